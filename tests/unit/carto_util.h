/* tests/unit/carto_util.h: what the cartography tests share, written independently of
 * src/carto/: evaluating a Mapper-style vertex list (IH_CARTO_CURVE_START: two control
 * points then the end) by the Bernstein form, sampling it densely, the distance from a
 * point to the sampled spline, a crossing-number point-in-ring test and the tangent
 * directions on both sides of every anchor. Header-only (static functions). */
#ifndef IH_TESTS_CARTO_UTIL_H
#define IH_TESTS_CARTO_UTIL_H

#include <math.h>
#include <stdlib.h>

#include "base/ih_base.h"
#include "isohyp/carto.h"
#include "unit/contour_util.h"


/* The spline as a dense polyline: `per` samples per curve, straight segments as is.
 * Returns a malloc'd array of 2 * *ns doubles. */
static inline double *spline_samples(const ih_carto_vertex *v, size_t n, int per, size_t *ns) {
  size_t cap = 2 * (n * (size_t)per + 2), m = 0;
  double *s = malloc(cap * sizeof *s);
  if (!s) exit(1);
  s[m++] = v[0].x;
  s[m++] = v[0].y;
  for (size_t k = 0; k + 1 < n;) {
    if ((v[k].flags & IH_CARTO_CURVE_START) && k + 3 < n) {
      for (int q = 1; q <= per; q++) {
        double t = (double)q / per, u = 1 - t;
        double b0 = u * u * u, b1 = 3 * u * u * t, b2 = 3 * u * t * t, b3 = t * t * t;
        s[m++] = b0 * v[k].x + b1 * v[k + 1].x + b2 * v[k + 2].x + b3 * v[k + 3].x;
        s[m++] = b0 * v[k].y + b1 * v[k + 1].y + b2 * v[k + 2].y + b3 * v[k + 3].y;
      }
      k += 3;
    } else {
      s[m++] = v[k + 1].x;
      s[m++] = v[k + 1].y;
      k += 1;
    }
  }
  *ns = m / 2;
  return s;
}

/* Distance from (x, y) to the polyline s (ns points). */
static inline double poly_dist(const double *s, size_t ns, double x, double y) {
  double best = INFINITY;
  for (size_t k = 0; k + 1 < ns; k++) {
    double d = seg_dist(x, y, s[2 * k], s[2 * k + 1], s[2 * k + 2], s[2 * k + 3]);
    if (d < best) best = d;
  }
  if (ns == 1) best = hypot(x - s[0], y - s[1]);
  return best;
}

/* The largest distance from a vertex or segment midpoint of xy to the spline. */
static inline double fit_error(const double *xy, size_t n, const ih_carto_vertex *v, size_t nv) {
  size_t ns;
  double *s = spline_samples(v, nv, 200, &ns), e = 0;
  for (size_t k = 0; k < n; k++) {
    e = fmax(e, poly_dist(s, ns, xy[2 * k], xy[2 * k + 1]));
    if (k + 1 < n)
      e = fmax(e, poly_dist(s, ns, 0.5 * (xy[2 * k] + xy[2 * k + 2]), 0.5 * (xy[2 * k + 1] + xy[2 * k + 3])));
  }
  free(s);
  return e;
}

static inline int ring_contains(const double *xy, size_t n, double x, double y) {
  int in = 0;
  for (size_t k = 0; k + 1 < n; k++) {
    double x1 = xy[2 * k], y1 = xy[2 * k + 1], x2 = xy[2 * k + 2], y2 = xy[2 * k + 3];
    if ((y1 > y) != (y2 > y) && x < x1 + (y - y1) / (y2 - y1) * (x2 - x1)) in = !in;
  }
  return in;
}

/* The number of anchors (vertices that are not control points). */
static inline size_t spline_anchors(const ih_carto_vertex *v, size_t n) {
  size_t a = 1;
  for (size_t k = 0; k + 1 < n;) {
    k += ((v[k].flags & IH_CARTO_CURVE_START) && k + 3 < n) ? 3 : 1;
    a++;
  }
  return a;
}

/* The largest angle (radians) between the incoming and outgoing tangents at the
 * interior anchors (and at the closing point when closed). */
static inline double max_kink(const ih_carto_vertex *v, size_t n, int closed) {
  double kmax = 0, ix = 0, iy = 0, fx = 0, fy = 0;
  int have = 0;
  for (size_t k = 0; k + 1 < n;) {
    double ox, oy, ex, ey;
    size_t next;
    if ((v[k].flags & IH_CARTO_CURVE_START) && k + 3 < n) {
      ox = v[k + 1].x - v[k].x, oy = v[k + 1].y - v[k].y;
      ex = v[k + 3].x - v[k + 2].x, ey = v[k + 3].y - v[k + 2].y;
      next = k + 3;
    } else {
      ox = ex = v[k + 1].x - v[k].x, oy = ey = v[k + 1].y - v[k].y;
      next = k + 1;
    }
    if (have) kmax = fmax(kmax, atan2(fabs(ix * oy - iy * ox), ix * ox + iy * oy));
    else fx = ox, fy = oy;
    have = 1;
    ix = ex, iy = ey;
    k = next;
  }
  if (closed && have) kmax = fmax(kmax, atan2(fabs(ix * fy - iy * fx), ix * fx + iy * fy));
  return kmax;
}

#endif
