/* src/pipeline/map_render.h: the map as a picture (cairo), for `isohyp map --png`. */
#ifndef IH_PIPELINE_MAP_RENDER_H
#define IH_PIPELINE_MAP_RENDER_H

#include <stddef.h>

#include "isohyp/omap.h"
#include "isohyp/raster.h"

/* The picture of a ground extent (metres) at 1:scale and dpi: ceil(extent / scale in
 * inches x dpi) pixels each way. IH_ERR_ARG (naming what) when a side is under 1 or over
 * cairo's 32767 pixels, or when its bytes (4 a pixel, 8 with the hillshade) exceed
 * budget: "lower --dpi, make the area smaller or raise --memory". *bytes may be NULL. */
ih_status ih__mapmaker_png_size(const char *what, double width_m, double height_m,
                                unsigned scale, double dpi, int hillshade, size_t budget,
                                int *w, int *h, double *bytes, ih_error *err);

/* Draw every object of the map at the map scale and dpi, grid north up, with the
 * styles of src/map/isom_style.c (x1.5 at 1:10000), ink by ink in ISOM 2017-2's order;
 * the extent is that of dem's cells with a height (ground units of unit_to_metre
 * metres), ceil(extent / scale in inches x dpi) pixels each way. The patterns and the
 * upright symbols point to magnetic north, grivation_deg east of grid north. With
 * hillshade, a hillshade of dem multiplies the area inks (the lines stay sharp). The PNG
 * records its dpi (pHYs) so that it prints at the map scale; written to a temporary file
 * and renamed. */
ih_status ih__mapmaker_render_png(const char *path, const ih_raster *dem, double unit_to_metre,
                                  const ih_map *map, unsigned scale, double dpi,
                                  double grivation_deg, int hillshade, size_t budget,
                                  ih_error *err);

#endif
