/* src/method/optimize.c: isohyp's optimiser of the full score S_λ(A|T) = mse + λ·energy
 * (thesis eq. 3.1, 4.1), the method the thesis concluded "would be necessary to
 * significantly improve upon current methods" (ch. 6). docs/optimize.md explains the
 * design, the measurements behind it and the alternatives that were tried and dropped.
 *
 * S is not differentiable, and not even continuous (a contour appears or vanishes, a
 * gradient estimate jumps), so this is a derivative-free descent that proposes changes of
 * A and keeps those that lower S, in four phases within a budget of score evaluations:
 *
 *   0. Start: the smoothed DEM (method smooth), or T itself when T's isolines score lower.
 *   1. Trajectories of the naive update (§4.1.3, naive.c): from the best A so far,
 *      `schedules` runs of up to 6 steps A ← A + w_k·G_{r_k}(T − I(C(A))) with G a
 *      Gaussian-like blur (three box means), each run with its own radius/weight schedule;
 *      the best A seen on ANY step is kept, not the last. The naive steps are far from
 *      monotone in S (one step can double the mse, the next halve it), so keeping the
 *      best point of a trajectory is what makes them useful. One-shot scores.
 *   2. Energy repair (local): for every line whose λ·F is large, A is blurred (3x3, twice)
 *      over the line's box and the change kept if S falls. Removes the tiny rings and
 *      kinks that phase 1 leaves.
 *   3. Local corrections: at the cell where the blurred error |G_4(T − I)| is largest
 *      (among cells not yet tried), A gains w·taper·G_4(T − I) over a disc of radius R
 *      (raised-cosine taper, w = 1, else 1/2), kept if S falls; a failed site is not
 *      tried again. Then the energy repair again.
 *   4. Global smoothing steps A + β(box_r(A) − A) kept if S falls.
 * Phases 2 and 3 use the incremental scorer (ih_scorer_rescore) and undo rejected
 * changes with ih_scorer_undo, so a rejected local move costs one local re-score.
 *
 * Determinism: the moves depend only on T, the options and the seed (which jitters the
 * radius R of the local moves; seed 0: no jitter). The evaluation budget, not the clock,
 * ends the search unless time_limit is set. Frozen cells (method.h) are never moved: every
 * change is multiplied by the free weight 1 − weight.
 *
 * The vertical bound (method.h) is a hard constraint: the start lies in the box
 * T ± M (smooth clamped by ih_method_tile, or T), and every proposal of every phase is
 * projected onto the box cell by cell (boxed()) before it is scored, so the search only
 * ever evaluates, and keeps, feasible A (a projected descent; docs/optimize.md).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "method/method_internal.h"

typedef struct {
  const ih_raster *T;
  const ih_method_options *o;
  const float *weight;
  const unsigned char *valid;
  size_t nx, ny, n;
  ih_scorer *sc;
  float *A, *B, *D;
  float *I_best; /* I(C(A)) of the best A of the start and phase 1 (one-shot scores) */
  ih_score cur;
  ih_method_stats *st;
  double t0;
  uint64_t rng;
  double work; /* the budget spent, in whole-tile scores (see budget_left) */
  double bound; /* M, the vertical bound in z units (INFINITY: none) */
} opt_ctx;

/* The budget counts whole-tile scores: a one-shot score costs 1, a local re-score 1/4
 * plus 3/4 of the share of the cells it re-evaluated (its cost is mostly the Z1 sweep over
 * those cells; on sparse contours the triangles are large and a local change reaches far).
 * The count depends only on the data, so the search stays deterministic while its time
 * stays nearly the same from tile to tile. */
static int budget_left(const opt_ctx *c) {
  if (c->work >= (double)c->o->optimize.max_evaluations) return 0;
  if (c->o->optimize.time_limit > 0 && ih_now_seconds() - c->t0 > c->o->optimize.time_limit)
    return 0;
  return 1;
}

