/* src/method/method_run.c: ih_method_run(), the one entry point through which every front
 * end (the map run, the preview, `isohyp contours`, Generate) runs a contour method
 * (include/isohyp/method.h): the options' lengths from metres on the ground to the
 * raster's units (ih_method_options_in_units, the only such conversion), then one tile
 * (ih_method_tile) or the seamless mosaic of the thesis's §4.1.2 (ih_method_mosaic), and
 * for optimize's mosaic the check over the whole area (best_over_area, below). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "isohyp/method.h"

ih_method_units ih_method_units_of(double unit_to_metre, double lat_deg) {
  if (unit_to_metre > 0 && isfinite(unit_to_metre))
    return (ih_method_units){unit_to_metre, unit_to_metre};
  double u = IH_METRES_PER_DEGREE * cos(lat_deg * IH_DEG_TO_RAD);
  return (ih_method_units){u > 1 ? u : 1, 1};
}

static int good_factor(double f) { return f > 0 && isfinite(f); }

ih_status ih_method_options_in_units(const ih_method_options *o, ih_method_units u,
                                     ih_method_options *out, ih_error *err) {
  if (!good_factor(u.xy_metres) || !good_factor(u.z_metres))
    return ih_fail(err, IH_ERR_ARG, "contour method: units of %g / %g metres are not positive",
                   u.xy_metres, u.z_metres);
  *out = *o;
  /* the score's default min_slope, interval / IH_SCORE_FLAT_SPACING, hides a length (the
   * spacing, in metres): as a slope it is the same in every unit, so it is fixed here */
  if (isnan(out->score.min_slope)) out->score.min_slope = ih_score_min_slope(&o->score);
  const double h = 1 / u.xy_metres, v = 1 / u.z_metres;
  out->score.interval *= v;
  out->score.base *= v;
  if (isfinite(out->smooth.max_diff)) out->smooth.max_diff *= v;
  out->score.simplify *= h;
  out->score.knoll_area *= h * h;
  out->naive.radius *= h;
  return IH_OK;
}

typedef struct sum_stats {
  const ih_mosaic_options *mo;
  ih_method_stats *sum;
} sum_stats;

static int add_tile_stats(void *user, const ih_mosaic_tile *t) {
  sum_stats *s = user;
  s->sum->steps += t->stats.steps;
  s->sum->evaluations += t->stats.evaluations;
  return s->mo->on_tile ? s->mo->on_tile(s->mo->on_tile_user, t) : 0;
}

static size_t windows_along(size_t n, size_t tile, size_t step) {
  return n <= tile ? 1 : 1 + (n - tile + step - 1) / step;
}

/* The mosaic over the box of T's valid cells only, grown by half the windows' overlap
 * (16 cells; on chablais_steep at 5 m, one window, margins of 0, 8, 16 and 32 cells gave
 * S 0.077, 0.033, 0.030 and 0.046 over the area: the ghost corners sit at the box's
 * corners, and too close they pin the data's edge, too far they weigh little), into
 * B (T's grid, NaN outside the box). 0 and nothing run (*ran = 0) unless that box takes
 * fewer windows than T: a DEM whose data covers a small part of its grid (a narrow
 * survey on a grid of whole DEM tiles, chablais_steep: 10 % of 512 x 512 cells) is then
 * optimised as one window, or a few, that each hold most of its lines, rather than cut
 * into windows whose seams and frozen neighbours split the few lines there are. The
 * windows see ghost corners (score.h) at the box's corners instead of T's, so neither
 * result is better everywhere (chablais_steep at 5 m: S over the area 0.030 against
 * 0.056; at 2.5 m 0.0112 against 0.0102): best_over_area keeps the better over T. */
