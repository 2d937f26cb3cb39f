/* src/carto/geom.c: the plane geometry of the cartography stage: ring area and
 * centroid (the shoelace formula and its first moments), point in ring (crossing
 * number), an interior point near the centroid, the convex hull (Andrew's monotone
 * chain, 1979) and the minimum-area enclosing rectangle by rotating calipers
 * (Toussaint, "Solving geometric problems with the rotating calipers", 1983: the
 * optimal rectangle has a side on a hull edge; three pointers, to the points of
 * extreme projection along the edge, across it and against it, move monotonically
 * round the hull, O(h) after the hull). Also the DEM side: bilinear sampling at pixel
 * centres and a scanline walk over the pixel centres inside a ring.
 *
 * Written here: these are a few dozen lines each, and the rings are already in
 * memory as arrays; converting every ring to GEOS geometries (whose minimum rotated
 * rectangle was, before GEOS 3.12, the minimum-WIDTH one) would cost more than the
 * work itself.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "carto/carto_internal.h"

double ih__ring_area2(const double *xy, size_t n) {
  double ox = xy[0], oy = xy[1], a = 0;
  for (size_t k = 1; k + 1 < n; k++) {
    double x1 = xy[2 * k] - ox, y1 = xy[2 * k + 1] - oy;
    double x2 = xy[2 * k + 2] - ox, y2 = xy[2 * k + 3] - oy;
    a += x1 * y2 - x2 * y1;
  }
  return a;
}

void ih__ring_centroid(const double *xy, size_t n, double *cx, double *cy) {
  double ox = xy[0], oy = xy[1], a = 0, sx = 0, sy = 0;
  for (size_t k = 1; k + 1 < n; k++) {
    double x1 = xy[2 * k] - ox, y1 = xy[2 * k + 1] - oy;
    double x2 = xy[2 * k + 2] - ox, y2 = xy[2 * k + 3] - oy;
    double c = x1 * y2 - x2 * y1;
    a += c;
    sx += (x1 + x2) * c;
    sy += (y1 + y2) * c;
  }
  if (a == 0) { /* degenerate: the vertex mean */
    for (size_t k = 0; k + 1 < n; k++) sx += xy[2 * k] - ox, sy += xy[2 * k + 1] - oy;
    *cx = ox + sx / (double)(n - 1);
    *cy = oy + sy / (double)(n - 1);
    return;
  }
  *cx = ox + sx / (3 * a);
  *cy = oy + sy / (3 * a);
}

