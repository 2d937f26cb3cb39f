/* src/contour/simplify.c: Ramer-Douglas-Peucker simplification of a contour set that
 * keeps its topology (thesis §2.3.2.1 and §3.2.2; Ramer 1972, Douglas & Peucker 1973).
 *
 * RDP per line: the vertex farthest from the chord of a range is kept and both halves
 * recurse, until every vertex of a range is within epsilon of its chord (distance to
 * the chord SEGMENT). Rings are first cut at three anchors (vertex 0, the vertex
 * farthest from it, the vertex farthest from the segment between those two) so that
 * they keep at least a triangle.
 *
 * Topology: a chord that RDP would accept is refused, and the range split at its
 * farthest vertex as if it were beyond epsilon, when
 *   (a) it intersects or touches any live segment of any line (the line itself
 *       included) other than at the chord's own two end points, or
 *   (b) a live vertex of another line, or of this line outside the range, lies inside
 *       the region between the chord and the part it replaces (even-odd rule), which
 *       would move that line to the other side of this one without any crossing.
 * Lines are processed one after the other and the index always holds the current
 * drawing (original segments of lines not yet done, chords of the ones done), which is
 * the scheme of JTS/GEOS's TopologyPreservingSimplifier plus the check (b) that it does
 * not make. Marching-squares lines never touch, so (a) and (b) with exact predicates
 * would be exact; the orientation test here is a floating-point one with a forward
 * error bound (Shewchuk's bound, widened): an uncertain sign counts as touching, which
 * can only refuse a chord, never let a crossing through. Coordinates are shifted to the
 * set's south-west corner first so the products stay small.
 *
 * Then ih_contours_simplify drops every line whose extent (the diagonal of its bounding
 * box) is under epsilon: a ring smaller than the tolerance is a point, not a contour (the
 * normal form of a scored set, isohyp/score.h). ih__contours_rdp is the RDP alone, for the
 * incremental scorer, which applies the same rule (ih__polyline_below_tolerance) to its
 * view.
 *
 * The index: a uniform grid of buckets over the set's bounding box; every segment is
 * registered in each bucket its (slightly widened) extent meets, row span by row span.
 * Original segments are in compact arrays (one slot per segment start), chords in
 * linked lists per bucket (one link node per bucket and chord). An entry is live when its start vertex is kept and the next
 * kept vertex is its end (nxt[]).
 *
 * Written here rather than taken from GEOS: GEOS's TopologyPreservingSimplifier does
 * not check (b) and needs a conversion of the whole set to GEOS geometries and back;
 * bench/bench_simplify compares speed and output.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "contour/contour_internal.h"
#include "isohyp/contour.h"

#define DEL UINT32_MAX
#define NONE (UINT32_MAX - 1)

typedef struct chord {
  uint32_t gi, gj;
} chord;

typedef struct clink { /* one chord in one bucket's list */
  int32_t chord, next;
} clink;

typedef struct simp {
  size_t nv;
  double *p;           /* local coordinates, 2 per vertex */
  uint32_t *line_of;   /* vertex -> line */
  uint32_t *nxt;       /* vertex -> next kept vertex, NONE (last), DEL (removed) */
  uint32_t *stamp;     /* vertex (segment start) -> last query that saw it */
  /* grid */
  double cs;
  size_t gw, gh;
  uint32_t *bstart;    /* gw*gh+1 */
  uint32_t *bent;      /* original segments by bucket (their start vertex) */
  int32_t *chead;      /* gw*gh, chord lists (into lk) */
  chord *ch;
  uint32_t *chstamp;
  size_t nch, capch;
  clink *lk;
  size_t nlk, caplk;
  uint32_t query;
  int nomem;
} simp;

/* ---- geometry ---- */

/* Sign of the orientation of (a, b, c): +1 left turn, -1 right, 0 collinear or too
 * close to tell. */
