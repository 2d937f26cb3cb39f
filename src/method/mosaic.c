/* src/method/mosaic.c: ih_method_mosaic(), a contour method over a whole DEM in
 * overlapping windows without seams (include/isohyp/method.h), after the thesis §4.1.2 and
 * figure 4.2: start from the central window and work outward, each window's overlap with
 * finished windows frozen to their values, a smooth step blending into the free interior.
 * Written here because it is the thesis's own scheme; nothing in a library does it.
 *
 * Windows. Window (i, j) covers columns [i·s, i·s + tile) and rows [j·s, j·s + tile) with
 * the step s = tile − overlap, clipped to the DEM; there are 1 + ⌈(nx − tile) / s⌉ of them
 * across (1 when nx <= tile), so the last one is at least overlap + 1 wide. Its core is the
 * window less overlap/2 on every side that has a neighbour: the cores tile the DEM.
 *
 * Order. The centre window is the one whose core holds the DEM's centre cell; ring(W) =
 * |i − ci| + |j − cj|; windows run ring by ring, inside a ring in row-major order.
 *
 * Two arrays: F[c], the value of the first window (in ring order) that covers c, over
 * the whole window (written once, when that window is done), and A, each window's
 * values on its core. Φ(W), the cells of W inside a window of an earlier ring, is the
 * union of W ∩ E over the (at most 8) neighbours E with ring(E) < ring(W). Of Φ(W):
 *   - cells outside W's core (other windows' cores): weight 1, value A[c] when the
 *     core's owner is of an earlier ring (its final value), else F[c];
 *   - cells of W's core within Chebyshev distance 1 of those (its first row / column
 *     next to earlier windows): weight 1, value F[c];
 *   - deeper cells of W's core: value F[c], weight 3u² − 2u³ with
 *     u = 1 − (d − 1) / (blend + 1), d the Euclidean distance to the cells of the first
 *     kind, 0 once u <= 0. The blend stays inside the overlap (blend <= overlap/2 − 1),
 *     where F holds the earlier window's values; the thesis's "smooth step ... close to
 *     the overlap region" needs neighbour values, and beyond the overlap there are none.
 * Cells outside Φ(W) are free. ih_method_tile() sets weight-1 cells to the frozen value
 * exactly. Then every window's own A equals A on its core and on the first row /
 * column of each neighbouring core: for a neighbour's core cell c, either its owner is
 * earlier (W took A[c]) or later; then c is in the owner's first row / column, where
 * the owner took F[c], and W either covered c first (F[c] is W's value) or took F[c]
 * too. test_method_mosaic.c checks this for every window, and that per-window contours
 * on the core plus one row / column meet at every seam.
 *
 * Why the windows of one ring can run in parallel. Two windows overlap only when they
 * are 8-neighbours (overlap < tile / 2: windows two apart are disjoint). 4-neighbours
 * differ in ring by exactly 1, so two windows of one ring that overlap are diagonal,
 * say (i, j) and (i + 1, j ± 1). Their shared cells are also covered by the two other
 * windows of that 2 x 2 block, (i + 1, j) and (i, j ± 1); going from (i, j) to
 * (i + 1, j ± 1) changes |i − ci| by a = ±1 and |j − cj| by b = ±1 with a + b = 0, so one
 * of them is −1 and the matching one of those two windows is in ring − 1. So the windows
 * of one ring share only cells of earlier rings (in Φ of both). Each reads F only in its
 * Φ (cells an earlier ring covered first) and A only at cores of earlier rings, all
 * final before the ring starts; it writes F only outside its Φ (cells no earlier ring
 * covers, so in no other window's Φ of this ring) and A only in its own core (a core
 * of this ring, which this ring's windows read as F, not A). Their results do not
 * depend on which runs first, or on the thread count. (Clipping to the DEM only
 * shrinks the intersections.)
 *
 * The windows' λ (area_lambda, default on; optimize only, the one method whose moves
 * weigh the two terms). Over the whole area, as `isohyp score` and the map see it,
 * S = SSE / N + λ · Σ_lines F, with SSE the squared error summed over the N valid cells of
 * T: the mse is a mean over the area, the energy a sum over its lines. A window scores
 * mse_w + λ · E_w with mse_w = SSE_w / N_w over its own N_w valid cells. A move inside
 * the window that changes SSE by δ and the energy by ΔF changes the area's S by
 * δ / N + λ ΔF and the window's by δ / N_w + λ ΔF: with the caller's λ a window takes
 * energy N / N_w times too cheaply, and over many windows the mosaic's λ·energy rules the
 * area's S (docs/quality.md, "Whole areas"). With λ_w = λ · N / N_w
 * (ih_mosaic_window_lambda) the window's objective is (N / N_w) · (SSE_w / N + λ E_w),
 * the area's S restricted to the window times a positive constant, so every move the
 * window accepts lowers the area's S by the same sign, and the window objectives weighted
 * by N_w / N add up to Σ SSE_w / N + λ Σ E_w: the area's S up to the cells and lines the
 * overlaps count twice. N_w counts the whole window (overlap included), where mse_w is
 * taken; one window (N_w = N) keeps λ. The windows' stats (on_tile) are scored with their
 * λ_w (ih_score.lambda says which).
 * The equality holds for the interpolation a window sees, and that differs from the
 * area's: a window's score pins its four corners to T with ghost sites (score.h), which
 * on sparse contours carry much of its interpolation, so a window can drop or bend a
 * line cheaply that the area needs (method_run.c, best_over_area), and with λ_w it is
 * pushed harder to do so (lasR_bcts_1.laz at 5 m: over the area mse 0.98 with λ_w
 * against 0.48 with λ, 24 lines against 26; docs/quality.md, "Whole areas").
 * ih_method_run therefore runs the mosaic both ways and keeps the better over the area.
 *
 * The caller's pins (ih_mosaic_options.pin / pin_weight, a plan's unit's frozen
 * neighbours, src/cluster/unit_pin.c) join the window's frozen cells: weight 1 always
 * (every window covering such a cell then holds the pin, so the argument above is
 * unchanged), a lower weight only where the window's own weight is lower and not 1.
 *
 * Memory (beyond T and A, the caller's): F (4 bytes a cell); per worker thread a crop
 * of T, frozen values and weights (3 · tile² floats) plus what ih_method_tile()
 * allocates for one tile; per batch of windows in flight (4 · threads at most) their
 * results (tile² floats each). raw and smooth run on the whole DEM instead (smooth: in
 * blocks of 512² cells with the smoothing's radius as halo, exactly the whole-grid
 * values; before that ih_smooth_normals' ~100 bytes per cell, plus a NaN copy of T when T has a nodata
 * marker). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "method/method_internal.h"

void ih_mosaic_options_default(ih_mosaic_options *o) {
  memset(o, 0, sizeof *o);
  o->tile = 256;
  o->overlap = 32;
  o->blend = 15;
  o->threads = 0;
  o->area_lambda = 1;
}

double ih_mosaic_window_lambda(double lambda, size_t area_cells, size_t window_cells) {
  if (!window_cells || !area_cells) return lambda;
  return lambda * (double)area_cells / (double)window_cells;
}

typedef struct win {
  size_t i, j;        /* grid position */
  size_t ring;
  size_t x0, y0, nx, ny;             /* window */
  size_t cx0, cy0, cnx, cny;         /* core */
} win;

