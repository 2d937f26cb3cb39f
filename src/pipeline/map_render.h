/* src/pipeline/map_render.h: a PNG preview of the map (cairo). */
#ifndef IH_PIPELINE_MAP_RENDER_H
#define IH_PIPELINE_MAP_RENDER_H

#include "isohyp/carto.h"
#include "isohyp/raster.h"

/* Draw the features at the map scale and dpi, grid north up, in ISOM 2017-2 colours and
 * line widths (×1.5 at 1:10000), over a hillshade of dem when hillshade is set. Written
 * to a temporary file and renamed. */
ih_status ih__mapmaker_render_png(const char *path, const ih_raster *dem, const ih_carto_set *cs,
                                  unsigned scale, double dpi, int hillshade, ih_error *err);

#endif