int ih__ring_contains(const double *xy, size_t n, double x, double y) {
  int in = 0;
  for (size_t k = 0; k + 1 < n; k++) {
    double x1 = xy[2 * k], y1 = xy[2 * k + 1], x2 = xy[2 * k + 2], y2 = xy[2 * k + 3];
    if ((y1 > y) != (y2 > y)) {
      double xc = x1 + (y - y1) / (y2 - y1) * (x2 - x1);
      if (x < xc) in = !in;
    }
  }
  return in;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

void ih__ring_inside_point(const double *xy, size_t n, double cx, double cy, double *px,
                           double *py) {
  *px = cx;
  *py = cy;
  if (ih__ring_contains(xy, n, cx, cy)) return;
  /* the crossings of y = cy, sorted: spans [x0,x1], [x2,x3], ... are inside */
  double stack_buf[64], *xs = stack_buf;
  size_t nc = 0;
  for (size_t k = 0; k + 1 < n; k++) {
    double y1 = xy[2 * k + 1], y2 = xy[2 * k + 3];
    if ((y1 > cy) != (y2 > cy)) nc++;
  }
  if (nc > 64 && !(xs = malloc(nc * sizeof *xs))) xs = NULL;
  if (xs && nc >= 2) {
    size_t m = 0;
    for (size_t k = 0; k + 1 < n; k++) {
      double x1 = xy[2 * k], y1 = xy[2 * k + 1], x2 = xy[2 * k + 2], y2 = xy[2 * k + 3];
      if ((y1 > cy) != (y2 > cy)) xs[m++] = x1 + (cy - y1) / (y2 - y1) * (x2 - x1);
    }
    qsort(xs, m, sizeof *xs, cmp_double);
    double best = INFINITY;
    for (size_t q = 0; q + 1 < m; q += 2) {
      double mid = 0.5 * (xs[q] + xs[q + 1]);
      double d = cx < xs[q] ? xs[q] - cx : cx > xs[q + 1] ? cx - xs[q + 1] : 0;
      if (d < best && ih__ring_contains(xy, n, mid, cy)) best = d, *px = mid;
    }
    if (xs != stack_buf) free(xs);
    if (best < INFINITY) return;
  } else if (xs && xs != stack_buf) {
    free(xs);
  }
  /* fallback: just inside the first edge of positive length */
  double a2 = ih__ring_area2(xy, n), side = a2 > 0 ? 1 : -1;
  for (size_t k = 0; k + 1 < n; k++) {
    double dx = xy[2 * k + 2] - xy[2 * k], dy = xy[2 * k + 3] - xy[2 * k + 1];
    double l = hypot(dx, dy);
    if (l == 0) continue;
    double e = 1e-3 * l;
    *px = 0.5 * (xy[2 * k] + xy[2 * k + 2]) - side * dy / l * e;
    *py = 0.5 * (xy[2 * k + 1] + xy[2 * k + 3]) + side * dx / l * e;
    return;
  }
}

double ih__dem_sample(const ih_raster *dem, double x, double y) {
  double fi = (x - dem->x0) / dem->dx - 0.5, fj = (dem->y0 - y) / dem->dy - 0.5;
  if (!(fi >= 0 && fj >= 0 && fi <= (double)(dem->nx - 1) && fj <= (double)(dem->ny - 1)))
    return NAN;
  size_t i0 = (size_t)fi, j0 = (size_t)fj;
  if (i0 + 1 >= dem->nx) i0 = dem->nx >= 2 ? dem->nx - 2 : 0;
  if (j0 + 1 >= dem->ny) j0 = dem->ny >= 2 ? dem->ny - 2 : 0;
  double tx = fi - (double)i0, ty = fj - (double)j0;
  size_t i1 = i0 + 1 < dem->nx ? i0 + 1 : i0, j1 = j0 + 1 < dem->ny ? j0 + 1 : j0;
  double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
  size_t q[4] = {j0 * dem->nx + i0, j0 * dem->nx + i1, j1 * dem->nx + i0, j1 * dem->nx + i1};
  double z = 0;
  for (int k = 0; k < 4; k++) {
    if (w[k] == 0) continue;
    float v = dem->z[q[k]];
    if (ih_raster_missing(dem, v)) return NAN;
    z += w[k] * v;
  }
  return z;
}

typedef struct xing {
  size_t j;
  double x;
} xing;

static int cmp_xing(const void *a, const void *b) {
  const xing *p = a, *q = b;
  if (p->j != q->j) return p->j < q->j ? -1 : 1;
  return p->x < q->x ? -1 : p->x > q->x;
}

int ih__ring_pixels(const ih_raster *dem, const double *xy, size_t n, ih_pixel_fn fn, void *ctx) {
  size_t cap = 0, nx = 0;
  xing *xs = NULL;
  double ymax_grid = dem->y0 - 0.5 * dem->dy; /* centre of row 0 */
  for (size_t k = 0; k + 1 < n; k++) {
    double x1 = xy[2 * k], y1 = xy[2 * k + 1], x2 = xy[2 * k + 2], y2 = xy[2 * k + 3];
    if (y1 == y2) continue;
    double lo = fmin(y1, y2), hi = fmax(y1, y2);
    /* rows whose centre yc satisfies lo <= yc < hi (the half-open crossing rule) */
    double jf_lo = (ymax_grid - hi) / dem->dy, jf_hi = (ymax_grid - lo) / dem->dy;
    if (jf_hi < 0 || jf_lo > (double)(dem->ny - 1)) continue;
    long ja = (long)floor(jf_lo) - 1, jb = (long)ceil(jf_hi) + 1;
    if (ja < 0) ja = 0;
    if (jb > (long)dem->ny - 1) jb = (long)dem->ny - 1;
    for (long j = ja; j <= jb; j++) {
      double yc = dem->y0 - ((double)j + 0.5) * dem->dy;
      if (!(yc >= lo && yc < hi)) continue;
      if (nx == cap) {
        size_t c2 = cap ? 2 * cap : 64;
        xing *t = realloc(xs, c2 * sizeof *t);
        if (!t) {
          free(xs);
          return -1;
        }
        xs = t;
        cap = c2;
      }
      xs[nx++] = (xing){(size_t)j, x1 + (yc - y1) / (y2 - y1) * (x2 - x1)};
    }
  }
  if (nx > 1) qsort(xs, nx, sizeof *xs, cmp_xing);
  for (size_t q = 0; q + 1 < nx;) {
    if (xs[q + 1].j != xs[q].j) { /* cannot happen for a closed ring; be safe */
      q++;
      continue;
    }
    double xa = xs[q].x, xb = xs[q + 1].x;
    double fa = (xa - dem->x0) / dem->dx - 0.5, fb = (xb - dem->x0) / dem->dx - 0.5;
    if (fb >= 0 && fa <= (double)(dem->nx - 1)) {
      long ia = (long)ceil(fa) - 1, ib = (long)floor(fb) + 1;
      if (ia < 0) ia = 0;
      if (ib > (long)dem->nx - 1) ib = (long)dem->nx - 1;
      for (long i = ia; i <= ib; i++) {
        double xc = dem->x0 + ((double)i + 0.5) * dem->dx;
        if (xc >= xa && xc < xb) fn(ctx, (size_t)i, xs[q].j);
      }
    }
    q += 2;
  }
  free(xs);
  return 0;
}

/* ---- convex hull and minimum-area rectangle ---- */

typedef struct p2 {
  double x, y;
} p2;

static int cmp_p2(const void *a, const void *b) {
  const p2 *p = a, *q = b;
  if (p->x != q->x) return p->x < q->x ? -1 : 1;
  return p->y < q->y ? -1 : p->y > q->y;
}

static double cross3(p2 o, p2 a, p2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

/* Anticlockwise hull of pts (sorted in place) into h (room for n + 1); returns its size. */
static size_t hull(p2 *pts, size_t n, p2 *h) {
  qsort(pts, n, sizeof *pts, cmp_p2);
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    while (k >= 2 && cross3(h[k - 2], h[k - 1], pts[i]) <= 0) k--;
    h[k++] = pts[i];
  }
  for (size_t i = n - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross3(h[k - 2], h[k - 1], pts[i]) <= 0) k--;
    h[k++] = pts[i];
  }
  return k > 1 ? k - 1 : k;
}

