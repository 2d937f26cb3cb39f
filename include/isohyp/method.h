/* isohyp/method.h: the contour methods. A method turns the true DEM T into a DEM A whose
 * isolines are the contour set (the thesis's framework, ../shared/seed/thesis.txt ch. 4,
 * figure 4.1: an initialisation, then updates), so every method's output is a DEM and
 * every later stage (marching squares, cartography, the score) is the same for all.
 *
 *   raw       A = T: the isolines of T.
 *   smooth    normal-field smoothing (smooth.h; §2.1.1, §4.1.1).
 *   naive     §4.1.3: from T or from the smoothed DEM, `steps` times
 *                 A ← A + w_k · mean_{r_k}(T − I(C(A)))
 *             with the box mean over a (2 r_k + 1)² window (ih_box_mean) and both r_k and
 *             w_k shrinking geometrically: the large structural errors first, the small
 *             local ones later and weaker. I is the score's Sibson Z1 re-interpolation
 *             (score.h). It ignores the energy term, as in the thesis.
 *   optimize  isohyp's own: a deterministic descent on the full S_λ (src/method/optimize.c
 *             and docs/optimize.md say how and what was tried).
 *
 * Tiles and seams (§4.1.2, figure 4.2). ih_method_tile() runs a method on one tile and can
 * be told to keep part of it fixed: frozen[c] holds values of already finished neighbours
 * and weight[c] in [0, 1] how strongly cell c is pinned to them. After the
 * initialisation and after every update the method sets
 *     A[c] = weight[c] · frozen[c] + (1 − weight[c]) · A[c],
 * so where weight is 1 the tile's A equals its neighbours' and their contours meet.
 * ih_method_mosaic() does the whole of a large DEM that way (see there).
 *
 * Units. ih_method_tile() and ih_method_mosaic() read every length of ih_method_options
 * in the units of the raster they are given, and take x, y and z in ONE unit (the cell
 * size dx is the smoothing's cell size: slopes are dz/dx). The front ends (the map run,
 * the preview, `isohyp contours`, Generate) do not call them: they call ih_method_run(),
 * whose options are on the ground, in metres, and which converts them to the raster's
 * units in one place (ih_method_options_in_units()).
 *
 * Vertical bound. With M = max_shift · score.interval finite, |A − T| <= M in every valid
 * cell of every method's result, tile and mosaic alike: smooth's result is clamped to
 * [T − M, T + M] cell by cell (a pointwise map of T and the whole-grid smoothing, so the
 * mosaic stays seamless); naive projects A onto that box after its start and after every
 * update; optimize proposes only A inside the box (every change is projected onto it
 * before it is scored, so the search never sees an A outside: a hard constraint, not a
 * penalty). Frozen values are the caller's and win over the bound (weight 1 cells keep
 * them); the mosaic's come from neighbours bounded the same way, and a blend of two values
 * in the box stays in it. raw is T.
 *
 * NaN cells of T are missing data: they are NaN in A too. All functions are thread-safe
 * on distinct outputs; the library never prints.
 */
#ifndef ISOHYP_METHOD_H
#define ISOHYP_METHOD_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/parallel.h"
#include "isohyp/raster.h"
#include "isohyp/score.h"
#include "isohyp/smooth.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ih_method {
  IH_METHOD_RAW = 0,
  IH_METHOD_SMOOTH = 1,
  IH_METHOD_NAIVE = 2,
  IH_METHOD_OPTIMIZE = 3
} ih_method;

/* "raw", "smooth", "naive", "optimize". */
const char *ih_method_name(ih_method m);
/* 0 and *m set when name is one of the above, -1 otherwise. */
int ih_method_parse(const char *name, ih_method *m);

typedef struct ih_naive_options {
  int steps;           /* updates, >= 0 (default 4) */
  int init_smooth;     /* 1: start from the smoothed DEM (default), 0: from T */
  double radius;       /* r_0, the first averaging radius, >= 0 (default 8): metres for
                        * ih_method_run, the raster's units for ih_method_tile/mosaic */
  double radius_decay; /* r_{k+1} = r_k · radius_decay, in (0, 1] (default 0.5) */
  double weight;       /* w_0, the first amplitude, > 0 (default 1) */
  double weight_decay; /* w_{k+1} = w_k · weight_decay, in (0, 1] (default 0.7) */
} ih_naive_options;