static inline int orient(const double *a, const double *b, const double *c) {
  double l = (b[0] - a[0]) * (c[1] - a[1]);
  double r = (b[1] - a[1]) * (c[0] - a[0]);
  double det = l - r;
  double bound = 1e-14 * (fabs(l) + fabs(r));
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return 0;
}

static inline double dist_seg2(const double *p, const double *a, const double *b) {
  double vx = b[0] - a[0], vy = b[1] - a[1];
  double wx = p[0] - a[0], wy = p[1] - a[1];
  double vv = vx * vx + vy * vy;
  double t = vv > 0 ? (wx * vx + wy * vy) / vv : 0;
  if (t < 0) t = 0;
  else if (t > 1) t = 1;
  double dx = wx - t * vx, dy = wy - t * vy;
  return dx * dx + dy * dy;
}

static inline int same(const double *a, const double *b) { return a[0] == b[0] && a[1] == b[1]; }

/* Does segment (c, d) cross or touch chord (a, b) anywhere but at a shared end point? */
static int conflict(const double *a, const double *b, const double *c, const double *d) {
  int sac = same(a, c), sad = same(a, d), sbc = same(b, c), sbd = same(b, d);
  int ns = sac + sad + sbc + sbd;
  if (ns >= 2) return 1;
  if (ns == 1) {
    const double *s = (sac || sad) ? a : b, *u = (s == a) ? b : a;
    const double *v = (sac || sbc) ? d : c;
    if (orient(s, u, v) != 0) return 0;
    return (u[0] - s[0]) * (v[0] - s[0]) + (u[1] - s[1]) * (v[1] - s[1]) > 0;
  }
  double tol = 1e-12 * (fabs(a[0]) + fabs(a[1]) + fabs(b[0]) + fabs(b[1]) + 1);
  if (fmax(a[0], b[0]) < fmin(c[0], d[0]) - tol || fmax(c[0], d[0]) < fmin(a[0], b[0]) - tol ||
      fmax(a[1], b[1]) < fmin(c[1], d[1]) - tol || fmax(c[1], d[1]) < fmin(a[1], b[1]) - tol)
    return 0;
  int o1 = orient(a, b, c), o2 = orient(a, b, d);
  if (o1 * o2 > 0) return 0;
  int o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o3 * o4 > 0) return 0;
  return 1;
}

/* Is q inside the closed polygon p[a..b] (vertices a, a+1, ..., b, back to a)? */
static int inside(const simp *s, uint32_t ga, uint32_t gb, const double *q) {
  int in = 0;
  const double *P = s->p;
  for (uint32_t g = ga; g <= gb; g++) {
    const double *u = P + 2 * (size_t)g, *v = P + 2 * (size_t)(g == gb ? ga : g + 1);
    if ((u[1] > q[1]) != (v[1] > q[1])) {
      double x = u[0] + (q[1] - u[1]) * (v[0] - u[0]) / (v[1] - u[1]);
      if (q[0] < x) in = !in;
    }
  }
  return in;
}

/* ---- the bucket grid ---- */

/* Calls visit(s, bucket, ctx) for every bucket the segment (a, b) widened by d meets;
 * returns non-zero as soon as visit does. */
typedef int (*visit_fn)(simp *s, size_t bucket, void *ctx);

