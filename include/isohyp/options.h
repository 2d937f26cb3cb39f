/* isohyp/options.h: the parameters of a map run, in ONE table that every front end uses:
 * the `isohyp map` command line (--NAME VALUE), the server's JSON (key NAME) and the web
 * app's Parameters step (GET /api/options). Each option has one name, one default and one
 * range everywhere, all written down in src/pipeline/options.c.
 *
 * The parameters are those of the thesis's OmapMaker (§5.2, figure 5.10, appendix A):
 *   interval      contour interval (m)
 *   method        raw | smooth | naive | optimize (chapter 4: raw marching squares, normal-
 *                 field smoothing §4.1.1, the naive interpolation correction §4.1.3, the
 *                 score optimiser)
 *   iterations    passes of the normal-field smoothing (smooth, and the start of naive
 *                 and optimize)
 *   naive-steps   update steps of the naive method (§4.1.3)
 *   optimize-evaluations, optimize-seed   the optimiser's budget per tile and its seed
 *   basemap       interval of the high-resolution base map contours, 0 = none
 *   knoll-min     closed loops smaller than this (m²) are dropped (appendix A.2)
 *   knoll-max     loops between knoll-min and knoll-max become dot knolls / depressions
 *   bezier-error  largest distance of the fitted Bézier curves from the polyline (m), 0 = none
 *   form-lines    form lines (appendix A.1) on / off
 *   scale         map scale denominator, 15000 or 10000 (ISOM 2017-2 symbol sets)
 *   res           DEM cell size (m) when the DEM is built from lidar (§3.1: 0.5 m); "auto"
 *                 (the default, stored as 0): from the ground-point density (dem.h,
 *                 ih_dem_res_for_density), a raster input keeps its own cells
 *   lambda        λ of the score S_λ (eq. 3.1; 0.01 in §4)
 *   max-shift     the vertical bound of the DEM-editing methods, in contour intervals:
 *                 A within T ± max-shift · interval in every cell (method.h), so no
 *                 contour lies where the ground is further than that from its level;
 *                 0.25 (a quarter interval) by default, "none" for no bound
 *   vegetation, veg-*   the vegetation layer and its bands and thresholds (vegetation.h)
 *   buildings, building-*   buildings (521) from class 6 returns, or from flat roofs of
 *                 single returns where no input has class 6 (buildings.h)
 *   water, water-min-area   water (301) from class 9 returns (water.h)
 *   water-lakes, water-lake-spread   lakes without returns (water.h)
 *   water-shallow, water-shallow-share   shallow water (302) inside it (water.h)
 *   intensity, intensity-min/-max/-symbol   the intensity filter (intensity.h)
 *   vector        the user's vector files (vector.h), repeatable; none by default
 *   layers        the map's layers a run makes (omap.h: contours, vegetation, water,
 *                 cliffs, buildings, boulders, vector, north, basemap), "all" by default;
 *                 given, on an existing map, only those are regenerated and the rest of
 *                 the map is kept (src/pipeline/map_refresh.c)
 *   map-unit      a survey larger than this (m) is mapped in work units of this edge and
 *                 merged, in bounded memory (src/pipeline/map_units.c); none: in memory
 *
 * Values as text: numbers in C syntax ("2.5"), booleans "on"/"off" (also true/false, yes/no,
 * 1/0), choices by their name ("smooth", "15000"), a LIMIT as a number or "none". ih_params_command() renders the
 * `isohyp map` command line that gives a set of options, for the web app to show; the
 * two knoll areas are written as `--knolls MIN,MAX`, the form `isohyp map` reads, and a
 * boolean as the flag `--NAME` (on) or `--NAME=off`.
 *
 * ih_params is what a user tunes; the full configuration of a run (outputs, CRS, magnetic
 * model, ...) is the map pipeline's own options struct. The method is method.h's
 * ih_method. Lengths (interval, basemap, bezier-error, res) are metres on the ground, areas
 * m², whatever the data's CRS: the method stage converts them to the raster's units
 * (ih_method_run), the map run its cartography's.
 */
#ifndef ISOHYP_OPTIONS_H
#define ISOHYP_OPTIONS_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/method.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An IH_PARAM_FILES value: file names, borrowed (the caller keeps them alive). */
#define IH_PARAM_FILES_MAX 16
typedef struct ih_param_files {
  int n;
  const char *path[IH_PARAM_FILES_MAX];
} ih_param_files;

