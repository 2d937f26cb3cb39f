/* src/score/scorer.c: repeated scoring of DEMs A against one T for an optimiser
 * (isohyp/score.h, ih_scorer).
 *
 * A re-score after a change of A inside a window:
 *   1. C(A) again, locally when that is provably exact (scorer_lines.c): the raw lines
 *      through the changed cells are re-traced within the box of those lines, and only
 *      they are re-simplified, when they and the lines they replace are farther than
 *      2 epsilon from every other line; otherwise marching squares and the topology-
 *      preserving simplification run on the whole tile (about 0.5 + 0.5 ms at 256 x 256).
 *   2. The sites and the Delaunay triangulation again (about 0.3 ms for 1000 sites).
 *   3. The triangles that differ: a site is "the same" when its position, value and
 *      gradient are bitwise equal; an old triangle survives when its three sites are the
 *      same and the new triangulation has the triangle on them. The natural neighbours of
 *      q are the vertices of the triangles whose circumcircle contains q, so a cell outside
 *      the (closed, widened by one unit) circumdiscs of all vanished and all new triangles
 *      has the same natural neighbours, with the same values and gradients, and therefore
 *      the same Z1 (also on the border and at sites: a hull edge is a chord of its
 *      triangle's circle, a site lies on the circles of its triangles).
 *   4. Z1 at the cells inside those discs only (the fast sweep with a mask); the squared
 *      errors there; the mse summed again over all cells in cell order (as the one-shot
 *      score does); the energy of the new set.
 * The contours are exactly C(A) (test_score_scorer.c compares them vertex for vertex);
 * the score is the one-shot score of the new A up to the rounding of the sweep (the
 * origin of a cavity's constants depends on where the sweep rebuilt it) and the order of
 * the energy sum: within 1e-12 relative (the test checks 1e-9). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "score/score_internal.h"
#include "score/scorer_lines.h"

struct ih_scorer {
  ih_raster T;
  ih_score_options o;
  double min_slope;
  size_t nc;
  float *A, *scratch;
  int have, local;
  sc_lines L;
  sc_sites S;
  double *I, *e2;
  uint8_t *mask;
  size_t updated;
  ih_score last;
  /* the state before the last re-score, for ih_scorer_undo */
  int can_undo;
  sc_lines L_prev;
  sc_sites S_prev;
  size_t box_prev[4]; /* i0, j0, i1, j1 of the samples that changed */
  float *A_prev;      /* their old values, box-sized */
  double *I_prev, *e2_prev; /* old values of the re-evaluated cells (mask) */
  ih_score last_prev;
  size_t updated_prev;
  int local_prev;
};

static void drop_undo(ih_scorer *s) {
  ih__sc_lines_free(&s->L_prev); /* also a copy left by a re-score that failed */
  if (!s->can_undo) return;
  ih__sc_sites_free(&s->S_prev);
  memset(&s->S_prev, 0, sizeof s->S_prev);
  s->can_undo = 0;
}

void ih_scorer_free(ih_scorer *s) {
  if (!s) return;
  ih_raster_free(&s->T);
  free(s->A);
  free(s->scratch);
  drop_undo(s);
  ih__sc_lines_free(&s->L);
  ih__sc_sites_free(&s->S);
  free(s->A_prev);
  free(s->I_prev);
  free(s->e2_prev);
  free(s->I);
  free(s->e2);
  free(s->mask);
  free(s);
}

ih_status ih_scorer_new(const ih_raster *T, const ih_score_options *opt, ih_scorer **out,
                        ih_error *err) {
  *out = NULL;
  ih_score_options d;
  if (!opt) ih_score_options_default(&d), opt = &d;
  double ms;
  ih_status st = ih__sc_check(T, opt, &ms, err);
  if (st) return st;
  ih_scorer *s = calloc(1, sizeof *s);
  if (!s) return ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory");
  s->o = *opt;
  s->o.exact = 0;
  s->min_slope = ms;
  s->nc = T->nx * T->ny;
  st = ih_raster_alloc(&s->T, T->nx, T->ny, T->x0, T->y0, T->dx, T->dy, T->crs_wkt, err);
  if (st) {
    free(s);
    return st;
  }
  s->T.has_nodata = T->has_nodata;
  s->T.nodata = T->nodata;
  memcpy(s->T.z, T->z, s->nc * sizeof *s->T.z);
  s->A = malloc(s->nc * sizeof *s->A);
  s->scratch = malloc(s->nc * sizeof *s->scratch);
  s->I = malloc(s->nc * sizeof *s->I);
  s->e2 = malloc(s->nc * sizeof *s->e2);
  s->mask = malloc(s->nc);
  s->A_prev = malloc(s->nc * sizeof *s->A_prev);
  s->I_prev = malloc(s->nc * sizeof *s->I_prev);
  s->e2_prev = malloc(s->nc * sizeof *s->e2_prev);
  if (!s->A || !s->scratch || !s->I || !s->e2 || !s->mask || !s->A_prev || !s->I_prev ||
      !s->e2_prev) {
    ih_scorer_free(s);
    return ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory (%zu cells)", T->nx * T->ny);
  }
  *out = s;
  return IH_OK;
}

