/* tests/unit/test_mosaic_lambda.c: the windows' λ of optimize's mosaic
 * (ih_mosaic_options.area_lambda, ih_mosaic_window_lambda; include/isohyp/method.h and
 * src/method/mosaic.c, "The windows' λ"; issue 16 item 5), on a synthetic rough terrain
 * with a hole of missing data (no shared data):
 *   - the closed form: λ_w = λ · N / N_w, and λ itself for one window (N_w = N);
 *   - the wiring: every window of a 12-window optimize mosaic is scored with
 *     λ · N / N_w, N and N_w the valid cells of T and of the window counted here from T
 *     (on_tile's stats.end.lambda), and with λ when area_lambda is 0; naive and the
 *     single-window mosaic keep λ;
 *   - the point of it: over the whole area (ih_score_dem on the whole of T, as
 *     `isohyp score` sees the map's contours) the mosaic with the windows' λ scores lower
 *     than the one whose windows each use λ, and with less energy; the windows' objectives
 *     weighted by N_w / N add up to the area's mse plus λ times the windows' summed
 *     energy (which over-counts the overlaps only: it is at least the area's);
 *   - ih_method_run keeps the lower over the area of the mosaic with the windows' λ and
 *     the one with λ in every window (method_run.c, best_over_area). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/method.h"
#include "isohyp/score.h"

#define NX 190
#define NY 150

static void terrain(ih_raster *T) {
  ih_error err;
  if (ih_raster_alloc(T, NX, NY, 500000, 6000000, 0.5, 0.5, NULL, &err)) exit(1);
  unsigned long long r = 777;
  for (size_t j = 0; j < NY; j++)
    for (size_t i = 0; i < NX; i++) {
      double x = i * 0.5, y = j * 0.5;
      double z = 100 + 0.08 * x + 0.05 * y;
      z += 6 * exp(-((x - 30) * (x - 30) + (y - 25) * (y - 25)) / (2 * 8.0 * 8.0));
      z += 4 * exp(-((x - 70) * (x - 70) + (y - 50) * (y - 50)) / (2 * 6.0 * 6.0));
      z -= 3 * exp(-(y - 0.4 * x - 20) * (y - 0.4 * x - 20) / (2 * 3.0 * 3.0));
      z += 0.15 * sin(x * 0.9) * cos(y * 0.7);
      r = r * 6364136223846793005ULL + 1442695040888963407ULL;
      z += 0.1 * ((double)(r >> 11) / 9007199254740992.0 - 0.5); /* per-cell noise */
      T->z[j * NX + i] = (float)z;
    }
  for (size_t j = 60; j < 75; j++) /* a hole: windows differ in their valid cells */
    for (size_t i = 100; i < 120; i++) T->z[j * NX + i] = NAN;
}

typedef struct rec {
  size_t n;
  size_t col0[64], row0[64], nx[64], ny[64];
  ih_score end[64];
} rec;

static int on_tile(void *user, const ih_mosaic_tile *t) {
  rec *R = user;
  if (R->n < 64) {
    R->col0[R->n] = t->col0, R->row0[R->n] = t->row0, R->nx[R->n] = t->nx,
    R->ny[R->n] = t->ny, R->end[R->n] = t->stats.end;
    R->n++;
  }
  return 0;
}

static size_t valid_in(const ih_raster *T, size_t x0, size_t y0, size_t nx, size_t ny) {
  size_t v = 0;
  for (size_t y = y0; y < y0 + ny; y++)
    for (size_t x = x0; x < x0 + nx; x++) v += !isnan(T->z[y * T->nx + x]);
  return v;
}

static void setup(ih_method_options *o, ih_mosaic_options *mo, int area_lambda) {
  ih_method_options_default(o);
  o->method = IH_METHOD_OPTIMIZE;
  o->score.interval = 1.0;
  /* every ring bends (no dots, score.h): a dot over the area that a window's edge cuts
   * bends in that window, which the energies' sum below does not bound */
  o->score.knoll_area = 0;
  o->smooth.iterations = 3;
  o->optimize.max_evaluations = 30;
  ih_mosaic_options_default(mo);
  mo->tile = 64;
  mo->overlap = 8;
  mo->blend = 3;
  mo->threads = 2;
  mo->area_lambda = area_lambda;
}

