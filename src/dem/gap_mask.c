/* src/dem/gap_mask.c: see gap_mask.h. */
#define _DEFAULT_SOURCE
#include "dem/gap_mask.h"

#include <math.h>
#include <stdlib.h>

void ih__chamfer(float *d, size_t nx, size_t ny) {
  const long W = (long)nx, H = (long)ny;
  const float s2 = (float)M_SQRT2;
  for (long y = 0; y < H; y++)
    for (long x = 0; x < W; x++) {
      float v = d[y * W + x];
      if (x > 0 && d[y * W + x - 1] + 1 < v) v = d[y * W + x - 1] + 1;
      if (y > 0) {
        if (d[(y - 1) * W + x] + 1 < v) v = d[(y - 1) * W + x] + 1;
        if (x > 0 && d[(y - 1) * W + x - 1] + s2 < v) v = d[(y - 1) * W + x - 1] + s2;
        if (x + 1 < W && d[(y - 1) * W + x + 1] + s2 < v) v = d[(y - 1) * W + x + 1] + s2;
      }
      d[y * W + x] = v;
    }
  for (long y = H - 1; y >= 0; y--)
    for (long x = W - 1; x >= 0; x--) {
      float v = d[y * W + x];
      if (x + 1 < W && d[y * W + x + 1] + 1 < v) v = d[y * W + x + 1] + 1;
      if (y + 1 < H) {
        if (d[(y + 1) * W + x] + 1 < v) v = d[(y + 1) * W + x] + 1;
        if (x + 1 < W && d[(y + 1) * W + x + 1] + s2 < v) v = d[(y + 1) * W + x + 1] + s2;
        if (x > 0 && d[(y + 1) * W + x - 1] + s2 < v) v = d[(y + 1) * W + x - 1] + s2;
      }
      d[y * W + x] = v;
    }
}

size_t ih__gap_mask(ih_raster *r, const ih_bin_point *pts, size_t n, double max_gap) {
  if (!(max_gap > 0)) return 0;
  const double res = r->dx;
  long pad = (long)ceil(max_gap / res) + 1;
  long W = (long)r->nx + 2 * pad, H = (long)r->ny + 2 * pad;
  float *d = malloc((size_t)W * (size_t)H * sizeof *d);
  if (!d) return (size_t)-1;
  const float far = 1e30f;
  for (long k = 0; k < W * H; k++) d[k] = far;
  /* grid origin: the north-west corner of the padded grid */
  double gx0 = r->x0 - pad * res, gy0 = r->y0 + pad * res;
  for (size_t k = 0; k < n; k++) {
    long c = (long)floor((pts[k].x - gx0) / res), w = (long)floor((gy0 - pts[k].y) / res);
    if (c >= 0 && c < W && w >= 0 && w < H) d[w * W + c] = 0;
  }
  ih__chamfer(d, (size_t)W, (size_t)H);
  /* a point anywhere in a cell is at most half a diagonal from its centre */
  float limit = (float)(max_gap / res + M_SQRT1_2);
  size_t masked = 0;
  for (size_t y = 0; y < r->ny; y++)
    for (size_t x = 0; x < r->nx; x++)
      if (d[(y + (size_t)pad) * (size_t)W + x + (size_t)pad] > limit) {
        r->z[y * r->nx + x] = NAN;
        masked++;
      }
  free(d);
  return masked;
}

typedef struct {
  double x, y;
} hull_pt;

static int cmp_pt(const void *a, const void *b) {
  const hull_pt *p = a, *q = b;
  if (p->x != q->x) return (p->x > q->x) - (p->x < q->x);
  return (p->y > q->y) - (p->y < q->y);
}

static double cross(hull_pt o, hull_pt a, hull_pt b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

size_t ih__hull_mask(ih_raster *r, const ih_bin_point *pts, size_t n) {
  if (n < 3) return 0;
  hull_pt *p = malloc(n * sizeof *p), *h = malloc(2 * n * sizeof *h);
  if (!p || !h) {
    free(p);
    free(h);
    return (size_t)-1;
  }
  for (size_t k = 0; k < n; k++) p[k] = (hull_pt){pts[k].x, pts[k].y};
  qsort(p, n, sizeof *p, cmp_pt);
  /* Andrew's monotone chain: counter-clockwise hull without collinear points */
  size_t m = 0;
  for (size_t k = 0; k < n; k++) {
    while (m >= 2 && cross(h[m - 2], h[m - 1], p[k]) <= 0) m--;
    h[m++] = p[k];
  }
  for (size_t k = n - 1, t = m + 1; k-- > 0;) {
    while (m >= t && cross(h[m - 2], h[m - 1], p[k]) <= 0) m--;
    h[m++] = p[k];
  }
  m--; /* the last point repeats the first */
  size_t masked = 0;
  for (size_t y = 0; y < r->ny; y++) {
    double cy = r->y0 - (y + 0.5) * r->dy;
    /* the hull's x interval on this row */
    double lo = INFINITY, hi = -INFINITY;
    for (size_t e = 0; e < m; e++) {
      hull_pt a = h[e], b = h[(e + 1) % m];
      if ((a.y <= cy && b.y >= cy) || (b.y <= cy && a.y >= cy)) {
        double x = a.y == b.y ? (cy == a.y ? a.x : NAN) : a.x + (cy - a.y) * (b.x - a.x) / (b.y - a.y);
        if (a.y == b.y && cy == a.y) {
          if (a.x < lo) lo = a.x;
          if (b.x < lo) lo = b.x;
          if (a.x > hi) hi = a.x;
          if (b.x > hi) hi = b.x;
        } else if (!isnan(x)) {
          if (x < lo) lo = x;
          if (x > hi) hi = x;
        }
      }
    }
    for (size_t x = 0; x < r->nx; x++) {
      double cx = r->x0 + (x + 0.5) * r->dx;
      float *v = &r->z[y * r->nx + x];
      if (!(cx >= lo && cx <= hi) && !isnan(*v)) {
        *v = NAN;
        masked++;
      }
    }
  }
  free(p);
  free(h);
  return masked;
}
