/* tests/unit/test_score_z1.c: Sibson's Z1 on the grid (src/score/interp.c), both
 * evaluators, against closed forms and each other:
 *   - spherical quadratics z = a + b x + c y + d (x² + y²) are reproduced exactly (Sibson
 *     1981; thesis §2.5.3.3) from their values and true gradients at random sites: at every
 *     cell, interior, border (hull edges) and sites, within 1e-9 of the value range;
 *   - cells on a site get the site's value exactly;
 *   - the fast sweep equals the exact evaluator (ih_tin_natural_neighbors per cell) within
 *     1e-9 for arbitrary values and gradients, on random sites and on a lattice of sites
 *     (co-circular everywhere: the sweep's undecided cells go to the exact query);
 *   - a masked evaluation writes only the masked cells and gives the same values;
 *   - contour sites of an analytic hill (ih__sc_sites_build): every gradient points uphill
 *     (positive dot product with the hill's analytic gradient), none is below min_slope,
 *     each magnitude equals eq. 3.3 recomputed here from the Delaunay neighbours, the
 *     ghosts have gradient 0; I is finite and the fast and exact paths agree. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/contour.h"
#include "isohyp/score.h"
#include "score/score_internal.h"

static uint64_t rng = 88172645463325252ULL;

typedef struct {
  double a, b, c, d;
} quad;

static double qval(const quad *q, double x, double y) { return q->a + q->b * x + q->c * y + q->d * (x * x + y * y); }

/* n random sites (plus the 4 corners) on an nx x ny frame with values and gradients of q
 * (q == NULL: random values and gradients); lattice > 0: sites on every lattice-th cell
 * centre instead. Coordinates in units; values and gradients per unit. */
static int make_sites(sc_sites *S, size_t nx, size_t ny, size_t n, const quad *q, int lattice) {
  int32_t W = (int32_t)((nx - 1) * IH_SC_UNITS), H = (int32_t)((ny - 1) * IH_SC_UNITS);
  size_t cap = n + 4 + (lattice ? (nx / lattice + 2) * (ny / lattice + 2) : 0);
  int32_t *x = malloc(cap * sizeof *x), *y = malloc(cap * sizeof *y);
  double *z = malloc(cap * sizeof *z), *gx = malloc(cap * sizeof *gx), *gy = malloc(cap * sizeof *gy);
  size_t m = 0;
  int32_t cx[4] = {0, W, 0, W}, cy[4] = {0, 0, H, H};
  for (int k = 0; k < 4; k++) x[m] = cx[k], y[m] = cy[k], m++;
  if (lattice) {
    for (size_t j = 0; j < ny; j += (size_t)lattice)
      for (size_t i = 0; i < nx; i += (size_t)lattice)
        x[m] = (int32_t)(i * IH_SC_UNITS), y[m] = (int32_t)(j * IH_SC_UNITS), m++;
  } else {
    for (size_t k = 0; k < n; k++) {
      x[m] = (int32_t)(test_urand(&rng) * W);
      y[m] = (int32_t)(test_urand(&rng) * H);
      if (k % 10 == 0) x[m] = test_urand(&rng) < 0.5 ? 0 : W; /* some on the border */
      m++;
    }
  }
  for (size_t k = 0; k < m; k++) {
    if (q) {
      z[k] = qval(q, x[k], y[k]);
      gx[k] = q->b + 2 * q->d * x[k];
      gy[k] = q->c + 2 * q->d * y[k];
    } else {
      z[k] = 10 * test_urand(&rng);
      gx[k] = (test_urand(&rng) - 0.5) * 1e-3;
      gy[k] = (test_urand(&rng) - 0.5) * 1e-3;
    }
  }
  ih_error err;
  int rc = ih__sc_sites_init(S, nx, ny, 0.001, m, x, y, z, gx, gy, &err) != IH_OK;
  if (rc) fprintf(stderr, "ih__sc_sites_init: %s\n", err.message);
  free(x), free(y), free(z), free(gx), free(gy);
  return rc;
}