const double *ih_scorer_interpolation(const ih_scorer *s) { return s->I; }
const ih_contour_set *ih_scorer_contours(const ih_scorer *s) { return &s->L.view; }
size_t ih_scorer_cells_updated(const ih_scorer *s) { return s->updated; }
int ih_scorer_last_local(const ih_scorer *s) { return s->local; }

/* Squared errors of the masked cells (all when mask is NULL), then the totals. */
static ih_status finish(ih_scorer *s, const uint8_t *mask, ih_score *out, size_t fallbacks,
                        ih_error *err) {
  double sum = 0;
  size_t cells = 0;
  for (size_t c = 0; c < s->nc; c++) {
    float t = s->T.z[c];
    if (ih_raster_missing(&s->T, t)) {
      s->e2[c] = 0;
      continue;
    }
    if (!mask || mask[c]) {
      double e = (double)t - s->I[c];
      s->e2[c] = e * e;
    }
    sum += s->e2[c];
    cells++;
  }
  if (!cells) return ih_fail(err, IH_ERR_EMPTY, "scorer: the DEM has no valid sample");
  ih_score *r = &s->last;
  memset(r, 0, sizeof *r);
  r->cells = cells;
  r->mse = sum / (double)cells;
  r->energy = ih_score_set_energy(&s->L.view, &s->o);
  r->lambda = s->o.lambda;
  r->S = r->mse + r->lambda * r->energy;
  r->lines = s->L.view.count;
  r->sites = s->S.n;
  r->fallbacks = fallbacks;
  if (out) *out = *r;
  return IH_OK;
}

ih_status ih_scorer_score(ih_scorer *s, const float *A, ih_score *out, ih_error *err) {
  drop_undo(s);
  memcpy(s->A, A, s->nc * sizeof *s->A);
  s->have = 0;
  s->local = 0;
  ih__sc_sites_free(&s->S);
  ih_status st = ih__sc_lines_full(&s->L, &s->T, s->A, &s->o, err);
  if (st) return ih_error_prefix(err, "scorer: contours: ");
  st = ih__sc_sites_build(&s->T, &s->L.view, s->min_slope, &s->S, err);
  if (st) return st;
  size_t fb = 0;
  st = ih__sc_interp_grid(&s->S, 0, NULL, s->I, &fb, err);
  if (st) return st;
  s->updated = s->nc;
  st = finish(s, NULL, out, fb, err);
  if (!st) s->have = 1;
  return st;
}

/* ---- the difference of two triangulations ------------------------------------------- */

