/* isohyp/vegetation.h: vegetation and open land from the same lidar as the DEM, as
 * ISOM 2017-2 area objects (401 open land ... 410 vegetation: fight).
 *
 * Three steps, one file each under src/vegetation/:
 *   1. veg_rasters.c  every return's height above ground (its z minus the DEM, bilinear
 *      between the DEM's cell centres), counted into cells of `cell` metres: returns per
 *      height band (ground < ground_max, undergrowth [under_lo, under_hi), low vegetation
 *      [low_lo, low_hi), canopy >= canopy_min), first returns, first returns in the
 *      canopy, first-of-many and single returns, and the canopy height (highest return).
 *      The files are streamed in blocks of records (the LAS reader's bounded window),
 *      so memory is the DEM plus these rasters (40 bytes a cell, 1/16 of the DEM's cells
 *      at 2 m over 0.5 m), whatever the number of points.
 *   2. veg_classify.c the rules below on box-window sums of those counts (the window is
 *      the smoothing), one class a cell; veg_sieve.c merges areas under ISOM 2017-2's
 *      minimum size for their symbol at the map scale into their neighbours.
 *   3. veg_polygons.c the classes as polygons with holes (GDALPolygonize), simplified
 *      (OGR/GEOS), in map units.
 *
 * The rules (the defaults of the options table, src/pipeline/options.c):
 *   cover  = first returns >= canopy_min / all first returns (the share of pulses that
 *            meet a crown first), in a window of radius `window` cells;
 *   open   where cover < open_cover: no canopy. Scattered trees (402 / 404) where the
 *            cover in the wide window (radius `scatter_window` cells, the 30 m of 402's
 *            ISOM minimum) reaches scatter_cover;
 *   rough  open land is rough (403 / 404) where the returns between ground_max and
 *            low_hi are at least rough_share of all returns below low_hi. This is
 *            Karttapullautin's yellow rule turned round (KP: open where the share of
 *            returns under its yellowheight reaches yellowthreshold): a share, not a
 *            count, so the survey's density drops out;
 *   green  in forest, g = returns in [low_lo, low_hi) / returns below low_hi (the low
 *            vegetation relative to the returns that reach below it): 406, 408, 410 from
 *            green_1 / green_2 / green_3. When the low vegetation stays under the
 *            undergrowth band's top (returns in [under_hi, low_hi) less than half of g),
 *            it is undergrowth instead: u = returns in [under_lo, under_hi) / returns
 *            below low_hi gives 407 / 409 from under_1 / under_2. Otherwise forest 405.
 *   Density: every measure is a share of returns of the same window, so a survey with
 *   k times the pulses gives the same expected shares; windows holding fewer than
 *   min_returns returns below low_hi are too thin to judge and stay forest (or open
 *   land by the cover alone). tests/vegetation/test_vegetation_demo.c maps the demo at
 *   two densities and compares.
 * Water (class 9), building (6, src/buildings) and noise (7, 18) returns are not counted; a cell whose returns are
 * mostly water, or that has none, gets no vegetation.
 *
 * Heights: the DEM may be in feet (unit_to_metre); band limits are metres and are
 * converted. A height-normalised file (ground at z = 0) works as it is: its DEM is 0.
 */
#ifndef ISOHYP_VEGETATION_H
#define ISOHYP_VEGETATION_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The classes: IH_VEG_NONE is no vegetation (water, no data); class k is ISOM 400 + k. */
enum {
  IH_VEG_NONE = 0,
  IH_VEG_OPEN = 1,              /* 401 */
  IH_VEG_OPEN_TREES = 2,        /* 402 */
  IH_VEG_ROUGH = 3,             /* 403 */
  IH_VEG_ROUGH_TREES = 4,       /* 404 */
  IH_VEG_FOREST = 5,            /* 405 */
  IH_VEG_SLOW = 6,              /* 406 */
  IH_VEG_UNDER_SLOW = 7,        /* 407 */
  IH_VEG_WALK = 8,              /* 408 */
  IH_VEG_UNDER_WALK = 9,        /* 409 */
  IH_VEG_FIGHT = 10,            /* 410 */
  IH_VEG_CLASSES = 11
};

/* "401" ... "410" for a class, NULL for IH_VEG_NONE or out of range. */
const char *ih_veg_code(int cls);

/* ISOM 2017-2's minimum area of the class's symbol on the ground, m², at 1:scale: the
 * figures of the specification (mm² on paper at 1:15000; 1:10000 maps are enlarged
 * 150 %, so the ground minimum is the same): 401 0.5, 402 4, 403 1, 404 6.25, 405 1 (openings),
 * 406 1, 407 1.5, 408 0.5, 409 1, 410 0.3. */
double ih_veg_min_area_m2(int cls, unsigned scale);

