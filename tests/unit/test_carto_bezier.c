/* tests/unit/test_carto_bezier.c: Bezier fitting (ih_carto_fit_bezier) against closed
 * forms, with the spline evaluated by the test's own Bernstein sums (carto_util.h):
 *   - circles (rings and open arcs, several radii, vertex counts and tolerances): every
 *     polyline vertex and segment midpoint within the error of the spline, the spline
 *     within the error (plus the polygon's own sagitta) of the true circle, far fewer
 *     vertices, exact end points, closing flag, G1 at every joint and at the closing
 *     point, no corner found;
 *   - straight lines at UTM-sized coordinates: one straight segment, exact ends;
 *   - a rotated square sampled densely: exactly its 4 corners, straight sides; an L;
 *   - sine waves: within the error of the polyline and of the true curve, ends exact;
 *   - random walks with spikes, repeated vertices and rings: within the error, exact
 *     ends, well-formed curve flags;
 *   - error 0 copies the polyline; bad arguments are refused.
 */
#include <string.h>

#include "check.h"
#include "unit/carto_util.h"

static const double CORNER = 80 * IH_PI / 180;

static double *circle_poly(double cx, double cy, double R, size_t n, double a0, double sweep, int closed,
                           size_t *np) {
  size_t m = closed ? n + 1 : n;
  double *xy = malloc(2 * m * sizeof *xy);
  for (size_t k = 0; k < n; k++) {
    double a = a0 + sweep * (double)k / (double)(closed ? n : n - 1);
    xy[2 * k] = cx + R * cos(a);
    xy[2 * k + 1] = cy + R * sin(a);
  }
  if (closed) xy[2 * n] = xy[0], xy[2 * n + 1] = xy[1];
  *np = m;
  return xy;
}

static void test_circles(void) {
  const double Rs[] = {5, 20, 100}, tols[] = {1.0, 0.1};
  const size_t ns[] = {24, 64, 256};
  for (int ri = 0; ri < 3; ri++)
    for (int ni = 0; ni < 3; ni++)
      for (int ti = 0; ti < 2; ti++)
        for (int closed = 0; closed <= 1; closed++) {
          double R = Rs[ri], tol = tols[ti], cx = 296500.25, cy = 5500400.75;
          size_t n = ns[ni], np;
          double sweep = closed ? 2 * IH_PI : 1.5 * IH_PI;
          double *xy = circle_poly(cx, cy, R, n, 0.3, sweep, closed, &np);
          ih_carto_vertex *v;
          size_t nv;
          ih_error err = {0};
          CHECK(ih_carto_fit_bezier(xy, np, closed, tol, CORNER, &v, &nv, &err) == IH_OK);
          double e = fit_error(xy, np, v, nv);
          CHECK_MSG(e <= tol * (1 + 1e-9), "R %g n %zu tol %g closed %d: error %g", R, n, tol, closed, e);
          /* the spline against the true circle */
          double step = sweep / (double)(closed ? n : n - 1);
          double sag = R * (1 - cos(step / 2));
          size_t ns2;
          double *s = spline_samples(v, nv, 100, &ns2), dev = 0;
          for (size_t k = 0; k < ns2; k++) dev = fmax(dev, fabs(hypot(s[2 * k] - cx, s[2 * k + 1] - cy) - R));
          free(s);
          CHECK_MSG(dev <= tol + sag + 1e-9, "R %g n %zu tol %g: circle deviation %g (sagitta %g)", R, n, tol,
                    dev, sag);
          /* ends exact, close flag */
          CHECK(v[0].x == xy[0] && v[0].y == xy[1]);
          CHECK(v[nv - 1].x == xy[2 * np - 2] && v[nv - 1].y == xy[2 * np - 1]);
          CHECK(!!(v[nv - 1].flags & IH_CARTO_CLOSE_POINT) == closed);
          /* smooth everywhere (no corner in a circle), closing point included, where the
           * polygon is a circle within the error (a coarser one is followed as a polygon) */
          double kink = max_kink(v, nv, closed);
          if (sag < tol / 2)
            CHECK_MSG(kink < 1e-6, "R %g n %zu tol %g closed %d: kink %g rad", R, n, tol, closed, kink);
          /* far fewer vertices where the polygon is dense compared with the error */
          if (n >= 64 && sag < tol / 4)
            CHECK_MSG(nv * 3 <= np, "R %g n %zu tol %g: %zu vertices out of %zu", R, n, tol, nv, np);
          free(v);
          free(xy);
        }
}

