/* isohyp/mapmaker.h: the whole way from lidar (or a DEM) to an orienteering map, as
 * `isohyp map`, `isohyp demo` and the web app's Generate run it (ih_mapmaker_run):
 *   1. DEM tiles (dem.h: Sibson Z0 of the ground points, or the input rasters), limited
 *      to o->dem's polygon or area, assembled into one raster in memory;
 *   2. the contour method (method.h, through ih_method_run, o->method): raw isolines,
 *      normal-field smoothing (smooth, the default; smooth.h), the thesis's naive
 *      correction or the S_λ optimiser; raw and smooth on the whole raster, naive and
 *      optimize as the seamless mosaic of 256² windows from the centre (§4.1.2);
 *   3. contours of its result (contour.h: marching squares + topology-preserving RDP) at
 *      method.score.interval, and with form_lines the half-interval candidates;
 *   4. cartography on the true DEM (carto.h: dot knolls, elongated knolls, depressions,
 *      index contours, slope lines, form lines, Bézier curves);
 *   4b. rock and relief on the true DEM (relief.h: 201/202 cliffs oriented downhill on
 *      the right, 204/205 boulders clear of the knoll dots, 601 magnetic north lines
 *      through the map's reference point);
 *   5. a georeferenced .omap in ISOM 2017-2 symbols (or o->symbols) rotated to magnetic
 *      north (omap.h, georef.h, wmm.h), and on request a GeoJSON (or GeoPackage) of every
 *      object, the DEM as GeoTIFF and a PNG of the whole map (ISOM colours and patterns,
 *      default 600 dpi; its pixels count against the memory budget before the DEM).
 * ih_mapmaker_stage_at names these stages for a progress value; ih_mapmaker_summary
 * counts what each made and times it.
 *
 * The map is bounded by memory: the raster takes 4 bytes a cell (16 MB a km² at 0.5 m),
 * the method's result as much again, and a run refuses an area too large for one map
 * (IH_ERR_NOMEM: limit it with a polygon). Lidar inputs whose headers' bounds are wider or
 * taller than map_unit are mapped instead as the work units of a plan (cluster.h), one
 * after the other with finished neighbours frozen, and merged (merge.h): the peak memory
 * is then that of one unit plus the merged map's objects (src/pipeline/map_units.c says
 * which outputs this covers).
 */
#ifndef ISOHYP_MAPMAKER_H
#define ISOHYP_MAPMAKER_H