static int for_buckets(simp *s, const double *a, const double *b, double d, visit_fn visit,
                       void *ctx) {
  double cs = s->cs;
  d += cs * 1e-6;
  double ylo = fmin(a[1], b[1]) - d, yhi = fmax(a[1], b[1]) + d;
  long r0 = (long)floor(ylo / cs), r1 = (long)floor(yhi / cs);
  if (r0 < 0) r0 = 0;
  if (r1 >= (long)s->gh) r1 = (long)s->gh - 1;
  double dy = b[1] - a[1], dx = b[0] - a[0];
  for (long r = r0; r <= r1; r++) {
    double y0 = r * cs - d, y1 = (r + 1) * cs + d;
    double t0 = 0, t1 = 1;
    if (dy != 0) {
      double ta = (y0 - a[1]) / dy, tb = (y1 - a[1]) / dy;
      if (ta > tb) {
        double t = ta;
        ta = tb;
        tb = t;
      }
      if (ta > t0) t0 = ta;
      if (tb < t1) t1 = tb;
      if (t0 > t1) t0 = t1 = (t0 + t1) * 0.5; /* rounding: keep the nearest point */
    }
    double xa = a[0] + t0 * dx, xb = a[0] + t1 * dx;
    double xlo = fmin(xa, xb) - d, xhi = fmax(xa, xb) + d;
    long c0 = (long)floor(xlo / cs), c1 = (long)floor(xhi / cs);
    if (c0 < 0) c0 = 0;
    if (c1 >= (long)s->gw) c1 = (long)s->gw - 1;
    for (long c = c0; c <= c1; c++)
      if (visit(s, (size_t)r * s->gw + (size_t)c, ctx)) return 1;
  }
  return 0;
}

static int count_visit(simp *s, size_t bkt, void *ctx) {
  (void)ctx;
  s->bstart[bkt + 1]++;
  return 0;
}

static int fill_visit(simp *s, size_t bkt, void *ctx) {
  uint32_t g = *(uint32_t *)ctx;
  s->bent[s->bstart[bkt]++] = g;
  return 0;
}

static int chord_visit(simp *s, size_t bkt, void *ctx) {
  int32_t id = *(int32_t *)ctx;
  if (s->nlk == s->caplk) {
    size_t nc = s->caplk ? 2 * s->caplk : 4096;
    clink *nl = nc <= INT32_MAX ? realloc(s->lk, nc * sizeof *nl) : NULL;
    if (!nl) {
      s->nomem = 1;
      return 1;
    }
    s->lk = nl;
    s->caplk = nc;
  }
  s->lk[s->nlk].chord = id;
  s->lk[s->nlk].next = s->chead[bkt];
  s->chead[bkt] = (int32_t)s->nlk++;
  return 0;
}

/* ---- the topology check of one chord ---- */

typedef struct qctx {
  uint32_t line, ga, gb;
  const double *pa, *pb;
  double reach2; /* squared distance within which a vertex may lie in the region */
} qctx;

/* Is segment gi -> gj a problem for the chord? */
static int check_segment(simp *s, const qctx *q, uint32_t gi, uint32_t gj) {
  if (s->line_of[gi] == q->line && gi >= q->ga && gi < q->gb) return 0; /* replaced */
  const double *c = s->p + 2 * (size_t)gi, *d = s->p + 2 * (size_t)gj;
  if (conflict(q->pa, q->pb, c, d)) return 1;
  for (int k = 0; k < 2; k++) {
    const double *v = k ? d : c;
    uint32_t gv = k ? gj : gi;
    if (same(v, q->pa) || same(v, q->pb)) continue;
    if (s->line_of[gv] == q->line && gv > q->ga && gv < q->gb) continue;
    if (dist_seg2(v, q->pa, q->pb) > q->reach2) continue;
    if (inside(s, q->ga, q->gb, v)) return 1;
  }
  return 0;
}

static int query_visit(simp *s, size_t bkt, void *ctx) {
  const qctx *q = ctx;
  for (uint32_t e = s->bstart[bkt], end = s->bstart[bkt + 1]; e < end; e++) {
    uint32_t g = s->bent[e];
    if (s->stamp[g] == s->query) continue;
    s->stamp[g] = s->query;
    if (s->nxt[g] != g + 1) continue; /* not live */
    if (check_segment(s, q, g, g + 1)) return 1;
  }
  for (int32_t li = s->chead[bkt]; li >= 0; li = s->lk[li].next) {
    int32_t id = s->lk[li].chord;
    if (s->chstamp[id] == s->query) continue;
    s->chstamp[id] = s->query;
    const chord *c = &s->ch[id];
    if (s->nxt[c->gi] != c->gj) continue;
    if (check_segment(s, q, c->gi, c->gj)) return 1;
  }
  return 0;
}

