/* src/server/preview_layers.h: the base-map layers of a preview (issue 13 item 9):
 * vegetation and open land, water, buildings, the user's vector data, cliffs, boulders and
 * the magnetic north lines of the previewed area, made by the one map run that `isohyp map`
 * runs (ih_mapmaker_run, include/isohyp/mapmaker.h), not by a second pipeline.
 *
 * How: the run gets the request's options through the one mapping of the options table
 * (ih_params_apply), its DEM limited to the tiles' union and a margin (dem.area), the union
 * as its core (has_core: areas and lines cut there, points kept inside) and a GeoJSON of
 * every object (out_geojson) in a private temporary folder, and no .omap. The GeoJSON is
 * read back with OGR, each vertex reprojected to EPSG:4326 by the transformer that
 * reprojects the preview's contours (crs.h), and each feature put in its layer by its ISOM
 * 2017-2 code (preview_layer_of). The run takes the preview's DEM window (the one the
 * preview's contours are drawn on, cached by preview.c) as its DEM (dem_given) rather
 * than building it again from the file, and hands back where it draws no contours (water,
 * out_blank), which the preview blanks in its own contours as the map does. The contour
 * method of this run is raw: the preview
 * draws its own contours of the method chosen, and no other layer depends on the method
 * (they are made from the points or the true DEM, mapmaker.h steps 1b-1e and 4b); the
 * contour lines (1xx) of this run are not sent.
 */
#ifndef IH_SERVER_PREVIEW_LAYERS_H
#define IH_SERVER_PREVIEW_LAYERS_H

#include "base/ih_base.h"
#include "isohyp/options.h"
#include "isohyp/raster.h"
#include "isohyp/wmm.h"
#include "server/catalog.h"
#include "server/jobs.h"
#include "server/json.h"

/* The layers in drawing order (bottom first), as the page names them. */
#define PREVIEW_LAYERS 7
extern const char *const preview_layer_names[PREVIEW_LAYERS];

/* The layer (an index of preview_layer_names) of an ISOM 2017-2 code, or -1 for one the
 * preview does not send (the contours and landforms, 1xx: the preview's own). */
int preview_layer_of(const char *code);

typedef struct preview_layers {
  char *json;                      /* {"vegetation": FeatureCollection, ...} (owned), or NULL */
  size_t count[PREVIEW_LAYERS];    /* features of each layer */
  double ms;                       /* the map run and the reading back */
  char note[IH_ERROR_MAX];         /* why a layer is empty (the run's own notes) */
  ih_raster blank;                 /* NaN where the map draws no contours (water), 0
                                      elsewhere, on the run's DEM grid (owned; z NULL: none) */
  double declination;              /* degrees east of true north: magnetic north, along
                                      which the page turns the area patterns (407/409
                                      stripes, 402/404 dots) as the map's picture does */
  int dem_reused;                  /* the run took the preview's DEM window */
} preview_layers;

/* The layers of the union box (xmin, ymin, xmax, ymax in the input's CRS) of `in`, for the
 * options o (res already resolved), on `threads` threads; the magnetic model wmm or the
 * declination for the north lines. win: the preview's DEM window (lidar inputs: it holds
 * the box and the margin the layers need, PREVIEW_LAYERS_MARGIN_M), taken as the run's
 * DEM; NULL (or a DEM input): the run builds its DEM of the box and the margin from the
 * file. The job cancels it (IH_ERR_CANCELLED). */
#define PREVIEW_LAYERS_MARGIN_M 30.0 /* so that cliffs and boulders at the edge see the ground around */
ih_status preview_layers_run(serve_job *job, const serve_snapshot *in, const ih_params *o,
                             const double box[4], const ih_raster *win, int threads,
                             const ih_wmm_model *wmm, double declination, preview_layers *out,
                             ih_error *err);
/* A copy of l (json and blank) into out. */
int preview_layers_copy(const preview_layers *l, preview_layers *out);
void preview_layers_free(preview_layers *l);

#endif
