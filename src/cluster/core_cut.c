/* src/cluster/core_cut.c: cut traced contours at a work unit's core box
 * (include/isohyp/cluster.h, ih_contours_cut_box), before they are simplified, so that the
 * two units on either side of an edge end their pieces of one contour at the same point.
 *
 * Segment clipping is Liang & Barsky's parametric clip ("A new concept and method for line
 * clipping", ACM TOG 3(1), 1984) against the closed box. Each segment is clipped with its
 * two ends in lexicographic order, and a crossing of the edge x = X is X exactly with y
 * interpolated from those ordered ends (and likewise for y = Y), so the unit on the other
 * side of the edge, clipping the same segment of the same contour, computes the same
 * point bit for bit. Written here: GEOS (through OGR) would clip too, but neither promises
 * that two clips of one segment by two boxes sharing an edge give the same point.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/cluster.h"
#include "isohyp/contour.h"

typedef struct out_set {
  ih_polyline *lines;
  size_t count, cap;
  double *pool;
  size_t used, pool_cap; /* doubles */
  size_t piece_start;    /* index into pool of the open piece, (size_t)-1: none */
  double level;
  int failed;
} out_set;

static void push_xy(out_set *o, double x, double y) {
  if (o->failed) return;
  if (o->used + 2 > o->pool_cap) {
    size_t nc = o->pool_cap ? 2 * o->pool_cap : 4096;
    double *np = realloc(o->pool, nc * sizeof *np);
    if (!np) {
      o->failed = 1;
      return;
    }
    o->pool = np;
    o->pool_cap = nc;
  }
  /* no repeated vertex (a crossing on a vertex) */
  if (o->piece_start != (size_t)-1 && o->used >= o->piece_start + 2 && o->pool[o->used - 2] == x &&
      o->pool[o->used - 1] == y)
    return;
  o->pool[o->used++] = x;
  o->pool[o->used++] = y;
}

static void begin_piece(out_set *o) { o->piece_start = o->used; }

static void end_piece(out_set *o, int closed) {
  if (o->failed || o->piece_start == (size_t)-1) return;
  size_t n = (o->used - o->piece_start) / 2;
  if (n < 2 || (closed && n < 4)) { /* a touch of the box: nothing */
    o->used = o->piece_start;
    o->piece_start = (size_t)-1;
    return;
  }
  if (o->count == o->cap) {
    size_t nc = o->cap ? 2 * o->cap : 64;
    ih_polyline *nl = realloc(o->lines, nc * sizeof *nl);
    if (!nl) {
      o->failed = 1;
      return;
    }
    o->lines = nl;
    o->cap = nc;
  }
  /* xy is an offset for now: the pool may still move */
  o->lines[o->count++] = (ih_polyline){o->level, closed, n, (double *)(uintptr_t)o->piece_start};
  o->piece_start = (size_t)-1;
}

static int inside_closed(const double *b, double x, double y) {
  return x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3];
}

/* Liang-Barsky on the segment p -> q against the closed box: 0 when it misses, else the
 * entry and exit points (ex, ey) and (fx, fy) in the direction p -> q, and whether the
 * segment is cut there (entered: p outside, left: q outside). */
static int clip_segment(const double *b, const double *p, const double *q, double e[2], double f[2],
                        int *entered, int *left) {
  /* canonical order */
  int swap = p[0] > q[0] || (p[0] == q[0] && p[1] > q[1]);
  const double *a = swap ? q : p, *c = swap ? p : q;
  double dx = c[0] - a[0], dy = c[1] - a[1];
  double t0 = 0, t1 = 1;
  int w0 = -1, w1 = -1; /* which edge gave t0 / t1: 0 xmin, 1 xmax, 2 ymin, 3 ymax */
  const double pk[4] = {-dx, dx, -dy, dy};
  const double qk[4] = {a[0] - b[0], b[2] - a[0], a[1] - b[1], b[3] - a[1]};
  for (int k = 0; k < 4; k++) {
    if (pk[k] == 0) {
      if (qk[k] < 0) return 0;
      continue;
    }
    double t = qk[k] / pk[k];
    if (pk[k] < 0) {
      if (t > t1) return 0;
      if (t > t0) t0 = t, w0 = k;
    } else {
      if (t < t0) return 0;
      if (t < t1) t1 = t, w1 = k;
    }
  }
  double P0[2], P1[2];
  const double edge[4] = {b[0], b[2], b[1], b[3]};
  if (w0 < 0) P0[0] = a[0], P0[1] = a[1];
  else if (w0 < 2) P0[0] = edge[w0], P0[1] = a[1] + t0 * dy;
  else P0[0] = a[0] + t0 * dx, P0[1] = edge[w0];
  if (w1 < 0) P1[0] = c[0], P1[1] = c[1];
  else if (w1 < 2) P1[0] = edge[w1], P1[1] = a[1] + t1 * dy;
  else P1[0] = a[0] + t1 * dx, P1[1] = edge[w1];
  if (!swap) {
    e[0] = P0[0], e[1] = P0[1], f[0] = P1[0], f[1] = P1[1];
    *entered = w0 >= 0;
    *left = w1 >= 0;
  } else {
    e[0] = P1[0], e[1] = P1[1], f[0] = P0[0], f[1] = P0[1];
    *entered = w1 >= 0;
    *left = w0 >= 0;
  }
  return 1;
}