static void quadratic_case(size_t nx, size_t ny, size_t n, const quad *q, const char *name) {
  sc_sites S;
  if (make_sites(&S, nx, ny, n, q, 0)) {
    CHECK_MSG(0, "%s: sites", name);
    return;
  }
  double *I = malloc(nx * ny * sizeof *I);
  for (int exact = 0; exact <= 1; exact++) {
    ih_error err;
    size_t fb = 0;
    CHECK(ih__sc_interp_grid(&S, exact, NULL, I, &fb, &err) == IH_OK);
    double lo = INFINITY, hi = -INFINITY, maxe = 0;
    for (size_t j = 0; j < ny; j++)
      for (size_t i = 0; i < nx; i++) {
        double X = (double)i * IH_SC_UNITS, Y = (double)(ny - 1 - j) * IH_SC_UNITS;
        double f = qval(q, X, Y), e = fabs(I[j * nx + i] - f);
        if (f < lo) lo = f;
        if (f > hi) hi = f;
        if (e > maxe) maxe = e;
      }
    CHECK_MSG(maxe <= 1e-9 * (hi - lo), "%s %s: max error %g over range %g", name,
              exact ? "exact" : "fast", maxe, hi - lo);
  }
  free(I);
  ih__sc_sites_free(&S);
}

static void compare_case(size_t nx, size_t ny, size_t n, int lattice, const char *name) {
  sc_sites S;
  if (make_sites(&S, nx, ny, n, NULL, lattice)) {
    CHECK_MSG(0, "%s: sites", name);
    return;
  }
  size_t nc = nx * ny;
  double *A = malloc(nc * sizeof *A), *B = malloc(nc * sizeof *B), *M = malloc(nc * sizeof *M);
  uint8_t *mask = malloc(nc);
  ih_error err;
  size_t fb = 0;
  CHECK(ih__sc_interp_grid(&S, 1, NULL, A, NULL, &err) == IH_OK);
  CHECK(ih__sc_interp_grid(&S, 0, NULL, B, &fb, &err) == IH_OK);
  double maxd = 0;
  size_t on_site = 0, site_bad = 0;
  for (size_t c = 0; c < nc; c++) {
    double d = fabs(A[c] - B[c]);
    if (d > maxd) maxd = d;
    if (sc_site_at(&S, c) >= 0) {
      on_site++;
      site_bad += A[c] != S.z[sc_site_at(&S, c)] || B[c] != S.z[sc_site_at(&S, c)];
    }
  }
  printf("%s: %zu sites, fast vs exact max %.3g, %zu fallbacks, %zu cells on sites\n", name, S.n,
         maxd, fb, on_site);
  CHECK_MSG(maxd <= 1e-9 * 10, "%s: fast vs exact %g", name, maxd);
  CHECK(site_bad == 0);
  if (lattice) CHECK(on_site > 0);
  if (lattice == 10) CHECK(fb > 0); /* the undecided cells were exercised */
  /* a mask: only those cells, the same values */
  for (size_t c = 0; c < nc; c++) {
    M[c] = -12345;
    mask[c] = (c * 2654435761u) % 7 == 0;
  }
  CHECK(ih__sc_interp_grid(&S, 0, mask, M, NULL, &err) == IH_OK);
  size_t bad = 0;
  for (size_t c = 0; c < nc; c++)
    bad += mask[c] ? fabs(M[c] - B[c]) > 1e-9 : M[c] != -12345;
  CHECK_MSG(bad == 0, "%s: %zu masked cells differ", name, bad);
  free(A), free(B), free(M), free(mask);
  ih__sc_sites_free(&S);
}

