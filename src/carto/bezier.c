/* src/carto/bezier.c: cubic Bezier splines fitted to contour polylines (thesis §2.3.2.2
 * and A.2), after P. J. Schneider, "An Algorithm for Automatically Fitting Digitized
 * Curves", Graphics Gems (1990).
 *
 * A line is first cut at its corners: a vertex where the line turns by at least
 * corner_angle, the turn measured between the chords to the points at arclength d
 * before and after it, both for d = tol and d = 3 tol (so that neither a wiggle or
 * spike within the allowed error nor a bend of radius a few tol is a corner, while a
 * corner rounded within the error still is), and only the sharpest within tol of each
 * other. Each piece between corners (or line ends) is fitted separately,
 * so no curve runs through a corner. A ring without corners is one piece that starts
 * and ends at its first vertex with the same tangent there (smooth when closed).
 *
 * Each piece is fitted by Schneider's scheme, iteratively (an explicit stack, left part
 * first, so very long lines cannot overflow the C stack):
 *   - end tangents estimated by the chord to the point at arclength tol (at least the
 *     next vertex, at most a third of the piece); at a split, the symmetric chord
 *     between the points tol before and after (at least the neighbouring vertices);
 *   - chord-length parameters; the two handle lengths by least squares along the
 *     tangents (Schneider's 2x2 system), falling back to a third of the chord (Wu and
 *     Barsky's heuristic) when the system is singular, a length is not positive, or the
 *     handles would cross each other along the chord (as paper.js's fitter does);
 *   - the error is the largest distance from a vertex, AND from the midpoint of every
 *     polyline segment (the thesis's addition: a curve that passes the vertices can
 *     still bulge between them), to the curve at its parameter; the midpoints get
 *     parameters of their own (initially halfway between their vertices' ones);
 *   - within tol: accepted. Within 4 tol: up to 4 rounds of Newton-Raphson
 *     reparametrisation of every parameter (Schneider's) and a refit. Otherwise the
 *     piece is split at the worst vertex (for a midpoint, the worse of its segment's
 *     interior ends), with the symmetric tangent there, and both halves recurse;
 *   - a piece of a single segment (the thesis's base case) becomes a curve along its
 *     end tangents when that curve stays within tol of the segment, otherwise a
 *     straight segment (which breaks the tangent continuity, as in the thesis);
 *   - a curve whose handles lie on its chord (within tol/1000) is written as a straight
 *     segment, so straight stretches stay straight.
 * Every anchor is a vertex of the input, written with its exact input coordinates (the
 * work is done relative to the first vertex, for precision).
 *
 * Written here rather than taken from a library: no Debian C library fits Bezier
 * splines to polylines (potrace fits bitmaps; Inkscape's and paper.js's fitters are C++
 * and JavaScript parts of applications), and the midpoint test is the thesis's own.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "carto/carto_internal.h"

typedef struct ih_bz_task {
  size_t a, b;       /* the piece is r[a..b] */
  ih_bz_pt t1, t2;   /* unit tangents: t1 at a pointing forward, t2 at b pointing back */
} ih_bz_task;

#define MAX_NEWTON 4
/* corners are measured at arclength tol and at CORNER_LONG * tol */
#define CORNER_LONG 3.0

static int ih_vbuf_push(ih_vbuf *b, double x, double y, unsigned flags) {
  if (b->n == b->cap) {
    size_t cap = b->cap ? 2 * b->cap : 64;
    ih_carto_vertex *v = realloc(b->v, cap * sizeof *v);
    if (!v) return -1;
    b->v = v;
    b->cap = cap;
  }
  b->v[b->n++] = (ih_carto_vertex){x, y, flags};
  return 0;
}

void ih__bz_ws_free(ih_bz_ws *ws) {
  if (!ws) return;
  free(ws->q);
  free(ws->orig);
  free(ws->r);
  free(ws->rorig);
  free(ws->s);
  free(ws->u);
  free(ws->um);
  free(ws->turn);
  free(ws->brk);
  free(ws->stack);
  memset(ws, 0, sizeof *ws);
}

