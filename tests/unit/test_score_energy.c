/* tests/unit/test_score_energy.c: the contour energy F (isohyp/score.h, thesis eq. 2.12)
 * against closed forms:
 *   - a circle of radius r sampled at n equal steps: the discretisation gives exactly
 *     (π/n)² / (r sin(π/n))², which converges to 1/r² with relative error ≈ (π/n)²/3;
 *   - straight lines (irregular spacing, any direction): 0;
 *   - one corner of an open line (the ends carry no term): θ² / m / L;
 *   - a square ring, with and without repeated vertices: 4 (π/2)² / s / (4 s);
 *   - dots (score.h): the area of a regular n-gon of circumradius r, (n/2) r² sin(2π/n),
 *     and of a rectangle; a ring of at most knoll_area carries no energy in the score's
 *     sum (ih_score_set_energy, and ih_score_contours's energy against its lines' F),
 *     a larger ring, an open line and knoll_area 0 their full F;
 *   - a sine wave y = A sin(kx): F against ∫κ² ds / ∫ds by adaptive Simpson quadrature of
 *     the analytic curvature (200000 intervals): relative error below 2% at 40 points
 *     per wavelength, below 0.2% at 160, and shrinking by a factor 3.5-4.5 each time the
 *     spacing halves (second-order convergence). */
#include <math.h>
#include <stdlib.h>

#include "base/ih_base.h"
#include "check.h"
#include "isohyp/score.h"

#ifndef IH_PI
#endif

static double poly_energy(double *xy, size_t n, int closed) {
  ih_polyline L = {0, closed, n, xy};
  return ih_polyline_energy(&L);
}

static double circle_energy(double r, size_t n, double cx, double cy, double phase) {
  double *xy = malloc(2 * (n + 1) * sizeof *xy);
  for (size_t k = 0; k <= n; k++) {
    double a = phase + 2 * IH_PI * (double)(k % n) / (double)n;
    xy[2 * k] = cx + r * cos(a);
    xy[2 * k + 1] = cy + r * sin(a);
  }
  double F = poly_energy(xy, n + 1, 1);
  free(xy);
  return F;
}

/* The sine wave's exact F = ∫κ² ds / ∫ ds over x in [0, X]: κ = |y''| / (1 + y'²)^{3/2},
 * ds = sqrt(1 + y'²) dx. */
static double sine_k2ds(double x, double A, double k) {
  double yp = A * k * cos(k * x), ypp = -A * k * k * sin(k * x);
  return ypp * ypp / pow(1 + yp * yp, 2.5);
}
static double sine_ds(double x, double A, double k) {
  double yp = A * k * cos(k * x);
  return sqrt(1 + yp * yp);
}
static double simpson(double (*f)(double, double, double), double a, double b, double A, double k) {
  size_t n = 200000;
  double h = (b - a) / (double)n, s = f(a, A, k) + f(b, A, k);
  for (size_t i = 1; i < n; i++) s += f(a + (double)i * h, A, k) * (i % 2 ? 4 : 2);
  return s * h / 3;
}

static double sine_energy(double A, double k, double X, size_t n) {
  double *xy = malloc(2 * n * sizeof *xy);
  for (size_t i = 0; i < n; i++) {
    double x = X * (double)i / (double)(n - 1);
    xy[2 * i] = x;
    xy[2 * i + 1] = A * sin(k * x);
  }
  double F = poly_energy(xy, n, 0);
  free(xy);
  return F;
}

