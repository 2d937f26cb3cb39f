/* src/server/preview.h: the Preview step of the web app (thesis §5.2, figures 5.9–5.10):
 * contours and a hillshade of a test tile and its neighbours, for the parameters chosen.
 *
 * What a preview does now:
 *   1. the DEM of the tiles (dem_source_read: a DEM input is read from its file, a lidar
 *      input is gridded by the DEM builder at `res`);
 *   2. the method, through ih_method_run (method.h) with the options of the one table
 *      (ih_params_method_options) in the window's units: raw and smooth per tile, each
 *      tile read with ih_smooth_radius() of overlap so that tiles agree where they meet;
 *      naive and optimize once over the whole window as a seamless mosaic, as a map
 *      makes it; then per tile, on up to 9 threads (ih_parallel_for), contours at `interval`
 *      (ih_contours_extract) simplified by RDP at 0.1 m, the base map's raw contours
 *      at `basemap` when it is not 0, and the tile's score S_λ (score.h: ih_score_dem of
 *      the method's DEM against the tile's DEM, the contours drawn, λ = `lambda`);
 *      with "compare", the same for a second set of options (another method);
 *   3. a hillshade (ih_hillshade) of the raw DEM, warped to Web Mercator (EPSG:3857, what
 *      Leaflet shows) and written as a PNG (GDAL's PNG driver);
 *   4. the contours reprojected to EPSG:4326 as GeoJSON, with "level", "index" (every
 *      5th level) and "closed"; "score": the mean over the tiles of S_λ, mse and energy
 *      (each tile scored as the thesis scores a tile), with each tile's.
 * Knolls, Bézier curves and form lines are the map's (Generate), not the preview's; the
 * result lists which options were applied.
 *   5. with "layers": true, the base map's other layers of the tiles' union (vegetation,
 *      water, buildings, vector data, cliffs, boulders, north lines) as "layers", one
 *      FeatureCollection each in EPSG:4326 with each feature's ISOM "code", made by the
 *      map run of `isohyp map` (preview_layers.h); when that run fails, "layers" is null
 *      and "layers_error" says why, and the contours are still sent. This step runs
 *      after step 1 and before step 2: the run takes the window of step 1 as its DEM (the
 *      window then also holds the layers' margin, PREVIEW_LAYERS_MARGIN_M), and the cells
 *      where it draws no contours (water, vector water) are blanked in step 2's surfaces
 *      before they are contoured, as the map blanks its own. "layers_declination" (the
 *      magnetic north the area patterns turn with), "layers_scale", "layers_dem_reused".
 *
 * Steps 1 and 3 depend on the input, the resolution and the tile only: they are cached
 * (preview_cache), so that after a parameter change only step 2 and 4 run again; step 5
 * is cached too, under the options it depends on.
 *
 * Events: "progress" {stage, done, total}, then "result" {...} or "error" {message}.
 */
#ifndef IH_SERVER_PREVIEW_H
#define IH_SERVER_PREVIEW_H

#include <stddef.h>

#include "isohyp/options.h"
#include "isohyp/parallel.h"
#include "isohyp/raster.h"
#include "server/catalog.h"
#include "server/jobs.h"
#include "server/preview_layers.h"

/* What does not change when only the parameters do: the DEM window last read and the
 * hillshade last drawn, each kept under a key of the input (path, size and modification
 * time, so that a file changed on disk is read again), its CRS, the resolution and the
 * window (or the tile). Shared by the previews of one server (guarded by mu). */
typedef struct preview_cache {
  pthread_mutex_t mu;
  char *win_key;         /* NULL: empty */
  ih_raster win;
  char *png_key;
  char *png;             /* the hillshade's data URL */
  double bounds[4];
  char *layers_key;      /* the base map's layers last made: the key also holds every
                          * option of theirs (the layers' groups, scale), so that tuning
                          * the contours alone reuses them */
  preview_layers layers;
} preview_cache;

void preview_cache_init(preview_cache *c);
void preview_cache_free(preview_cache *c);

typedef struct preview_request {
  preview_cache *cache;  /* the server's (not owned), or NULL */
  size_t file;
  serve_snapshot input;  /* owned */
  int ti, tj;            /* the tile chosen */
  ih_params opt;
  int compare;           /* 1: also the contours and score of cmp (a second method) */
  ih_params cmp;
  int threads;           /* for the tiles; <= 0: all cores (at most 9 are used) */
  char *command;         /* the `isohyp map` line of these options (owned, may be NULL) */
  int layers;            /* 1: also the base map's layers (preview_layers.h) */
  const struct ih_wmm_model *wmm; /* their north lines: the server's magnetic model, or */
  double declination;    /* the declination given (degrees east) */
} preview_request;

void preview_request_free(void *req);
/* A job_fn: arg is a preview_request. */
void preview_run(serve_job *job, void *arg);

/* The input's grid. DEM inputs: the raster's own pixels (nothing to do). Lidar inputs:
 * cells of res metres aligned to the CRS grid (as the DEM builder makes them) over the
 * header bounds: sets in->gt, width, height and tile_px (tiles of about tile_size).
 * IH_ERR_CRS for a geographic lidar CRS. */
ih_status dem_source_grid(serve_snapshot *in, double res_m, ih_error *err);

/* The DEM samples of the pixel window [c0, c0 + nx) x [r0, r0 + ny) of the input's grid
 * into *out (ih_raster_free). DEM inputs: the raster's pixels (nodata becomes NaN). Lidar
 * inputs: the DEM builder (dem.h: Sibson natural-neighbour Z0 of the ground and water
 * points, seamless tiles) run on the tiles that touch the window, at res metres, on
 * `threads` threads; progress goes to `progress` (which may stop it). Cells the builder
 * leaves out (beyond the survey) are NaN. */
ih_status dem_source_read(const serve_snapshot *in, int c0, int r0, int nx, int ny, double res_m,
                          int threads, ih_progress progress, ih_raster *out, ih_error *err);

#endif