/* How much of a change cell i takes: 0 for frozen or missing cells. */
static double free_w(const opt_ctx *c, size_t i) {
  if (!c->valid[i]) return 0;
  if (!c->weight) return 1;
  double w = c->weight[i];
  return w >= 1 ? 0 : w <= 0 ? 1 : 1 - w;
}

/* v projected onto [T_i − M, T_i + M] (v itself when there is no bound, and on frozen
 * cells, whose values are the caller's: the mosaic's come from bounded neighbours). */
static float boxed(const opt_ctx *c, size_t i, float v) {
  if (!isfinite(c->bound) || (c->weight && c->weight[i] >= 1)) return v;
  double t = c->T->z[i], lo = t - c->bound, hi = t + c->bound;
  return v < lo ? (float)lo : v > hi ? (float)hi : v;
}

static double urand(opt_ctx *c) { /* xorshift64* */
  c->rng ^= c->rng >> 12;
  c->rng ^= c->rng << 25;
  c->rng ^= c->rng >> 27;
  return (double)((c->rng * 0x2545F4914F6CDD1DULL) >> 11) / 9007199254740992.0;
}

/* out = G_r(T - I): the error blurred by three box means of radius max(1, r/2) cells. */
static ih_status blurred_error(const opt_ctx *c, const float *If, const double *Id, double r,
                               float *out, ih_error *err) {
  for (size_t i = 0; i < c->n; i++)
    out[i] = c->valid[i] ? (float)(c->T->z[i] - (If ? (double)If[i] : Id[i])) : NAN;
  int rr = (int)lround(r / 2);
  if (rr < 1) rr = 1;
  ih_status rc = IH_OK;
  for (int pass = 0; pass < 3 && !rc; pass++) rc = ih_box_mean(out, c->nx, c->ny, rr, out, 1, err);
  return rc;
}

/* B equals A except in the window; score B there; keep (A = B) or undo (B = A). */
static ih_status try_local(opt_ctx *c, size_t x0, size_t y0, size_t x1, size_t y1, int *accepted,
                           ih_error *err) {
  *accepted = 0;
  ih_score s;
  ih_status rc = ih_scorer_rescore(c->sc, c->B, x0, y0, x1 - x0, y1 - y0, &s, err);
  c->st->evaluations++;
  c->work += 0.25 + 0.75 * (double)ih_scorer_cells_updated(c->sc) / (double)c->n;
  if (rc) return rc;
  if (s.S < c->cur.S) {
    for (size_t y = y0; y < y1; y++)
      memcpy(c->A + y * c->nx + x0, c->B + y * c->nx + x0, (x1 - x0) * sizeof *c->A);
    c->cur = s;
    *accepted = 1;
    c->st->steps++;
    return IH_OK;
  }
  for (size_t y = y0; y < y1; y++)
    memcpy(c->B + y * c->nx + x0, c->A + y * c->nx + x0, (x1 - x0) * sizeof *c->A);
  /* nothing to undo when no sample changed; then (or when the scorer could not keep the
   * undo copy) re-scoring the old window is a no-op or the slow way back */
  if (ih_scorer_undo(c->sc, NULL, NULL) != IH_OK)
    rc = ih_scorer_rescore(c->sc, c->A, x0, y0, x1 - x0, y1 - y0, &s, err);
  return rc;
}

/* Clip [x0, x1) x [y0, y1) to the grid. */
static void clip_box(const opt_ctx *c, long *x0, long *y0, long *x1, long *y1) {
  if (*x0 < 0) *x0 = 0;
  if (*y0 < 0) *y0 = 0;
  if (*x1 > (long)c->nx) *x1 = (long)c->nx;
  if (*y1 > (long)c->ny) *y1 = (long)c->ny;
}

typedef struct {
  double f;
  long x0, y0, x1, y1;
} line_box;

static int cmp_box(const void *a, const void *b) {
  const line_box *p = a, *q = b;
  if (p->f != q->f) return p->f > q->f ? -1 : 1;
  if (p->y0 != q->y0) return p->y0 < q->y0 ? -1 : 1;
  return (p->x0 > q->x0) - (p->x0 < q->x0);
}