typedef struct rect {
  size_t x0, y0, x1, y1; /* window-local, half-open */
} rect;

typedef struct mosaic_job {
  const ih_raster *T;
  const ih_method_options *o;
  const ih_mosaic_options *mo;
  size_t area_cells; /* valid cells of T, for the windows' λ (area_lambda) */
  float *A;
  float *F;         /* every cell's value from the first window (in ring order) covering it */
  size_t step, ov;
  int blend;        /* as used: at most overlap / 2 - 1 */
  win *wins;        /* grid order: wins[j * nwx + i] */
  size_t nwx, nwy;
  size_t *order;    /* processing order -> index into wins */
  /* the batch in flight */
  size_t batch0, batch_n;
  float **out;      /* batch slot -> tile² floats */
  ih_status *st;    /* per slot */
  ih_error *errs;   /* per slot */
  ih_method_stats *stats;
  /* per worker */
  float **crop, **frozen, **weight;
} mosaic_job;

static size_t count_windows(size_t n, size_t t, size_t step) {
  return n <= t ? 1 : 1 + (n - t + step - 1) / step;
}

/* The frozen rectangles of w (window-local), at most 8; returns their number. */
static int frozen_rects(const mosaic_job *J, const win *w, rect *r) {
  int n = 0;
  for (int dj = -1; dj <= 1; dj++)
    for (int di = -1; di <= 1; di++) {
      if (!di && !dj) continue;
      if ((di < 0 && w->i == 0) || (dj < 0 && w->j == 0)) continue;
      size_t i = w->i + (size_t)(ptrdiff_t)di, j = w->j + (size_t)(ptrdiff_t)dj;
      if (i >= J->nwx || j >= J->nwy) continue;
      const win *e = &J->wins[j * J->nwx + i];
      if (e->ring >= w->ring) continue;
      size_t x0 = e->x0 > w->x0 ? e->x0 : w->x0, y0 = e->y0 > w->y0 ? e->y0 : w->y0;
      size_t x1 = e->x0 + e->nx < w->x0 + w->nx ? e->x0 + e->nx : w->x0 + w->nx;
      size_t y1 = e->y0 + e->ny < w->y0 + w->ny ? e->y0 + e->ny : w->y0 + w->ny;
      if (x0 >= x1 || y0 >= y1) continue;
      r[n++] = (rect){x0 - w->x0, y0 - w->y0, x1 - w->x0, y1 - w->y0};
    }
  return n;
}