static int ws_reserve(ih_bz_ws *ws, size_t n) {
  if (n <= ws->cap) return 0;
  size_t cap = ws->cap ? ws->cap : 256;
  while (cap < n) cap *= 2;
#define GROW(p)                                     \
  do {                                              \
    void *t_ = realloc(ws->p, cap * sizeof *ws->p); \
    if (!t_) return -1;                             \
    ws->p = t_;                                     \
  } while (0)
  GROW(q);
  GROW(orig);
  GROW(r);
  GROW(rorig);
  GROW(s);
  GROW(u);
  GROW(um);
  GROW(turn);
  GROW(brk);
#undef GROW
  ws->cap = cap;
  return 0;
}

static int push_task(ih_bz_ws *ws, size_t *top, ih_bz_task t) {
  if (*top == ws->stack_cap) {
    size_t cap = ws->stack_cap ? 2 * ws->stack_cap : 64;
    ih_bz_task *s = realloc(ws->stack, cap * sizeof *s);
    if (!s) return -1;
    ws->stack = s;
    ws->stack_cap = cap;
  }
  ws->stack[(*top)++] = t;
  return 0;
}

static inline ih_bz_pt sub(ih_bz_pt a, ih_bz_pt b) { return (ih_bz_pt){a.x - b.x, a.y - b.y}; }
static inline ih_bz_pt add(ih_bz_pt a, ih_bz_pt b) { return (ih_bz_pt){a.x + b.x, a.y + b.y}; }
static inline ih_bz_pt scl(ih_bz_pt a, double s) { return (ih_bz_pt){a.x * s, a.y * s}; }
static inline double dot(ih_bz_pt a, ih_bz_pt b) { return a.x * b.x + a.y * b.y; }
static inline double len(ih_bz_pt a) { return sqrt(a.x * a.x + a.y * a.y); }
static inline double len2(ih_bz_pt a) { return a.x * a.x + a.y * a.y; }
static inline ih_bz_pt unit(ih_bz_pt a) {
  double l = len(a);
  return l > 0 ? scl(a, 1 / l) : (ih_bz_pt){0, 0};
}

static inline ih_bz_pt bez(const ih_bz_pt c[4], double t) {
  double s = 1 - t, b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
  return (ih_bz_pt){b0 * c[0].x + b1 * c[1].x + b2 * c[2].x + b3 * c[3].x,
                    b0 * c[0].y + b1 * c[1].y + b2 * c[2].y + b3 * c[3].y};
}

/* The line being fitted: r[0..m] with cumulative arclength s[], total L; closed lines
 * wrap (r[m] == r[0]). */
typedef struct line {
  const ih_bz_pt *r;
  const double *s;
  size_t m;
  double L;
  int closed;
} line;

/* The point at arclength t along the line (wrapped when closed, clamped when open). */
static ih_bz_pt point_at(const line *ln, double t) {
  if (ln->closed) {
    t = fmod(t, ln->L);
    if (t < 0) t += ln->L;
  } else if (t <= 0) {
    return ln->r[0];
  } else if (t >= ln->L) {
    return ln->r[ln->m];
  }
  size_t lo = 0, hi = ln->m; /* s[lo] <= t < s[hi] */
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (ln->s[mid] <= t) lo = mid;
    else hi = mid;
  }
  double seg = ln->s[hi] - ln->s[lo], f = seg > 0 ? (t - ln->s[lo]) / seg : 0;
  return add(ln->r[lo], scl(sub(ln->r[hi], ln->r[lo]), f));
}

/* The symmetric tangent at vertex k: the chord between the points d before and after
 * it (at least the neighbouring vertices), kept within arclength [lo, hi]. */