/* Phase 2: blur A over the box of each line with a large λF, largest first. */
static ih_status energy_repair(opt_ctx *c, ih_error *err) {
  const ih_contour_set *cs = ih_scorer_contours(c->sc);
  size_t m = cs->count, k = 0;
  if (!m) return IH_OK;
  line_box *bx = malloc(m * sizeof *bx);
  if (!bx) return ih_fail(err, IH_ERR_NOMEM, "optimize: out of memory");
  const double res = c->T->dx;
  const int pad = 3;
  for (size_t l = 0; l < m; l++) {
    const ih_polyline *p = &cs->lines[l];
    double F = ih_score_line_energy(p, &c->o->score); /* 0 for a dot (score.h) */
    if (c->o->score.lambda * F < 1e-4 * c->cur.S) continue;
    double xa = INFINITY, xb = -INFINITY, ya = INFINITY, yb = -INFINITY;
    for (size_t v = 0; v < p->n; v++) {
      double x = (p->xy[2 * v] - c->T->x0) / res - 0.5, y = (c->T->y0 - p->xy[2 * v + 1]) / res - 0.5;
      xa = fmin(xa, x), xb = fmax(xb, x), ya = fmin(ya, y), yb = fmax(yb, y);
    }
    line_box b = {F, (long)floor(xa) - pad, (long)floor(ya) - pad, (long)ceil(xb) + pad + 1,
                  (long)ceil(yb) + pad + 1};
    clip_box(c, &b.x0, &b.y0, &b.x1, &b.y1);
    if (b.x1 - b.x0 > 96 || b.y1 - b.y0 > 96 || b.x1 <= b.x0 || b.y1 <= b.y0) continue;
    bx[k++] = b;
  }
  qsort(bx, k, sizeof *bx, cmp_box);
  ih_status rc = IH_OK;
  for (size_t i = 0; i < k && budget_left(c) && !rc; i++) {
    const line_box *b = &bx[i];
    /* two 3x3 means within the box: A -> D (pass 1) -> B (pass 2); outside the box the
     * neighbours are A's */
    for (int rep = 0; rep < 2; rep++)
      for (long y = b->y0; y < b->y1; y++)
        for (long x = b->x0; x < b->x1; x++) {
          size_t i0 = (size_t)y * c->nx + (size_t)x;
          if (!c->valid[i0]) continue;
          double s = 0;
          int cnt = 0;
          for (long yy = y - 1; yy <= y + 1; yy++)
            for (long xx = x - 1; xx <= x + 1; xx++) {
              if (xx < 0 || yy < 0 || xx >= (long)c->nx || yy >= (long)c->ny) continue;
              int inside = xx >= b->x0 && xx < b->x1 && yy >= b->y0 && yy < b->y1;
              float v = (rep && inside ? c->D : c->A)[(size_t)yy * c->nx + (size_t)xx];
              if (!isnan(v)) s += v, cnt++;
            }
          float mean = (float)(s / cnt);
          if (rep == 0) c->D[i0] = mean;
          else c->B[i0] = boxed(c, i0, (float)(c->A[i0] + free_w(c, i0) * (mean - c->A[i0])));
        }
    int acc;
    rc = try_local(c, (size_t)b->x0, (size_t)b->y0, (size_t)b->x1, (size_t)b->y1, &acc, err);
  }
  free(bx);
  return rc;
}