static void new_query(simp *s) {
  if (++s->query == 0) { /* wrapped: reset the stamps */
    memset(s->stamp, 0, s->nv * sizeof *s->stamp);
    if (s->nch) memset(s->chstamp, 0, s->nch * sizeof *s->chstamp);
    s->query = 1;
  }
}

static int chord_ok(simp *s, uint32_t line, uint32_t ga, uint32_t gb, double dmax) {
  qctx q = {line, ga, gb, s->p + 2 * (size_t)ga, s->p + 2 * (size_t)gb, 0};
  double reach = dmax * (1 + 1e-9) + s->cs * 1e-9;
  q.reach2 = reach * reach;
  new_query(s);
  return !for_buckets(s, q.pa, q.pb, reach, query_visit, &q);
}

static void accept_chord(simp *s, uint32_t ga, uint32_t gb) {
  for (uint32_t g = ga + 1; g < gb; g++) s->nxt[g] = DEL;
  s->nxt[ga] = gb;
  if (s->nch == s->capch) {
    size_t nc = s->capch ? 2 * s->capch : 4096;
    chord *n1 = realloc(s->ch, nc * sizeof *n1);
    if (n1) s->ch = n1;
    uint32_t *n2 = n1 ? realloc(s->chstamp, nc * sizeof *n2) : NULL;
    if (n2) s->chstamp = n2;
    if (!n1 || !n2 || nc > INT32_MAX) {
      s->nomem = 1;
      return;
    }
    s->capch = nc;
  }
  int32_t id = (int32_t)s->nch++;
  s->ch[id].gi = ga;
  s->ch[id].gj = gb;
  s->chstamp[id] = 0;
  for_buckets(s, s->p + 2 * (size_t)ga, s->p + 2 * (size_t)gb, 0, chord_visit, &id);
}

/* ---- RDP ---- */

typedef struct range {
  uint32_t a, b;
} range;

static void rdp(simp *s, uint32_t line, uint32_t a0, uint32_t b0, double eps, range **stk,
                size_t *cap, size_t *splits) {
  size_t top = 0;
  (*stk)[top++] = (range){a0, b0};
  double eps2 = eps * eps;
  while (top && !s->nomem) {
    range rg = (*stk)[--top];
    if (rg.b - rg.a < 2) continue;
    const double *pa = s->p + 2 * (size_t)rg.a, *pb = s->p + 2 * (size_t)rg.b;
    double dmax2 = -1;
    uint32_t f = rg.a + 1;
    for (uint32_t g = rg.a + 1; g < rg.b; g++) {
      double d2 = dist_seg2(s->p + 2 * (size_t)g, pa, pb);
      if (d2 > dmax2) {
        dmax2 = d2;
        f = g;
      }
    }
    if (dmax2 <= eps2) {
      if (chord_ok(s, line, rg.a, rg.b, sqrt(dmax2))) {
        accept_chord(s, rg.a, rg.b);
        continue;
      }
      (*splits)++;
    }
    if (top + 2 > *cap) {
      size_t nc = 2 * *cap;
      range *ns = realloc(*stk, nc * sizeof *ns);
      if (!ns) {
        s->nomem = 1;
        return;
      }
      *stk = ns;
      *cap = nc;
    }
    (*stk)[top++] = (range){f, rg.b};
    (*stk)[top++] = (range){rg.a, f};
  }
}