static ih_bz_pt center_tangent(const line *ln, size_t k, double d, double lo, double hi) {
  double sk = ln->s[k];
  double sp, sn;
  if (k > 0) sp = ln->s[k - 1];
  else sp = ln->closed ? ln->s[ln->m - 1] - ln->L : sk;
  if (k < ln->m) sn = ln->s[k + 1];
  else sn = ln->closed ? ln->L + ln->s[1] : sk;
  double b = fmin(sk - d, sp), f = fmax(sk + d, sn);
  if (b < lo) b = lo;
  if (f > hi) f = hi;
  ih_bz_pt t = unit(sub(point_at(ln, f), point_at(ln, b)));
  if (t.x == 0 && t.y == 0) t = unit(sub(ln->r[k < ln->m ? k + 1 : k], ln->r[k > 0 ? k - 1 : k]));
  return t;
}

/* The end tangents of the piece [a, b]. */
static ih_bz_pt start_tangent(const line *ln, size_t a, size_t b, double d) {
  double piece = ln->s[b] - ln->s[a];
  double t = fmax(fmin(d, piece / 3), ln->s[a + 1] - ln->s[a]);
  return unit(sub(point_at(ln, ln->s[a] + t), ln->r[a]));
}
static ih_bz_pt end_tangent(const line *ln, size_t a, size_t b, double d) {
  double piece = ln->s[b] - ln->s[a];
  double t = fmax(fmin(d, piece / 3), ln->s[b] - ln->s[b - 1]);
  return unit(sub(point_at(ln, ln->s[b] - t), ln->r[b]));
}

/* Schneider's least-squares handle lengths for the piece [a, b] at parameters u. */
static void generate(const line *ln, size_t a, size_t b, const double *u, ih_bz_pt t1,
                     ih_bz_pt t2, ih_bz_pt c[4]) {
  const ih_bz_pt *p = ln->r;
  ih_bz_pt p0 = p[a], p3 = p[b];
  double c00 = 0, c01 = 0, c11 = 0, x0 = 0, x1 = 0;
  for (size_t i = a; i <= b; i++) {
    double t = u[i], s = 1 - t;
    double b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
    ih_bz_pt a1 = scl(t1, b1), a2 = scl(t2, b2);
    c00 += dot(a1, a1);
    c01 += dot(a1, a2);
    c11 += dot(a2, a2);
    ih_bz_pt tmp = sub(p[i], add(scl(p0, b0 + b1), scl(p3, b2 + b3)));
    x0 += dot(a1, tmp);
    x1 += dot(a2, tmp);
  }
  double det = c00 * c11 - c01 * c01;
  double seg = len(sub(p3, p0)), al = -1, ar = -1;
  if (fabs(det) > 1e-12 * c00 * c11) {
    al = (x0 * c11 - x1 * c01) / det;
    ar = (c00 * x1 - c01 * x0) / det;
  }
  double eps = 1e-6 * seg;
  if (!(al > eps && ar > eps)) {
    al = ar = seg / 3;
  } else {
    /* handles crossing each other along the chord make a loop: fall back */
    ih_bz_pt chord = sub(p3, p0);
    if (dot(scl(t1, al), chord) - dot(scl(t2, ar), chord) > seg * seg) al = ar = seg / 3;
  }
  c[0] = p0;
  c[1] = add(p0, scl(t1, al));
  c[2] = add(p3, scl(t2, ar));
  c[3] = p3;
}

/* The largest error over the vertices and segment midpoints of [a, b]; *worst gets the
 * vertex to split at. Squared distances until the end. */