static void test_straight(void) {
  uint64_t seed = 7;
  for (int trial = 0; trial < 20; trial++) {
    double a = urand(&seed) * 2 * IH_PI, x0 = 297000 + 100 * urand(&seed), y0 = 5500000 + 100 * urand(&seed);
    size_t n = 3 + (size_t)(urand(&seed) * 60);
    double *xy = malloc(2 * n * sizeof *xy), t = 0;
    for (size_t k = 0; k < n; k++) {
      xy[2 * k] = x0 + t * cos(a);
      xy[2 * k + 1] = y0 + t * sin(a);
      t += 0.2 + 3 * urand(&seed);
    }
    ih_carto_vertex *v;
    size_t nv;
    CHECK(ih_carto_fit_bezier(xy, n, 0, 1.0, CORNER, &v, &nv, NULL) == IH_OK);
    CHECK_MSG(nv == 2, "straight line of %zu vertices: %zu out", n, nv);
    CHECK(v[0].flags == 0 && v[nv - 1].flags == 0);
    CHECK(v[0].x == xy[0] && v[0].y == xy[1] && v[nv - 1].x == xy[2 * n - 2] && v[nv - 1].y == xy[2 * n - 1]);
    free(v);
    free(xy);
  }
  /* an L: two straight legs and a right-angle corner */
  double L[2 * 21];
  for (int k = 0; k <= 10; k++) L[2 * k] = 100 + k, L[2 * k + 1] = 200;
  for (int k = 1; k <= 10; k++) L[2 * (10 + k)] = 110, L[2 * (10 + k) + 1] = 200 + k;
  ih_carto_vertex *v;
  size_t nv;
  CHECK(ih_carto_fit_bezier(L, 21, 0, 1.0, CORNER, &v, &nv, NULL) == IH_OK);
  CHECK_MSG(nv == 3, "L: %zu vertices", nv);
  if (nv == 3) CHECK(v[1].x == 110 && v[1].y == 200 && !(v[0].flags & 1) && !(v[1].flags & 1));
  free(v);
}

static void test_square(void) {
  const double angles[] = {0, 17, 45, 100};
  for (int ai = 0; ai < 4; ai++) {
    double th = angles[ai] * IH_PI / 180, side = 20, cx = 296321.5, cy = 5500123.25;
    size_t per = 10, n = 4 * per + 1;
    double *xy = malloc(2 * n * sizeof *xy), corners[8];
    for (int c = 0; c < 4; c++) {
      double u0 = (c == 0 || c == 3) ? -1 : 1, v0 = (c < 2) ? -1 : 1; /* anticlockwise */
      corners[2 * c] = cx + side / 2 * (u0 * cos(th) - v0 * sin(th));
      corners[2 * c + 1] = cy + side / 2 * (u0 * sin(th) + v0 * cos(th));
    }
    for (int c = 0; c < 4; c++)
      for (size_t k = 0; k < per; k++) {
        double f = (double)k / per;
        const double *p = corners + 2 * c, *q = corners + 2 * ((c + 1) % 4);
        xy[2 * (c * per + k)] = k ? p[0] + f * (q[0] - p[0]) : p[0];
        xy[2 * (c * per + k) + 1] = k ? p[1] + f * (q[1] - p[1]) : p[1];
      }
    /* start the ring mid-side so that the closing point is not a corner */
    double *r = malloc(2 * n * sizeof *r);
    for (size_t k = 0; k + 1 < n; k++) {
      r[2 * k] = xy[2 * ((k + 5) % (n - 1))];
      r[2 * k + 1] = xy[2 * ((k + 5) % (n - 1)) + 1];
    }
    r[2 * n - 2] = r[0], r[2 * n - 1] = r[1];
    ih_carto_vertex *v;
    size_t nv;
    CHECK(ih_carto_fit_bezier(r, n, 1, 1.0, CORNER, &v, &nv, NULL) == IH_OK);
    CHECK_MSG(nv == 5, "square at %g deg: %zu vertices", angles[ai], nv);
    int found = 0;
    for (int c = 0; c < 4; c++)
      for (size_t k = 0; k < nv; k++)
        if (v[k].x == corners[2 * c] && v[k].y == corners[2 * c + 1]) {
          found++;
          break;
        }
    CHECK_MSG(found == 4, "square at %g deg: %d corners kept", angles[ai], found);
    for (size_t k = 0; k < nv; k++) CHECK((v[k].flags & IH_CARTO_CURVE_START) == 0);
    CHECK(v[nv - 1].x == v[0].x && v[nv - 1].y == v[0].y && (v[nv - 1].flags & IH_CARTO_CLOSE_POINT));
    CHECK(fit_error(r, n, v, nv) < 1e-9);
    free(v);
    free(xy);
    free(r);
  }
}