/* One line's vertices xy[0..n) (a ring rotated to start outside, when it leaves the box). */
static void cut_line(out_set *o, const double *b, const double *xy, size_t n, size_t start, int ring) {
  size_t segs = n - 1;
  const double *v0 = &xy[2 * start];
  if (!ring && inside_closed(b, v0[0], v0[1])) {
    begin_piece(o);
    push_xy(o, v0[0], v0[1]);
  }
  for (size_t s = 0; s < segs; s++) {
    size_t i = ring ? (start + s) % (n - 1) : s;
    size_t k = ring ? (i + 1) % (n - 1) : s + 1;
    const double *p = &xy[2 * i], *q = &xy[2 * k];
    double e[2], f[2];
    int entered, left;
    if (!clip_segment(b, p, q, e, f, &entered, &left)) {
      if (o->piece_start != (size_t)-1) end_piece(o, 0); /* cannot happen: p was inside */
      continue;
    }
    if (entered || o->piece_start == (size_t)-1) {
      if (o->piece_start != (size_t)-1) end_piece(o, 0);
      begin_piece(o);
      push_xy(o, e[0], e[1]);
    }
    push_xy(o, f[0], f[1]);
    if (left) end_piece(o, 0);
  }
  if (o->piece_start != (size_t)-1) end_piece(o, 0);
}

ih_status ih_contours_cut_box(ih_contour_set *set, const double box[4], double whole, ih_error *err) {
  out_set o = {0};
  o.piece_start = (size_t)-1;
  for (size_t l = 0; l < set->count && !o.failed; l++) {
    const ih_polyline *pl = &set->lines[l];
    if (pl->n < 2) continue;
    o.level = pl->level;
    double mn[2] = {INFINITY, INFINITY}, mx[2] = {-INFINITY, -INFINITY};
    int all_in = 1;
    size_t outside = (size_t)-1;
    for (size_t v = 0; v < pl->n; v++) {
      double x = pl->xy[2 * v], y = pl->xy[2 * v + 1];
      if (x < mn[0]) mn[0] = x;
      if (y < mn[1]) mn[1] = y;
      if (x > mx[0]) mx[0] = x;
      if (y > mx[1]) mx[1] = y;
      if (!inside_closed(box, x, y)) {
        all_in = 0;
        if (outside == (size_t)-1) outside = v;
      }
    }
    if (pl->closed && mx[0] - mn[0] < whole && mx[1] - mn[1] < whole) {
      double cx = 0.5 * (mn[0] + mx[0]), cy = 0.5 * (mn[1] + mx[1]);
      if (!(cx >= box[0] && cx < box[2] && cy >= box[1] && cy < box[3])) continue;
      all_in = 1; /* kept whole by the unit that holds its centre */
    }
    if (all_in) { /* kept as it is */
      begin_piece(&o);
      for (size_t v = 0; v < pl->n; v++) push_xy(&o, pl->xy[2 * v], pl->xy[2 * v + 1]);
      end_piece(&o, pl->closed);
      continue;
    }
    if (pl->closed && outside == pl->n - 1) outside = 0; /* the repeat of vertex 0 */
    cut_line(&o, box, pl->xy, pl->n, pl->closed ? outside : 0, pl->closed);
  }
  if (o.failed) {
    free(o.lines);
    free(o.pool);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory cutting the contours at the core");
  }
  for (size_t k = 0; k < o.count; k++) o.lines[k].xy = o.pool + (size_t)(uintptr_t)o.lines[k].xy;
  free(set->lines);
  free(set->pool_);
  set->lines = o.lines;
  set->count = o.count;
  set->pool_ = o.pool;
  return IH_OK;
}