#include "isohyp/buildings.h"
#include "isohyp/water.h"
#include "isohyp/intensity.h"
#include "isohyp/vector.h"
#include "isohyp/carto.h"
#include "isohyp/dem.h"
#include "isohyp/error.h"
#include "isohyp/method.h"
#include "isohyp/relief.h"
#include "isohyp/smooth.h"
#include "isohyp/vegetation.h"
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
  ih_relief_options relief;    /* cliffs, boulders, north lines (relief.h); lengths in metres */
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
  const char *out_png;         /* optional: the whole map as a picture, ISOM 2017-2 colours
                                  and patterns (src/pipeline/map_render.c), grid north up */
  double png_dpi;              /* its dots per inch of paper at the map scale (default 600,
                                  print quality) */
  int png_hillshade;           /* a hillshade multiplied over the picture's area colours */
  ih_progress progress;        /* whole run, in per mille */
  int vegetation;              /* the vegetation layer (vegetation.h; default on): lidar
                                  inputs only, its areas under the contours */
  ih_veg_options veg;          /* its bands and thresholds (metres) */
  int buildings;               /* buildings from class 6 (buildings.h; default on) */
  ih_bld_options bld;
  int water;                   /* water (301) from class 9 (water.h; default on); no
                                  contours inside it */
  ih_wat_options wat;
  int intensity;               /* the intensity filter (intensity.h; default off) */
  ih_int_options inten;
  char intensity_symbol[8];    /* its area symbol's code (default "301") */
  const char *vector[IH_VEC_FILES_MAX]; /* the user's vector files (vector.h: roads, paths, railways,
                                  power lines, fences, streams, buildings, water), n_vector
                                  of them; they take precedence over the lidar's 521/301 */
  size_t n_vector;
  int templates;               /* the template GeoTIFFs (default on): MAP.hillshade.tif and
                                  MAP.slope.tif, for lidar with vegetation also
                                  MAP.canopy.tif and MAP.vegdensity.tif, beside the map
                                  (MAP: out_omap without .omap), part of its output set and
                                  linked as georeferenced templates (map_templates.c) */
  const char *templates_dir;   /* with out_omap NULL (a work unit, src/cluster/unit_run.c):
                                  the template GeoTIFFs as DIR/KIND.tif in this folder, cut
                                  at `core` with has_core, linked nowhere (the merge
                                  mosaics them); NULL: none without out_omap */
  double basemap;              /* > 0: the base map (thesis fig. 5.10): raw contours of the
                                  true DEM at this interval (m), as hidden non-printing
                                  helper lines 101.2; 0 none (default) */
  size_t memory_budget;        /* bytes the run may plan to use (cost.h); 0: half the
                                  physical memory. Checked when the DEM's extent is known,
                                  before any tile is gridded */
  const char *out_surface;     /* optional: the contour method's result as GeoTIFF */
  int has_core;                /* a work unit of a plan (cluster.h): the traced contours are
                                  cut at `core` before they are simplified (closed ones
                                  smaller than core_whole on both sides kept whole by the
                                  core holding their centre, ih_contours_cut_box); in the
                                  GeoJSON/GeoPackage output areas and cliffs are cut at the
                                  core and points kept when the core holds them. out_omap
                                  may then be NULL */
  double core[4];              /* minx, miny, maxx, maxy (CRS units), half-open */
  double core_whole;
  /* optional (naive, optimize): values the contour method keeps (ih_mosaic_options.pin),
   * asked for once the DEM's grid is known: pin fills value (NaN) and weight (0), each
   * dem->nx * dem->ny floats, for a plan's unit from its finished neighbours' surfaces
   * (src/cluster/unit_pin.c); an error fails the run. NULL: none */
  ih_status (*pin)(void *user, const struct ih_raster *dem, float *value, float *weight,
                   ih_error *err);
  void *pin_user;
  unsigned layers;             /* bit set of the layers to make (omap.h IH_MAP_LAYER_*;
                                  default IH_MAP_LAYERS_ALL, 0 reads as all) */
  int refresh;                 /* when out_omap exists: regenerate only `layers` in it and
                                  keep all its other objects, its symbols, templates and
                                  view (src/pipeline/map_refresh.c); its georeferencing
                                  must be this run's; out_png then draws the refreshed map
                                  (its kept objects too). out_geojson is refused with
                                  layers other than all */
  int point_cache;             /* 1 (default): each lidar input decoded once, its points kept
                                  for the later passes in a temporary file beside the output
                                  (las_cache.h); 0: every pass decodes it (for tests and
                                  benchmarks; the outputs are the same bytes) */
  /* optional: the DEM already made from these inputs by ih_dem_build at dem.res (the web
   * app's preview window, src/server/dem_source.c), used for step 1 instead of building
   * it again: the run copies its cells (z in the CRS's units, NaN where none) and takes the
   * CRS, units and kind from dem_given_summary (crs_wkt, or the raster's; unit_to_metre,
   * unit_name; has_data_box 1 when the inputs are rasters, 0 for lidar). dem.area and
   * dem.polygon are not used then; the points' passes (vegetation, buildings, water) still
   * read the inputs, on its grid. NULL: the DEM is built */
  const struct ih_raster *dem_given;
  const ih_dem_summary *dem_given_summary;
  /* optional: where the run draws no contours (water from class 9 and the lakes, vector
   * water; step 2): on return a raster on the DEM's grid, NaN at the blanked cells and 0
   * elsewhere (the caller frees it, ih_raster_free), for a caller that draws contours of
   * its own on that grid (the web app's preview). NULL: not made */
  struct ih_raster *out_blank;
  double map_unit;             /* metres (CRS units); lidar inputs whose bounds exceed it on
                                  a side are mapped in work units of this edge and merged
                                  (src/pipeline/map_units.c); INFINITY: always in memory.
                                  Default 1000 (the options table's map-unit) */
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
  size_t cliffs, impassable_cliffs, north_lines; /* 202 + 201 lines, of them 201; 601 */
  size_t boulders, large_boulders;               /* 204 + 205 points, of them 205 */
  size_t objects;
  size_t geojson_objects;      /* features written to out_geojson (after the core's cut) */
  size_t veg_polygons;         /* vegetation areas written */
  double veg_area_m2[IH_VEG_CLASSES]; /* ground area of each class (before simplification) */
  char veg_note[512];          /* why there is no vegetation, when there is none */
  double seconds_veg;
  size_t buildings;            /* 521 areas written */
  size_t building_returns;     /* class 6 returns seen */
  ih_bld_source building_source; /* where the buildings came from: class 6 or, with no
                                    class 6 in the inputs, roofs (buildings.h) */
  size_t roof_returns;         /* IH_BLD_ROOFS: single returns on the roofs found */
  double seconds_buildings;
  size_t water_areas;          /* 301 and 302 areas written */
  size_t shallow_areas;        /* of them, 302 shallow water (water.h) */
  double shallow_area_m2;
  size_t water_returns;        /* class 9 returns seen */
  double water_area_m2;
  double seconds_water;
  size_t lakes;                /* of them, lakes without returns (water.h) */
  double lake_confidence_min;  /* the least sure of them (0 without) */
  double lake_spread_max;      /* the largest rim spread of them, m */
  size_t gaps_not_level;       /* enclosed no-return areas left out as not level */
  size_t intensity_areas;      /* the intensity filter's areas written */
  size_t intensity_singles, intensity_picked; /* single ground returns seen / in range */
  double seconds_intensity;
  size_t vector_objects;       /* objects from the vector files (vector.h) */
  size_t vector_read, vector_unmapped, vector_outside, vector_invalid; /* features read, mapped
                                  by no rule, wholly outside the map's area (the DEM's cells
                                  with data), geometries PROJ could not reproject
                                  or GEOS could not clip */
  size_t vector_replaced_buildings, vector_replaced_water; /* lidar 521 / 301 areas dropped
                                  for the vector ones they overlap */
  double seconds_vector;
  size_t lidar_decodes;        /* passes that decoded a lidar input (las_cache.h): one a
                                  file with point_cache on */
  size_t lidar_cache_served;   /* passes that streamed the points from the cache */
  uint64_t lidar_cache_bytes;  /* the cache's temporary file at its largest */
  size_t basemap_contours;     /* 101.2 helper lines written */
  size_t templates;            /* template GeoTIFFs written and linked */
  double declination, convergence, grivation; /* degrees, as written */
  int epsg;
  double seconds_dem, seconds_method, seconds_contours, seconds_carto, seconds_relief, seconds_write;
  double seconds_png;          /* drawing and writing the picture (part of seconds_write) */
  int refreshed;               /* out_omap existed and was refreshed (options.refresh) */
  size_t refresh_kept, refresh_removed; /* its objects kept, and removed for the new ones */
  size_t refresh_templates;    /* of `templates`, those it did not link yet, now linked */
  size_t geojson_kept;         /* --layers: features of out_geojson kept from the file there
                                  (src/pipeline/map_refresh_geojson.c); the run's, of the
                                  named layers, are geojson_objects - geojson_kept */
  size_t refresh_unpictured;   /* its objects the picture (out_png) leaves out: text, or
                                  geometry an ih_map cannot hold */
  int refused;  /* 1: refused before the work by a limit of cost.h (too many contour levels,
                   over memory_budget), IH_ERR_ARG: the values given cannot work */
  size_t units;                /* > 0: mapped in this many work units of map_unit, merged
                                  (map_units.c); the per-stage counts above are then 0 */
  long unit_peak_rss_kib;      /* the process's peak RSS after the last unit */
  size_t merged_lines, merged_joins, merged_areas; /* the merge's (merge.h) */
  char merged_codes[1024];     /* the merged objects by ISOM code (ih_merge_codes_text) */
} ih_mapmaker_summary;

void ih_mapmaker_summary_free(ih_mapmaker_summary *s);

/* The run. Its names are ih_mapmaker_*: ih_map_* is the map document's (omap.h). */
ih_status ih_mapmaker_run(const char *const *inputs, size_t n_inputs,
                          const ih_mapmaker_options *o, ih_mapmaker_summary *s, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
