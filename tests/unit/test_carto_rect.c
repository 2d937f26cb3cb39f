/* tests/unit/test_carto_rect.c: the minimum-area enclosing rectangle
 * (ih_carto_min_rect) against closed forms and brute force:
 *   - rectangles w x h at any rotation, given as corners, points along the sides and
 *     random interior points: length max(w,h), width min(w,h), the long side's
 *     direction and the centre;
 *   - ellipses a x b rotated by theta (densely sampled): the minimum rectangle of an
 *     ellipse is the axis-aligned 2a x 2b one (the area of the rectangle at angle phi
 *     is 4 sqrt(a^2 b^2 + (a^2 - b^2)^2 cos^2 sin^2), least at phi = 0), so the aspect is
 *     a/b and the angle theta;
 *   - random point clouds: the area equals the brute-force minimum over the directions
 *     of all point pairs (the optimum has a side on a hull edge);
 *   - collinear and coincident points.
 */
#include "check.h"
#include "unit/carto_util.h"

static double angle_diff(double a, double b) { /* modulo pi */
  double d = fmod(fabs(a - b), IH_PI);
  return fmin(d, IH_PI - d);
}

static void test_rectangles(void) {
  const double angles[] = {0, 10, 30, 45, 60, 89, 90, 91, 135, 179.5};
  uint64_t seed = 3;
  for (int ai = 0; ai < 10; ai++)
    for (int shape = 0; shape < 3; shape++) {
      double w = shape == 0 ? 30 : shape == 1 ? 8 : 12, h = shape == 0 ? 10 : shape == 1 ? 20 : 12;
      double th = angles[ai] * IH_PI / 180, cx = 296500 + 10 * shape, cy = 5500500 - 3 * ai;
      size_t n = 0;
      double xy[2 * 200];
      for (int side = 0; side < 4; side++)
        for (int k = 0; k < 10; k++) { /* the outline, corners included */
          double f = k / 10.0, u, v;
          switch (side) {
          case 0: u = -w / 2 + f * w, v = -h / 2; break;
          case 1: u = w / 2, v = -h / 2 + f * h; break;
          case 2: u = w / 2 - f * w, v = h / 2; break;
          default: u = -w / 2, v = h / 2 - f * h; break;
          }
          xy[n++] = cx + u * cos(th) - v * sin(th);
          xy[n++] = cy + u * sin(th) + v * cos(th);
        }
      for (int k = 0; k < 30; k++) { /* interior points */
        double u = (urand(&seed) - 0.5) * w * 0.99, v = (urand(&seed) - 0.5) * h * 0.99;
        xy[n++] = cx + u * cos(th) - v * sin(th);
        xy[n++] = cy + u * sin(th) + v * cos(th);
      }
      ih_carto_rect r;
      CHECK(ih_carto_min_rect(xy, n / 2, &r, NULL) == IH_OK);
      CHECK_NEAR(r.length, fmax(w, h), 1e-7);
      CHECK_NEAR(r.width, fmin(w, h), 1e-7);
      CHECK_NEAR(r.cx, cx, 1e-7);
      CHECK_NEAR(r.cy, cy, 1e-7);
      CHECK(r.angle >= 0 && r.angle < IH_PI);
      if (w != h) {
        double want = w > h ? th : th + IH_PI / 2;
        CHECK_MSG(angle_diff(r.angle, want) < 1e-9, "rect %gx%g at %g deg: angle %g", w, h, angles[ai],
                  r.angle * 180 / IH_PI);
      }
    }
}

