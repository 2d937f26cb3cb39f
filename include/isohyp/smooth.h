/* isohyp/smooth.h: DEM smoothing filters that run before contour extraction.
 *
 * ih_smooth_normals(): feature-preserving normal-field smoothing, the FPDEMS method of
 * Lindsay, Francioni and Cockburn (2019), "LiDAR DEM smoothing and the preservation of
 * drainage features", Remote Sensing 11(16):1926, as WhiteboxTools implements it
 * (FeaturePreservingSmoothing, whitebox-tools-app/src/tools/terrain_analysis/
 * feature_preserving_smoothing.rs), and as the thesis (§2.1.1, §4.1.1) uses it as the
 * initialisation of its contour optimisation. Three steps:
 *  1. every cell's surface normal n = (a, b, 1) with a = -dz/dx, b = -dz/dy from Horn's
 *     (1981) 3x3 differences (x east, y north);
 *  2. the normals are smoothed once over a filter x filter window: the neighbours' (a, b)
 *     are averaged with weight (cos θ - cos θt)^2 where cos θ, the cosine of the angle
 *     between the neighbour's and the centre cell's normal, exceeds cos θt, else 0;
 *  3. `iterations` times, each cell's elevation becomes the weighted mean of the heights,
 *     at the cell's centre, of the planes through its 8 neighbours that have the
 *     neighbours' smoothed normals; the weight is again (cos θ - cos θt)^2, now between
 *     the smoothed normals of the cell and of the neighbour, and the cell itself is not
 *     part of the mean. A cell none of whose neighbours qualifies keeps its elevation.
 *
 * Two ways of running step 3 and of treating missing 3x3 neighbours (ih_smooth_options.
 * wbt_compat):
 *  0 (default): every iteration reads the previous iteration's grid (Jacobi), so rows run
 *     in parallel, the result does not depend on the thread count or on scan direction,
 *     and a cell's result depends only on input cells within ih_smooth_radius() of it:
 *     smoothing a tile with that much overlap gives exactly the whole-grid values in the
 *     tile's core. Horn's estimate is the 1-2-1 weighted mean of the differences along
 *     the three rows (columns) of the 3x3 block; where a neighbour is outside the grid or
 *     NaN, that line's difference is taken one-sided, or the line is left out, so a plane
 *     keeps its exact gradient up to the grid's edge and around holes.
 *  1: WhiteboxTools exactly: the update runs in place, in raster order (cells already
 *     updated in this pass are read by the cells after them), on one thread; a missing
 *     3x3 neighbour takes the centre cell's value (which halves the gradient at edges).
 * In both, the smoothing window and the update skip neighbours outside the grid or NaN.
 *
 * A property of the method (WhiteboxTools' too): smooth knolls and hollows, whose normals
 * are within θt of each other, get higher (deeper) with every iteration. Two causes: a
 * neighbour's tangent plane lies above a surface curving down (by about half the curvature
 * times the squared spacing), and near the top the weights favour the normals of the
 * same flank, which steepens the smoothed slopes there. A 2 m Gaussian knoll of sigma
 * 6 cells rises by 0.07 m after 1 iteration and by 0.18 m after 4 (tests/unit/
 * test_smooth.c). ih_smooth_options.midpoint = 1 takes for each plane the mean of the
 * neighbour's and the cell's smoothed normals (the trapezoid rule, exact for quadratic
 * surfaces): the same knoll rises 0.016 m, and no more with more iterations. Not in
 * WhiteboxTools, so off by default.
 *
 * WhiteboxTools' other parameters: --max_diff is max_diff here (a cell whose update moves
 * it more than max_diff from its input elevation is set back to its input elevation, in
 * every iteration; WhiteboxTools' command line leaves it off, its Python/GUI front ends
 * pass 0.5); --zfactor is not offered: the grids isohyp makes are in projected metres.
 *
 * NaN cells are nodata: they stay NaN and are never used. Cells are square, `res` on a
 * side, in the unit of z (the normals come from dz / res, so the angles are true only in
 * one unit: a grid in US feet with z in feet takes res in feet). isohyp's DEMs keep x, y
 * and z in one unit, so res is the raster's dx; ih_method_run (method.h) is what converts
 * where they differ (a geographic CRS). Row 0 is the northern edge; the grid is row-major
 * (z[row * nx + col]).
 */
#ifndef ISOHYP_SMOOTH_H
#define ISOHYP_SMOOTH_H

#include <stddef.h>

#include "isohyp/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_smooth_options {
  int filter;           /* window for the normal smoothing, odd, >= 3 cells (default 15, the
                         * thesis's choice; WhiteboxTools' default is 11) */
  double threshold_deg; /* θt in degrees, (0, 180] (default 15) */
  int iterations;       /* elevation updates, >= 0; 0 returns the input (default 3, as in
                         * WhiteboxTools; the thesis left it to the user) */
  double max_diff;      /* in the unit of z, > 0; INFINITY (the default) means no limit
                         * (ih_method_run takes it in metres) */
  int wbt_compat;       /* 0 (default) or 1, see above */
  int midpoint;         /* 0 (default, WhiteboxTools) or 1, see above */
  int threads;          /* <= 0: all cores. The result is the same for every value */
} ih_smooth_options;

void ih_smooth_options_default(ih_smooth_options *opt);

/* The radius, in cells, of the input that one output cell depends on with wbt_compat = 0:
 * filter / 2 + 1 + iterations (0 when iterations is 0). Tiles smoothed with at least this
 * overlap agree exactly with smoothing the whole grid. */
int ih_smooth_radius(const ih_smooth_options *opt);

/* Smooth the nx x ny grid `in` into `out` (caller's memory, nx * ny floats, not
 * overlapping `in`). opt == NULL means the defaults. Scratch memory is about 100 bytes a
 * cell, allocated and freed inside. Fails with IH_ERR_ARG (bad option, size or res) or
 * IH_ERR_NOMEM; `out` is then undefined. */
ih_status ih_smooth_normals(const float *in, size_t nx, size_t ny, double res,
                            const ih_smooth_options *opt, float *out, ih_error *err);

/* The same with caller-kept scratch memory: a workspace grows to the largest grid it has
 * served and keeps its memory, which spares the page faults of fresh memory on every tile
 * (on this project's VM those cost as much as the smoothing itself). One workspace serves
 * one call at a time (one per worker thread). ih_smooth_workspace_new() returns NULL when
 * out of memory; ih_smooth_workspace_free(NULL) is allowed. */
typedef struct ih_smooth_workspace ih_smooth_workspace;
ih_smooth_workspace *ih_smooth_workspace_new(void);
void ih_smooth_workspace_free(ih_smooth_workspace *ws);
ih_status ih_smooth_normals_ws(ih_smooth_workspace *ws, const float *in, size_t nx, size_t ny,
                               double res, const ih_smooth_options *opt, float *out, ih_error *err);

/* Box mean that skips NaN (the thesis's naive update, §4.1.3, averages the error grid
 * T - I over a square region): out[c] = mean of the non-NaN cells of `in` in the
 * (2r+1) x (2r+1) window centred on c, clipped at the grid's edges; NaN where `in` is NaN
 * or the window holds no value. r >= 0. From summed-area tables (Crow 1984) of the values
 * (in double) and of the counts: O(1) per cell whatever r; 12 bytes a cell of scratch.
 * out may equal in. Fails with IH_ERR_ARG or IH_ERR_NOMEM. */
ih_status ih_box_mean(const float *in, size_t nx, size_t ny, int r, float *out, int threads,
                      ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
