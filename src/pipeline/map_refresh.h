/* src/pipeline/map_refresh.h: `isohyp map --layers LIST` on an existing map
 * (map_refresh.c): the named layers' objects regenerated, everything else of the map kept.
 * Library-private; used by map_run.c. */
#ifndef IH_PIPELINE_MAP_REFRESH_H
#define IH_PIPELINE_MAP_REFRESH_H

#include <stddef.h>

#include <libxml/tree.h>

#include "isohyp/error.h"
#include "isohyp/georef.h"
#include "isohyp/omap.h"

typedef struct ih__map_refresh {
  const char *path; /* the existing map (borrowed) */
  xmlDocPtr doc;    /* it, parsed */
  ih_georef g;      /* its georeferencing */
} ih__map_refresh;

/* Read the existing map at path: a Mapper XML file (<map>) with a projected
 * georeferencing, an EPSG code, <symbols> whose symbols have codes, and <parts> with
 * <objects>. IH_ERR_FORMAT / IH_ERR_IO naming the file and what is wrong. */
ih_status ih__map_refresh_open(const char *path, ih__map_refresh *r, ih_error *err);

/* The new run's georeferencing g against the map's: the same scale, EPSG code, reference
 * point (1 mm) and combined scale factor (1e-6), else IH_ERR_ARG naming both. On success
 * g's declination and grivation become the map's, so that the new objects are placed as
 * the kept ones are (a refresh on another date does not turn the map). */
ih_status ih__map_refresh_georef(const ih__map_refresh *r, ih_georef *g, ih_error *err);

typedef struct ih__map_refresh_stats {
  size_t kept, removed, added; /* objects of the map kept, of the named layers removed, new */
  size_t templates_linked;     /* templates of the fresh map the map did not link, linked */
} ih__map_refresh_stats;

/* The merge: every object of the map whose symbol's code is in one of the layers of the
 * bit set `layers` (omap.h, ih_map_layer_of) is removed, and the objects of those layers
 * in fresh_path (the run's new map, written with the georeferencing of
 * ih__map_refresh_georef) take their place (where the layer's first object was, else at
 * the end of the first part), referring to the map's symbol of the same code. The rest of
 * the map (notes, georeferencing, colours, symbols, other objects, templates, view) is
 * kept node for node, but that the fresh map's templates (the run's regenerated ones) that
 * the map does not link (by file name) are linked at the end of its list. The result goes
 * to out_path (may be fresh_path). IH_ERR_FORMAT when
 * the map lacks a symbol the new objects need, IH_ERR_IO naming the file. */
ih_status ih__map_refresh_merge(ih__map_refresh *r, const char *fresh_path, unsigned layers,
                                const char *out_path, ih__map_refresh_stats *stats, ih_error *err);

/* The (merged) map's objects as an ih_map (omap.h), for the picture of the whole map
 * (map_render.c): ground coordinates through the map's georeferencing, point rotations
 * back to directions, paths split into their parts (a closed first part a ring, its
 * closed followers holes). Text objects, objects of a symbol without a code and paths
 * the map could not hold (fewer than 3 distinct vertices in a ring, a curve cut short)
 * are left out: *skipped counts them. */
ih_status ih__map_refresh_objects(const ih__map_refresh *r, ih_map **out, size_t *skipped, ih_error *err);

/* --geojson on a refresh (map_refresh_geojson.c): into out_path (a temporary of
 * final_path, whose extension picks GeoJSON or GeoPackage), the features of `existing`
 * (the file at final_path before the run; NULL or missing: none) whose code is in no
 * layer of `layers`, and in place of the others the features of fresh_path (the run's
 * GeoJSON) of those layers, in the run's order. The existing file must be in the CRS wkt
 * and have a field "code". *kept, *added: features kept and written from the run. */
ih_status ih__map_refresh_geojson(const char *existing, const char *fresh_path, unsigned layers,
                                  const char *out_path, const char *final_path, const char *wkt,
                                  size_t *kept, size_t *added, ih_error *err);

void ih__map_refresh_close(ih__map_refresh *r);

#endif