static double max_error(const line *ln, size_t a, size_t b, const double *u, const double *um,
                        const ih_bz_pt c[4], size_t *worst) {
  const ih_bz_pt *p = ln->r;
  double emax = 0;
  size_t w = (a + b) / 2;
  for (size_t i = a; i < b; i++) {
    double ev = 0;
    if (i > a) {
      ev = len2(sub(bez(c, u[i]), p[i]));
      if (ev > emax) {
        emax = ev;
        w = i;
      }
    }
    ih_bz_pt mid = scl(add(p[i], p[i + 1]), 0.5);
    double em = len2(sub(bez(c, um[i]), mid));
    if (em > emax) {
      emax = em;
      /* split at an interior end of this segment: the worse one */
      if (i == a) w = i + 1;
      else if (i + 1 == b) w = i;
      else {
        double en = len2(sub(bez(c, u[i + 1]), p[i + 1]));
        w = en > ev ? i + 1 : i;
      }
    }
  }
  *worst = w;
  return sqrt(emax);
}

/* One Newton-Raphson step for the parameter t of point q on curve c. */
static double newton(const ih_bz_pt c[4], ih_bz_pt q, double t) {
  double s = 1 - t;
  ih_bz_pt d0 = sub(c[1], c[0]), d1 = sub(c[2], c[1]), d2 = sub(c[3], c[2]);
  ih_bz_pt q1 = scl(add(add(scl(d0, s * s), scl(d1, 2 * s * t)), scl(d2, t * t)), 3);
  ih_bz_pt q2 = scl(add(scl(sub(d1, d0), s), scl(sub(d2, d1), t)), 6);
  ih_bz_pt diff = sub(bez(c, t), q);
  double num = dot(diff, q1), den = dot(q1, q1) + dot(diff, q2);
  if (den == 0 || !isfinite(den)) return t;
  double nt = t - num / den;
  return nt < 0 ? 0 : nt > 1 ? 1 : nt;
}

/* Distance from point q to segment [a, b]. */
static double seg_dist(ih_bz_pt q, ih_bz_pt a, ih_bz_pt b) {
  ih_bz_pt v = sub(b, a), w = sub(q, a);
  double vv = dot(v, v), t = vv > 0 ? dot(w, v) / vv : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  return len(sub(w, scl(v, t)));
}

/* Is the curve straight enough to be written as its chord? */
static int is_straight(const ih_bz_pt c[4], double tol) {
  double lim = 1e-3 * tol;
  return seg_dist(c[1], c[0], c[3]) <= lim && seg_dist(c[2], c[0], c[3]) <= lim;
}

typedef struct emit {
  ih_vbuf *out;
  const double *xy; /* the input, for exact anchors */
  const size_t *rorig;
  double ox, oy;    /* origin of the local coordinates */
  ih_bz_stats *st;
  double tol;
} emit;

static int emit_anchor(emit *e, size_t k) {
  size_t o = e->rorig[k];
  return ih_vbuf_push(e->out, e->xy[2 * o], e->xy[2 * o + 1], 0);
}

/* Append the segment ending at anchor b: a straight one (c == NULL) or a curve. */
static int emit_segment(emit *e, const ih_bz_pt *c, size_t b) {
  if (c && !is_straight(c, e->tol)) {
    e->out->v[e->out->n - 1].flags |= IH_CARTO_CURVE_START;
    if (ih_vbuf_push(e->out, c[1].x + e->ox, c[1].y + e->oy, 0) ||
        ih_vbuf_push(e->out, c[2].x + e->ox, c[2].y + e->oy, 0))
      return -1;
    e->st->curves++;
  } else {
    e->st->straights++;
  }
  return emit_anchor(e, b);
}