typedef struct ih_optimize_options {
  int schedules;       /* naive trajectories tried first, 0..6 (default 2) */
  int max_evaluations; /* the budget, in whole-tile score evaluations, >= 1 (default 60:
                        * about 0.6 s on one core for a 256 x 256 tile of 0.5 m cells).
                        * A local re-score counts 1/4 plus 3/4 of the share of the cells
                        * it re-evaluates, so the time per tile varies little; the search
                        * stops there, or earlier when no move is left worth trying */
  double time_limit;   /* seconds per tile; <= 0: none (default 0). A limit that is hit
                        * makes the result depend on the machine's speed */
  uint64_t seed;       /* jitters the size of the local moves; 0: none (default 1). The
                        * result depends only on T, the options and the seed */
} ih_optimize_options;

typedef struct ih_method_options {
  ih_method method;            /* default smooth */
  ih_smooth_options smooth;    /* smooth, and the start of naive and optimize; its
                                * max_diff is a length (of z) */
  ih_naive_options naive;      /* its radius is a length */
  ih_optimize_options optimize;
  ih_score_options score;      /* interval, base, λ, ... of the S_λ that naive and optimize
                                * use (their I, their target); also the contour levels.
                                * Lengths: interval, base (of z) and simplify (the RDP
                                * tolerance, on the ground); λ and min_slope have none */
  double max_shift;            /* the vertical bound of every DEM-editing method (smooth,
                                * naive, optimize), in contour intervals: A stays within
                                * T ± max_shift · score.interval in every valid cell, so
                                * every contour at level L lies where T is within that of L
                                * (thesis §2.1.1, ref. [5]: DEM editing with hard accuracy
                                * bounds). Unit-free, so no unit conversion: the bound
                                * is vertical, in z's unit like the interval. >= 0; INFINITY:
                                * no bound (the methods as they were before the bound);
                                * default 0.25, a quarter interval. See "Vertical bound". */
} ih_method_options;

void ih_method_options_default(ih_method_options *o);
/* IH_ERR_ARG naming the first option out of range. */
ih_status ih_method_options_check(const ih_method_options *o, ih_error *err);

typedef struct ih_method_stats {
  ih_score start;       /* S_λ of the initial A (naive, optimize; zero otherwise) */
  ih_score end;         /* S_λ of the result (naive, optimize; zero otherwise) */
  int steps;            /* updates done (naive) or moves accepted (optimize) */
  int evaluations;      /* score evaluations */
  double seconds;
  int area_fallback;    /* optimize by ih_method_run as a mosaic: 0 its own result (the
                           windows' λ, area_lambda) was kept; 1 raw's, 2 smooth's, 3 the
                           mosaic whose windows all use λ, which scored lower over the
                           whole area, 4 the mosaic over the box of T's valid cells only
                           (where that box takes fewer windows, and
                           no pins are given; method_run.c) */
} ih_method_stats;

/* One tile: T (raster, square pixels) → A (T->nx * T->ny floats, caller's). frozen and
 * weight: both NULL, or both nx*ny floats (see above; weight 0 leaves a cell free).
 * stats may be NULL. Fails with IH_ERR_ARG, IH_ERR_NOMEM, or the score's errors; A is
 * then undefined. A tile whose T has no valid cell comes back all NaN. */
ih_status ih_method_tile(const ih_raster *T, const ih_method_options *o, const float *frozen,
                         const float *weight, float *A, ih_method_stats *stats, ih_error *err);

/* ---- Whole DEMs in tiles, seamlessly (§4.1.2) ---------------------------------------- */

typedef struct ih_mosaic_tile {
  size_t index, count;      /* this tile's place in the processing order, of all tiles */
  size_t col0, row0;        /* the tile's window of the mosaic (overlap included) */
  size_t nx, ny;
  size_t core_col0, core_row0, core_nx, core_ny; /* the part of the window it owns */
  const float *A;           /* the tile's own result, nx * ny, row-major; valid during
                             * the call (all NaN for a window without valid T) */
  ih_method_stats stats;    /* zero for raw and smooth and for skipped windows */
} ih_mosaic_tile;