ih_status ih__contours_rdp(ih_contour_set *set, double epsilon, ih_simplify_stats *stats,
                           ih_error *err) {
  size_t nv = ih_contour_set_vertices(set);
  if (stats) {
    memset(stats, 0, sizeof *stats);
    stats->vertices_in = stats->vertices_out = nv;
  }
  if (!(epsilon > 0) || nv == 0) return IH_OK;
  if (!isfinite(epsilon)) return ih_fail(err, IH_ERR_ARG, "simplification tolerance %g", epsilon);
  if (nv >= NONE - 1 || set->count >= UINT32_MAX)
    return ih_fail(err, IH_ERR_NOMEM, "%zu contour vertices are too many to simplify at once", nv);
  simp s = {0};
  s.nv = nv;
  ih_status st = IH_OK;
  size_t splits = 0;
  range *stk = NULL;
  s.p = malloc(nv * 2 * sizeof(double));
  s.line_of = malloc(nv * sizeof(uint32_t));
  s.nxt = malloc(nv * sizeof(uint32_t));
  s.stamp = calloc(nv, sizeof(uint32_t));
  if (!s.p || !s.line_of || !s.nxt || !s.stamp) goto nomem;
  /* Local coordinates from the south-west corner of the set. */
  double minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY;
  for (size_t l = 0; l < set->count; l++) {
    const ih_polyline *pl = &set->lines[l];
    for (size_t i = 0; i < pl->n; i++) {
      minx = fmin(minx, pl->xy[2 * i]);
      maxx = fmax(maxx, pl->xy[2 * i]);
      miny = fmin(miny, pl->xy[2 * i + 1]);
      maxy = fmax(maxy, pl->xy[2 * i + 1]);
    }
  }
  {
    size_t g = 0;
    for (size_t l = 0; l < set->count; l++) {
      const ih_polyline *pl = &set->lines[l];
      for (size_t i = 0; i < pl->n; i++, g++) {
        s.p[2 * g] = pl->xy[2 * i] - minx;
        s.p[2 * g + 1] = pl->xy[2 * i + 1] - miny;
        s.line_of[g] = (uint32_t)l;
        s.nxt[g] = i + 1 < pl->n ? (uint32_t)(g + 1) : NONE;
      }
    }
  }
  /* The grid: about two vertices per bucket, at most 4096 x 4096 buckets. */
  double w = maxx - minx, h = maxy - miny, ext = fmax(w, h);
  s.cs = sqrt(fmax(w * h, ext * ext * 1e-6) / ((double)nv / 2 + 1));
  if (s.cs < ext / 4096) s.cs = ext / 4096;
  if (!(s.cs > 0)) s.cs = 1;
  s.gw = (size_t)(w / s.cs) + 1;
  s.gh = (size_t)(h / s.cs) + 1;
  size_t nb = s.gw * s.gh;
  s.bstart = calloc(nb + 1, sizeof(uint32_t));
  s.chead = malloc(nb * sizeof(int32_t));
  if (!s.bstart || !s.chead) goto nomem;
  for (size_t b = 0; b < nb; b++) s.chead[b] = -1;
  for (uint32_t g = 0; g < nv; g++)
    if (s.nxt[g] != NONE) for_buckets(&s, s.p + 2 * (size_t)g, s.p + 2 * (size_t)(g + 1), 0,
                                      count_visit, NULL);
  for (size_t b = 0; b < nb; b++) {
    if ((uint64_t)s.bstart[b + 1] + s.bstart[b] > UINT32_MAX) goto nomem;
    s.bstart[b + 1] += s.bstart[b];
  }
  s.bent = malloc(((size_t)s.bstart[nb] + 1) * sizeof(uint32_t));
  if (!s.bent) goto nomem;
  for (uint32_t g = 0; g < nv; g++)
    if (s.nxt[g] != NONE) for_buckets(&s, s.p + 2 * (size_t)g, s.p + 2 * (size_t)(g + 1), 0,
                                      fill_visit, &g);
  for (size_t b = nb; b > 0; b--) s.bstart[b] = s.bstart[b - 1];
  s.bstart[0] = 0;
  /* RDP, line by line. */
  size_t cap = 256;
  stk = malloc(cap * sizeof *stk);
  if (!stk) goto nomem;
  uint32_t off = 0;
  for (size_t l = 0; l < set->count && !s.nomem; l++) {
    const ih_polyline *pl = &set->lines[l];
    uint32_t n = (uint32_t)pl->n;
    if (!pl->closed) {
      if (n > 2) rdp(&s, (uint32_t)l, off, off + n - 1, epsilon, &stk, &cap, &splits);
    } else if (n > 4) {
      const double *p0 = s.p + 2 * (size_t)off;
      uint32_t f1 = 1, f2 = 0;
      double best = -1;
      for (uint32_t i = 1; i + 1 < n; i++) {
        const double *q = s.p + 2 * (size_t)(off + i);
        double d2 = (q[0] - p0[0]) * (q[0] - p0[0]) + (q[1] - p0[1]) * (q[1] - p0[1]);
        if (d2 > best) {
          best = d2;
          f1 = i;
        }
      }
      best = -1;
      for (uint32_t i = 1; i + 1 < n; i++) {
        if (i == f1) continue;
        double d2 = dist_seg2(s.p + 2 * (size_t)(off + i), p0, s.p + 2 * (size_t)(off + f1));
        if (d2 > best) {
          best = d2;
          f2 = i;
        }
      }
      uint32_t x = f1 < f2 ? f1 : f2, y = f1 < f2 ? f2 : f1;
      rdp(&s, (uint32_t)l, off, off + x, epsilon, &stk, &cap, &splits);
      rdp(&s, (uint32_t)l, off + x, off + y, epsilon, &stk, &cap, &splits);
      rdp(&s, (uint32_t)l, off + y, off + n - 1, epsilon, &stk, &cap, &splits);
    }
    off += n;
  }
  if (s.nomem) goto nomem;
  /* Compact every line to its kept vertices, from the original coordinates. */
  off = 0;
  size_t total = 0;
  for (size_t l = 0; l < set->count; l++) {
    ih_polyline *pl = &set->lines[l];
    uint32_t n = (uint32_t)pl->n, k = 0;
    for (uint32_t g = off; g != NONE; g = s.nxt[g], k++) {
      uint32_t i = g - off;
      pl->xy[2 * k] = pl->xy[2 * i];
      pl->xy[2 * k + 1] = pl->xy[2 * i + 1];
    }
    pl->n = k;
    total += k;
    off += n;
  }
  if (stats) {
    stats->vertices_out = total;
    stats->topology_splits = splits;
  }
  goto done;
nomem:
  st = ih_fail(err, IH_ERR_NOMEM, "no memory to simplify %zu contour vertices", nv);
done:
  free(stk);
  free(s.p);
  free(s.line_of);
  free(s.nxt);
  free(s.stamp);
  free(s.bstart);
  free(s.bent);
  free(s.chead);
  free(s.ch);
  free(s.chstamp);
  free(s.lk);
  return st;
}