static ih_status box_mosaic(const ih_raster *T, const ih_method_options *o,
                            const ih_mosaic_options *m, float *B, int *ran, ih_error *err) {
  *ran = 0;
  /* not for a plan's unit with pinned neighbours (src/cluster/unit_pin.c): its seams
   * join because every unit runs the same windows over the same grid, and a box of the
   * unit's own data would cut them elsewhere (tests/cluster/test_unit_seams_optimize.sh
   * then found one end of 107 unjoined) */
  if (m->pin || m->pin_weight) return IH_OK;
  size_t x0 = T->nx, y0 = T->ny, x1 = 0, y1 = 0;
  for (size_t y = 0; y < T->ny; y++)
    for (size_t x = 0; x < T->nx; x++)
      if (!ih_raster_missing(T, T->z[y * T->nx + x])) {
        if (x < x0) x0 = x;
        if (x >= x1) x1 = x + 1;
        if (y < y0) y0 = y;
        if (y >= y1) y1 = y + 1;
      }
  if (x1 <= x0 || y1 <= y0 || m->tile <= m->overlap) return IH_OK;
  const size_t g = (size_t)m->overlap / 2, tile = (size_t)m->tile, step = tile - (size_t)m->overlap;
  x0 = x0 > g ? x0 - g : 0, y0 = y0 > g ? y0 - g : 0;
  x1 = x1 + g < T->nx ? x1 + g : T->nx, y1 = y1 + g < T->ny ? y1 + g : T->ny;
  const size_t bx = x1 - x0, by = y1 - y0;
  if (windows_along(bx, tile, step) * windows_along(by, tile, step) >=
      windows_along(T->nx, tile, step) * windows_along(T->ny, tile, step))
    return IH_OK;
  ih_raster C = *T;
  C.nx = bx, C.ny = by;
  C.x0 = T->x0 + (double)x0 * T->dx, C.y0 = T->y0 - (double)y0 * T->dy;
  float *buf = malloc(2 * bx * by * sizeof *buf);
  if (!buf) return ih_fail(err, IH_ERR_NOMEM, "optimize: out of memory for the data's box");
  float *out = buf + bx * by;
  for (size_t y = 0; y < by; y++) memcpy(buf + y * bx, T->z + (y0 + y) * T->nx + x0, bx * sizeof *buf);
  C.z = buf;
  ih_status rc = ih_method_mosaic(&C, o, m, out, err);
  if (!rc) {
    for (size_t c = 0; c < T->nx * T->ny; c++) B[c] = NAN;
    for (size_t y = 0; y < by; y++) memcpy(B + (y0 + y) * T->nx + x0, out + y * bx, bx * sizeof *B);
    *ran = 1;
  }
  free(buf);
  return rc;
}

/* optimize as a mosaic: every window starts from the better of smooth and raw and keeps
 * only moves that lower its own S, so no window ends worse than its start, but the whole
 * area can: each window's score (score.h) pins its four corners to T's values with ghost
 * sites, which on sparse contours (sparse or thinned lidar at a fine cell, little relief)
 * carry much of the window's interpolation, and the optimiser then drops or bends lines
 * whose information the corners supplied; over the whole area those corners are not
 * sites, and the mse rises (lasR_bcts_1 thinned to 0.045 points/m² at 0.5 m: S 1.79 in
 * 256² windows against smooth's 1.37 and raw's 1.65 over the area, 0.41 as one window;
 * bench/bench_density.sh). So the mosaic's result is scored over the whole area, as
 * `isohyp score` and the map's contours see it, against raw's and smooth's over the same
 * area, and the lowest S is kept: optimize is never worse than raw or smooth over the
 * area it is run on. Where the data covers a small part of T, the mosaic over the data's
 * box (box_mosaic) is a further candidate. Costs three whole-area scores and one grid (smooth's); with the
 * windows' λ (mosaic.c, area_lambda) also the mosaic with λ in every window and its score,
 * which doubles optimize's time on a DEM of more than one window. */