typedef struct ih_mosaic_options {
  int tile;      /* window side in cells, 16..65536 (default 256, the thesis's tile) */
  int overlap;   /* cells shared by neighbouring windows, even, >= 2, < tile / 2
                  * (default 32: 16 m at 0.5 m) */
  int blend;     /* cells of smooth-step blend after the pinned row / column, 0..tile;
                  * at most overlap / 2 − 1 is used (default 15) */
  int threads;   /* tiles run at once; <= 0: all cores */
  int area_lambda; /* 1 (default): optimize's window w weighs energy with
                    * λ_w = λ · N / N_w (ih_mosaic_window_lambda; N, N_w: valid cells of T
                    * and of the window), so that its objective is the whole area's S
                    * restricted to the window (up to a positive factor): the mse is a
                    * mean over the area, the energy a sum over all its lines.
                    * ih_method_run then also runs the mosaic with 0 and keeps the better
                    * over the area (twice optimize's time; method_run.c says why).
                    * 0: every window uses λ (each window optimised as if it were the
                    * map) */
  ih_progress progress; /* tiles done of all, from the calling thread; non-zero cancels */
  /* Called once per tile, in processing order, from the calling thread; returning
   * non-zero cancels. May be NULL. */
  int (*on_tile)(void *user, const ih_mosaic_tile *tile);
  void *on_tile_user;
  /* Optional values to keep, on T's grid (T->nx * T->ny floats each; NULL: none), for a
   * plan's unit whose finished neighbours' surfaces are known (src/cluster/unit_pin.c).
   * naive and optimize: a cell with pin_weight 1 is pin exactly in every window (and so
   * in A); one with a weight in (0, 1) is blended towards pin with that weight unless the
   * window's own freezing holds it with weight 1 (the windows stay seamless among
   * themselves); weight 0 or a NaN pin leaves the cell to the window. optimize's check
   * over the area (ih_method_run), when it keeps raw's or smooth's values, pins them the
   * same way. raw and smooth are local and ignore the pins. */
  const float *pin, *pin_weight;
} ih_mosaic_options;

void ih_mosaic_options_default(ih_mosaic_options *o);

/* λ_w = lambda · area_cells / window_cells, the λ of a window of window_cells valid cells
 * in a mosaic over area_cells valid cells (area_lambda; src/method/mosaic.c says why);
 * lambda itself when either count is 0. */
double ih_mosaic_window_lambda(double lambda, size_t area_cells, size_t window_cells);

/* Run the method over T (any size) in windows of tile x tile cells that overlap by
 * `overlap` (clipped at the DEM's edges, so edge windows are smaller), starting from the
 * window whose core holds the centre cell and working outward in rings of growing
 * Manhattan distance (figure 4.2). A window's core is the window less overlap/2 on every
 * side that has a neighbour; the cores tile the DEM and A (T->nx * T->ny, caller's) gets
 * each window's own values in its core.
 * Freezing: a window's cells that lie in a window of an earlier ring are frozen to the
 * values known there: weight 1 and the owner's value on the cells of other windows'
 * cores (those of earlier rings: their final values); weight 1 on its own core's first
 * row / column next to them; then, inside the overlap, a smooth step
 * (3u² − 2u³) from 1 to 0 over `blend` cells towards the values of the window that
 * covered the cell first (beyond the overlap no neighbour has values: the cells are
 * free). So each window's own A equals A on its core and on the first row / column of
 * every neighbouring core, and contours drawn per window on its core plus the first
 * row / column of the next windows meet their neighbours' exactly.
 * The windows of one ring run in parallel: they share only cells that an earlier ring
 * covers (src/method/mosaic.c says why), so the result does not depend on the thread
 * count. Windows without a valid cell of T are skipped cheaply (NaN).
 * raw and smooth need no freezing: raw is T, and smooth is computed with all threads in
 * blocks of 512² cells with ih_smooth_radius() cells of halo, which gives exactly the
 * whole-grid values (smooth.h; wbt_compat's in-place scan runs on the whole of T at once);
 * on_tile still gets their crops.
 * optimize's windows weigh the energy with λ_w = λ · N / N_w (area_lambda above), so that
 * each window minimises the whole area's S, not its own (on_tile's stats carry λ_w).
 * Memory besides T and A: naive and optimize 4 bytes a cell (the first-cover values) plus
 * per thread 3 tile² floats and one ih_method_tile(), plus 4 · threads tile² floats
 * of results in flight; smooth one block's scratch (about 100 bytes a cell of a 534²
 * block, 30 MB), not 100 bytes a cell of T.
 * Fails as ih_method_tile (the message names the tile: "tile 3 of 12 (columns ...,
 * rows ...): "), IH_ERR_ARG on bad options, or IH_ERR_CANCELLED. mo NULL: defaults. */