/* Fit the piece [a, b] of the line with end tangents t1, t2. */
static int fit_piece(const line *ln, ih_bz_ws *ws, emit *e, size_t a0, size_t b0, ih_bz_pt t1,
                     ih_bz_pt t2, double tol) {
  size_t top = 0;
  if (push_task(ws, &top, (ih_bz_task){a0, b0, t1, t2})) return -1;
  double *u = ws->u, *um = ws->um;
  const ih_bz_pt *p = ln->r;
  while (top) {
    ih_bz_task t = ws->stack[--top];
    size_t a = t.a, b = t.b;
    ih_bz_pt c[4];
    if (b == a + 1) {
      double seg = len(sub(p[b], p[a]));
      c[0] = p[a];
      c[1] = add(p[a], scl(t.t1, seg / 3));
      c[2] = add(p[b], scl(t.t2, seg / 3));
      c[3] = p[b];
      double dev = 0;
      for (int k = 1; k < 8; k++) dev = fmax(dev, seg_dist(bez(c, k / 8.0), p[a], p[b]));
      if (emit_segment(e, dev <= tol ? c : NULL, b)) return -1;
      continue;
    }
    double chord = len(sub(p[b], p[a]));
    if (chord <= 1e-9 * (ln->s[b] - ln->s[a])) {
      /* both ends at one point (a ring): split at the vertex farthest from it */
      size_t k = a + 1;
      double best = -1;
      for (size_t i = a + 1; i < b; i++) {
        double d = len(sub(p[i], p[a]));
        if (d > best) best = d, k = i;
      }
      ih_bz_pt tc = center_tangent(ln, k, tol, ln->s[a], ln->s[b]);
      if (push_task(ws, &top, (ih_bz_task){k, b, tc, t.t2}) ||
          push_task(ws, &top, (ih_bz_task){a, k, t.t1, scl(tc, -1)}))
        return -1;
      continue;
    }
    double sa = ln->s[a], sl = ln->s[b] - sa;
    for (size_t i = a; i <= b; i++) u[i] = (ln->s[i] - sa) / sl;
    for (size_t i = a; i < b; i++) um[i] = 0.5 * (u[i] + u[i + 1]);
    generate(ln, a, b, u, t.t1, t.t2, c);
    size_t worst;
    double e_max = max_error(ln, a, b, u, um, c, &worst);
    if (e_max > tol && e_max <= 4 * tol) {
      for (int it = 0; it < MAX_NEWTON && e_max > tol; it++) {
        for (size_t i = a + 1; i < b; i++) u[i] = newton(c, p[i], u[i]);
        for (size_t i = a; i < b; i++) um[i] = newton(c, scl(add(p[i], p[i + 1]), 0.5), um[i]);
        generate(ln, a, b, u, t.t1, t.t2, c);
        e_max = max_error(ln, a, b, u, um, c, &worst);
      }
    }
    if (e_max <= tol) {
      if (emit_segment(e, c, b)) return -1;
      continue;
    }
    ih_bz_pt tc = center_tangent(ln, worst, tol, ln->s[a], ln->s[b]);
    if (push_task(ws, &top, (ih_bz_task){worst, b, tc, t.t2}) ||
        push_task(ws, &top, (ih_bz_task){a, worst, t.t1, scl(tc, -1)}))
      return -1;
  }
  return 0;
}

static double turn_at(const line *ln, size_t k, double d) {
  ih_bz_pt pk = ln->r[k];
  ih_bz_pt v1 = sub(pk, point_at(ln, ln->s[k] - d));
  ih_bz_pt v2 = sub(point_at(ln, ln->s[k] + d), pk);
  double cr = v1.x * v2.y - v1.y * v2.x, dt = dot(v1, v2);
  return (cr == 0 && dt == 0) ? 0 : atan2(fabs(cr), dt);
}

/* Turning angle at every vertex of q[0..m-1]: the smaller of the turns measured at
 * arclength d and CORNER_LONG * d. */
static void turning(const line *ln, size_t m, double d, double *turn) {
  for (size_t k = 0; k < m; k++) {
    if (!ln->closed && (k == 0 || k == ln->m)) {
      turn[k] = 0;
      continue;
    }
    turn[k] = fmin(turn_at(ln, k, d), turn_at(ln, k, CORNER_LONG * d));
  }
}