/* Contour sites of z = 30 exp(-r²/(2 σ²)) + 0.02 x: gradient directions and magnitudes. */
static void hill_case(void) {
  size_t nx = 120, ny = 100;
  ih_raster T;
  ih_error err;
  if (ih_raster_alloc(&T, nx, ny, 5000, 8000, 0.5, 0.5, NULL, &err)) {
    CHECK(0);
    return;
  }
  double hx = 5000 + 31, hy = 8000 - 24, sg = 9;
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      double x = 5000 + (i + 0.5) * 0.5, y = 8000 - (j + 0.5) * 0.5;
      double r2 = (x - hx) * (x - hx) + (y - hy) * (y - hy);
      T.z[j * nx + i] = (float)(30 * exp(-r2 / (2 * sg * sg)) + 0.02 * (x - 5000));
    }
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = 2.5;
  ih_contour_set C;
  CHECK(ih_contours_extract(&T, &co, &C, &err) == IH_OK);
  CHECK(ih_contours_simplify(&C, 0.1, NULL, &err) == IH_OK);
  double smin = 0.03;
  sc_sites S;
  CHECK(ih__sc_sites_build(&T, &C, smin, &S, &err) == IH_OK);
  double unit = S.unit, fx0 = 5000 + 0.25, fy0 = 8000 - (ny - 0.5) * 0.5;
  size_t contour_sites = 0, uphill = 0, below = 0, above = 0;
  int32_t nb[256];
  for (size_t s = 0; s < S.n; s++) {
    double x = fx0 + S.x[s] * unit, y = fy0 + S.y[s] * unit;
    int corner = (S.x[s] == 0 || S.x[s] == S.W) && (S.y[s] == 0 || S.y[s] == S.H);
    if (corner) {
      CHECK(S.gx[s] == 0 && S.gy[s] == 0); /* the ghosts */
      continue;
    }
    contour_sites++;
    double r2 = (x - hx) * (x - hx) + (y - hy) * (y - hy), e = 30 * exp(-r2 / (2 * sg * sg));
    double tgx = -e * (x - hx) / (sg * sg) + 0.02, tgy = -e * (y - hy) / (sg * sg);
    double gx = S.gx[s] / unit, gy = S.gy[s] / unit, g = hypot(gx, gy);
    if (gx * tgx + gy * tgy > 0) uphill++;
    if (g < smin * (1 - 1e-12)) below++;
    /* eq. 3.3 recomputed: max over neighbours of (z_k - z_i)(u·ĝ)/|u|², clamped */
    size_t k = ih_tin_site_neighbors(S.tin, s, nb, 256);
    double l = -INFINITY;
    for (size_t i = 0; i < k && i < 256; i++) {
      double ex = (S.x[nb[i]] - S.x[s]) * unit, ey = (S.y[nb[i]] - S.y[s]) * unit;
      double v = (S.z[nb[i]] - S.z[s]) * (ex * gx + ey * gy) / g / (ex * ex + ey * ey);
      if (v > l) l = v;
    }
    if (fabs(g - (l > smin ? l : smin)) > 1e-9 * g) above++;
  }
  printf("hill: %zu contour sites, %zu uphill, %zu below min slope, %zu off eq. 3.3\n",
         contour_sites, uphill, below, above);
  CHECK(contour_sites > 100);
  CHECK(uphill == contour_sites);
  CHECK(below == 0);
  CHECK(above == 0);
  /* the interpolation: at a site the level; finite everywhere; the exact path agrees */
  float *I = malloc(nx * ny * sizeof *I), *J = malloc(nx * ny * sizeof *J);
  ih_score_options so;
  ih_score_options_default(&so);
  so.interval = 2.5;
  so.min_slope = smin;
  CHECK(ih_score_interpolate(&T, &C, &so, I, &err) == IH_OK);
  so.exact = 1;
  CHECK(ih_score_interpolate(&T, &C, &so, J, &err) == IH_OK);
  size_t nonfinite = 0, differ = 0;
  for (size_t c = 0; c < nx * ny; c++) {
    nonfinite += !isfinite(I[c]);
    differ += fabs(I[c] - J[c]) > 1e-4;
  }
  CHECK(nonfinite == 0);
  CHECK(differ == 0);
  free(I), free(J);
  ih__sc_sites_free(&S);
  ih_contour_set_free(&C);
  ih_raster_free(&T);
}

int main(void) {
  quad q1 = {3.0, 2e-4, -1e-4, 3e-9};   /* units: 1 unit = 1 mm, so slopes ~0.2 m/m */
  quad q2 = {-50.0, 0, 0, -1e-8};       /* a dome */
  quad q3 = {7.0, 1e-3, 5e-4, 0};       /* a plane */
  quadratic_case(64, 48, 60, &q1, "quadratic 64x48");
  quadratic_case(40, 70, 200, &q2, "dome 40x70");
  quadratic_case(33, 33, 15, &q3, "plane 33x33");
  compare_case(80, 60, 150, 0, "random 80x60");
  compare_case(50, 50, 8, 0, "sparse 50x50");
  compare_case(61, 41, 0, 4, "lattice 61x41");
  compare_case(61, 41, 0, 10, "lattice-10 61x41"); /* cells on circumcircles: (5±1, 5±7) */
  compare_case(30, 30, 0, 1, "every cell 30x30");
  hill_case();
  return check_summary();
}