ih_status ih_method_mosaic(const ih_raster *T, const ih_method_options *o,
                           const ih_mosaic_options *mo, float *A, ih_error *err);

/* ---- The one entry point of the front ends ------------------------------------------ */

/* The units of a raster, as metres per unit. For a projected CRS both are its linear
 * unit's (1 for metres, 0.3048006096 for US survey feet: isohyp's DEMs keep z in the
 * unit of x and y, as the lidar has it); for a geographic CRS xy is the metres per degree
 * at the area's latitude and z is 1. */
typedef struct ih_method_units {
  double xy_metres; /* metres per unit of x, y and of the cell size */
  double z_metres;  /* metres per unit of z */
} ih_method_units;

/* The units of a raster whose CRS has unit_to_metre metres per unit (crs.h; 0 or less for
 * a geographic CRS, then the metres per degree at latitude lat_deg are used). */
ih_method_units ih_method_units_of(double unit_to_metre, double lat_deg);

/* The ONE conversion of the options' lengths from metres on the ground to the units of a
 * raster with units u: the vertical ones (score.interval, score.base, smooth.max_diff)
 * divided by u.z_metres, the horizontal ones (score.simplify, naive.radius) by
 * u.xy_metres; a default (NaN) score.min_slope becomes the slope it stands for
 * (interval / IH_SCORE_FLAT_SPACING in metres, score.h), a slope being the same in every
 * unit. ih_method_run() runs the methods with them; the map run, the preview and
 * `isohyp contours` draw their contours on the raster with the converted score.interval,
 * score.base and score.simplify, so that the lines are those the score sees. IH_ERR_ARG
 * when a factor is not positive and finite. */
ih_status ih_method_options_in_units(const ih_method_options *o, ih_method_units u,
                                     ih_method_options *out, ih_error *err);

/* Run the method o->method on T into A (T->nx * T->ny floats, caller's), with the
 * options in metres (see above) converted to T's units u here. The one call of every
 * front end:
 *   mo NULL: T is one tile (ih_method_tile, nothing frozen); stats (may be NULL) gets
 *            its statistics;
 *   mo given: T is any size and runs as a seamless mosaic of tiles (ih_method_mosaic,
 *            §4.1.2; raw and smooth on the whole of T at once); stats, when not NULL, gets
 *            the sums of the tiles' steps and evaluations and the time (start and end
 *            zero: per-tile scores come through mo->on_tile). optimize's mosaic is
 *            then scored over the whole of T against raw's and smooth's and, with
 *            mo->area_lambda and more than one window, the mosaic whose windows use λ,
 *            and, when the box of T's valid cells takes fewer windows than T and
 *            mo has no pins, the mosaic over that box only; the lowest S is what A gets (stats->area_fallback says which).
 * When u.xy_metres differs from u.z_metres (a geographic CRS) the methods run on a copy
 * of T's geometry scaled so that its cells are in z's unit (slopes are then dz/dx in one
 * unit); A is on T's grid either way. Fails as ih_method_tile / ih_method_mosaic, or
 * IH_ERR_ARG for bad units. */
ih_status ih_method_run(const ih_raster *T, ih_method_units u, const ih_method_options *o,
                        const ih_mosaic_options *mo, float *A, ih_method_stats *stats,
                        ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
