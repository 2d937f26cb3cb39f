/* src/score/scorer_lines.c: the contour set C(A) of the scorer (scorer.c), kept as raw
 * marching-squares lines next to their simplified versions, and its update after a change
 * of A in a window without re-contouring the whole tile.
 *
 * Local re-extraction. Let B be the closed box of the cells that have a changed sample as
 * a corner. A raw line that passes through a cell of B has a vertex on that cell's
 * boundary, so inside B; lines with no vertex in B are unchanged (marching squares is
 * local). A new line through B coincides, outside B, with parts of old lines through B
 * (outside B the edges and samples are the old ones), so all new lines through B lie in
 * the box R of B and the vertices of the old lines through B, widened by one sample. The
 * new lines are those of the contours of A restricted to R (A with every sample outside R
 * missing: the same grid, so the same vertex coordinates to the bit) that have a vertex in
 * B; if one of them ends on R's edge where that is not the tile's, it was cut by R and the
 * update gives up (the caller re-contours everything).
 *
 * Local simplification (RDP: ih__contours_rdp; the lines that ih_contours_simplify would
 * then drop, those under epsilon, stay in raw/simp and are left out of the view only).
 * ih_contours_simplify decides each shortcut of a line against the
 * current drawing of all lines, so in general a line's result depends on the others and
 * on their order. But a shortcut replaces a part of the line by a chord within epsilon of
 * it, and the checks (crossing, touching, enclosing a vertex) only involve other lines
 * within epsilon of the chord: a line farther than 2 epsilon from every other line is
 * simplified exactly as it would be alone, whatever the others do. So when every removed
 * and every new line is farther than 2 epsilon (+1e-9 of the tile size) from all other
 * lines (raw geometry, segment to segment, through a bucket grid of pixels), the new
 * lines are simplified one by one and the others keep their simplified geometry: the set
 * is then exactly what the whole-tile simplification gives. Otherwise the update gives
 * up. On the shared DTM at 2.5 m that happens only where lines come within 0.2 m, i.e.
 * on slopes above 12 (cliffs). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contour/contour_internal.h"
#include "score/scorer_lines.h"

void ih__sc_lines_free(sc_lines *L) {
  for (size_t i = 0; i < L->n; i++) free(L->raw[i].xy), free(L->simp[i].xy);
  free(L->raw), free(L->simp), free(L->view.lines);
  memset(L, 0, sizeof *L);
}

static int copy_line(sc_line *d, const ih_polyline *p) {
  d->level = p->level;
  d->closed = p->closed;
  d->n = p->n;
  d->xy = malloc((p->n ? p->n : 1) * 2 * sizeof *d->xy);
  if (!d->xy) return -1;
  if (p->n) memcpy(d->xy, p->xy, p->n * 2 * sizeof *d->xy); /* p->xy may be NULL */
  return 0;
}

static int reserve(sc_lines *L, size_t n) {
  if (n <= L->cap) return 0;
  size_t c = L->cap ? L->cap : 64;
  while (c < n) c *= 2;
  sc_line *a = realloc(L->raw, c * sizeof *a);
  if (!a) return -1;
  L->raw = a;
  sc_line *b = realloc(L->simp, c * sizeof *b);
  if (!b) return -1;
  L->simp = b;
  L->cap = c;
  return 0;
}

static int cmp_line_idx(const void *a, const void *b, const sc_lines *L) {
  size_t i = *(const size_t *)a, j = *(const size_t *)b;
  const sc_line *x = &L->raw[i], *y = &L->raw[j];
  if (x->level != y->level) return x->level < y->level ? -1 : 1;
  if (x->xy[0] != y->xy[0]) return x->xy[0] < y->xy[0] ? -1 : 1;
  if (x->xy[1] != y->xy[1]) return x->xy[1] < y->xy[1] ? -1 : 1;
  return (i > j) - (i < j);
}