static int in_rect(const rect *r, size_t x, size_t y) {
  return x >= r->x0 && x < r->x1 && y >= r->y0 && y < r->y1;
}

/* Chebyshev distance in cells from (x, y) to the rectangle; 0 inside. */
static double rect_dcheb(const rect *r, size_t x, size_t y) {
  double dx = x < r->x0 ? (double)(r->x0 - x) : x >= r->x1 ? (double)(x - r->x1 + 1) : 0;
  double dy = y < r->y0 ? (double)(r->y0 - y) : y >= r->y1 ? (double)(y - r->y1 + 1) : 0;
  return dx > dy ? dx : dy;
}

/* The ring of the window whose core holds global cell (x, y). */
static size_t owner_ring(const mosaic_job *J, size_t x, size_t y) {
  size_t h = J->ov / 2, s = J->step;
  size_t i = x < h ? 0 : (x - h) / s, j = y < h ? 0 : (y - h) / s;
  if (i >= J->nwx) i = J->nwx - 1;
  if (j >= J->nwy) j = J->nwy - 1;
  return J->wins[j * J->nwx + i].ring;
}

/* Squared distance in cells from (x, y) to the rectangle; 0 inside. */
static double rect_d2(const rect *r, size_t x, size_t y) {
  double dx = x < r->x0 ? (double)(r->x0 - x) : x >= r->x1 ? (double)(x - r->x1 + 1) : 0;
  double dy = y < r->y0 ? (double)(r->y0 - y) : y >= r->y1 ? (double)(y - r->y1 + 1) : 0;
  return dx * dx + dy * dy;
}