/* Phase 1. A (and c->cur) become the best A seen; the scorer is then set to it. */
static ih_status trajectories(opt_ctx *c, ih_error *err) {
  /* radius r_0 in cells, weight w_0, radius factor per step; the weight falls by 0.7 */
  static const double sched[][3] = {{16, 1, 0.5}, {8, 1, 0.5}, {32, 1, 0.5},
                                    {16, 0.6, 0.5}, {8, 0.6, 0.7}, {4, 0.6, 0.7}};
  const size_t nsched = (size_t)c->o->optimize.schedules < sizeof sched / sizeof *sched
                            ? (size_t)c->o->optimize.schedules
                            : sizeof sched / sizeof *sched;
  float *cur = malloc(c->n * sizeof *cur), *I = malloc(c->n * sizeof *I);
  ih_status rc = IH_OK;
  if (!cur || !I) {
    rc = ih_fail(err, IH_ERR_NOMEM, "optimize: out of memory");
    goto out;
  }
  for (size_t k = 0; k < nsched && budget_left(c) && !rc; k++) {
    /* each run starts from the best A so far, whose I is kept */
    memcpy(cur, c->A, c->n * sizeof *cur);
    memcpy(I, c->I_best, c->n * sizeof *I);
    ih_score sc;
    double r = sched[k][0], w = sched[k][1];
    for (int step = 0; step < 6 && !rc && budget_left(c); step++) {
      rc = blurred_error(c, I, NULL, r, c->D, err);
      if (rc) break;
      for (size_t i = 0; i < c->n; i++)
        if (!isnan(c->D[i])) cur[i] = boxed(c, i, cur[i] + (float)(w * free_w(c, i) * c->D[i]));
      rc = ih_score_dem(c->T, cur, &c->o->score, &sc, I, err);
      c->st->evaluations++, c->work += 1;
      if (!rc && sc.S < c->cur.S) {
        c->cur = sc;
        memcpy(c->A, cur, c->n * sizeof *cur);
        memcpy(c->I_best, I, c->n * sizeof *I);
      }
      r *= sched[k][2];
      w *= 0.7;
    }
  }
out:
  free(cur);
  free(I);
  if (!rc) rc = ih_scorer_score(c->sc, c->A, &c->cur, err);
  c->st->evaluations++, c->work += 1;
  return rc;
}

/* Phase 3. */
static ih_status local_corrections(opt_ctx *c, ih_error *err) {
  unsigned char *tried = calloc(c->n, 1);
  if (!tried) return ih_fail(err, IH_ERR_NOMEM, "optimize: out of memory");
  ih_status rc = IH_OK;
  static const double ws[] = {1.0, 0.5};
  while (budget_left(c) && !rc) {
    rc = blurred_error(c, NULL, ih_scorer_interpolation(c->sc), 8, c->D, err);
    if (rc) break;
    size_t bi = 0;
    double bv = 0;
    for (size_t i = 0; i < c->n; i++) {
      double v = isnan(c->D[i]) || tried[i] ? 0 : fabs(c->D[i]) * free_w(c, i);
      if (v > bv) bv = v, bi = i;
    }
    if (bv < 0.02 * c->o->score.interval) break; /* nothing left worth a move */
    long R = c->o->optimize.seed ? (long)lround(24 * (0.75 + 0.5 * urand(c))) : 24;
    long px = (long)(bi % c->nx), py = (long)(bi / c->nx);
    long x0 = px - R, x1 = px + R + 1, y0 = py - R, y1 = py + R + 1;
    clip_box(c, &x0, &y0, &x1, &y1);
    int acc = 0;
    for (int wi = 0; wi < 2 && !acc && budget_left(c) && !rc; wi++) {
      for (long y = y0; y < y1; y++)
        for (long x = x0; x < x1; x++) {
          size_t i = (size_t)y * c->nx + (size_t)x;
          double d = sqrt((double)((x - px) * (x - px) + (y - py) * (y - py))) / (double)R;
          double taper = d >= 1 ? 0 : 0.5 + 0.5 * cos(IH_PI * d);
          if (!isnan(c->D[i]))
            c->B[i] = boxed(c, i, c->A[i] + (float)(ws[wi] * taper * free_w(c, i) * c->D[i]));
        }
      rc = try_local(c, (size_t)x0, (size_t)y0, (size_t)x1, (size_t)y1, &acc, err);
    }
    if (!acc)
      for (long y = py - R / 2; y <= py + R / 2; y++)
        for (long x = px - R / 2; x <= px + R / 2; x++)
          if (x >= 0 && y >= 0 && x < (long)c->nx && y < (long)c->ny)
            tried[(size_t)y * c->nx + (size_t)x] = 1;
  }
  free(tried);
  return rc;
}