/* Sort the lines by level (then first vertex) and rebuild the view of the simplified ones. */
static int rebuild_view(sc_lines *L, double interval, double base) {
  size_t n = L->n;
  size_t *idx = malloc((n ? n : 1) * sizeof *idx);
  sc_line *r = malloc((n ? n : 1) * sizeof *r), *s = malloc((n ? n : 1) * sizeof *s);
  ih_polyline *v = malloc((n ? n : 1) * sizeof *v);
  if (!idx || !r || !s || !v) {
    free(idx), free(r), free(s), free(v);
    return -1;
  }
  for (size_t i = 0; i < n; i++) idx[i] = i;
  /* insertion sort: the order is nearly kept between updates */
  for (size_t i = 1; i < n; i++) {
    size_t t = idx[i], j = i;
    while (j > 0 && cmp_line_idx(&idx[j - 1], &t, L) > 0) idx[j] = idx[j - 1], j--;
    idx[j] = t;
  }
  for (size_t i = 0; i < n; i++) r[i] = L->raw[idx[i]], s[i] = L->simp[idx[i]];
  if (n) { /* with no line L->raw and L->simp are NULL */
    memcpy(L->raw, r, n * sizeof *r);
    memcpy(L->simp, s, n * sizeof *s);
  }
  size_t nv = 0;
  for (size_t i = 0; i < n; i++) {
    v[nv] = (ih_polyline){L->simp[i].level, L->simp[i].closed, L->simp[i].n, L->simp[i].xy};
    if (!ih__polyline_below_tolerance(&v[nv], L->epsilon)) nv++;
  }
  free(L->view.lines);
  L->view = (ih_contour_set){nv, v, interval, base, NULL};
  free(idx), free(r), free(s);
  return 0;
}

int ih__sc_lines_copy(sc_lines *dst, const sc_lines *src) {
  memset(dst, 0, sizeof *dst);
  dst->epsilon = src->epsilon;
  if (reserve(dst, src->n ? src->n : 1)) goto fail;
  for (size_t i = 0; i < src->n; i++) {
    const sc_line *r = &src->raw[i], *m = &src->simp[i];
    ih_polyline pr = {r->level, r->closed, r->n, r->xy}, pm = {m->level, m->closed, m->n, m->xy};
    if (copy_line(&dst->raw[i], &pr)) goto fail;
    if (copy_line(&dst->simp[i], &pm)) {
      free(dst->raw[i].xy);
      goto fail;
    }
    dst->n = i + 1;
  }
  if (rebuild_view(dst, src->view.interval, src->view.base)) goto fail;
  return 0;
fail:
  ih__sc_lines_free(dst);
  return -1;
}

static ih_contour_options contour_opts(const ih_score_options *o) {
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = o->interval;
  co.base = o->base;
  co.saddle = o->saddle;
  return co;
}

ih_status ih__sc_lines_full(sc_lines *L, const ih_raster *T, const float *A, const ih_score_options *o,
                            ih_error *err) {
  ih__sc_lines_free(L);
  ih_raster R = *T;
  R.z = (float *)A; /* read only */
  ih_contour_options co = contour_opts(o);
  ih_contour_set C;
  ih_status st = ih_contours_extract(&R, &co, &C, err);
  if (st) return st;
  if (reserve(L, C.count)) goto nomem;
  for (size_t i = 0; i < C.count; i++) {
    if (copy_line(&L->raw[i], &C.lines[i])) goto nomem;
    L->simp[i].xy = NULL;
    L->n = i + 1;
  }
  L->epsilon = o->simplify;
  if (o->simplify > 0 && (st = ih__contours_rdp(&C, o->simplify, NULL, err))) {
    ih_contour_set_free(&C);
    for (size_t i = 0; i < L->n; i++) free(L->raw[i].xy);
    L->n = 0;
    return st;
  }
  for (size_t i = 0; i < C.count; i++)
    if (copy_line(&L->simp[i], &C.lines[i])) goto nomem;
  ih_contour_set_free(&C);
  if (rebuild_view(L, o->interval, o->base)) goto nomem2;
  return IH_OK;
nomem:
  ih_contour_set_free(&C);
nomem2:
  for (size_t i = 0; i < L->n; i++) free(L->raw[i].xy), free(L->simp[i].xy), L->simp[i].xy = NULL;
  L->n = 0;
  return ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory");
}

/* ---- distances between lines (bucket grid of pixels) --------------------------------- */

static double seg_dist2(const double *p, const double *q) {
  /* squared distance between segments p0p1 and q0q1 */
  double ux = p[2] - p[0], uy = p[3] - p[1], vx = q[2] - q[0], vy = q[3] - q[1];
  double d1 = ux * (q[1] - p[1]) - uy * (q[0] - p[0]), d2 = ux * (q[3] - p[1]) - uy * (q[2] - p[0]);
  double d3 = vx * (p[1] - q[1]) - vy * (p[0] - q[0]), d4 = vx * (p[3] - q[1]) - vy * (p[2] - q[0]);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return 0;
  double best = INFINITY;
  const double *pts[4][2] = {{p, q}, {p + 2, q}, {q, p}, {q + 2, p}};
  for (int k = 0; k < 4; k++) {
    const double *a = pts[k][0], *s = pts[k][1];
    double sx = s[2] - s[0], sy = s[3] - s[1], l2 = sx * sx + sy * sy;
    double t = l2 > 0 ? ((a[0] - s[0]) * sx + (a[1] - s[1]) * sy) / l2 : 0;
    if (t < 0) t = 0;
    if (t > 1) t = 1;
    double ex = a[0] - (s[0] + t * sx), ey = a[1] - (s[1] + t * sy), d = ex * ex + ey * ey;
    if (d < best) best = d;
  }
  return best;
}

