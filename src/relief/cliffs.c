/* src/relief/cliffs.c: cliff lines from the DEM (ISOM 2017-2 201 / 202), the rule of
 * include/isohyp/relief.h: the excess drop over a short baseline along the downhill
 * direction, non-maximum suppression of the gradient (Canny, "A computational approach to
 * edge detection", IEEE PAMI 8(6), 1986) for one-cell-wide lines, chaining through the 8
 * neighbours, joining of chain ends, Douglas-Peucker simplification, and orientation with
 * the downhill side on the right. Written here: no library does cliff detection on a DEM,
 * and the steps are short raster and polyline passes on the mosaic already in memory.
 * In a work unit (ih_relief_cliffs_core) each smoothed line is cut at the unit's core with
 * the contours' exact cut (src/cluster/core_cut.c) before Douglas-Peucker, so that the two
 * units on either side of a core edge end their pieces of one cliff at the same point; its
 * class, height and downhill side are still the whole line's as the unit sees it. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "isohyp/cluster.h"
#include "isohyp/contour.h"
#include "relief/relief_internal.h"

/* ---- the raster: bilinear samples at pixel-centre coordinates (column, row) ---- */

static float at(const ih_raster *r, long i, long j) {
  if (i < 0 || j < 0 || i >= (long)r->nx || j >= (long)r->ny) return NAN;
  float v = r->z[(size_t)j * r->nx + (size_t)i];
  return ih_raster_missing(r, v) ? NAN : v;
}

/* (c, r) in cells, c = 0 at the centre of column 0 */
static double sample(const ih_raster *r, double c, double rw) {
  double fc = floor(c), fr = floor(rw);
  long i = (long)fc, j = (long)fr;
  double a = c - fc, b = rw - fr;
  double z00 = at(r, i, j), z10 = at(r, i + 1, j), z01 = at(r, i, j + 1), z11 = at(r, i + 1, j + 1);
  return (1 - b) * ((1 - a) * z00 + a * z10) + b * ((1 - a) * z01 + a * z11);
}

/* Gradient in height per ground unit, x east, y north (rows run south). */
static int gradient(const ih_raster *r, long i, long j, double *gx, double *gy) {
  double e = at(r, i + 1, j), w = at(r, i - 1, j), n = at(r, i, j - 1), s = at(r, i, j + 1);
  if (isnan(e) || isnan(w) || isnan(n) || isnan(s)) return 0;
  *gx = (e - w) / (2 * r->dx);
  *gy = (n - s) / (2 * r->dy);
  return 1;
}

static double grad_mag_at(const ih_raster *r, double c, double rw) {
  long i = lround(c), j = lround(rw);
  double gx, gy;
  return gradient(r, i, j, &gx, &gy) ? hypot(gx, gy) : 0;
}

/* ---- chains ---- */

typedef struct chain {
  size_t n, cap;
  long *cell; /* j * nx + i */
  int dead;
} chain;

static int chain_push(chain *c, long v) {
  if (c->n == c->cap) {
    size_t cap = c->cap ? 2 * c->cap : 32;
    long *nc = realloc(c->cell, cap * sizeof *nc);
    if (!nc) return -1;
    c->cell = nc;
    c->cap = cap;
  }
  c->cell[c->n++] = v;
  return 0;
}

static void chain_reverse(chain *c) {
  for (size_t a = 0, b = c->n ? c->n - 1 : 0; a < b; a++, b--) {
    long t = c->cell[a];
    c->cell[a] = c->cell[b];
    c->cell[b] = t;
  }
}

static const int DI[8] = {1, 1, 0, -1, -1, -1, 0, 1}, DJ[8] = {0, -1, -1, -1, 0, 1, 1, 1};

/* Walk from the chain's last cell through unvisited marked neighbours, 4-neighbours first
 * (a staircase of 8-connected cells is followed cell by cell). */
static int walk(const uint8_t *mark, uint8_t *seen, size_t nx, size_t ny, chain *c) {
  for (;;) {
    long cur = c->cell[c->n - 1];
    long i = cur % (long)nx, j = cur / (long)nx, next = -1;
    for (int pass = 0; pass < 2 && next < 0; pass++)
      for (int k = pass; k < 8; k += 2) {
        long a = i + DI[k], b = j + DJ[k];
        if (a < 0 || b < 0 || a >= (long)nx || b >= (long)ny) continue;
        long q = b * (long)nx + a;
        if (mark[q] && !seen[q]) {
          next = q;
          break;
        }
      }
    if (next < 0) return 0;
    seen[next] = 1;
    if (chain_push(c, next)) return -1;
  }
}

