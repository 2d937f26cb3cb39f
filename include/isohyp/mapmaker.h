/* isohyp/mapmaker.h: the whole way from lidar (or a DEM) to an orienteering map:
 * DEM tiles (dem.h) → the contour method (raw isolines or normal-field smoothing,
 * smooth.h) → contours (contour.h: marching squares + topology-preserving RDP) →
 * cartography (carto.h: dot knolls, elongated knolls, depressions, index contours,
 * slope lines, Bézier curves) → a georeferenced .omap rotated to magnetic north
 * (omap.h, georef.h), and on request a GeoJSON of every object, the DEM as GeoTIFF
 * and a PNG preview.
 *
 * The DEM tiles are assembled into one raster in memory (4 bytes a cell: 16 MB a km²
 * at 0.5 m) and the method and contours run on the whole of it, so the map has no
 * tile seams at all. Areas larger than memory are for the batch mode (tile by tile
 * with frozen overlaps), which this function does not do.
 */
#ifndef ISOHYP_MAPMAKER_H
#define ISOHYP_MAPMAKER_H

#include "isohyp/carto.h"
#include "isohyp/dem.h"
#include "isohyp/error.h"
#include "isohyp/method.h"
#include "isohyp/smooth.h"
#include "isohyp/wmm.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_map_options {
  ih_dem_options dem;          /* the DEM stage (res, classes, polygon, crs, threads) */
  ih_method method;            /* default smooth */
  ih_smooth_options smooth;    /* the smoothing method's options (also the start of naive
                                  and optimize) */
  ih_naive_options naive;      /* method naive (method.h) */
  ih_optimize_options optimize;/* method optimize (method.h) */
  double lambda;               /* λ of the S_λ that naive and optimize use (default 0.01) */
  double interval;             /* contour interval, metres (default 5) */
  double base;                 /* levels are base + k·interval (default 0) */
  double simplify;             /* RDP tolerance, metres (default 0.1) */
  ih_carto_options carto;      /* knolls, index contours, slope lines, Bézier, form lines */
  int form_lines;              /* add form lines (thesis A.1): half-interval lines kept where
                                  dropping them worsens the Sibson Z1 re-interpolation error
                                  by more than carto.form_threshold */
  unsigned scale;              /* 15000 or 10000 (default 15000) */
  const char *symbols;         /* a user's symbol set (.omap) or NULL for isohyp's ISOM 2017-2 */
  double decimal_year;         /* the map date, for the magnetic declination */
  const ih_wmm_model *wmm;     /* the magnetic model; NULL: use declination as given */
  double declination;          /* degrees east, only when wmm is NULL */
  const char *out_omap;        /* required */
  const char *out_geojson;     /* optional: every object with its ISOM code */
  const char *out_dem;         /* optional: the DEM as GeoTIFF */
  const char *out_png;         /* optional: a preview in ISOM colours */
  double png_dpi;              /* default 300 */
  int png_hillshade;           /* draw a hillshade under the preview */
  ih_progress progress;        /* whole run, in per mille */
} ih_map_options;

void ih_map_options_default(ih_map_options *o);

/* The stage a run of ih_map_run with this method is in at a progress value (per mille of
 * o->progress): "reading the points", "building the DEM", "contour method", "contours",
 * "cartography", "writing", "done". The split follows the stages' usual share of the time
 * (the naive and optimize methods take most of a run), so that time-left estimates from
 * the progress are about right. */
const char *ih_map_stage_at(ih_method method, uint64_t permille);

typedef struct ih_map_summary {
  ih_dem_summary dem;
  size_t contours, index_contours, knolls, elongated_knolls, depressions, slope_lines, form_lines;
  size_t objects;
  double declination, convergence, grivation; /* degrees, as written */
  int epsg;
  double seconds_dem, seconds_method, seconds_contours, seconds_carto, seconds_write;
} ih_map_summary;

void ih_map_summary_free(ih_map_summary *s);

ih_status ih_map_run(const char *const *inputs, size_t n_inputs, const ih_map_options *o,
                     ih_map_summary *s, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
