/* tests/unit/test_score_cgal.c: isohyp's Z1 re-interpolation (both evaluators of
 * src/score/interp.c) against CGAL's sibson_c1_interpolation over
 * natural_neighbor_coordinates_2 (computed by the test-only program
 * tests/cgal/z1_reference.cpp) on the same sites, values and gradients, at the cell
 * centres: within 1e-9 of the value range. Site sets: random sites with random values
 * and gradients; the contour vertices of an analytic hill with the eq. 3.3 gradients of
 * ih__sc_sites_build; and, when ../shared is there, the contours of a 256 x 256 tile of the
 * shared DTM at 0.5 m (every third cell). CGAL is required: without it the test fails. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/contour.h"
#include "isohyp/score.h"
#include "score/score_internal.h"
#include "unit/score_testutil.h"

#ifndef IH_Z1_REFERENCE
#define IH_Z1_REFERENCE ""
#endif

static uint64_t rng = 0x9E3779B97F4A7C15ULL;

/* Compare at every step-th cell (both coordinates). */
static void compare(const char *name, const sc_sites *S, size_t step) {
  size_t nx = S->nx, ny = S->ny, nc = nx * ny;
  char dir[] = "/tmp/ih_score_cgal_XXXXXX", in[64], out[64], cmd[4096];
  if (!mkdtemp(dir)) {
    CHECK_MSG(0, "%s: mkdtemp failed", name);
    return;
  }
  snprintf(in, sizeof in, "%s/in.txt", dir);
  snprintf(out, sizeof out, "%s/out.txt", dir);
  FILE *f = fopen(in, "w");
  fprintf(f, "%zu\n", S->n);
  for (size_t s = 0; s < S->n; s++)
    fprintf(f, "%d %d %.17g %.17g %.17g\n", S->x[s], S->y[s], S->z[s], S->gx[s], S->gy[s]);
  size_t nq = 0;
  for (size_t j = 0; j < ny; j += step)
    for (size_t i = 0; i < nx; i += step) nq++;
  fprintf(f, "%zu\n", nq);
  for (size_t j = 0; j < ny; j += step)
    for (size_t i = 0; i < nx; i += step)
      fprintf(f, "%zu %zu\n", i * IH_SC_UNITS, (ny - 1 - j) * IH_SC_UNITS);
  fclose(f);
  snprintf(cmd, sizeof cmd, "'%s' '%s' '%s'", IH_Z1_REFERENCE, in, out);
  int rc = IH_Z1_REFERENCE[0] ? system(cmd) : -1;
  CHECK_MSG(rc == 0, "%s: the CGAL reference program (%s) failed (%d)%s", name, IH_Z1_REFERENCE,
            rc, IH_Z1_REFERENCE[0] ? "" : ": CGAL was not found at configure time");
  double *E = malloc(nc * sizeof *E), *F = malloc(nc * sizeof *F);
  ih_error err;
  CHECK(ih__sc_interp_grid(S, 1, NULL, E, NULL, &err) == IH_OK);
  CHECK(ih__sc_interp_grid(S, 0, NULL, F, NULL, &err) == IH_OK);
  FILE *r = rc == 0 ? fopen(out, "r") : NULL;
  double lo = INFINITY, hi = -INFINITY, de = 0, df = 0;
  size_t bad = 0, n = 0;
  for (size_t j = 0; r && j < ny; j += step)
    for (size_t i = 0; i < nx; i += step) {
      int ok;
      double v;
      if (fscanf(r, "%d %lf", &ok, &v) != 2 || ok != 1) {
        bad++;
        continue;
      }
      size_t c = j * nx + i;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
      if (fabs(E[c] - v) > de) de = fabs(E[c] - v);
      if (fabs(F[c] - v) > df) df = fabs(F[c] - v);
      n++;
    }
  if (r) fclose(r);
  double tol = 1e-9 * (hi - lo > 1 ? hi - lo : 1);
  printf("%s: %zu sites, %zu queries, CGAL vs exact %.3g, vs fast %.3g (range %.4g)\n", name, S->n,
         n, de, df, hi - lo);
  CHECK_MSG(n == nq && bad == 0, "%s: %zu of %zu queries compared, %zu bad", name, n, nq, bad);
  CHECK_MSG(de <= tol, "%s: exact vs CGAL %g", name, de);
  CHECK_MSG(df <= tol, "%s: fast vs CGAL %g", name, df);
  free(E), free(F);
  remove(in), remove(out), rmdir(dir);
}