typedef struct ih_veg_options {
  double cell;            /* raster cell, m (default 2) */
  double ground_max;      /* returns below this height are ground hits, m (0.25) */
  double under_lo, under_hi; /* undergrowth band, m (0.25, 1.2) */
  double low_lo, low_hi;  /* low vegetation band, m (0.5, 3) */
  double canopy_min;      /* first returns at least this high meet a crown, m (3) */
  int window;             /* radius of the counting window, cells (2: 10 m at 2 m) */
  int scatter_window;     /* radius of the scattered-trees window, cells (7: 30 m) */
  double open_cover;      /* canopy cover below which a cell is open (0.25) */
  double scatter_cover;   /* wide-window cover from which open land has trees (0.04) */
  double rough_share;     /* share of low returns from which open land is rough (0.15) */
  double green_1, green_2, green_3; /* low-vegetation share for 406 / 408 / 410
                                       (0.12, 0.3, 0.5) */
  double under_1, under_2; /* undergrowth share for 407 / 409 (0.15, 0.4) */
  double min_returns;     /* returns below low_hi a window needs to be judged (8) */
  double simplify;        /* polygon simplification tolerance, m (default 1.5) */
  unsigned scale;         /* map scale for the minimum areas (15000) */
  int threads;            /* LAZ decoding; <= 0 all cores */
} ih_veg_options;

void ih_veg_options_default(ih_veg_options *o);
/* IH_ERR_ARG naming the option when the bands or thresholds are out of order. */
ih_status ih_veg_options_check(const ih_veg_options *o, ih_error *err);

/* The rasters of step 1: nx × ny cells of `cell` CRS units, north-west corner (x0, y0),
 * row 0 north, like ih_raster. */
typedef struct ih_veg_rasters {
  size_t nx, ny;
  double x0, y0, cell;        /* CRS units */
  uint32_t *n_all;            /* returns counted (no water, no noise) */
  uint32_t *n_ground;         /* h < ground_max */
  uint32_t *n_under;          /* under_lo <= h < under_hi */
  uint32_t *n_low;            /* low_lo <= h < low_hi */
  uint32_t *n_tall_low;       /* under_hi <= h < low_hi */
  uint32_t *n_below;          /* h < low_hi */
  uint32_t *n_first;          /* first returns */
  uint32_t *n_first_canopy;   /* first returns with h >= canopy_min */
  uint32_t *n_first_of_many;  /* return 1 of > 1 */
  uint32_t *n_single;         /* return 1 of 1 */
  uint32_t *n_water;          /* class 9 */
  float *canopy;              /* highest h of the cell, m; NaN without returns */
  uint64_t points, above_ground; /* returns counted; of them h >= ground_max */
  uint64_t non_ground;        /* returns counted whose class is not 2 (ground) */
} ih_veg_rasters;

/* Step 1: stream the LAS/LAZ/COPC inputs against the DEM (unit_to_metre: the DEM's and
 * the points' CRS unit in metres). Points outside the DEM or over a missing cell are
 * skipped. Errors name the file. */
ih_status ih_veg_rasters_build(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                               double unit_to_metre, const ih_veg_options *o,
                               ih_veg_rasters *out, ih_error *err);
void ih_veg_rasters_free(ih_veg_rasters *r);

/* Step 2: a class (IH_VEG_*) for every cell into cls (nx × ny), then the ISOM minimum
 * areas (veg_sieve.c). */
ih_status ih_veg_classify(const ih_veg_rasters *r, double unit_to_metre,
                          const ih_veg_options *o, uint8_t *cls, ih_error *err);
/* Merge every 4-connected area of one class smaller than min_cells[class] into the class
 * it shares the longest border with; repeated until nothing changes (at most 8 rounds).
 * IH_VEG_NONE areas are never merged nor grown into. */
ih_status ih_veg_sieve(uint8_t *cls, size_t nx, size_t ny, const double min_cells[IH_VEG_CLASSES],
                       ih_error *err);

/* Step 3: polygons. */
typedef struct ih_veg_polygon {
  int cls;
  size_t rings;     /* the first the outline, the others holes */
  size_t *ring_n;   /* vertices of each ring (closed: last == first) */
  double *xy;       /* x0, y0, x1, y1, ... CRS units */
} ih_veg_polygon;

typedef struct ih_veg_polygons {
  size_t count;
  ih_veg_polygon *items; /* by class, then as GDAL found them */
  double area_m2[IH_VEG_CLASSES];
} ih_veg_polygons;

ih_status ih_veg_polygonize(const uint8_t *cls, const ih_veg_rasters *r, double unit_to_metre,
                            const ih_veg_options *o, ih_veg_polygons *out, ih_error *err);
void ih_veg_polygons_free(ih_veg_polygons *p);

/* All three. *out is empty (count 0) with a note in `note` (may be NULL) when the inputs
 * have no returns but ground ones (class 2), or none above ground_max: not an error. */
ih_status ih_veg_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_veg_options *o, ih_veg_polygons *out,
                     char *note, size_t note_size, ih_error *err);
/* ih_veg_run that hands the rasters of step 1 to the caller in *keep (to free with
 * ih_veg_rasters_free; zeroed when the file has no returns above the ground, so no
 * vegetation): the map's canopy-height and density templates are drawn from them.
 * keep NULL: ih_veg_run. */
ih_status ih_veg_run_keep(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                          double unit_to_metre, const ih_veg_options *o, ih_veg_polygons *out,
                          char *note, size_t note_size, ih_veg_rasters *keep, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