static int run_window(void *ctx, size_t item, int worker) {
  mosaic_job *J = ctx;
  size_t slot = item;
  const win *w = &J->wins[J->order[J->batch0 + item]];
  const ih_raster *T = J->T;
  float *crop = J->crop[worker], *out = J->out[slot];
  size_t n = w->nx * w->ny, nvalid = 0;
  for (size_t y = 0; y < w->ny; y++) {
    const float *src = T->z + (w->y0 + y) * T->nx + w->x0;
    memcpy(crop + y * w->nx, src, w->nx * sizeof *crop);
    for (size_t x = 0; x < w->nx; x++) nvalid += !ih_raster_missing(T, src[x]);
  }
  memset(&J->stats[slot], 0, sizeof J->stats[slot]);
  J->st[slot] = IH_OK;
  if (nvalid == 0) { /* nothing to do: skipped cheaply */
    for (size_t c = 0; c < n; c++) out[c] = NAN;
    return 0;
  }
  rect r[8];
  int nr = frozen_rects(J, w, r);
  float *frozen = NULL, *weight = NULL;
  const float *pin = J->mo->pin, *pin_w = J->mo->pin_weight;
  if (!pin || !pin_w) pin = pin_w = NULL;
  if (nr > 0 || pin) {
    frozen = J->frozen[worker];
    weight = J->weight[worker];
    for (size_t c = 0; c < n; c++) frozen[c] = NAN, weight[c] = 0;
  }
  if (nr > 0) {
    /* the frame (window less core) as 4 strips, and its part in earlier windows */
    size_t cx0 = w->cx0 - w->x0, cx1 = cx0 + w->cnx, cy0 = w->cy0 - w->y0, cy1 = cy0 + w->cny;
    rect strip[4] = {{0, 0, cx0, w->ny}, {cx1, 0, w->nx, w->ny}, {cx0, 0, cx1, cy0},
                     {cx0, cy1, cx1, w->ny}};
    rect fr[32];
    int nf = 0;
    for (int k = 0; k < nr; k++)
      for (int q = 0; q < 4; q++) {
        rect a = {r[k].x0 > strip[q].x0 ? r[k].x0 : strip[q].x0,
                  r[k].y0 > strip[q].y0 ? r[k].y0 : strip[q].y0,
                  r[k].x1 < strip[q].x1 ? r[k].x1 : strip[q].x1,
                  r[k].y1 < strip[q].y1 ? r[k].y1 : strip[q].y1};
        if (a.x0 < a.x1 && a.y0 < a.y1) fr[nf++] = a;
      }
    double b1 = (double)J->blend + 1;
    for (size_t y = 0; y < w->ny; y++)
      for (size_t x = 0; x < w->nx; x++) {
        size_t c = y * w->nx + x, g = (w->y0 + y) * T->nx + w->x0 + x;
        int in_phi = 0;
        for (int k = 0; k < nr && !in_phi; k++) in_phi = in_rect(&r[k], x, y);
        frozen[c] = NAN;
        weight[c] = 0;
        if (!in_phi) continue; /* this window is the first to cover the cell: free */
        if (x < cx0 || x >= cx1 || y < cy0 || y >= cy1) {
          /* another window's core: its owner's value once the owner is done */
          frozen[c] = owner_ring(J, w->x0 + x, w->y0 + y) < w->ring ? J->A[g] : J->F[g];
          weight[c] = 1;
          continue;
        }
        double d2 = INFINITY, dc = INFINITY;
        for (int k = 0; k < nf; k++) {
          double e = rect_d2(&fr[k], x, y), ch = rect_dcheb(&fr[k], x, y);
          if (e < d2) d2 = e;
          if (ch < dc) dc = ch;
        }
        /* the first row / column of the core, which the neighbours' crops share: pinned;
         * then the earlier window's values blend out with a smooth step */
        double u = dc <= 1 ? 1 : 1 - (sqrt(d2) - 1) / b1;
        if (u > 0) {
          frozen[c] = J->F[g];
          weight[c] = u >= 1 ? 1 : (float)(u * u * (3 - 2 * u));
        }
      }
  }
  if (pin) /* the caller's values: weight 1 wins (every window then holds pin there, so the
            * windows agree on it); a blend only where the window's own freezing is not 1 */
    for (size_t y = 0; y < w->ny; y++)
      for (size_t x = 0; x < w->nx; x++) {
        size_t c = y * w->nx + x, g = (w->y0 + y) * T->nx + w->x0 + x;
        float pw = pin_w[g], pv = pin[g];
        if (!(pw > 0) || isnan(pv) || (weight[c] >= 1 && pw < 1) || pw < weight[c]) continue;
        frozen[c] = pv;
        weight[c] = pw >= 1 ? 1 : pw;
      }
  ih_raster tile = *T;
  tile.nx = w->nx;
  tile.ny = w->ny;
  tile.x0 = T->x0 + (double)w->x0 * T->dx;
  tile.y0 = T->y0 - (double)w->y0 * T->dy;
  tile.z = crop;
  tile.crs_wkt = NULL;
  /* optimize's objective per window: the area's S restricted to the window, scaled by
   * N_area / N_w, i.e. λ_w = λ · N_area / N_w (see the header, "The windows' λ") */
  ih_method_options ow = *J->o;
  if (J->mo->area_lambda && ow.method == IH_METHOD_OPTIMIZE)
    ow.score.lambda = ih_mosaic_window_lambda(ow.score.lambda, J->area_cells, nvalid);
  J->st[slot] = ih_method_tile(&tile, &ow, frozen, weight, out, &J->stats[slot], &J->errs[slot]);
  return 0; /* errors are reported in processing order by the caller */
}