typedef struct ih_params {
  double interval;         /* m */
  ih_method method;
  int iterations;
  int naive_steps;
  int optimize_evaluations;
  int optimize_seed;
  double basemap;          /* m, 0: no base map */
  double knoll_min;        /* m² */
  double knoll_max;        /* m² */
  double bezier_error;     /* m, 0: polylines */
  int form_lines;          /* 0 / 1 */
  int scale;               /* 15000 or 10000 */
  double res;              /* m; 0: auto (IH_DEM_RES_AUTO) */
  double lambda;
  double max_shift;        /* contour intervals; INFINITY: none */
  int vegetation;          /* 0 / 1: the vegetation layer (include/isohyp/vegetation.h) */
  double veg_cell;         /* m */
  double veg_under_min, veg_under_max, veg_low_min, veg_low_max; /* m */
  double veg_open_cover, veg_rough_share;
  double veg_green_1, veg_green_2, veg_green_3, veg_under_1, veg_under_2;
  int buildings;           /* 0 / 1: buildings from class 6 (include/isohyp/buildings.h) */
  double building_min_area; /* m² */
  int building_source;     /* ih_bld_source: auto, class6, roofs */
  double building_roof_height, building_roof_rms; /* m */
  double building_roof_single;
  int water;
  double water_min_area;    /* m² */
  int water_lakes;          /* 0 / 1: lakes without returns (water.h, src/water/wat_gaps.c) */
  double water_lake_spread; /* m */
  double water_lake_min_area; /* m² */
  int water_shallow;          /* 0 / 1: shallow water, 302 (water.h, src/water/wat_shallow.c) */
  double water_shallow_share;
  int intensity;            /* 0 / 1: the intensity filter (include/isohyp/intensity.h) */
  double intensity_min, intensity_max; /* the file's intensity units */
  int intensity_symbol;     /* 301, 302, 401 or 403 */
  int cliffs;              /* 0 / 1 */
  double cliff_small;      /* m */
  double cliff_large;      /* m */
  double cliff_min_length; /* m */
  int boulders;            /* 0 / 1 */
  double boulder_min;      /* m */
  int north_lines;         /* 0 / 1 */
  int templates;           /* 0 / 1: the hillshade, slope, canopy and density GeoTIFFs as Mapper templates */
  ih_param_files vector;   /* the user's vector files (include/isohyp/vector.h) */
  int layers;              /* bit set of the map's layers (omap.h IH_MAP_LAYER_*): the ones a
                              run makes; on an existing map only these are regenerated */
  double map_unit;         /* m; INFINITY: none, one map in memory (mapmaker.h map_unit) */
} ih_params;

typedef enum ih_param_type {
  IH_PARAM_NUMBER = 0, /* a double in [min, max] */
  IH_PARAM_INT,        /* an integer in [min, max] */
  IH_PARAM_BOOL,       /* 0 or 1 */
  IH_PARAM_CHOICE,     /* one of choices[]; the field holds choice_values[k] */
  IH_PARAM_LIMIT       /* a double in [min, max], or the word "none": no limit, stored as
                          INFINITY (JSON: the string "none"; GET /api/options lists it as a
                          "number" with "none": "none") */,
  IH_PARAM_FILES       /* file names, repeatable (--vector A --vector B): each
                          ih_param_set_text adds one, up to IH_PARAM_FILES_MAX; the field is
                          an ih_param_files; as a number its count; formatted as the names
                          joined by ", ", or "none". GET /api/options lists it as "files";
                          the server takes no file names from a request (it reads only the
                          files it was started with: `isohyp serve --vector FILE`) */,
  IH_PARAM_NAMES       /* a set of the names choices[] (the map's layers): an int bit set,
                          bit k for choices[k]; max is every bit, the default; as text the
                          names joined by "," or "all" for every one. GET /api/options
                          lists it as "names" with its choices */
} ih_param_type;