static void test_sine(void) {
  const double tols[] = {1.0, 0.25, 0.05};
  for (int ti = 0; ti < 3; ti++) {
    double A = 5, lam = 40, h = 0.5, tol = tols[ti];
    size_t n = (size_t)(3 * lam / h) + 1;
    double *xy = malloc(2 * n * sizeof *xy);
    for (size_t k = 0; k < n; k++) {
      double x = k * h;
      xy[2 * k] = 296000 + x;
      xy[2 * k + 1] = 5500000 + A * sin(2 * IH_PI * x / lam);
    }
    ih_carto_vertex *v;
    size_t nv;
    CHECK(ih_carto_fit_bezier(xy, n, 0, tol, CORNER, &v, &nv, NULL) == IH_OK);
    CHECK_MSG(fit_error(xy, n, v, nv) <= tol * (1 + 1e-9), "sine tol %g", tol);
    CHECK(v[0].x == xy[0] && v[0].y == xy[1] && v[nv - 1].x == xy[2 * n - 2] && v[nv - 1].y == xy[2 * n - 1]);
    CHECK(max_kink(v, nv, 0) < 1e-6);
    /* against the true sine: a fine polyline of it */
    size_t nf = 20 * n;
    double *f = malloc(2 * nf * sizeof *f);
    for (size_t k = 0; k < nf; k++) {
      double x = (double)k * (3 * lam) / (double)(nf - 1);
      f[2 * k] = 296000 + x, f[2 * k + 1] = 5500000 + A * sin(2 * IH_PI * x / lam);
    }
    size_t ns;
    double *s = spline_samples(v, nv, 50, &ns), dev = 0;
    for (size_t k = 0; k < ns; k += 3) dev = fmax(dev, poly_dist(f, nf, s[2 * k], s[2 * k + 1]));
    double sag = A * pow(2 * IH_PI / lam, 2) * h * h / 8; /* the polyline's own chord error */
    CHECK_MSG(dev <= tol + sag + 1e-6, "sine tol %g: %g from the true curve", tol, dev);
    if (tol >= 0.25) CHECK_MSG(nv * 3 < n, "sine tol %g: %zu vertices of %zu", tol, nv, n);
    free(s);
    free(f);
    free(v);
    free(xy);
  }
}

static void test_noisy_circle(void) {
  /* a circle with noise well under the error: still within the error everywhere */
  uint64_t seed = 99;
  size_t n = 400, np;
  double *xy = circle_poly(1000, 2000, 60, n, 0, 2 * IH_PI, 1, &np);
  for (size_t k = 0; k + 1 < np; k++) {
    xy[2 * k] += 0.3 * (urand(&seed) - 0.5);
    xy[2 * k + 1] += 0.3 * (urand(&seed) - 0.5);
  }
  xy[2 * np - 2] = xy[0], xy[2 * np - 1] = xy[1];
  ih_carto_vertex *v;
  size_t nv;
  CHECK(ih_carto_fit_bezier(xy, np, 1, 0.5, CORNER, &v, &nv, NULL) == IH_OK);
  CHECK(fit_error(xy, np, v, nv) <= 0.5 * (1 + 1e-9));
  CHECK_MSG(nv * 4 < np, "noisy circle: %zu of %zu", nv, np);
  free(v);
  free(xy);
}

