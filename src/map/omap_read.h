/* src/map/omap_read.h: reading an OpenOrienteering Mapper file (XML format) as a libxml2
 * tree, safely, for the two readers of .omap files: the scorer's contours
 * (src/contour/contour_read.c) and `isohyp map --layers` (src/pipeline/map_refresh.c).
 * Library-internal. */
#ifndef IH_MAP_OMAP_READ_H
#define IH_MAP_OMAP_READ_H

#include <stddef.h>

#include <libxml/tree.h>

#include "isohyp/error.h"
#include "isohyp/georef.h"
#include "isohyp/omap.h"

/* Parse the file at path (data NULL) or the bytes data[0..size) named path. The file is
 * untrusted: no network, no external DTD, no entity substitution, libxml2's default
 * limits, nothing printed. IH_ERR_FORMAT naming the file and libxml2's reason. */
ih_status ih__omap_parse(const char *path, const char *data, size_t size, xmlDocPtr *out, ih_error *err);

/* The text of attribute `name` (its text children only) into buf; 0 when n has none. */
int ih__xml_attr_text(xmlNodePtr n, const char *name, char *buf, size_t size);
double ih__xml_attr_d(xmlNodePtr n, const char *name, double fallback);
/* An integer attribute; fallback when missing, not a number or outside [lo, hi]. */
long ih__xml_attr_l(xmlNodePtr n, const char *name, long lo, long hi, long fallback);
/* The first element called name among first, its following siblings and their
 * descendants, in document order (iterative, elements only). */
xmlNodePtr ih__xml_find(xmlNodePtr first, const char *name);
/* The text and CDATA children of n joined (malloc'd; NULL when out of memory). */
char *ih__xml_text(xmlNodePtr n);
/* Is n an element called name? */
int ih__xml_is(xmlNodePtr n, const char *name);

/* The projected georeferencing of a parsed map: scale, grid_scale_factor (as
 * combined_scale_factor), auxiliary_scale_factor, declination, grivation, the reference
 * point and the EPSG code of <projected_crs id="EPSG"><parameter> (0 when the CRS is
 * given otherwise). IH_ERR_FORMAT naming path when the map has no projected reference
 * point. */
ih_status ih__omap_georef(xmlDocPtr doc, const char *path, ih_georef *g, ih_error *err);

/* An object's coordinate text, "x y flags;x y;..." (paper µm, y down; Mapper's point
 * flags, 1: the next three points are a cubic Bézier segment's), into (*v)[0..n), grown
 * as needed (*cap its capacity); the count n, or (size_t)-1 when out of memory. */
size_t ih__omap_coords(const char *text, ih_map_vertex **v, size_t *cap);

#endif