static int report(const ih_mosaic_options *mo, size_t done, size_t total) {
  return mo->progress.fn ? mo->progress.fn(mo->progress.user, done, total) : 0;
}

static ih_status fail_tile(ih_error *err, const win *w, size_t index, size_t count) {
  return ih_error_prefix(err, "tile %zu of %zu (columns %zu..%zu, rows %zu..%zu): ", index + 1,
                         count, w->x0, w->x0 + w->nx - 1, w->y0, w->y0 + w->ny - 1);
}

static ih_status tile_done(const ih_mosaic_options *mo, const win *w, size_t index, size_t count,
                           const float *tileA, const ih_method_stats *stats, ih_error *err) {
  if (mo->on_tile) {
    ih_mosaic_tile t = {.index = index, .count = count, .col0 = w->x0, .row0 = w->y0,
                        .nx = w->nx, .ny = w->ny, .core_col0 = w->cx0, .core_row0 = w->cy0,
                        .core_nx = w->cnx, .core_ny = w->cny, .A = tileA};
    if (stats) t.stats = *stats;
    if (mo->on_tile(mo->on_tile_user, &t))
      return ih_fail(err, IH_ERR_CANCELLED, "contour method: cancelled after tile %zu of %zu",
                     index + 1, count);
  }
  if (report(mo, index + 1, count))
    return ih_fail(err, IH_ERR_CANCELLED, "contour method: cancelled after tile %zu of %zu",
                   index + 1, count);
  return IH_OK;
}

/* The processing order: by (ring, row, column), a unique key, so the order is the same
 * whatever the sort (a Shell sort here: qsort has no context argument in C11). */
static void sort_order(size_t *order, const win *wins, size_t n) {
  for (size_t gap = n / 2; gap > 0; gap /= 2)
    for (size_t a = gap; a < n; a++) {
      size_t v = order[a], b = a;
      while (b >= gap) {
        const win *p = &wins[order[b - gap]], *q = &wins[v];
        int greater = p->ring != q->ring ? p->ring > q->ring
                      : p->j != q->j     ? p->j > q->j
                                         : p->i > q->i;
        if (!greater) break;
        order[b] = order[b - gap];
        b -= gap;
      }
      order[b] = v;
    }
}

/* The smoothing in blocks of SMOOTH_BLOCK² cells, each smoothed with a halo of
 * ih_smooth_radius() cells: exactly the whole-grid values (smooth.h), in a working set
 * of one block's scratch (about 100 bytes a cell of (SMOOTH_BLOCK + 2·radius)², 30 MB)
 * instead of 100 bytes a cell of the whole DEM. wbt_compat's in-place scan has no such
 * radius: it runs on the whole DEM. */