/* Random walks (sharp turns, spikes, repeated vertices, rings): the contract holds. */
static void test_random_walks(void) {
  uint64_t seed = 2024;
  for (int trial = 0; trial < 300; trial++) {
    size_t n = 2 + (size_t)(urand(&seed) * 120);
    int closed = trial % 3 == 0 && n >= 4;
    double *xy = malloc(2 * (n + 1) * sizeof *xy), a = urand(&seed) * 6.3, x = 5e5, y = 6e6;
    double wig = trial % 2 ? 0.3 : 2.5;
    for (size_t k = 0; k < n; k++) {
      xy[2 * k] = x, xy[2 * k + 1] = y;
      if (urand(&seed) < 0.05) continue; /* a repeated vertex */
      a += wig * (urand(&seed) - 0.5);
      double st = 0.05 + 2 * urand(&seed);
      x += st * cos(a), y += st * sin(a);
    }
    if (closed) xy[2 * n] = xy[0], xy[2 * n + 1] = xy[1], n++;
    double tol = trial % 4 == 0 ? 0.1 : 1.0;
    ih_carto_vertex *v;
    size_t nv;
    CHECK(ih_carto_fit_bezier(xy, n, closed, tol, CORNER, &v, &nv, NULL) == IH_OK);
    double e = fit_error(xy, n, v, nv);
    CHECK_MSG(e <= tol * (1 + 1e-9), "walk %d (n %zu, closed %d): error %g", trial, n, closed, e);
    if (!closed) {
      CHECK(v[0].x == xy[0] && v[0].y == xy[1]);
      CHECK(v[nv - 1].x == xy[2 * n - 2] && v[nv - 1].y == xy[2 * n - 1]);
    } else { /* a ring may start at a corner: at one of its vertices */
      int found = 0;
      for (size_t k = 0; k < n; k++) found |= v[0].x == xy[2 * k] && v[0].y == xy[2 * k + 1];
      CHECK(found);
      CHECK(v[0].x == v[nv - 1].x && v[0].y == v[nv - 1].y && (v[nv - 1].flags & IH_CARTO_CLOSE_POINT));
    }
    /* a curve start is always followed by two control points and an end */
    for (size_t k = 0; k < nv; k++)
      if (v[k].flags & IH_CARTO_CURVE_START) CHECK(k + 3 < nv);
    free(v);
    free(xy);
  }
}

static void test_args(void) {
  double sq[] = {0, 0, 1, 0, 1, 1, 0, 1, 0, 0}, open3[] = {0, 0, 1, 0, 2, 1};
  ih_carto_vertex *v;
  size_t nv;
  ih_error err = {0};
  CHECK(ih_carto_fit_bezier(sq, 5, 1, 0, CORNER, &v, &nv, &err) == IH_OK && nv == 5);
  for (size_t k = 0; k < 5 && nv == 5; k++) CHECK(v[k].x == sq[2 * k] && v[k].y == sq[2 * k + 1]);
  free(v);
  CHECK(ih_carto_fit_bezier(open3, 3, 1, 1, CORNER, &v, &nv, &err) == IH_ERR_ARG);
  sq[8] = 0.5;
  CHECK(ih_carto_fit_bezier(sq, 5, 1, 1, CORNER, &v, &nv, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "first vertex") != NULL);
  double dup[] = {5, 5, 5, 5};
  CHECK(ih_carto_fit_bezier(dup, 2, 0, 1, CORNER, &v, &nv, &err) == IH_OK && nv == 2);
  free(v);
}

int main(void) {
  test_circles();
  test_straight();
  test_square();
  test_sine();
  test_noisy_circle();
  test_random_walks();
  test_args();
  return check_summary();
}