static inline uint64_t mix64(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

typedef struct {
  size_t mask;
  uint64_t *key; /* 0 = empty (keys are stored + 1) */
  int32_t *val;
} hmap;

static int hmap_init(hmap *h, size_t n) {
  size_t cap = 16;
  while (cap < 2 * n + 2) cap *= 2;
  h->mask = cap - 1;
  h->key = calloc(cap, sizeof *h->key);
  h->val = malloc(cap * sizeof *h->val);
  return h->key && h->val ? 0 : -1;
}
static void hmap_free(hmap *h) {
  free(h->key);
  free(h->val);
}
static void hmap_put(hmap *h, uint64_t k, int32_t v) {
  k++;
  size_t i = mix64(k) & h->mask;
  while (h->key[i] && h->key[i] != k) i = (i + 1) & h->mask;
  h->key[i] = k;
  h->val[i] = v;
}
static int32_t hmap_get(const hmap *h, uint64_t k) {
  k++;
  size_t i = mix64(k) & h->mask;
  while (h->key[i]) {
    if (h->key[i] == k) return h->val[i];
    i = (i + 1) & h->mask;
  }
  return -1;
}

static inline uint64_t pos_key(int32_t x, int32_t y) {
  return ((uint64_t)(uint32_t)x << 32) | (uint32_t)y;
}
/* A triangle by its three site ids, rotated to start at the smallest (a collision only
 * costs a re-evaluation: a match is checked against the stored triangle). */
static inline uint64_t tri_key(int32_t a, int32_t b, int32_t c) {
  int32_t v[3] = {a, b, c};
  int m = a < b ? (a < c ? 0 : 2) : (b < c ? 1 : 2);
  uint64_t p = (uint32_t)v[m], q = (uint32_t)v[(m + 1) % 3], r = (uint32_t)v[(m + 2) % 3];
  return mix64((p << 32 | q) ^ mix64(r + 0x9e3779b97f4a7c15ULL));
}

static void mark_disc(ih_scorer *s, double cx, double cy, double r2) {
  size_t nx = s->T.nx, ny = s->T.ny;
  double R = sqrt(r2) + 1.0; /* one unit of margin: the closed disc, and rounding */
  double rlo = ceil((cy - R) / IH_SC_UNITS), rhi = floor((cy + R) / IH_SC_UNITS);
  if (rlo < 0) rlo = 0;
  if (rhi > (double)ny - 1) rhi = (double)ny - 1;
  for (double r = rlo; r <= rhi; r++) {
    double dy = r * IH_SC_UNITS - cy, h2 = R * R - dy * dy;
    if (h2 < 0) continue;
    double h = sqrt(h2);
    double ilo = ceil((cx - h) / IH_SC_UNITS), ihi = floor((cx + h) / IH_SC_UNITS);
    if (ilo < 0) ilo = 0;
    if (ihi > (double)nx - 1) ihi = (double)nx - 1;
    if (ilo > ihi) continue;
    size_t j = ny - 1 - (size_t)r;
    memset(s->mask + j * nx + (size_t)ilo, 1, (size_t)(ihi - ilo) + 1);
  }
}

static int same_site(const sc_sites *A, int32_t a, const sc_sites *B, int32_t b) {
  return A->z[a] == B->z[b] && A->gx[a] == B->gx[b] && A->gy[a] == B->gy[b];
}

/* Mark the cells the change from O to N can reach. -1: out of memory. */
static int mark_changes(ih_scorer *s, const sc_sites *O, const sc_sites *N) {
  memset(s->mask, 0, s->nc);
  hmap pos, tri;
  if (hmap_init(&pos, N->n) || hmap_init(&tri, N->ntri)) {
    hmap_free(&pos);
    return -1;
  }
  for (size_t v = 0; v < N->n; v++) hmap_put(&pos, pos_key(N->x[v], N->y[v]), (int32_t)v);
  int32_t *map = malloc((O->n ? O->n : 1) * sizeof *map);
  uint8_t *kept = calloc(N->ntri ? N->ntri : 1, 1);
  if (!map || !kept) {
    free(map), free(kept), hmap_free(&pos), hmap_free(&tri);
    return -1;
  }
  for (size_t v = 0; v < O->n; v++) {
    int32_t w = hmap_get(&pos, pos_key(O->x[v], O->y[v]));
    map[v] = w >= 0 && same_site(O, (int32_t)v, N, w) ? w : -1;
  }
  for (size_t t = 0; t < N->ntri; t++) {
    const int32_t *v = N->tv + 3 * t;
    hmap_put(&tri, tri_key(v[0], v[1], v[2]), (int32_t)t);
  }
  for (size_t t = 0; t < O->ntri; t++) {
    const int32_t *v = O->tv + 3 * t;
    int32_t a = map[v[0]], b = map[v[1]], c = map[v[2]], u = -1;
    if (a >= 0 && b >= 0 && c >= 0) {
      u = hmap_get(&tri, tri_key(a, b, c));
      if (u >= 0) { /* the same triangle (any rotation, same orientation)? */
        const int32_t *w = N->tv + 3 * u;
        int ok = 0;
        for (int r = 0; r < 3 && !ok; r++) ok = w[r] == a && w[(r + 1) % 3] == b && w[(r + 2) % 3] == c;
        if (!ok) u = -1;
      }
    }
    if (u >= 0) kept[u] = 1;
    else mark_disc(s, O->cx[t], O->cy[t], O->r2[t]);
  }
  for (size_t t = 0; t < N->ntri; t++)
    if (!kept[t]) mark_disc(s, N->cx[t], N->cy[t], N->r2[t]);
  free(map), free(kept);
  hmap_free(&pos), hmap_free(&tri);
  return 0;
}

ih_status ih_scorer_rescore(ih_scorer *s, const float *A, size_t col0, size_t row0, size_t cols,
                            size_t rows, ih_score *out, ih_error *err) {
  size_t nx = s->T.nx, ny = s->T.ny;
  if (col0 > nx || row0 > ny || cols > nx - col0 || rows > ny - row0)
    return ih_fail(err, IH_ERR_ARG, "scorer: window %zu+%zu x %zu+%zu outside the %zu x %zu grid",
                   col0, cols, row0, rows, nx, ny);
  drop_undo(s);
  if (!s->have) {
    /* no previous A: the window's values over the scorer's copy is not defined; the caller
     * promised A differs only there, so A is whole */
    return ih_scorer_score(s, A, out, err);
  }
  /* the samples that really changed */
  size_t i0 = nx, i1 = 0, j0 = ny, j1 = 0;
  for (size_t j = row0; j < row0 + rows; j++)
    for (size_t i = col0; i < col0 + cols; i++) {
      float a = A[j * nx + i], b = s->A[j * nx + i];
      if (a == b || (isnan(a) && isnan(b))) continue;
      if (i < i0) i0 = i;
      if (i > i1) i1 = i;
      if (j < j0) j0 = j;
      if (j > j1) j1 = j;
    }
  if (i0 == nx) { /* nothing */
    s->updated = 0;
    s->local = 1;
    if (out) *out = s->last;
    return IH_OK;
  }
  /* keep what an undo needs: the old samples of the box, lines, sites (below), I, e2 */
  size_t bw = i1 - i0 + 1;
  for (size_t j = j0; j <= j1; j++) {
    memcpy(s->A_prev + (j - j0) * bw, s->A + j * nx + i0, bw * sizeof *s->A);
    memcpy(s->A + j * nx + i0, A + j * nx + i0, bw * sizeof *s->A);
  }
  s->box_prev[0] = i0, s->box_prev[1] = j0, s->box_prev[2] = i1, s->box_prev[3] = j1;
  int undo_ok = ih__sc_lines_copy(&s->L_prev, &s->L) == 0;
  s->last_prev = s->last;
  s->updated_prev = s->updated;
  s->local_prev = s->local;
  ih_status st = IH_OK;
  int rc = ih__sc_lines_update(&s->L, &s->T, s->A, s->scratch, i0, j0, i1, j1, &s->o, &st, err);
  s->local = rc == 1;
  if (rc == 0) st = ih__sc_lines_full(&s->L, &s->T, s->A, &s->o, err);
  if (st) {
    s->have = 0;
    return ih_error_prefix(err, "scorer: contours: ");
  }
  sc_sites N;
  st = ih__sc_sites_build(&s->T, &s->L.view, s->min_slope, &N, err);
  if (st) {
    s->have = 0;
    return st;
  }
  if (mark_changes(s, &s->S, &N)) {
    ih__sc_sites_free(&N);
    s->have = 0;
    return ih_fail(err, IH_ERR_NOMEM, "scorer: out of memory");
  }
  if (undo_ok) {
    s->S_prev = s->S;
    s->can_undo = 1;
  } else {
    ih__sc_sites_free(&s->S);
  }
  s->S = N;
  size_t fb = 0, upd = 0;
  for (size_t c = 0; c < s->nc; c++)
    if (s->mask[c]) {
      upd++;
      s->I_prev[c] = s->I[c];
      s->e2_prev[c] = s->e2[c];
    }
  st = ih__sc_interp_grid(&s->S, 0, s->mask, s->I, &fb, err);
  if (st) {
    s->have = 0;
    return st;
  }
  s->updated = upd;
  st = finish(s, s->mask, out, fb, err);
  if (st) drop_undo(s);
  return st;
}

ih_status ih_scorer_undo(ih_scorer *s, ih_score *out, ih_error *err) {
  if (!s->can_undo)
    return ih_fail(err, IH_ERR_ARG, "scorer: nothing to undo (no re-score since the last "
                                    "score or undo, or it changed nothing)");
  size_t nx = s->T.nx, i0 = s->box_prev[0], j0 = s->box_prev[1], i1 = s->box_prev[2],
         j1 = s->box_prev[3], bw = i1 - i0 + 1;
  for (size_t j = j0; j <= j1; j++)
    memcpy(s->A + j * nx + i0, s->A_prev + (j - j0) * bw, bw * sizeof *s->A);
  ih__sc_lines_free(&s->L);
  s->L = s->L_prev;
  memset(&s->L_prev, 0, sizeof s->L_prev);
  ih__sc_sites_free(&s->S);
  s->S = s->S_prev;
  memset(&s->S_prev, 0, sizeof s->S_prev);
  for (size_t c = 0; c < s->nc; c++)
    if (s->mask[c]) s->I[c] = s->I_prev[c], s->e2[c] = s->e2_prev[c];
  s->last = s->last_prev;
  s->updated = s->updated_prev;
  s->local = s->local_prev;
  s->can_undo = 0;
  if (out) *out = s->last;
  return IH_OK;
}