/* ---- the update ------------------------------------------------------------------------ */

static int in_box(double x, double y, const double *b) {
  return x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3];
}

static int line_in_box(const sc_line *l, const double *b) {
  for (size_t k = 0; k < l->n; k++)
    if (in_box(l->xy[2 * k], l->xy[2 * k + 1], b)) return 1;
  return 0;
}

/* Is every line in `chg` (count nchg) farther than d from every line of `oth` (a line is
 * not compared with itself)? The segments of oth near the changed lines go into a bucket
 * grid of 4 x 4 pixels over the changed lines' box. -1: out of memory. */
static int isolated(const sc_line *const *oth, size_t noth, const sc_line *const *chg, size_t nchg,
                    const ih_raster *T, double d) {
  if (!nchg) return 1;
  double bx0 = INFINITY, bx1 = -INFINITY, by0 = INFINITY, by1 = -INFINITY;
  for (size_t c = 0; c < nchg; c++)
    for (size_t k = 0; k < chg[c]->n; k++) {
      double x = chg[c]->xy[2 * k], y = chg[c]->xy[2 * k + 1];
      bx0 = fmin(bx0, x), bx1 = fmax(bx1, x), by0 = fmin(by0, y), by1 = fmax(by1, y);
    }
  bx0 -= 2 * d, by0 -= 2 * d, bx1 += 2 * d, by1 += 2 * d;
  double cs = 4 * T->dx;
  size_t gx = (size_t)((bx1 - bx0) / cs) + 1, gy = (size_t)((by1 - by0) / cs) + 1;
  size_t nb = gx * gy;
  size_t *cnt = calloc(nb + 1, sizeof *cnt);
  if (!cnt) return -1;
#define BUCKET_RANGE(s)                                                               \
  long i0 = (long)floor((fmin(s[0], s[2]) - d - bx0) / cs);                           \
  long i1 = (long)floor((fmax(s[0], s[2]) + d - bx0) / cs);                           \
  long j0 = (long)floor((fmin(s[1], s[3]) - d - by0) / cs);                           \
  long j1 = (long)floor((fmax(s[1], s[3]) + d - by0) / cs);                           \
  if (i0 < 0) i0 = 0;                                                                 \
  if (j0 < 0) j0 = 0;                                                                 \
  if (i1 >= (long)gx) i1 = (long)gx - 1;                                              \
  if (j1 >= (long)gy) j1 = (long)gy - 1;
  for (size_t a = 0; a < noth; a++)
    for (size_t k = 0; k + 1 < oth[a]->n; k++) {
      const double *sg = oth[a]->xy + 2 * k;
      if (fmax(sg[0], sg[2]) < bx0 || fmin(sg[0], sg[2]) > bx1 || fmax(sg[1], sg[3]) < by0 ||
          fmin(sg[1], sg[3]) > by1)
        continue;
      BUCKET_RANGE(sg)
      for (long j = j0; j <= j1; j++)
        for (long i = i0; i <= i1; i++) cnt[(size_t)j * gx + (size_t)i + 1]++;
    }
  for (size_t b = 0; b < nb; b++) cnt[b + 1] += cnt[b];
  size_t total = cnt[nb];
  int64_t *ent = malloc((total ? total : 1) * sizeof *ent);
  size_t *fill = malloc((nb + 1) * sizeof *fill);
  if (!ent || !fill) {
    free(cnt), free(ent), free(fill);
    return -1;
  }
  memcpy(fill, cnt, (nb + 1) * sizeof *fill);
  for (size_t a = 0; a < noth; a++)
    for (size_t k = 0; k + 1 < oth[a]->n; k++) {
      const double *sg = oth[a]->xy + 2 * k;
      if (fmax(sg[0], sg[2]) < bx0 || fmin(sg[0], sg[2]) > bx1 || fmax(sg[1], sg[3]) < by0 ||
          fmin(sg[1], sg[3]) > by1)
        continue;
      BUCKET_RANGE(sg)
      for (long j = j0; j <= j1; j++)
        for (long i = i0; i <= i1; i++) ent[fill[(size_t)j * gx + (size_t)i]++] = (int64_t)a << 32 | (int64_t)k;
    }
  free(fill);
  int ok = 1;
  double d2 = d * d;
  for (size_t c = 0; c < nchg && ok; c++)
    for (size_t k = 0; k + 1 < chg[c]->n && ok; k++) {
      const double *sg = chg[c]->xy + 2 * k;
      BUCKET_RANGE(sg)
      for (long j = j0; j <= j1 && ok; j++)
        for (long i = i0; i <= i1 && ok; i++) {
          size_t b = (size_t)j * gx + (size_t)i;
          for (size_t e = cnt[b]; e < cnt[b + 1]; e++) {
            size_t a = (size_t)(ent[e] >> 32), kk = (size_t)(ent[e] & 0xffffffff);
            if (oth[a] == chg[c]) continue;
            if (seg_dist2(sg, oth[a]->xy + 2 * kk) <= d2) {
              ok = 0;
              break;
            }
          }
        }
    }
#undef BUCKET_RANGE
  free(cnt), free(ent);
  return ok;
}