#define SMOOTH_BLOCK 512

static ih_status whole_dem(const ih_raster *T, const ih_method_options *o,
                           const ih_mosaic_options *mo, float *A, ih_error *err) {
  size_t n = T->nx * T->ny;
  if (o->method == IH_METHOD_RAW) {
    for (size_t c = 0; c < n; c++) A[c] = ih_raster_missing(T, T->z[c]) ? NAN : T->z[c];
    return IH_OK;
  }
  ih_smooth_options so = o->smooth;
  so.threads = mo->threads;
  const size_t R = (size_t)ih_smooth_radius(&so);
  const int blocks = !so.wbt_compat && (T->nx > SMOOTH_BLOCK + 2 * R || T->ny > SMOOTH_BLOCK + 2 * R);
  if (!blocks) {
    const float *in = T->z;
    float *copy = NULL;
    if (T->has_nodata) {
      copy = malloc(n * sizeof *copy);
      if (!copy)
        return ih_fail(err, IH_ERR_NOMEM, "smoothing: out of memory for a %zu x %zu DEM", T->nx,
                       T->ny);
      for (size_t c = 0; c < n; c++) copy[c] = ih_raster_missing(T, T->z[c]) ? NAN : T->z[c];
      in = copy;
    }
    ih_status rc = ih_smooth_normals(in, T->nx, T->ny, T->dx, &so, A, err);
    free(copy);
    if (!rc) ih__method_clamp(A, T, ih__method_bound(o));
    return rc;
  }
  const size_t W = SMOOTH_BLOCK + 2 * R;
  float *in = malloc(W * W * sizeof *in), *out = malloc(W * W * sizeof *out);
  ih_smooth_workspace *ws = ih_smooth_workspace_new();
  ih_status rc = IH_OK;
  if (!in || !out || !ws)
    rc = ih_fail(err, IH_ERR_NOMEM, "smoothing: out of memory for a %zu x %zu block", W, W);
  for (size_t by = 0; !rc && by < T->ny; by += SMOOTH_BLOCK)
    for (size_t bx = 0; !rc && bx < T->nx; bx += SMOOTH_BLOCK) {
      size_t cnx = T->nx - bx < SMOOTH_BLOCK ? T->nx - bx : SMOOTH_BLOCK;
      size_t cny = T->ny - by < SMOOTH_BLOCK ? T->ny - by : SMOOTH_BLOCK;
      size_t x0 = bx > R ? bx - R : 0, y0 = by > R ? by - R : 0;
      size_t x1 = bx + cnx + R < T->nx ? bx + cnx + R : T->nx;
      size_t y1 = by + cny + R < T->ny ? by + cny + R : T->ny;
      size_t wx = x1 - x0, wy = y1 - y0, valid = 0;
      for (size_t y = 0; y < wy; y++)
        for (size_t x = 0; x < wx; x++) {
          float v = T->z[(y0 + y) * T->nx + x0 + x];
          int missing = ih_raster_missing(T, v);
          in[y * wx + x] = missing ? NAN : v;
          valid += !missing;
        }
      if (!valid) /* nothing to smooth: NaN stays NaN */
        for (size_t c = 0; c < wx * wy; c++) out[c] = NAN;
      else
        rc = ih_smooth_normals_ws(ws, in, wx, wy, T->dx, &so, out, err);
      for (size_t y = 0; !rc && y < cny; y++)
        memcpy(A + (by + y) * T->nx + bx, out + (by - y0 + y) * wx + (bx - x0),
               cnx * sizeof *A);
    }
  ih_smooth_workspace_free(ws);
  free(in);
  free(out);
  /* the vertical bound, cell by cell: a pointwise map of T and the whole-grid values, so
   * the blocks stay seamless */
  if (!rc) ih__method_clamp(A, T, ih__method_bound(o));
  return rc;
}