static int neighbours(const uint8_t *mark, size_t nx, size_t ny, long q) {
  long i = q % (long)nx, j = q / (long)nx;
  int n = 0;
  for (int k = 0; k < 8; k++) {
    long a = i + DI[k], b = j + DJ[k];
    if (a >= 0 && b >= 0 && a < (long)nx && b < (long)ny && mark[b * (long)nx + a]) n++;
  }
  return n;
}

/* Douglas-Peucker on xy (n points) into keep[] flags. */
static void dp(const double *xy, size_t a, size_t b, double tol, uint8_t *keep) {
  if (b <= a + 1) return;
  double ax = xy[2 * a], ay = xy[2 * a + 1], bx = xy[2 * b], by = xy[2 * b + 1];
  double L = hypot(bx - ax, by - ay), best = -1;
  size_t at_k = a;
  for (size_t k = a + 1; k < b; k++) {
    double px = xy[2 * k], py = xy[2 * k + 1];
    double d = L > 0 ? fabs((bx - ax) * (ay - py) - (ax - px) * (by - ay)) / L : hypot(px - ax, py - ay);
    if (d > best) best = d, at_k = k;
  }
  if (best > tol) {
    keep[at_k] = 1;
    dp(xy, a, at_k, tol, keep);
    dp(xy, at_k, b, tol, keep);
  }
}

/* Douglas-Peucker of the n vertices pts (ends kept) into xy (room for n), reversed when
 * rev, pushed as one cliff line; keep: room for n flags. */
static ih_status simplify_push(ih_relief_set *out, const char *code, const double *pts, size_t n, double tol,
                               int rev, double height, uint8_t *keep, double *xy, ih_error *err) {
  memset(keep, 0, n);
  keep[0] = keep[n - 1] = 1;
  dp(pts, 0, n - 1, tol, keep);
  size_t m = 0;
  for (size_t v = 0; v < n; v++)
    if (keep[v]) xy[2 * m] = pts[2 * v], xy[2 * m + 1] = pts[2 * v + 1], m++;
  if (rev)
    for (size_t a = 0, b = m - 1; a < b; a++, b--)
      for (int d = 0; d < 2; d++) {
        double t = xy[2 * a + d];
        xy[2 * a + d] = xy[2 * b + d];
        xy[2 * b + d] = t;
      }
  return ih__relief_push(out, code, xy, m, height, err);
}

static ih_status cliffs(const ih_raster *dem, const ih_relief_options *o, const double *core,
                        ih_relief_set *out, ih_error *err);

ih_status ih_relief_cliffs(const ih_raster *dem, const ih_relief_options *o, ih_relief_set *out,
                           ih_error *err) {
  return cliffs(dem, o, NULL, out, err);
}

ih_status ih_relief_cliffs_core(const ih_raster *dem, const ih_relief_options *o, const double core[4],
                                ih_relief_set *out, ih_error *err) {
  return cliffs(dem, o, core, out, err);
}