int ih__sc_lines_update(sc_lines *L, const ih_raster *T, const float *A, float *scratch,
                        size_t si0, size_t sj0, size_t si1, size_t sj1, const ih_score_options *o,
                        ih_status *st, ih_error *err) {
  *st = IH_OK;
  size_t nx = T->nx, ny = T->ny;
  double dx = T->dx, dy = T->dy;
#define XC(i) (T->x0 + ((double)(i) + 0.5) * dx)
#define YC(j) (T->y0 - ((double)(j) + 0.5) * dy)
  /* B: the cells with a changed corner, i in [si0-1, si1], j in [sj0-1, sj1] */
  size_t ci0 = si0 ? si0 - 1 : 0, cj0 = sj0 ? sj0 - 1 : 0;
  size_t ci1 = si1 < nx - 1 ? si1 : nx - 2, cj1 = sj1 < ny - 1 ? sj1 : ny - 2;
  double tol = 1e-9 * dx;
  double B[4] = {XC(ci0) - tol, XC(ci1 + 1) + tol, YC(cj1 + 1) - tol, YC(cj0) + tol};
  /* the old lines through B, and R */
  uint8_t *hit = calloc(L->n ? L->n : 1, 1);
  if (!hit) goto nomem;
  double rx0 = XC(ci0), rx1 = XC(ci1 + 1), ry0 = YC(cj1 + 1), ry1 = YC(cj0);
  size_t nhit = 0;
  for (size_t i = 0; i < L->n; i++)
    if (line_in_box(&L->raw[i], B)) {
      hit[i] = 1;
      nhit++;
      for (size_t k = 0; k < L->raw[i].n; k++) {
        double x = L->raw[i].xy[2 * k], y = L->raw[i].xy[2 * k + 1];
        if (x < rx0) rx0 = x;
        if (x > rx1) rx1 = x;
        if (y < ry0) ry0 = y;
        if (y > ry1) ry1 = y;
      }
    }
  /* R in samples, one sample wider */
  double fi0 = floor((rx0 - T->x0) / dx - 0.5) - 1, fi1 = ceil((rx1 - T->x0) / dx - 0.5) + 1;
  double fj0 = floor((T->y0 - ry1) / dy - 0.5) - 1, fj1 = ceil((T->y0 - ry0) / dy - 0.5) + 1;
  size_t Ri0 = fi0 < 0 ? 0 : (size_t)fi0, Rj0 = fj0 < 0 ? 0 : (size_t)fj0;
  size_t Ri1 = fi1 > (double)nx - 1 ? nx - 1 : (size_t)fi1, Rj1 = fj1 > (double)ny - 1 ? ny - 1 : (size_t)fj1;
  /* A restricted to R */
  for (size_t c = 0; c < nx * ny; c++) scratch[c] = NAN;
  for (size_t j = Rj0; j <= Rj1; j++)
    memcpy(scratch + j * nx + Ri0, A + j * nx + Ri0, (Ri1 - Ri0 + 1) * sizeof *A);
  ih_raster R = *T;
  R.z = scratch;
  ih_contour_options co = contour_opts(o);
  ih_contour_set E;
  *st = ih_contours_extract(&R, &co, &E, err);
  if (*st) {
    free(hit);
    return -1;
  }
  /* the new lines: through B, not cut by R */
  size_t nnew = 0;
  sc_line *nw = malloc((E.count ? E.count : 1) * sizeof *nw);
  if (!nw) {
    ih_contour_set_free(&E);
    goto nomem;
  }
  double eR[4] = {XC(Ri0), XC(Ri1), YC(Rj1), YC(Rj0)};
  int tile_edge[4] = {Ri0 == 0, Ri1 == nx - 1, Rj1 == ny - 1, Rj0 == 0};
  int cut = 0;
  for (size_t i = 0; i < E.count && !cut; i++) {
    sc_line l = {E.lines[i].level, E.lines[i].closed, E.lines[i].n, E.lines[i].xy};
    if (!line_in_box(&l, B)) continue;
    for (size_t k = 0; k < l.n && !cut; k++) {
      double x = l.xy[2 * k], y = l.xy[2 * k + 1];
      cut = (!tile_edge[0] && x == eR[0]) || (!tile_edge[1] && x == eR[1]) ||
            (!tile_edge[2] && y == eR[2]) || (!tile_edge[3] && y == eR[3]);
    }
    nw[nnew++] = l;
  }
  int rc = 0;
  if (cut) goto giveup;
  /* isolation: removed lines against the kept ones; new lines against kept + new */
  if (o->simplify > 0) {
    const sc_line **oth = malloc((L->n + nnew + 1) * sizeof *oth);
    const sc_line **rem = malloc((nhit + 1) * sizeof *rem);
    const sc_line **nwp = malloc((nnew + 1) * sizeof *nwp);
    if (!oth || !rem || !nwp) {
      free(oth), free(rem), free(nwp);
      rc = -2;
      goto giveup;
    }
    size_t no = 0, nr = 0;
    for (size_t i = 0; i < L->n; i++) {
      if (hit[i]) rem[nr++] = &L->raw[i];
      else oth[no++] = &L->raw[i];
    }
    for (size_t i = 0; i < nnew; i++) nwp[i] = &nw[i];
    double dmin = 2 * o->simplify + 1e-9 * (double)(nx + ny) * dx;
    int iso = isolated(oth, no, rem, nr, T, dmin);
    if (iso == 1) {
      for (size_t i = 0; i < nnew; i++) oth[no + i] = &nw[i];
      iso = isolated(oth, no + nnew, nwp, nnew, T, dmin);
    }
    free(oth), free(rem), free(nwp);
    if (iso < 0) rc = -2;
    if (iso != 1) goto giveup;
  }
  /* replace: simplify each new line alone */
  sc_line *sr = calloc(nnew ? nnew : 1, sizeof *sr), *ss = calloc(nnew ? nnew : 1, sizeof *ss);
  int bad = !sr || !ss;
  for (size_t i = 0; i < nnew && !bad; i++) {
    ih_polyline p = {nw[i].level, nw[i].closed, nw[i].n, nw[i].xy};
    bad = copy_line(&sr[i], &p) || copy_line(&ss[i], &p);
    if (bad) break;
    if (o->simplify > 0) {
      ih_polyline one = {ss[i].level, ss[i].closed, ss[i].n, ss[i].xy};
      ih_contour_set s1 = {1, &one, o->interval, o->base, NULL};
      if ((*st = ih__contours_rdp(&s1, o->simplify, NULL, err))) bad = 2;
      ss[i].n = one.n;
      ss[i].closed = one.closed;
    }
  }
  if (!bad && reserve(L, L->n - nhit + nnew)) bad = 1;
  if (bad) {
    for (size_t i = 0; i < nnew && sr && ss; i++) free(sr[i].xy), free(ss[i].xy);
    free(sr), free(ss);
    rc = bad == 2 ? -1 : -2;
    goto giveup;
  }
  size_t m = 0;
  for (size_t i = 0; i < L->n; i++) {
    if (hit[i]) {
      free(L->raw[i].xy), free(L->simp[i].xy);
      continue;
    }
    L->raw[m] = L->raw[i], L->simp[m] = L->simp[i], m++;
  }
  for (size_t i = 0; i < nnew; i++) L->raw[m] = sr[i], L->simp[m] = ss[i], m++;
  L->n = m;
  free(sr), free(ss);
  if (rebuild_view(L, o->interval, o->base)) rc = -2;
  free(nw), free(hit);
  ih_contour_set_free(&E);
  if (rc == -2) {
    *st = ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory");
    return -1;
  }
  return 1;
giveup:
  free(nw), free(hit);
  ih_contour_set_free(&E);
  if (rc == -2) *st = ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory");
  return rc < 0 ? -1 : 0;
nomem:
  free(hit);
  *st = ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory");
  return -1;
#undef XC
#undef YC
}