/* Is vertex k the sharpest turn within arclength d (ties: the first)? */
static int is_peak(const line *ln, size_t m, const double *turn, size_t k, double d) {
  double sk = ln->s[k];
  for (size_t step = 1; step < m; step++) { /* forward */
    size_t j = k + step;
    double dist;
    if (j >= m) {
      if (!ln->closed) break;
      j -= m;
      dist = ln->L - sk + ln->s[j];
    } else {
      dist = ln->s[j] - sk;
    }
    if (dist > d || j == k) break;
    if (turn[j] > turn[k] || (turn[j] == turn[k] && j < k)) return 0;
  }
  for (size_t step = 1; step < m; step++) { /* backward */
    double dist;
    size_t j;
    if (step > k) {
      if (!ln->closed) break;
      j = k + m - step;
      dist = sk + ln->L - ln->s[j];
    } else {
      j = k - step;
      dist = sk - ln->s[j];
    }
    if (dist > d || j == k) break;
    if (turn[j] > turn[k] || (turn[j] == turn[k] && j < k)) return 0;
  }
  return 1;
}

static void cumulate(ih_bz_ws *ws, size_t m1) {
  ws->s[0] = 0;
  for (size_t i = 1; i < m1; i++) ws->s[i] = ws->s[i - 1] + len(sub(ws->r[i], ws->r[i - 1]));
}

static int copy_polyline(const double *xy, size_t n, int closed, ih_vbuf *out) {
  for (size_t i = 0; i < n; i++)
    if (ih_vbuf_push(out, xy[2 * i], xy[2 * i + 1], closed && i == n - 1 ? IH_CARTO_CLOSE_POINT : 0))
      return -1;
  return 0;
}

int ih__bz_fit(const double *xy, size_t n, int closed, double tol, double corner_angle,
               ih_bz_ws *ws, ih_vbuf *out, ih_bz_stats *st) {
  ih_bz_stats dummy = {0};
  if (!st) st = &dummy;
  if (n < 2) return copy_polyline(xy, n, 0, out);
  if (!(tol > 0)) return copy_polyline(xy, n, closed, out);
  if (ws_reserve(ws, n + 2)) return -1;
  double ox = xy[0], oy = xy[1];
  /* the distinct consecutive vertices (a ring without its closing repeat) */
  size_t m = 0;
  size_t nin = closed ? n - 1 : n;
  for (size_t i = 0; i < nin; i++) {
    ih_bz_pt q = {xy[2 * i] - ox, xy[2 * i + 1] - oy};
    if (m && q.x == ws->q[m - 1].x && q.y == ws->q[m - 1].y) continue;
    ws->q[m] = q;
    ws->orig[m++] = i;
  }
  if (closed)
    while (m > 1 && ws->q[m - 1].x == ws->q[0].x && ws->q[m - 1].y == ws->q[0].y) m--;
  if (!closed && m >= 1 && ws->orig[m - 1] != n - 1) ws->orig[m - 1] = n - 1; /* exact end */
  if (m < (closed ? 3u : 2u)) return copy_polyline(xy, n, closed, out);

  emit e = {out, xy, ws->rorig, ox, oy, st, tol};
  line ln;
  if (!closed) {
    memcpy(ws->r, ws->q, m * sizeof *ws->r);
    memcpy(ws->rorig, ws->orig, m * sizeof *ws->rorig);
    cumulate(ws, m);
    ln = (line){ws->r, ws->s, m - 1, ws->s[m - 1], 0};
    turning(&ln, m, tol, ws->turn);
    size_t nb = 0;
    ws->brk[nb++] = 0;
    for (size_t k = 1; k + 1 < m; k++)
      if (ws->turn[k] >= corner_angle && is_peak(&ln, m, ws->turn, k, tol)) ws->brk[nb++] = k;
    ws->brk[nb++] = m - 1;
    st->corners += nb - 2;
    if (emit_anchor(&e, 0)) return -1;
    for (size_t q = 0; q + 1 < nb; q++) {
      size_t a = ws->brk[q], b = ws->brk[q + 1];
      if (fit_piece(&ln, ws, &e, a, b, start_tangent(&ln, a, b, tol), end_tangent(&ln, a, b, tol),
                    tol))
        return -1;
    }
    return 0;
  }

  /* closed: find the corners on the cyclic line q[0..m-1] */
  memcpy(ws->r, ws->q, m * sizeof *ws->r);
  ws->r[m] = ws->q[0];
  memcpy(ws->rorig, ws->orig, m * sizeof *ws->rorig);
  ws->rorig[m] = ws->orig[0];
  cumulate(ws, m + 1);
  ln = (line){ws->r, ws->s, m, ws->s[m], 1};
  turning(&ln, m, tol, ws->turn);
  size_t nb = 0;
  for (size_t k = 0; k < m; k++)
    if (ws->turn[k] >= corner_angle && is_peak(&ln, m, ws->turn, k, tol)) ws->brk[nb++] = k;
  st->corners += nb;
  size_t rot = nb ? ws->brk[0] : 0;
  if (rot) { /* start at the first corner */
    for (size_t i = 0; i < m; i++) {
      ws->r[i] = ws->q[(i + rot) % m];
      ws->rorig[i] = ws->orig[(i + rot) % m];
    }
    ws->r[m] = ws->r[0];
    ws->rorig[m] = ws->rorig[0];
    cumulate(ws, m + 1);
    ln.L = ws->s[m];
    for (size_t q = 0; q < nb; q++) ws->brk[q] -= rot;
  }
  if (emit_anchor(&e, 0)) return -1;
  if (nb == 0) {
    ih_bz_pt tc = center_tangent(&ln, 0, tol, -INFINITY, INFINITY);
    if (fit_piece(&ln, ws, &e, 0, m, tc, scl(tc, -1), tol)) return -1;
  } else {
    ws->brk[nb] = m;
    /* end tangents of pieces may not look across a corner: the open-line estimates */
    ln.closed = 0;
    for (size_t q = 0; q < nb; q++) {
      size_t a = ws->brk[q], b = ws->brk[q + 1];
      if (fit_piece(&ln, ws, &e, a, b, start_tangent(&ln, a, b, tol), end_tangent(&ln, a, b, tol),
                    tol))
        return -1;
    }
  }
  out->v[out->n - 1].flags |= IH_CARTO_CLOSE_POINT;
  return 0;
}