int main(void) {
  ih_raster T;
  ih_error err = {0};
  terrain(&T);
  const size_t n = (size_t)NX * NY;
  const size_t N = valid_in(&T, 0, 0, NX, NY);
  CHECK(N == n - 15 * 20);

  /* the closed form */
  CHECK(fabs(ih_mosaic_window_lambda(0.01, 1000, 250) - 0.04) < 1e-15);
  CHECK(ih_mosaic_window_lambda(0.01, 4096, 4096) == 0.01);
  CHECK(ih_mosaic_window_lambda(0.01, 4096, 0) == 0.01);
  ih_mosaic_options d;
  ih_mosaic_options_default(&d);
  CHECK(d.area_lambda == 1); /* the default, as map_run.c and `isohyp contours` use it */

  float *A1 = malloc(n * sizeof *A1), *A0 = malloc(n * sizeof *A0);
  ih_method_options o;
  ih_mosaic_options mo;
  static rec R1, R0;

  /* the wiring: every window's λ from its own valid cells */
  setup(&o, &mo, 1);
  mo.on_tile = on_tile, mo.on_tile_user = &R1;
  int rc = ih_method_mosaic(&T, &o, &mo, A1, &err);
  CHECK_MSG(rc == IH_OK, "%s", err.message);
  CHECK(R1.n == 12);
  size_t right = 0, scaled = 0;
  for (size_t k = 0; k < R1.n; k++) {
    size_t Nw = valid_in(&T, R1.col0[k], R1.row0[k], R1.nx[k], R1.ny[k]);
    double want = 0.01 * (double)N / (double)Nw;
    right += fabs(R1.end[k].lambda - want) <= 1e-12 * want && R1.end[k].cells == Nw;
    scaled += R1.end[k].lambda > 0.02; /* every window is well under a third of the area */
  }
  CHECK_MSG(right == R1.n, "%zu of %zu windows with λ·N/N_w", right, R1.n);
  CHECK(scaled == R1.n);

  setup(&o, &mo, 0);
  mo.on_tile = on_tile, mo.on_tile_user = &R0;
  rc = ih_method_mosaic(&T, &o, &mo, A0, &err);
  CHECK_MSG(rc == IH_OK, "%s", err.message);
  size_t plain = 0;
  for (size_t k = 0; k < R0.n; k++) plain += R0.end[k].lambda == 0.01;
  CHECK(R0.n == 12 && plain == 12);

  /* one window (tile larger than T): λ unchanged */
  {
    static rec R;
    setup(&o, &mo, 1);
    mo.tile = 256;
    mo.overlap = 32;
    mo.on_tile = on_tile, mo.on_tile_user = &R;
    o.optimize.max_evaluations = 4;
    CHECK(ih_method_mosaic(&T, &o, &mo, A0, &err) == IH_OK);
    CHECK(R.n == 1 && R.end[0].lambda == 0.01);
  }
  /* naive ignores the energy: its windows are not rescaled */
  {
    static rec R;
    setup(&o, &mo, 1);
    o.method = IH_METHOD_NAIVE;
    o.naive.steps = 1;
    mo.on_tile = on_tile, mo.on_tile_user = &R;
    CHECK(ih_method_mosaic(&T, &o, &mo, A0, &err) == IH_OK);
    size_t k = 0;
    while (k < R.n && R.end[k].lambda == 0.01) k++;
    CHECK(R.n == 12 && k == 12);
  }

  /* the whole area: the windows' λ lowers the area's S */
  setup(&o, &mo, 0);
  CHECK(ih_method_mosaic(&T, &o, &mo, A0, &err) == IH_OK);
  ih_score s1, s0;
  CHECK(ih_score_dem(&T, A1, &o.score, &s1, NULL, &err) == IH_OK);
  CHECK(ih_score_dem(&T, A0, &o.score, &s0, NULL, &err) == IH_OK);
  printf("whole area: S with the windows' λ %.5f = %.5f + %.5f, with λ per window %.5f = "
         "%.5f + %.5f\n", s1.S, s1.mse, s1.lambda * s1.energy, s0.S, s0.mse,
         s0.lambda * s0.energy);
  CHECK_MSG(s1.S < 0.98 * s0.S, "S %g against %g", s1.S, s0.S);
  CHECK(s1.energy < s0.energy);
  /* Σ_w (N_w / N) · (mse_w + λ_w E_w) = Σ_w SSE_w / N + λ Σ_w E_w: the windows' energies
   * enter at the area's λ, the area's own energy counted once per window that holds a
   * line (the overlaps twice), less what the seams cut */
  double sum = 0, sum_e = 0;
  for (size_t k = 0; k < R1.n; k++) {
    sum += (double)R1.end[k].cells / (double)N * R1.end[k].S;
    sum_e += (double)R1.end[k].cells / (double)N * R1.end[k].lambda * R1.end[k].energy;
  }
  printf("windows: Σ (N_w/N)·S_w %.5f, of it λ·energy %.5f (area: λ·energy %.5f)\n", sum,
         sum_e, s1.lambda * s1.energy);
  CHECK_MSG(sum_e > 0.5 * s1.lambda * s1.energy && sum_e < 3 * s1.lambda * s1.energy,
            "Σ λ E_w %g, λ E %g", sum_e, s1.lambda * s1.energy);
  /* ih_method_run, as the front ends run it: scored over the area against the mosaic
   * whose windows use λ (and raw's, smooth's), the lowest kept: here at most the lower of
   * the two mosaics above, with area_fallback naming the one kept */
  {
    float *Ar = malloc(n * sizeof *Ar);
    ih_method_stats st;
    setup(&o, &mo, 1);
    ih_score sr;
    CHECK(ih_method_run(&T, (ih_method_units){1, 1}, &o, &mo, Ar, &st, &err) == IH_OK);
    CHECK(ih_score_dem(&T, Ar, &o.score, &sr, NULL, &err) == IH_OK);
    double lo = fmin(s1.S, s0.S);
    CHECK_MSG(sr.S <= lo * (1 + 1e-9), "ih_method_run S %g, mosaics %g / %g", sr.S, s1.S, s0.S);
    CHECK(st.area_fallback == (s1.S <= s0.S ? 0 : 3) || st.area_fallback == 1 ||
          st.area_fallback == 2);
    printf("ih_method_run: S %.5f, kept %d\n", sr.S, st.area_fallback);
    free(Ar);
  }
  free(A1);
  free(A0);
  ih_raster_free(&T);
  return check_summary();
}