int ih__polyline_below_tolerance(const ih_polyline *line, double epsilon) {
  if (!(epsilon > 0)) return 0;
  if (!line->n) return 1;
  double minx = line->xy[0], maxx = minx, miny = line->xy[1], maxy = miny;
  for (size_t i = 1; i < line->n; i++) {
    minx = fmin(minx, line->xy[2 * i]);
    maxx = fmax(maxx, line->xy[2 * i]);
    miny = fmin(miny, line->xy[2 * i + 1]);
    maxy = fmax(maxy, line->xy[2 * i + 1]);
  }
  return hypot(maxx - minx, maxy - miny) < epsilon;
}

ih_status ih_contours_simplify(ih_contour_set *set, double epsilon, ih_simplify_stats *stats,
                               ih_error *err) {
  ih_status st = ih__contours_rdp(set, epsilon, stats, err);
  if (st || !(epsilon > 0)) return st;
  /* drop the specks: lines (their storage stays in the pool) whose extent is under epsilon */
  size_t kept = 0, dropped_vertices = 0;
  for (size_t l = 0; l < set->count; l++) {
    if (ih__polyline_below_tolerance(&set->lines[l], epsilon)) {
      dropped_vertices += set->lines[l].n;
      continue;
    }
    set->lines[kept++] = set->lines[l];
  }
  if (stats) {
    stats->lines_dropped = set->count - kept;
    stats->vertices_out -= dropped_vertices;
  }
  set->count = kept;
  return IH_OK;
}