static void random_case(void) {
  size_t nx = 70, ny = 55, m = 0, n = 180;
  int32_t W = (int32_t)((nx - 1) * IH_SC_UNITS), H = (int32_t)((ny - 1) * IH_SC_UNITS);
  int32_t x[200], y[200];
  double z[200], gx[200], gy[200];
  int32_t cx[4] = {0, W, 0, W}, cy[4] = {0, 0, H, H};
  for (int k = 0; k < 4; k++) x[m] = cx[k], y[m] = cy[k], m++;
  for (size_t k = 0; k < n; k++, m++) {
    x[m] = (int32_t)(test_urand(&rng) * W), y[m] = (int32_t)(test_urand(&rng) * H);
    if (k % 12 == 0) y[m] = test_urand(&rng) < 0.5 ? 0 : H;
  }
  for (size_t k = 0; k < m; k++) {
    z[k] = 100 + 20 * test_urand(&rng);
    gx[k] = (test_urand(&rng) - 0.5) * 2e-3;
    gy[k] = (test_urand(&rng) - 0.5) * 2e-3;
  }
  sc_sites S;
  ih_error err;
  if (ih__sc_sites_init(&S, nx, ny, 0.001, m, x, y, z, gx, gy, &err)) {
    CHECK_MSG(0, "random: %s", err.message);
    return;
  }
  compare("random", &S, 1);
  ih__sc_sites_free(&S);
}

static void contour_case(const char *name, const ih_raster *T, double interval, size_t step) {
  ih_score_options so;
  ih_score_options_default(&so);
  so.interval = interval;
  ih_contour_set C;
  ih_error err;
  if (ih__sc_contours_of(T, NULL, &so, &C, &err)) {
    CHECK_MSG(0, "%s: %s", name, err.message);
    return;
  }
  sc_sites S;
  if (ih__sc_sites_build(T, &C, ih_score_min_slope(&so), &S, &err)) {
    CHECK_MSG(0, "%s: %s", name, err.message);
    ih_contour_set_free(&C);
    return;
  }
  compare(name, &S, step);
  ih__sc_sites_free(&S);
  ih_contour_set_free(&C);
}

int main(void) {
  random_case();
  /* an analytic hill */
  ih_raster T;
  ih_error err;
  size_t nx = 110, ny = 90;
  if (ih_raster_alloc(&T, nx, ny, 1000, 2000, 0.5, 0.5, NULL, &err) == IH_OK) {
    for (size_t j = 0; j < ny; j++)
      for (size_t i = 0; i < nx; i++) {
        double x = (double)i * 0.5 - 25, y = (double)j * 0.5 - 20;
        T.z[j * nx + i] = (float)(20 * exp(-(x * x + 0.6 * y * y) / 150) - 0.05 * y + 3 * sin(x / 7));
      }
    contour_case("hill", &T, 1.0, 1);
    ih_raster_free(&T);
  }
  /* the shared DTM */
  const char *sh = getenv("IH_SHARED");
#ifdef IH_SHARED_DIR
  if (!sh) sh = IH_SHARED_DIR;
#endif
  if (sh && score_dtm_tile(sh, 2, 3, &T) == 0) {
    contour_case("DTM tile 2,3 at 2.5 m", &T, 2.5, 3);
    ih_raster_free(&T);
  } else {
    printf("note: shared DTM not available, its case is skipped\n");
  }
  return check_summary();
}
