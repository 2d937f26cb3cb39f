/* src/dem/dem_internal.h: pieces of the DEM stage shared between its files. */
#ifndef IH_DEM_INTERNAL_H
#define IH_DEM_INTERNAL_H

#include "isohyp/dem.h"

/* An area polygon read with OGR from any vector file (GeoJSON, GeoPackage, ...): the
 * union of its polygons. */
typedef struct ih_dem_area ih_dem_area;
/* The area of a run: o->polygon read from its file, or o->area built in memory; *out is
 * NULL when the run has none. IH_ERR_ARG when both are given. */
ih_status ih__dem_area_open(const ih_dem_options *o, ih_dem_area **out, ih_error *err);
/* How messages name the run's area: its file, or o->area.name ("the area"). */
const char *ih__dem_area_label(const ih_dem_options *o);
/* Does the rectangle [x0,x1] × [y0,y1] touch the area? */
int ih__dem_area_touches(const ih_dem_area *a, double x0, double y0, double x1, double y1);
/* Its bounding box: xmin, ymin, xmax, ymax. */
void ih__dem_area_envelope(const ih_dem_area *a, double box[4]);
void ih__dem_area_free(ih_dem_area *a);

/* The raster-input path of ih_dem_build (dem_rasters.c). */
ih_status ih__dem_build_rasters(const char *const *inputs, size_t n_inputs, const ih_dem_options *o,
                                const ih_dem_callbacks *cb, void *user, ih_dem_summary *s,
                                ih_error *err);

#endif