static ih_status cliffs(const ih_raster *dem, const ih_relief_options *o, const double *core,
                        ih_relief_set *out, ih_error *err) {
  if (!(o->cliff_small > 0) || !(o->cliff_large > 0) || !(o->cliff_reach > 0) ||
      !(o->cliff_min_length >= 0))
    return ih_fail(err, IH_ERR_ARG,
                   "cliffs: thresholds %g m and %g m, reach %g m, minimum length %g m: want heights "
                   "and reach > 0, length >= 0",
                   o->cliff_small, o->cliff_large, o->cliff_reach, o->cliff_min_length);
  const size_t nx = dem->nx, ny = dem->ny, N = nx * ny;
  if (nx < 3 || ny < 3) return IH_OK;
  float *excess = malloc(N * sizeof *excess);
  uint8_t *mark = calloc(N, 1), *seen = calloc(N, 1);
  if (!excess || !mark || !seen) {
    free(excess), free(mark), free(seen);
    return ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory for %zu x %zu cells", nx, ny);
  }
  const double h = 0.5 * (dem->dx + dem->dy), r = o->cliff_reach;
  /* a face at least 45 degrees steep, or as steep as the DEM's central differences over
   * two cells show a vertical step of cliff_small at 80 % */
  const double g_min = fmin(1.0, 0.8 * o->cliff_small / (2 * h));
  /* 1. excess drop and non-maximum suppression */
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      size_t q = j * nx + i;
      excess[q] = NAN;
      double gx, gy;
      if (!gradient(dem, (long)i, (long)j, &gx, &gy)) continue;
      double g = hypot(gx, gy);
      if (!(g >= g_min)) continue;
      /* downhill unit vector in ground (x east, y north) and in cells (c right, row down) */
      double nxg = -gx / g, nyg = -gy / g;
      double dc = nxg / dem->dx, dr = -nyg / dem->dy;
      double up1 = sample(dem, i - r * dc, j - r * dr), dn1 = sample(dem, i + r * dc, j + r * dr);
      double up3 = sample(dem, i - 3 * r * dc, j - 3 * r * dr), dn3 = sample(dem, i + 3 * r * dc, j + 3 * r * dr);
      if (isnan(up1) || isnan(dn1) || isnan(up3) || isnan(dn3)) continue;
      double drop = up1 - dn1, around = (up3 - dn3) - drop;
      double ex = drop - 0.5 * around;
      excess[q] = (float)ex;
      if (ex < o->cliff_small) continue;
      /* the steepest cell across the face (one step of a cell either way) */
      double ga = grad_mag_at(dem, i + dc * h, j + dr * h), gb = grad_mag_at(dem, i - dc * h, j - dr * h);
      if (g >= ga && g > gb) mark[q] = 1;
    }
  /* 2. chains: from the ends first, then what is left (loops) */
  chain *chains = NULL;
  size_t nch = 0, capch = 0;
  ih_status st = IH_OK;
  for (int pass = 0; pass < 2 && !st; pass++)
    for (size_t q = 0; q < N && !st; q++) {
      if (!mark[q] || seen[q]) continue;
      if (pass == 0 && neighbours(mark, nx, ny, (long)q) != 1) continue;
      if (nch == capch) {
        size_t cap = capch ? 2 * capch : 64;
        chain *nc = realloc(chains, cap * sizeof *nc);
        if (!nc) {
          st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
          break;
        }
        chains = nc;
        capch = cap;
      }
      chain *c = &chains[nch++];
      memset(c, 0, sizeof *c);
      seen[q] = 1;
      if (chain_push(c, (long)q) || walk(mark, seen, nx, ny, c)) {
        st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
        break;
      }
      if (pass == 1) { /* started inside: walk the other way too */
        chain_reverse(c);
        if (walk(mark, seen, nx, ny, c)) st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
      }
    }
  /* 3. join chain ends less than 2.5 cells apart whose downhill directions agree (a cell
   * missed along a cliff): each chain grows at its end, then at its start, through an
   * index of the chains' end cells (endp: 2 chain + end + 1, 0 for none) */
  long *endp = st ? NULL : calloc(N, sizeof *endp);
  if (!st && !endp) st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
  for (size_t k = 0; k < nch && !st; k++) {
    endp[chains[k].cell[0]] = (long)(2 * k) + 1;
    if (chains[k].n > 1) endp[chains[k].cell[chains[k].n - 1]] = (long)(2 * k + 1) + 1;
  }
  for (size_t a = 0; a < nch && !st; a++) {
    chain *A = &chains[a];
    if (A->dead) continue;
    for (int side = 0; side < 2 && !st; side++) {
      for (;;) {
        long e = A->cell[A->n - 1], ei = e % (long)nx, ej = e / (long)nx;
        double gx0, gy0;
        if (!gradient(dem, ei, ej, &gx0, &gy0)) break;
        long hit = -1;
        for (long dj = -2; dj <= 2 && hit < 0; dj++)
          for (long di = -2; di <= 2 && hit < 0; di++) {
            long i2 = ei + di, j2 = ej + dj;
            if ((di == 0 && dj == 0) || i2 < 0 || j2 < 0 || i2 >= (long)nx || j2 >= (long)ny) continue;
            if ((double)(di * di + dj * dj) > 6.25) continue;
            long v = endp[j2 * (long)nx + i2];
            if (!v || (size_t)((v - 1) / 2) == a || chains[(v - 1) / 2].dead) continue;
            double gx1, gy1;
            if (!gradient(dem, i2, j2, &gx1, &gy1) || gx0 * gx1 + gy0 * gy1 <= 0) continue;
            hit = v - 1;
          }
        if (hit < 0) break;
        chain *B = &chains[hit / 2];
        endp[e] = 0;
        endp[B->cell[0]] = 0;
        endp[B->cell[B->n - 1]] = 0;
        if (hit & 1) chain_reverse(B);
        for (size_t k = 0; k < B->n && !st; k++)
          if (chain_push(A, B->cell[k])) st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
        B->dead = 1;
        if (st) break;
        endp[A->cell[0]] = (long)(2 * a) + 1;
        endp[A->cell[A->n - 1]] = (long)(2 * a + 1) + 1;
      }
      /* now grow the other end: reverse, and swap the ends in the index */
      chain_reverse(A);
      endp[A->cell[0]] = (long)(2 * a) + 1;
      if (A->n > 1) endp[A->cell[A->n - 1]] = (long)(2 * a + 1) + 1;
    }
  }
  free(endp);
  /* 4. lines: centres, simplified, oriented, classed, long enough */
  double *xy = NULL, *sx = NULL;
  float *ex = NULL;
  uint8_t *keep = NULL;
  size_t cap = 0;
  for (size_t k = 0; k < nch && !st; k++) {
    chain *c = &chains[k];
    if (c->dead || c->n < 2) continue;
    if (c->n > cap) {
      cap = c->n;
      double *a = realloc(xy, 2 * cap * sizeof *a), *b = realloc(sx, 2 * cap * sizeof *b);
      if (a) xy = a;
      if (b) sx = b;
      float *e = realloc(ex, cap * sizeof *e);
      if (e) ex = e;
      uint8_t *kp = realloc(keep, cap);
      if (kp) keep = kp;
      if (!a || !b || !e || !kp) {
        st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
        break;
      }
    }
    double side = 0, len = 0;
    for (size_t v = 0; v < c->n; v++) {
      long i = c->cell[v] % (long)nx, j = c->cell[v] / (long)nx;
      xy[2 * v] = dem->x0 + (i + 0.5) * dem->dx;
      xy[2 * v + 1] = dem->y0 - (j + 0.5) * dem->dy;
      ex[v] = excess[c->cell[v]];
    }
    for (size_t v = 0; v + 1 < c->n; v++) {
      double dx = xy[2 * v + 2] - xy[2 * v], dy = xy[2 * v + 3] - xy[2 * v + 1];
      len += hypot(dx, dy);
      long i = c->cell[v] % (long)nx, j = c->cell[v] / (long)nx;
      double gx, gy;
      if (gradient(dem, i, j, &gx, &gy)) side += -gx * dy + gy * dx; /* downhill . right normal */
    }
    if (len < o->cliff_min_length) continue;
    /* a line curled around a small bump (its vertices span less than 0.45 of its length:
     * more than about three quarters of a circle) is a knoll's or boulder's flank */
    double span = 0;
    for (size_t a = 0; a < c->n; a += 1 + c->n / 64)
      for (size_t b = a + 1; b < c->n; b++)
        span = fmax(span, hypot(xy[2 * a] - xy[2 * b], xy[2 * a + 1] - xy[2 * b + 1]));
    if (span < 0.45 * len) continue;
    /* the median excess (insertion sort: chains are short) */
    for (size_t a = 1; a < c->n; a++) {
      float t = ex[a];
      size_t b = a;
      while (b > 0 && ex[b - 1] > t) ex[b] = ex[b - 1], b--;
      ex[b] = t;
    }
    double med = ex[c->n / 2];
    /* a light smoothing of the cell staircase (ends kept), then Douglas-Peucker */
    sx[0] = xy[0], sx[1] = xy[1];
    sx[2 * c->n - 2] = xy[2 * c->n - 2], sx[2 * c->n - 1] = xy[2 * c->n - 1];
    for (size_t v = 1; v + 1 < c->n; v++)
      for (int d = 0; d < 2; d++)
        sx[2 * v + d] = 0.25 * xy[2 * v - 2 + d] + 0.5 * xy[2 * v + d] + 0.25 * xy[2 * v + 2 + d];
    const char *code = med >= o->cliff_large ? "201" : "202";
    if (!core) {
      st = simplify_push(out, code, sx, c->n, 0.5 * h, side < 0, med, keep, xy, err);
      continue;
    }
    /* a work unit: cut at the core first (the contours' exact cut), then each piece
     * simplified with its ends kept, so that the neighbour's piece ends at the same point */
    ih_contour_set cut = {0};
    double *pool = malloc(2 * c->n * sizeof *pool);
    ih_polyline *one = malloc(sizeof *one);
    if (!pool || !one) {
      free(pool), free(one);
      st = ih_fail(err, IH_ERR_NOMEM, "cliffs: out of memory");
      break;
    }
    memcpy(pool, sx, 2 * c->n * sizeof *pool);
    *one = (ih_polyline){0, 0, c->n, pool};
    cut.count = 1, cut.lines = one, cut.pool_ = pool;
    st = ih_contours_cut_box(&cut, core, 0, err);
    for (size_t k2 = 0; k2 < cut.count && !st; k2++)
      st = simplify_push(out, code, cut.lines[k2].xy, cut.lines[k2].n, 0.5 * h, side < 0, med, keep, xy, err);
    ih_contour_set_free(&cut);
  }
  for (size_t k = 0; k < nch; k++) free(chains[k].cell);
  free(chains);
  free(xy), free(sx), free(ex), free(keep);
  free(excess), free(mark), free(seen);
  return st;
}