int main(void) {
  /* circles: the closed form of the discretisation, and convergence to 1/r² */
  double r = 7.5, prev_err = INFINITY;
  for (size_t n = 8; n <= 4096; n *= 4) {
    double F = circle_energy(r, n, 1234.5, -987.25, 0.3);
    double s = sin(IH_PI / (double)n), want = (IH_PI / (double)n) * (IH_PI / (double)n) / (r * r * s * s);
    CHECK_NEAR(F / want, 1.0, 1e-12);
    double err = fabs(F * r * r - 1);
    CHECK_MSG(err < (IH_PI / (double)n) * (IH_PI / (double)n) / 3 * 1.05, "n=%zu err %g", n, err);
    CHECK(err < prev_err);
    prev_err = err;
  }
  CHECK_NEAR(circle_energy(r, 4096, 0, 0, 0) * r * r, 1.0, 1e-6);
  CHECK_NEAR(circle_energy(2.0, 1024, 0, 0, 0), 0.25, 0.25 * 1e-5);

  /* straight lines: irregular spacing, diagonal, open */
  {
    double xy[12];
    double t[6] = {0, 0.3, 1.7, 2.0, 5.5, 9.0};
    for (int i = 0; i < 6; i++) xy[2 * i] = 10 + 0.6 * t[i], xy[2 * i + 1] = -3 + 0.8 * t[i];
    CHECK_NEAR(poly_energy(xy, 6, 0), 0.0, 1e-15);
    double two[4] = {0, 0, 3, 4};
    CHECK(poly_energy(two, 2, 0) == 0);
  }

  /* one corner: open L, a = 3, b = 4; the ends carry no curvature */
  {
    double xy[6] = {0, 0, 3, 0, 3, 4};
    double want = (IH_PI / 2) * (IH_PI / 2) / 3.5 / 7;
    CHECK_NEAR(poly_energy(xy, 3, 0), want, 1e-14);
    double dup[10] = {0, 0, 0, 0, 3, 0, 3, 0, 3, 4}; /* repeated vertices count once */
    CHECK_NEAR(poly_energy(dup, 5, 0), want, 1e-14);
    double obtuse[6] = {0, 0, 2, 0, 3, 1}; /* 45° turn, m = (2 + √2)/2, L = 2 + √2 */
    double m = (2 + sqrt(2)) / 2;
    CHECK_NEAR(poly_energy(obtuse, 3, 0), (IH_PI / 4) * (IH_PI / 4) / m / (2 * m), 1e-14);
  }

  /* a square ring of side s: 4 corners of π/2 */
  {
    double s = 2.5, want = 4 * (IH_PI / 2) * (IH_PI / 2) / s / (4 * s);
    double sq[10] = {0, 0, s, 0, s, s, 0, s, 0, 0};
    CHECK_NEAR(poly_energy(sq, 5, 1), want, 1e-14);
    double sq2[14] = {0, 0, s, 0, s, 0, s, s, 0, s, 0, s, 0, 0};
    CHECK_NEAR(poly_energy(sq2, 7, 1), want, 1e-14);
    /* the same as an open line is missing the term at its end vertex */
    CHECK_NEAR(poly_energy(sq, 5, 0), 3 * (IH_PI / 2) * (IH_PI / 2) / s / (4 * s), 1e-14);
  }

  /* a sine wave: second-order convergence to the analytic value */
  {
    double A = 2.0, k = 2 * IH_PI / 20.0, X = 60.0; /* 3 wavelengths of 20 m */
    double exact = simpson(sine_k2ds, 0, X, A, k) / simpson(sine_ds, 0, X, A, k);
    double e40 = fabs(sine_energy(A, k, X, 121) / exact - 1);  /* 40 points / wavelength */
    double e80 = fabs(sine_energy(A, k, X, 241) / exact - 1);
    double e160 = fabs(sine_energy(A, k, X, 481) / exact - 1);
    printf("sine: exact F %.9g, relative errors %.3g %.3g %.3g\n", exact, e40, e80, e160);
    CHECK(e40 < 0.02);
    CHECK(e160 < 0.002);
    CHECK_MSG(e40 / e80 > 3.5 && e40 / e80 < 4.5, "order: %g", e40 / e80);
    CHECK_MSG(e80 / e160 > 3.5 && e80 / e160 < 4.5, "order: %g", e80 / e160);
  }

  /* the set sums its lines */
  {
    double a[6] = {0, 0, 3, 0, 3, 4}, b[10] = {0, 0, 1, 0, 1, 1, 0, 1, 0, 0};
    ih_polyline L[2] = {{0, 0, 3, a}, {5, 1, 5, b}};
    ih_contour_set set = {2, L, 5, 0, NULL};
    CHECK_NEAR(ih_contour_set_energy(&set), ih_polyline_energy(&L[0]) + ih_polyline_energy(&L[1]),
               1e-15);
  }

  /* dots: rings of at most knoll_area are points for the energy */
  {
    const size_t n = 64;
    double small[2 * 65], big[2 * 65], open[2 * 64];
    /* far from the origin, as map coordinates are */
    const double cx = 405000, cy = 3276000, rs = 7, rb = 7.2;
    for (size_t k = 0; k <= n; k++) {
      double a = 2 * IH_PI * (double)(k % n) / (double)n;
      small[2 * k] = cx + rs * cos(a), small[2 * k + 1] = cy + rs * sin(a);
      big[2 * k] = cx + 50 + rb * cos(a), big[2 * k + 1] = cy + rb * sin(a);
      if (k < n) open[2 * k] = cx + 100 + rs * cos(a), open[2 * k + 1] = cy + rs * sin(a);
    }
    ih_polyline L[3] = {{10, 1, n + 1, small}, {10, 1, n + 1, big}, {10, 0, n, open}};
    double as = 0.5 * (double)n * rs * rs * sin(2 * IH_PI / (double)n);
    double ab = 0.5 * (double)n * rb * rb * sin(2 * IH_PI / (double)n);
    printf("dots: areas %.9g (closed form %.9g), %.9g (%.9g)\n", ih_polyline_area(&L[0]), as,
           ih_polyline_area(&L[1]), ab);
    CHECK_NEAR(ih_polyline_area(&L[0]), as, 1e-9 * as);
    CHECK_NEAR(ih_polyline_area(&L[1]), ab, 1e-9 * ab);
    CHECK(ih_polyline_area(&L[2]) == 0);
    double rect[10] = {0, 0, 0, 3, 5, 3, 5, 0, 0, 0}; /* clockwise: the area is absolute */
    ih_polyline R = {0, 1, 5, rect};
    CHECK_NEAR(ih_polyline_area(&R), 15, 1e-12);
    /* 153.6 m² <= 160 < 162.5 m² */
    CHECK(as < IH_SCORE_KNOLL_AREA && ab > IH_SCORE_KNOLL_AREA);
    ih_score_options o;
    ih_score_options_default(&o);
    CHECK(o.knoll_area == IH_SCORE_KNOLL_AREA);
    CHECK(ih_score_is_dot(&L[0], &o) && !ih_score_is_dot(&L[1], &o) && !ih_score_is_dot(&L[2], &o));
    double F0 = ih_polyline_energy(&L[0]), F1 = ih_polyline_energy(&L[1]),
           F2 = ih_polyline_energy(&L[2]);
    CHECK(F0 > 0.9 / (rs * rs) && F1 > 0.9 / (rb * rb) && F2 > 0);
    CHECK(ih_score_line_energy(&L[0], &o) == 0);
    CHECK(ih_score_line_energy(&L[1], &o) == F1);
    ih_contour_set set = {3, L, 5, 0, NULL};
    CHECK_NEAR(ih_score_set_energy(&set, &o), F1 + F2, 1e-15);
    o.knoll_area = 0; /* every ring bends */
    CHECK_NEAR(ih_score_set_energy(&set, &o), F0 + F1 + F2, 1e-15);
    o.knoll_area = 1000; /* both rings are dots */
    CHECK_NEAR(ih_score_set_energy(&set, &o), F2, 1e-15);

    /* the score's energy is the same sum: on a 300 x 100 m DEM of 1 m around the lines */
    ih_raster T;
    ih_error err;
    CHECK(ih_raster_alloc(&T, 300, 100, cx - 50, cy + 50, 1, 1, NULL, &err) == IH_OK);
    for (size_t c = 0; c < 300 * 100; c++) T.z[c] = 10;
    ih_score sc;
    ih_score_options_default(&o);
    CHECK(ih_score_contours(&T, &set, &o, &sc, NULL, &err) == IH_OK);
    CHECK_NEAR(sc.energy, F1 + F2, 1e-12);
    o.knoll_area = 0;
    CHECK(ih_score_contours(&T, &set, &o, &sc, NULL, &err) == IH_OK);
    CHECK_NEAR(sc.energy, F0 + F1 + F2, 1e-12);
    o.knoll_area = -1;
    CHECK(ih_score_contours(&T, &set, &o, &sc, NULL, &err) == IH_ERR_ARG);
    ih_raster_free(&T);
  }
  return check_summary();
}