ih_status ih_carto_fit_bezier(const double *xy, size_t n, int closed, double max_error,
                              double corner_angle, ih_carto_vertex **out, size_t *nout,
                              ih_error *err) {
  if (!out || !nout || (n && !xy)) return ih_fail(err, IH_ERR_ARG, "Bezier fit: NULL argument");
  *out = NULL;
  *nout = 0;
  if (closed && n < 4)
    return ih_fail(err, IH_ERR_ARG, "Bezier fit: a closed line needs at least 4 vertices, got %zu", n);
  if (closed && (xy[0] != xy[2 * n - 2] || xy[1] != xy[2 * n - 1]))
    return ih_fail(err, IH_ERR_ARG, "Bezier fit: a closed line must end at its first vertex");
  for (size_t i = 0; i < 2 * n; i++)
    if (!isfinite(xy[i])) return ih_fail(err, IH_ERR_ARG, "Bezier fit: vertex %zu is not finite", i / 2);
  if (!isfinite(max_error) && max_error > 0)
    return ih_fail(err, IH_ERR_ARG, "Bezier fit: the maximum error must be finite");
  ih_bz_ws ws = {0};
  ih_vbuf b = {0};
  int rc = ih__bz_fit(xy, n, closed, max_error, corner_angle, &ws, &b, NULL);
  ih__bz_ws_free(&ws);
  if (rc) {
    free(b.v);
    return ih_fail(err, IH_ERR_NOMEM, "Bezier fit: out of memory (%zu vertices)", n);
  }
  *out = b.v;
  *nout = b.n;
  return IH_OK;
}