static void test_ellipses(void) {
  const double thetas[] = {0, 20, 30, 77, 120, 165};
  const double ab[][2] = {{10, 5}, {30, 6}, {9, 3}};
  for (int ti = 0; ti < 6; ti++)
    for (int k = 0; k < 3; k++) {
      double a = ab[k][0], b = ab[k][1], th = thetas[ti] * IH_PI / 180;
      size_t n = 1440;
      double *xy = malloc(2 * n * sizeof *xy);
      for (size_t q = 0; q < n; q++) {
        double t = 2 * IH_PI * (q + 0.37) / n, u = a * cos(t), v = b * sin(t);
        xy[2 * q] = 1000 + u * cos(th) - v * sin(th);
        xy[2 * q + 1] = 2000 + u * sin(th) + v * cos(th);
      }
      ih_carto_rect r;
      CHECK(ih_carto_min_rect(xy, n, &r, NULL) == IH_OK);
      CHECK_NEAR(r.length / r.width, a / b, 1e-3 * a / b);
      CHECK_NEAR(r.length, 2 * a, 1e-3 * a);
      CHECK_MSG(angle_diff(r.angle, th) < 0.01, "ellipse %gx%g at %g deg: angle %g deg", a, b, thetas[ti],
                r.angle * 180 / IH_PI);
      CHECK_NEAR(r.cx, 1000, 1e-3 * a);
      CHECK_NEAR(r.cy, 2000, 1e-3 * a);
      free(xy);
    }
}

/* The least area over rectangles with a side along the direction of some point pair. */
static double brute_area(const double *xy, size_t n) {
  double best = INFINITY;
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++) {
      double ex = xy[2 * j] - xy[2 * i], ey = xy[2 * j + 1] - xy[2 * i + 1], l = hypot(ex, ey);
      if (l == 0) continue;
      ex /= l, ey /= l;
      double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
      for (size_t k = 0; k < n; k++) {
        double pa = xy[2 * k] * ex + xy[2 * k + 1] * ey, pb = -xy[2 * k] * ey + xy[2 * k + 1] * ex;
        a0 = fmin(a0, pa), a1 = fmax(a1, pa), b0 = fmin(b0, pb), b1 = fmax(b1, pb);
      }
      best = fmin(best, (a1 - a0) * (b1 - b0));
    }
  return best;
}

static void test_random(void) {
  uint64_t seed = 11;
  for (int trial = 0; trial < 200; trial++) {
    size_t n = 3 + (size_t)(urand(&seed) * 40);
    double xy[2 * 64];
    double sx = 1 + 20 * urand(&seed), sy = 1 + 20 * urand(&seed);
    for (size_t k = 0; k < n; k++) xy[2 * k] = sx * urand(&seed), xy[2 * k + 1] = sy * urand(&seed);
    ih_carto_rect r;
    CHECK(ih_carto_min_rect(xy, n, &r, NULL) == IH_OK);
    double want = brute_area(xy, n);
    CHECK_MSG(fabs(r.length * r.width - want) <= 1e-9 * (1 + want), "trial %d (n %zu): area %.12g, brute %.12g",
              trial, n, r.length * r.width, want);
    /* every point inside the rectangle */
    double ex = cos(r.angle), ey = sin(r.angle);
    int inside = 1;
    for (size_t k = 0; k < n; k++) {
      double dx = xy[2 * k] - r.cx, dy = xy[2 * k + 1] - r.cy;
      double pa = dx * ex + dy * ey, pb = -dx * ey + dy * ex;
      if (fabs(pa) > r.length / 2 + 1e-9 || fabs(pb) > r.width / 2 + 1e-9) inside = 0;
    }
    CHECK_MSG(inside, "trial %d: a point outside the rectangle", trial);
  }
}

static void test_degenerate(void) {
  double line[] = {0, 0, 1, 1, 3, 3, 2, 2}, pt[] = {5, 5, 5, 5};
  ih_carto_rect r;
  CHECK(ih_carto_min_rect(line, 4, &r, NULL) == IH_OK);
  CHECK_NEAR(r.length, 3 * sqrt(2), 1e-12);
  CHECK(r.width == 0);
  CHECK_NEAR(r.angle, IH_PI / 4, 1e-12);
  CHECK_NEAR(r.cx, 1.5, 1e-12);
  CHECK(ih_carto_min_rect(pt, 2, &r, NULL) == IH_OK && r.length == 0 && r.cx == 5 && r.cy == 5);
  CHECK(ih_carto_min_rect(pt, 0, &r, NULL) == IH_ERR_ARG);
}

int main(void) {
  test_rectangles();
  test_ellipses();
  test_random();
  test_degenerate();
  return check_summary();
}