ih_status ih_carto_min_rect(const double *xy, size_t n, ih_carto_rect *r, ih_error *err) {
  if (!r || (n && !xy)) return ih_fail(err, IH_ERR_ARG, "minimum rectangle: NULL argument");
  memset(r, 0, sizeof *r);
  if (n == 0) return ih_fail(err, IH_ERR_ARG, "minimum rectangle: no points");
  double ox = xy[0], oy = xy[1];
  p2 *pts = malloc(n * sizeof *pts), *h = malloc((n + 1) * sizeof *h);
  if (!pts || !h) {
    free(pts);
    free(h);
    return ih_fail(err, IH_ERR_NOMEM, "minimum rectangle: out of memory (%zu points)", n);
  }
  for (size_t i = 0; i < n; i++) {
    pts[i] = (p2){xy[2 * i] - ox, xy[2 * i + 1] - oy};
    if (!isfinite(pts[i].x) || !isfinite(pts[i].y)) {
      free(pts);
      free(h);
      return ih_fail(err, IH_ERR_ARG, "minimum rectangle: point %zu is not finite", i);
    }
  }
  size_t m = hull(pts, n, h);
  if (m == 1 || (m == 2 && h[0].x == h[1].x && h[0].y == h[1].y)) {
    r->cx = ox + h[0].x;
    r->cy = oy + h[0].y;
  } else if (m == 2) {
    r->cx = ox + 0.5 * (h[0].x + h[1].x);
    r->cy = oy + 0.5 * (h[0].y + h[1].y);
    r->length = hypot(h[1].x - h[0].x, h[1].y - h[0].y);
    double a = atan2(h[1].y - h[0].y, h[1].x - h[0].x);
    if (a < 0) a += IH_PI;
    if (a >= IH_PI) a -= IH_PI;
    r->angle = a;
  } else {
    h[m] = h[0];
    double best = INFINITY;
    size_t kr = 1, kn = 1, kl = 1;
#define DOT(p, v) ((p).x * (v).x + (p).y * (v).y)
    for (size_t i = 0; i < m; i++) {
      double ex = h[i + 1].x - h[i].x, ey = h[i + 1].y - h[i].y, el = hypot(ex, ey);
      p2 e = {ex / el, ey / el}, nv = {-e.y, e.x}; /* nv points into the hull */
      if (i == 0) kr = 1;
      while (DOT(h[(kr + 1) % m], e) > DOT(h[kr % m], e)) kr++;
      if (i == 0) kn = kr;
      while (DOT(h[(kn + 1) % m], nv) > DOT(h[kn % m], nv)) kn++;
      if (i == 0) kl = kn;
      while (DOT(h[(kl + 1) % m], e) < DOT(h[kl % m], e)) kl++;
      double emax = DOT(h[kr % m], e), emin = DOT(h[kl % m], e);
      double n0 = DOT(h[i], nv), nmax = DOT(h[kn % m], nv);
      double L = emax - emin, W = nmax - n0, area = L * W;
      if (area < best) {
        best = area;
        double me = 0.5 * (emax + emin), mn = 0.5 * (nmax + n0);
        r->cx = ox + e.x * me + nv.x * mn;
        r->cy = oy + e.y * me + nv.y * mn;
        double a;
        if (L >= W) {
          r->length = L, r->width = W;
          a = atan2(e.y, e.x);
        } else {
          r->length = W, r->width = L;
          a = atan2(nv.y, nv.x);
        }
        while (a < 0) a += IH_PI;
        while (a >= IH_PI) a -= IH_PI;
        r->angle = a;
      }
    }
#undef DOT
  }
  free(pts);
  free(h);
  return IH_OK;
}
