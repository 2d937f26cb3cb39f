/* isohyp/mapmaker.h: the whole way from lidar (or a DEM) to an orienteering map:
 * DEM tiles (dem.h) → the contour method (method.h: raw isolines, normal-field
 * smoothing, naive or optimize, through ih_method_run) → contours (contour.h: marching squares + topology-preserving RDP) →
 * cartography (carto.h: dot knolls, elongated knolls, depressions, index contours,
 * slope lines, Bézier curves) → a georeferenced .omap rotated to magnetic north
 * (omap.h, georef.h), and on request a GeoJSON of every object, the DEM as GeoTIFF
 * and a PNG preview.
 *
 * The DEM tiles are assembled into one raster in memory (4 bytes a cell: 16 MB a km²
 * at 0.5 m) and the method runs on the whole of it as a seamless mosaic (§4.1.2) and
 * the contours on its result, so the map has no tile seams. Areas larger than memory are for the batch mode (tile by tile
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

typedef struct ih_mapmaker_options {
  ih_dem_options dem;          /* the DEM stage (res, classes, polygon, crs, threads) */
  ih_method_options method;    /* the contour method (method.h; default smooth) and its
                                  lengths in metres on the ground: method.score.interval
                                  the contour interval (default 5), .base (levels are
                                  base + k·interval, default 0), .simplify the RDP
                                  tolerance (default 0.1), .lambda the λ of the S_λ that
                                  naive and optimize use (default 0.01). The run converts
                                  them to the DEM's units (ih_method_run) */
  ih_carto_options carto;      /* knolls, index contours, slope lines, Bézier, form lines;
                                  lengths in metres, areas in m² */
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
  size_t memory_budget;        /* bytes the run may plan to use (cost.h); 0: half the
                                  physical memory. Checked when the DEM's extent is known,
                                  before any tile is gridded */
} ih_mapmaker_options;

void ih_mapmaker_options_default(ih_mapmaker_options *o);

/* The stage a run of ih_mapmaker_run with this method is in at a progress value (per mille of
 * o->progress): "reading the points", "building the DEM", "contour method", "contours",
 * "cartography", "writing", "done". The split follows the stages' usual share of the time
 * (the naive and optimize methods take most of a run), so that time-left estimates from
 * the progress are about right. */
const char *ih_mapmaker_stage_at(ih_method method, uint64_t permille);

typedef struct ih_mapmaker_summary {
  ih_dem_summary dem;
  size_t contours, index_contours, knolls, elongated_knolls, depressions, slope_lines, form_lines;
  size_t objects;
  double declination, convergence, grivation; /* degrees, as written */
  int epsg;
  double seconds_dem, seconds_method, seconds_contours, seconds_carto, seconds_write;
  int refused;  /* 1: refused before the work by a limit of cost.h (too many contour levels,
                   over memory_budget), IH_ERR_ARG: the values given cannot work */
} ih_mapmaker_summary;

void ih_mapmaker_summary_free(ih_mapmaker_summary *s);

/* The run. Its names are ih_mapmaker_*: ih_map_* is the map document's (omap.h). */
ih_status ih_mapmaker_run(const char *const *inputs, size_t n_inputs,
                          const ih_mapmaker_options *o, ih_mapmaker_summary *s, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
