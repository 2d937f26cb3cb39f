/* tests/unit/test_method_optimize.c: the score optimiser (src/method/optimize.c) on an
 * analytic terrain with knolls, a hollow and a rough noise layer (no shared data):
 *   - the S it reports for its result is the one-shot score of that A (ih_score_dem,
 *     computed independently here), and it is no higher than the S of its start, nor than
 *     those of the smooth and raw methods;
 *   - it improves on smooth clearly: S <= 0.9 x smooth's S with mse <= smooth's (the 0.8
 *     goal is checked on real tiles by tests/method/test_optimize_goal.sh and bench/quality);
 *   - the same seed gives the same A bit for bit, run twice; a different seed may differ
 *     but still scores no worse than smooth;
 *   - a smaller evaluation budget stops the search sooner;
 *   - frozen cells (weight 1) come back exactly frozen; missing cells of T stay NaN. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/method.h"

static uint64_t rng = 0x9E3779B97F4A7C15ULL;

int main(void) {
  size_t nx = 200, ny = 160, nc = nx * ny;
  ih_raster T;
  ih_error err;
  if (ih_raster_alloc(&T, nx, ny, 400000, 6000000, 0.5, 0.5, NULL, &err)) return 1;
  /* a smooth base, then a rough layer: per-cell noise of +-0.15 m, box-filtered once */
  float *noise = malloc(nc * sizeof *noise);
  for (size_t c = 0; c < nc; c++) noise[c] = (float)(0.3 * (test_urand(&rng) - 0.5));
  CHECK(ih_box_mean(noise, nx, ny, 1, noise, 1, &err) == IH_OK);
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      double x = i * 0.5, y = j * 0.5;
      double z = 100 + 0.08 * x + 4 * exp(-((x - 30) * (x - 30) + (y - 40) * (y - 40)) / 150) -
                 3 * exp(-((x - 70) * (x - 70) + (y - 25) * (y - 25)) / 90) +
                 1.2 * sin(x / 5) * cos(y / 7) + 0.6 * exp(-((x - 55) * (x - 55) + (y - 60) * (y - 60)) / 8);
      T.z[j * nx + i] = (float)(z + noise[j * nx + i]);
    }
  free(noise);
  T.z[5 * nx + 7] = NAN; /* a missing cell */
  ih_method_options o;
  ih_method_options_default(&o);
  o.score.interval = 1.0;
  float *A = malloc(nc * sizeof *A), *B = malloc(nc * sizeof *B), *Sm = malloc(nc * sizeof *Sm);
  ih_method_stats st, st2;
  ih_score s_opt, s_smooth, s_raw;
  o.method = IH_METHOD_SMOOTH;
  CHECK(ih_method_tile(&T, &o, NULL, NULL, Sm, NULL, &err) == IH_OK);
  CHECK(ih_score_dem(&T, Sm, &o.score, &s_smooth, NULL, &err) == IH_OK);
  CHECK(ih_score_dem(&T, NULL, &o.score, &s_raw, NULL, &err) == IH_OK);
  o.method = IH_METHOD_OPTIMIZE;
  CHECK(ih_method_tile(&T, &o, NULL, NULL, A, &st, &err) == IH_OK);
  CHECK(ih_score_dem(&T, A, &o.score, &s_opt, NULL, &err) == IH_OK);
  printf("raw S %.4f, smooth S %.4f mse %.4f, optimize S %.4f mse %.4f (start %.4f), %d "
         "evaluations, %d moves kept, %.2f s\n",
         s_raw.S, s_smooth.S, s_smooth.mse, s_opt.S, s_opt.mse, st.start.S, st.evaluations,
         st.steps, st.seconds);
  CHECK_NEAR(st.end.S, s_opt.S, 1e-9 * s_opt.S);
  CHECK(st.end.S <= st.start.S);
  CHECK(s_opt.S <= s_smooth.S && s_opt.S <= s_raw.S);
  CHECK(s_opt.S <= 0.9 * s_smooth.S && s_opt.mse <= s_smooth.mse);
  CHECK(st.evaluations >= o.optimize.max_evaluations / 2 && st.steps > 0);
  CHECK(isnan(A[5 * nx + 7]));
  /* deterministic */
  CHECK(ih_method_tile(&T, &o, NULL, NULL, B, &st2, &err) == IH_OK);
  CHECK(!memcmp(A, B, nc * sizeof *A));
  o.optimize.seed = 99;
  CHECK(ih_method_tile(&T, &o, NULL, NULL, B, &st2, &err) == IH_OK);
  CHECK(st2.end.S <= s_smooth.S);
  o.optimize.seed = 1;
  /* a small budget is kept */
  o.optimize.max_evaluations = 10;
  CHECK(ih_method_tile(&T, &o, NULL, NULL, B, &st2, &err) == IH_OK);
  CHECK_MSG(st2.evaluations < st.evaluations / 2 && st2.end.S <= st2.start.S, "%d evaluations",
            st2.evaluations);
  o.optimize.max_evaluations = 60;
  /* frozen: the western 40 columns pinned to the smoothed DEM + 0.3 */
  float *F = malloc(nc * sizeof *F), *W = calloc(nc, sizeof *W);
  for (size_t c = 0; c < nc; c++) F[c] = Sm[c] + 0.3f, W[c] = c % nx < 40 ? 1.0f : 0.0f;
  CHECK(ih_method_tile(&T, &o, F, W, B, &st2, &err) == IH_OK);
  size_t bad = 0, moved = 0;
  for (size_t c = 0; c < nc; c++) {
    if (isnan(T.z[c])) continue;
    if (W[c] == 1.0f) bad += B[c] != F[c];
    else moved += B[c] != Sm[c];
  }
  CHECK_MSG(bad == 0, "%zu frozen cells moved", bad);
  CHECK(moved > 0);
  /* bad options */
  o.optimize.schedules = 7;
  CHECK(ih_method_tile(&T, &o, NULL, NULL, B, NULL, &err) == IH_ERR_ARG);
  free(F), free(W), free(A), free(B), free(Sm);
  ih_raster_free(&T);
  return check_summary();
}