/* Phase 4. */
static ih_status global_smoothing(opt_ctx *c, ih_error *err) {
  static const double sm[][2] = {{2, 1.0}, {2, 0.5}, {4, 0.5}, {1, 1.0}};
  for (size_t k = 0; k < sizeof sm / sizeof *sm && budget_left(c); k++) {
    ih_status rc = ih_box_mean(c->A, c->nx, c->ny, (int)sm[k][0], c->D, 1, err);
    if (rc) return rc;
    for (size_t i = 0; i < c->n; i++)
      c->B[i] = isnan(c->D[i]) ? c->A[i]
                               : boxed(c, i, c->A[i] + (float)(sm[k][1] * free_w(c, i) *
                                                                (c->D[i] - c->A[i])));
    ih_score sc;
    rc = ih_score_dem(c->T, c->B, &c->o->score, &sc, NULL, err);
    c->st->evaluations++, c->work += 1;
    if (rc) return rc;
    if (sc.S < c->cur.S) memcpy(c->A, c->B, c->n * sizeof *c->A), c->cur = sc;
  }
  return IH_OK;
}

ih_status ih__method_optimize_run(const ih_raster *T, const ih_method_options *o,
                                  const float *frozen, const float *weight,
                                  const unsigned char *valid, float *A, ih_method_stats *st,
                                  ih_error *err) {
  opt_ctx c;
  memset(&c, 0, sizeof c);
  c.T = T, c.o = o, c.weight = weight, c.valid = valid;
  c.nx = T->nx, c.ny = T->ny, c.n = T->nx * T->ny, c.A = A, c.st = st;
  c.t0 = ih_now_seconds();
  c.rng = o->optimize.seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL;
  c.bound = ih__method_bound(o);
  ih_status rc = ih_scorer_new(T, &o->score, &c.sc, err);
  if (rc) return ih_error_prefix(err, "optimize method: ");
  c.B = malloc(c.n * sizeof *c.B);
  c.D = malloc(c.n * sizeof *c.D);
  c.I_best = malloc(c.n * sizeof *c.I_best);
  if (!c.B || !c.D || !c.I_best) {
    rc = ih_fail(err, IH_ERR_NOMEM, "optimize: out of memory for a %zu x %zu tile", c.nx, c.ny);
    goto out;
  }
  /* 0. the start: smooth (A as given), or T (pinned) when it scores lower */
  rc = ih_score_dem(T, A, &o->score, &c.cur, c.I_best, err);
  st->evaluations++, c.work += 1;
  if (rc) goto out;
  memcpy(c.B, T->z, c.n * sizeof *c.B);
  ih__method_pin(c.B, frozen, weight, valid, c.n);
  ih_score raw;
  rc = ih_score_dem(T, c.B, &o->score, &raw, c.D, err);
  st->evaluations++, c.work += 1;
  if (rc) goto out;
  if (raw.S < c.cur.S) {
    memcpy(A, c.B, c.n * sizeof *A), c.cur = raw;
    memcpy(c.I_best, c.D, c.n * sizeof *c.I_best);
  }
  st->start = c.cur;
  rc = trajectories(&c, err);
  if (!rc) memcpy(c.B, c.A, c.n * sizeof *c.B), rc = energy_repair(&c, err);
  if (!rc) rc = local_corrections(&c, err);
  if (!rc) rc = energy_repair(&c, err);
  if (!rc) rc = global_smoothing(&c, err);
  st->end = c.cur;
out:
  ih_scorer_free(c.sc);
  free(c.B);
  free(c.D);
  free(c.I_best);
  if (rc) ih_error_prefix(err, "optimize method: ");
  return rc;
}