static ih_status best_over_area(const ih_raster *T, const ih_method_options *o,
                                const ih_mosaic_options *mo, float *A, ih_method_stats *stats,
                                ih_error *err) {
  const size_t n = T->nx * T->ny;
  ih_score s_opt, s_raw, s_smooth;
  ih_status rc = ih_score_dem(T, A, &o->score, &s_opt, NULL, err);
  if (!rc) rc = ih_score_dem(T, NULL, &o->score, &s_raw, NULL, err);
  if (rc) return rc;
  float *B = malloc(n * sizeof *B);
  if (!B) return ih_fail(err, IH_ERR_NOMEM, "optimize: out of memory for the area check");
  ih_mosaic_options m = *mo;
  m.on_tile = NULL, m.progress = (ih_progress){0};
  int kept = 0;
  /* the windows' λ (area_lambda, mosaic.c) against the caller's λ in every window: each
   * window's ghost corners make its objective differ from the area's, and on sparse
   * contours λ_w can lose over the area (lasR_bcts_1.laz at 5 m); the better is kept */
  if (mo->area_lambda && (T->nx > (size_t)mo->tile || T->ny > (size_t)mo->tile)) {
    ih_score s_plain;
    m.area_lambda = 0;
    rc = ih_method_mosaic(T, o, &m, B, err);
    if (!rc) rc = ih_score_dem(T, B, &o->score, &s_plain, NULL, err);
    if (!rc && s_plain.S < s_opt.S) {
      memcpy(A, B, n * sizeof *A);
      s_opt = s_plain;
      kept = 3;
    }
    m.area_lambda = mo->area_lambda;
  }
  int ran = 0;
  if (!rc) rc = box_mosaic(T, o, &m, B, &ran, err);
  if (!rc && ran) {
    ih_score s_box;
    rc = ih_score_dem(T, B, &o->score, &s_box, NULL, err);
    if (!rc && s_box.S < s_opt.S) {
      memcpy(A, B, n * sizeof *A);
      s_opt = s_box;
      kept = 4;
    }
  }
  ih_method_options so = *o;
  so.method = IH_METHOD_SMOOTH;
  if (!rc) rc = ih_method_mosaic(T, &so, &m, B, err);
  if (!rc) rc = ih_score_dem(T, B, &o->score, &s_smooth, NULL, err);
  if (!rc && s_smooth.S < s_opt.S && s_smooth.S <= s_raw.S) {
    memcpy(A, B, n * sizeof *A);
    kept = 2;
  } else if (!rc && s_raw.S < s_opt.S) {
    memcpy(A, T->z, n * sizeof *A);
    kept = 1;
  }
  free(B);
  if (!rc && (kept == 1 || kept == 2) && mo->pin && mo->pin_weight) /* the caller's pins hold for
                                       raw's / smooth's values too (the plain mosaic, 3, has them) */
    for (size_t c = 0; c < n; c++) {
      float w = mo->pin_weight[c], v = mo->pin[c];
      if (!(w > 0) || isnan(v) || isnan(A[c])) continue;
      A[c] = w >= 1 ? v : w * v + (1 - w) * A[c];
    }
  if (stats && !rc) stats->area_fallback = kept;
  return rc;
}

ih_status ih_method_run(const ih_raster *T, ih_method_units u, const ih_method_options *o,
                        const ih_mosaic_options *mo, float *A, ih_method_stats *stats,
                        ih_error *err) {
  ih_method_options in_units;
  ih_status rc = ih_method_options_in_units(o, u, &in_units, err);
  if (rc) return rc;
  if (!T) return ih_fail(err, IH_ERR_ARG, "contour method: no raster");
  ih_raster S = *T;
  const double scale = u.xy_metres / u.z_metres;
  if (scale != 1) { /* x, y in z's unit, so that the slopes are dz/dx in one unit: the
                     * raster's geometry and the horizontal lengths scale alike */
    S.x0 *= scale;
    S.y0 *= scale;
    S.dx *= scale;
    S.dy *= scale;
    in_units.score.simplify *= scale;
    in_units.score.knoll_area *= scale * scale;
    in_units.naive.radius *= scale;
  }
  if (!mo) return ih_method_tile(&S, &in_units, NULL, NULL, A, stats, err);
  const int check = o->method == IH_METHOD_OPTIMIZE;
  if (!stats) {
    rc = ih_method_mosaic(&S, &in_units, mo, A, err);
    return rc || !check ? rc : best_over_area(&S, &in_units, mo, A, NULL, err);
  }
  ih_method_stats sum;
  memset(&sum, 0, sizeof sum);
  double t0 = ih_now_seconds();
  ih_mosaic_options m = *mo;
  sum_stats ss = {mo, &sum};
  m.on_tile = add_tile_stats;
  m.on_tile_user = &ss;
  rc = ih_method_mosaic(&S, &in_units, &m, A, err);
  if (!rc && check) rc = best_over_area(&S, &in_units, mo, A, &sum, err);
  sum.seconds = ih_now_seconds() - t0;
  if (stats) *stats = sum;
  return rc;
}