typedef struct ih_param_desc {
  const char *name;              /* "interval": CLI --interval, JSON key "interval" */
  ih_param_type type;
  double def, min, max;          /* NUMBER/INT: default and range; BOOL: 0..1; CHOICE:
                                    def is the default's stored value, min/max unused */
  const char *unit;              /* "m", "m²" or "" */
  const char *const *choices;    /* CHOICE: NULL-terminated names, else NULL */
  const int *choice_values;      /* CHOICE: the stored value of each name */
  const char *label;             /* short label for a form: "Contour interval" */
  const char *help;              /* one sentence */
  size_t offset_;                /* internal: where the value lives in ih_params */
  const char *zero_name;         /* NUMBER: the word for the value 0, which then means
                                    "chosen from the data" (res: "auto"), accepted and
                                    printed instead of 0 and allowed beside [min, max];
                                    NULL: 0 is an ordinary number */
} ih_param_desc;

/* The defaults of the table. */
void ih_params_default(ih_params *o);

/* The table, in display order. */
size_t ih_param_count(void);
const ih_param_desc *ih_param_at(size_t i);
/* By name; NULL if none. */
const ih_param_desc *ih_param_find(const char *name);
/* The stage, or base-map layer, an option belongs to, for a form that groups them (the
 * web app's Parameters step, GET /api/options "group"): "contours" (the contour method and
 * its cartography), "map" (scale, DEM cells, templates), or the layer it tunes:
 * "vegetation", "water", "buildings", "vector", "cliffs", "boulders", "north-lines" (the
 * names of the preview's layers, src/server/preview_layers.h). Never NULL. */
const char *ih_param_group(const ih_param_desc *d);

/* Set one option from text (as on the command line). IH_ERR_ARG, with a message naming
 * the option, its range or choices, when the name is unknown or the value does not fit. */
ih_status ih_param_set_text(ih_params *o, const char *name, const char *text, ih_error *err);
/* Set a NUMBER, INT or BOOL option from a number (an INT must be integral, a BOOL 0 or 1),
 * or a CHOICE by its stored value (scale 10000). IH_ERR_ARG as above. */
ih_status ih_param_set_number(ih_params *o, const char *name, double v, ih_error *err);

/* The value as a number (BOOL 0/1, CHOICE its stored value). */
double ih_param_get_number(const ih_params *o, const ih_param_desc *d);
/* The value as text, in the form ih_param_set_text reads ("5", "smooth", "on"). */
void ih_param_format(const ih_params *o, const ih_param_desc *d, char *buf, size_t size);
/* The default as text. */
void ih_param_format_default(const ih_param_desc *d, char *buf, size_t size);

/* Checks across options (every value in range, knoll-min <= knoll-max). IH_ERR_ARG. */
ih_status ih_params_check(const ih_params *o, ih_error *err);

/* The `isohyp map` command line for these options: "isohyp map IN... -o OUT --NAME VALUE
 * ...", inputs and output quoted for a POSIX shell where needed; options equal to their
 * default are left out unless `all`. out may be NULL (no -o). Writes at most size bytes
 * (NUL-terminated when size > 0) and returns the length the whole line needs, as
 * snprintf does. */
size_t ih_params_command(const ih_params *o, const char *const *inputs, size_t ninputs,
                              const char *out, int all, char *buf, size_t size);

/* The parameters of the contour method (method.h) into mo: method, interval
 * (score.interval, metres), lambda (score.lambda), iterations (smooth.iterations),
 * naive-steps (naive.steps), optimize-evaluations/optimize-seed
 * (optimize.max_evaluations/seed), max-shift (max_shift, intervals). The other fields of mo are left as they are. The one
 * mapping of the table to the method, for the map run (ih_params_apply), the preview and
 * `isohyp contours`. */
void ih_params_method_options(const ih_params *p, ih_method_options *mo);

/* Put the parameters into a map run's options (include/isohyp/mapmaker.h): the method's
 * (ih_params_method_options into o->method), form-lines, knoll-min/knoll-max
 * (carto.knoll_min_area/knoll_max_area), bezier-error (carto.bezier_error), scale, and
 * res (dem.res; a res other than the default also resamples DEM inputs), basemap
 * (the base map's helper contours, 101.2) and templates. IH_ERR_ARG when
 * ih_params_check fails. */
struct ih_mapmaker_options;
ih_status ih_params_apply(const ih_params *p, struct ih_mapmaker_options *o, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