ih_status ih_method_mosaic(const ih_raster *T, const ih_method_options *o,
                           const ih_mosaic_options *mo_in, float *A, ih_error *err) {
  ih_mosaic_options mo_def;
  if (!mo_in) {
    ih_mosaic_options_default(&mo_def);
    mo_in = &mo_def;
  }
  const ih_mosaic_options *mo = mo_in;
  ih_status rc = ih_method_options_check(o, err);
  if (rc) return rc;
  if (mo->tile < 16 || mo->tile > 65536)
    return ih_fail(err, IH_ERR_ARG, "mosaic: tile %d out of range 16..65536", mo->tile);
  if (mo->overlap < 2 || mo->overlap % 2 || 2 * mo->overlap >= mo->tile)
    return ih_fail(err, IH_ERR_ARG, "mosaic: overlap %d: wants an even number >= 2 below tile/2 (%d)",
                   mo->overlap, mo->tile / 2);
  if (mo->blend < 0 || mo->blend > mo->tile)
    return ih_fail(err, IH_ERR_ARG, "mosaic: blend %d out of range 0..%d", mo->blend, mo->tile);
  if (!T || !T->z || T->nx < 1 || T->ny < 1 || !(T->dx > 0) ||
      fabs(T->dx - T->dy) > 1e-9 * T->dx)
    return ih_fail(err, IH_ERR_ARG, "contour method: wants a raster with square pixels");

  size_t t = (size_t)mo->tile, ov = (size_t)mo->overlap, step = t - ov;
  size_t nwx = count_windows(T->nx, t, step), nwy = count_windows(T->ny, t, step);
  size_t count = nwx * nwy;
  win *wins = calloc(count, sizeof *wins);
  size_t *order = malloc(count * sizeof *order);
  if (!wins || !order) {
    free(wins);
    free(order);
    return ih_fail(err, IH_ERR_NOMEM, "mosaic: out of memory for %zu tiles", count);
  }
  size_t ci = 0, cj = 0;
  for (size_t j = 0; j < nwy; j++)
    for (size_t i = 0; i < nwx; i++) {
      win *w = &wins[j * nwx + i];
      w->i = i;
      w->j = j;
      w->x0 = i * step;
      w->y0 = j * step;
      w->nx = (w->x0 + t < T->nx ? w->x0 + t : T->nx) - w->x0;
      w->ny = (w->y0 + t < T->ny ? w->y0 + t : T->ny) - w->y0;
      w->cx0 = i > 0 ? w->x0 + ov / 2 : 0;
      w->cy0 = j > 0 ? w->y0 + ov / 2 : 0;
      w->cnx = (i + 1 < nwx ? w->x0 + t - ov / 2 : T->nx) - w->cx0;
      w->cny = (j + 1 < nwy ? w->y0 + t - ov / 2 : T->ny) - w->cy0;
      if (T->nx / 2 >= w->cx0 && T->nx / 2 < w->cx0 + w->cnx) ci = i;
      if (T->ny / 2 >= w->cy0 && T->ny / 2 < w->cy0 + w->cny) cj = j;
    }
  for (size_t k = 0; k < count; k++) {
    win *w = &wins[k];
    w->ring = (w->i > ci ? w->i - ci : ci - w->i) + (w->j > cj ? w->j - cj : cj - w->j);
    order[k] = k;
  }
  sort_order(order, wins, count);

  int threads = ih_threads_resolve(mo->threads);
  mosaic_job J = {.T = T, .o = o, .mo = mo, .A = A, .wins = wins, .nwx = nwx, .nwy = nwy,
                  .order = order};
  float *buf = NULL;

  if (o->method == IH_METHOD_RAW || o->method == IH_METHOD_SMOOTH) {
    rc = whole_dem(T, o, mo, A, err);
    if (!rc && mo->on_tile) {
      buf = malloc(t * t * sizeof *buf);
      if (!buf) rc = ih_fail(err, IH_ERR_NOMEM, "mosaic: out of memory");
    }
    for (size_t k = 0; !rc && k < count; k++) {
      const win *w = &wins[order[k]];
      if (buf)
        for (size_t y = 0; y < w->ny; y++)
          memcpy(buf + y * w->nx, A + (w->y0 + y) * T->nx + w->x0, w->nx * sizeof *buf);
      rc = tile_done(mo, w, k, count, buf, NULL, err);
    }
    free(buf);
    free(wins);
    free(order);
    return rc;
  }

  /* naive, optimize: window by window. */
  size_t batch = (size_t)threads * 4;
  if (batch > count) batch = count;
  int workers = threads < (int)batch ? threads : (int)batch;
  J.step = step;
  J.ov = ov;
  for (size_t c = 0; c < T->nx * T->ny; c++) J.area_cells += !ih_raster_missing(T, T->z[c]);
  J.blend = mo->blend < (int)ov / 2 - 1 ? mo->blend : (int)ov / 2 - 1;
  J.F = malloc(T->nx * T->ny * sizeof *J.F);
  J.out = calloc(batch, sizeof *J.out);
  J.st = calloc(batch, sizeof *J.st);
  J.errs = calloc(batch, sizeof *J.errs);
  J.stats = calloc(batch, sizeof *J.stats);
  J.crop = calloc((size_t)workers, sizeof *J.crop);
  J.frozen = calloc((size_t)workers, sizeof *J.frozen);
  J.weight = calloc((size_t)workers, sizeof *J.weight);
  int ok = J.F && J.out && J.st && J.errs && J.stats && J.crop && J.frozen && J.weight;
  for (size_t s = 0; ok && s < batch; s++) ok = (J.out[s] = malloc(t * t * sizeof(float))) != NULL;
  for (int w = 0; ok && w < workers; w++)
    ok = (J.crop[w] = malloc(t * t * sizeof(float))) && (J.frozen[w] = malloc(t * t * sizeof(float))) &&
         (J.weight[w] = malloc(t * t * sizeof(float)));
  if (!ok) rc = ih_fail(err, IH_ERR_NOMEM, "mosaic: out of memory for %zu tiles in flight", batch);

  for (size_t k = 0; !rc && k < count;) {
    /* one batch: windows of one ring only */
    size_t ring = wins[order[k]].ring, m = 0;
    while (m < batch && k + m < count && wins[order[k + m]].ring == ring) m++;
    J.batch0 = k;
    J.batch_n = m;
    ih_parallel_for(m, workers, run_window, &J);
    for (size_t s = 0; !rc && s < m; s++) {
      const win *w = &wins[order[k + s]];
      if (J.st[s]) {
        *err = J.errs[s];
        rc = fail_tile(err, w, k + s, count);
        break;
      }
      /* F: the cells no earlier ring covers (this window is their first); A: the core */
      rect r[8];
      int nr = frozen_rects(&J, w, r);
      const float *out = J.out[s];
      for (size_t y = 0; y < w->ny; y++)
        for (size_t x = 0; x < w->nx; x++) {
          int frozen = 0;
          for (int q = 0; q < nr && !frozen; q++) frozen = in_rect(&r[q], x, y);
          if (!frozen) J.F[(w->y0 + y) * T->nx + w->x0 + x] = out[y * w->nx + x];
        }
      for (size_t y = w->cy0; y < w->cy0 + w->cny; y++)
        memcpy(A + y * T->nx + w->cx0, out + (y - w->y0) * w->nx + (w->cx0 - w->x0),
               w->cnx * sizeof *A);
      rc = tile_done(mo, w, k + s, count, out, &J.stats[s], err);
    }
    k += m;
  }

  for (size_t s = 0; J.out && s < batch; s++) free(J.out[s]);
  for (int w = 0; w < workers; w++) {
    if (J.crop) free(J.crop[w]);
    if (J.frozen) free(J.frozen[w]);
    if (J.weight) free(J.weight[w]);
  }
  free(J.F);
  free(J.out);
  free(J.st);
  free(J.errs);
  free(J.stats);
  free(J.crop);
  free(J.frozen);
  free(J.weight);
  free(wins);
  free(order);
  return rc;
}
