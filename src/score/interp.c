/* src/score/interp.c: Sibson's Z1 (thesis eq. 2.9) at every cell centre of the grid, from
 * the sites of sites.c. Two evaluators of the same function:
 *
 * EXACT: ih_tin_natural_neighbors (tin.h: exact predicates, the cavity by depth-first
 * search, Watson's areas) at each cell, cells in serpentine order so that each walk
 * starts next to the previous cell.
 *
 * FAST: the same natural neighbours and areas from a row sweep over circumcircles. The
 * natural neighbours of q are the vertices of its Bowyer–Watson cavity, the triangles
 * whose circumcircle strictly contains q. Along a row of cell centres, the cells inside
 * one circumcircle form an interval, so the cavity only changes where some interval
 * starts or ends: per row, every circle crossing it yields an enter and a leave event,
 * and between events the cavity, its boundary and everything in the areas that does not
 * depend on q stay the same. At an event the cavity's boundary (counter-clockwise, by a
 * depth-first search over the member triangles, as in tin_nn.c) and its per-vertex
 * constants are rebuilt; at every cell only what depends on q is evaluated:
 *   - g_i, the circumcentre of (q, v_i, v_i+1): a vertex of q's Voronoi cell;
 *   - the area q takes from v_i's cell, 2 A_i = g_{i-1} × g_i + g_i × C_{T_i} + K_i
 *     + C_{T_{i-1}} × g_{i-1}, where T_i is the cavity triangle on boundary edge i and K_i
 *     the sum of C_t × C_t' over the consecutive cavity triangles t, t' around v_i (the
 *     polygon g_{i-1}, g_i, C_t1 .. C_tm of Watson 1992 / CGAL / tin_nn.c, split into the
 *     parts that move with q and the part that does not; all relative to the origin O
 *     of the rebuild, so the numbers stay small);
 *   - Z1 from the areas, distances, values and gradients.
 * The circle tests use precomputed circumcircles, exact up to the final rounding (the
 * inputs are integers and every product before the division is exact below 2^53); a test
 * within 1e-11 (relative) of its threshold marks its cell as undecided. Undecided cells,
 * and cells whose cavity fails the disc check (boundary edges = triangles + 2, every
 * member reached once), are handed to the exact query and counted (fallbacks). So both
 * evaluators use the same natural neighbours, except for q within rounding of a
 * circumcircle, where the extra neighbour's coordinate is zero anyway: the values agree
 * to rounding (test_score_z1.c).
 *
 * Special cells, in both: a cell centre on a site takes the site's value; one on the
 * frame's border (the convex hull: the ghosts are its corners and no site lies outside)
 * is interpolated along the hull edge between the two sites bracketing it, with the
 * linear coordinates there (as ih_tin_natural_neighbors reports for IH_NN_HULL_EDGE).
 *
 * Why not the discrete Sibson method (Park et al. 2006): every cell scatters to all cells
 * closer to it than its nearest site, so its cost grows with the square of the distance
 * to the nearest site: with contours 20-100 m apart on 0.5 m cells that is 10^3 to 10^4
 * cells per cell (10^8 per tile), and it is only an approximation; the sweep is exact
 * and costs about the number of natural neighbours per cell.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "score/score_internal.h"

/* ---- the exact evaluator ------------------------------------------------------------- */

static ih_status exact_cell(const sc_sites *S, ih_tin_query *Q, double qx, double qy, double *out,
                            ih_error *err) {
  ih_nn nn;
  ih_status st = ih_tin_natural_neighbors(Q, qx, qy, &nn, err);
  if (st) return ih_error_prefix(err, "score: Z1 at (%g, %g) units: ", qx, qy);
  *out = ih__sc_z1(S, nn.count, nn.site, nn.weight, nn.dist, qx, qy);
  return IH_OK;
}

/* Z1 on the frame's border between the two sites bracketing q along side sd. */
static double border_z1(const sc_sites *S, int sd, double qx, double qy) {
  const int32_t *L = S->side[sd];
  size_t n = S->nside[sd];
  const int32_t *key = sd < 2 ? S->x : S->y;
  double c = sd < 2 ? qx : qy;
  size_t lo = 0, hi = n; /* the last site with key < c */
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if ((double)key[L[mid]] < c) lo = mid;
    else hi = mid;
  }
  if (lo + 1 >= n) lo = n >= 2 ? n - 2 : 0;
  int32_t site[2] = {L[lo], L[lo + 1]};
  double ca = key[site[0]], cb = key[site[1]];
  double w[2], d[2];
  w[0] = (cb - c) / (cb - ca);
  w[1] = 1.0 - w[0];
  d[0] = c - ca;
  d[1] = cb - c;
  return ih__sc_z1(S, 2, site, w, d, qx, qy);
}

/* ---- the fast evaluator --------------------------------------------------------------- */

#define REL_TOL 1e-11

/* An AVX2 build of the per-cell loops, chosen at run time (no FMA: the same bits). */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SC_HAVE_AVX2 1
#endif
/* GCC's -O2 cost model does not vectorise these loops; ask for it (clang does at -O2). */
#if defined(__GNUC__) && !defined(__clang__)
#define SC_VECTORISE __attribute__((optimize("tree-vectorize", "vect-cost-model=dynamic")))
#else
#define SC_VECTORISE
#endif

typedef struct sweep {
  const sc_sites *S;
  size_t nt;
  /* rows of each circle, and the triangles bucketed by first row */
  int32_t *rlo, *rhi, *byrow, *rowstart;
  double *R; /* circumradius */
  int32_t *active;
  size_t nactive;
  /* per row: events bucketed by cell; undecided cells */
  int32_t *evcount, *evstart, *ev; /* ev: t (enter) or ~t (leave) */
  size_t capev;
  uint8_t *undecided;
  /* the cavity's members */
  uint8_t *in;
  int32_t *mem, *pos;
  size_t nmem;
  uint32_t *seen, stamp;
  double *Ksite; /* per site, zero between rebuilds */
  /* the cavity's boundary and constants */
  int good;            /* 1: boundary below is this member set's, 0: rebuild, -1: bad */
  size_t k;
  int32_t *stack, *bnd, *site;
  double ox, oy;       /* origin of the rebuild */
  double *sx, *sy, *sz, *sgx, *sgy; /* per boundary vertex: site data (k + 1) */
  double *ctx, *cty, *ctxp, *ctyp, *K; /* C_{T_i}, C_{T_{i-1}} relative to O; K_i */
  /* per cell, k + 1 each */
  double *rx, *ry, *d2, *gx, *gy, *w, *di, *zi;
  int avx2;
} sweep;

static void sweep_free(sweep *W) {
  void *p[] = {W->R, W->rlo, W->rhi,  W->byrow, W->rowstart, W->active, W->evcount, W->evstart,
               W->ev,  W->undecided, W->in, W->mem, W->pos, W->seen, W->Ksite, W->stack, W->bnd,
               W->site, W->ctx, W->cty, W->K, W->rx, W->ry, W->gx, W->gy, W->w,
               W->sx, W->sy, W->sz, W->sgx, W->sgy, W->ctxp, W->ctyp, W->d2, W->di, W->zi};
  for (size_t i = 0; i < sizeof p / sizeof *p; i++) free(p[i]);
}

static int sweep_init(sweep *W, const sc_sites *S) {
  memset(W, 0, sizeof *W);
  W->S = S;
  size_t nt = S->ntri, nx = S->nx, ny = S->ny, kc = nt + 3;
  W->nt = nt;
  W->rlo = malloc(nt * sizeof *W->rlo);
  W->R = malloc((nt ? nt : 1) * sizeof *W->R);
  if (!W->R) return -1;
  W->rhi = malloc(nt * sizeof *W->rhi);
  W->byrow = malloc(nt * sizeof *W->byrow);
  W->rowstart = calloc(ny + 1, sizeof *W->rowstart);
  W->active = malloc(nt * sizeof *W->active);
  W->evcount = malloc((nx + 1) * sizeof *W->evcount);
  W->evstart = malloc((nx + 2) * sizeof *W->evstart);
  W->capev = 2 * nt + 16;
  W->ev = malloc(W->capev * sizeof *W->ev);
  W->undecided = malloc(nx);
  W->in = calloc(nt, 1);
  W->mem = malloc(nt * sizeof *W->mem);
  W->pos = malloc(nt * sizeof *W->pos);
  W->seen = calloc(nt, sizeof *W->seen);
  W->Ksite = calloc(S->n, sizeof *W->Ksite);
  W->stack = malloc((2 * nt + 8) * sizeof *W->stack);
  W->bnd = malloc(kc * sizeof *W->bnd);
  W->site = malloc(kc * sizeof *W->site);
  W->ctx = malloc(kc * sizeof *W->ctx);
  W->cty = malloc(kc * sizeof *W->cty);
  W->K = malloc(kc * sizeof *W->K);
  W->rx = malloc(kc * sizeof *W->rx);
  W->ry = malloc(kc * sizeof *W->ry);
  W->gx = malloc(kc * sizeof *W->gx);
  W->gy = malloc(kc * sizeof *W->gy);
  W->w = malloc(kc * sizeof *W->w);
  double **more[] = {&W->sx, &W->sy, &W->sz, &W->sgx, &W->sgy, &W->ctxp, &W->ctyp,
                     &W->d2, &W->di, &W->zi};
  for (size_t i = 0; i < sizeof more / sizeof *more; i++)
    if (!(*more[i] = malloc(kc * sizeof **more[i]))) return -1;
#ifdef SC_HAVE_AVX2
  W->avx2 = __builtin_cpu_supports("avx2");
#endif
  if (!W->rlo || !W->rhi || !W->byrow || !W->rowstart || !W->active || !W->evcount ||
      !W->evstart || !W->ev || !W->undecided || !W->in || !W->mem || !W->pos || !W->seen || !W->Ksite ||
      !W->stack || !W->bnd || !W->site || !W->ctx || !W->cty || !W->K || !W->rx || !W->ry ||
      !W->gx || !W->gy || !W->w)
    return -1;
  /* frame rows (y = r * units) each circle can reach, one row of margin either side; the
   * exact interval per row is decided by the circle test */
  for (size_t t = 0; t < nt; t++) {
    double R = sqrt(S->r2[t]);
    W->R[t] = R;
    double lo = floor((S->cy[t] - R) / IH_SC_UNITS) - 1, hi = ceil((S->cy[t] + R) / IH_SC_UNITS) + 1;
    if (lo < 1) lo = 1;
    if (hi > (double)ny - 2) hi = (double)ny - 2;
    W->rlo[t] = (int32_t)lo;
    W->rhi[t] = (int32_t)hi;
    if (lo <= hi) W->rowstart[(size_t)lo + 1]++;
  }
  for (size_t r = 0; r < ny; r++) W->rowstart[r + 1] += W->rowstart[r];
  int32_t *cur = malloc((ny + 1) * sizeof *cur);
  if (!cur) return -1;
  memcpy(cur, W->rowstart, (ny + 1) * sizeof *cur);
  for (size_t t = 0; t < nt; t++)
    if (W->rlo[t] <= W->rhi[t]) W->byrow[cur[W->rlo[t]]++] = (int32_t)t;
  free(cur);
  return 0;
}

/* Circle test of triangle t against q: 1 strictly inside, 0 outside or on, -1 too close
 * to tell. */
static inline int conflict(const sc_sites *S, int32_t t, double qx, double qy) {
  double ex = qx - S->cx[t], ey = qy - S->cy[t];
  double d2 = ex * ex + ey * ey, r2 = S->r2[t];
  double diff = d2 - r2, tol = REL_TOL * (d2 + r2);
  if (diff < -tol) return 1;
  if (diff > tol) return 0;
  return -1;
}

static inline int32_t nxt(int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }

/* The interval [i0, i1] of interior cells of the row at y whose centre is strictly inside
 * circle t (empty: i0 > i1); cells within rounding of the circle are marked undecided. */
static void row_interval(sweep *W, int32_t t, double y, int32_t *pi0, int32_t *pi1) {
  const sc_sites *S = W->S;
  int32_t imax = (int32_t)S->nx - 2;
  double dy = y - S->cy[t], h2 = S->r2[t] - dy * dy;
  double h = h2 > 0 ? sqrt(h2) : 0, cx = S->cx[t];
  double a = ceil((cx - h) / IH_SC_UNITS), b = floor((cx + h) / IH_SC_UNITS);
  if (a < 1) a = 1;
  if (b > imax) b = imax;
  int32_t i0, i1;
  if (a > b) { /* no cell by the estimate: the nearest cell to the centre may still be in */
    double m = nearbyint(cx / IH_SC_UNITS);
    if (m < 1) m = 1;
    if (m > imax) m = imax;
    i0 = i1 = (int32_t)m;
  } else {
    i0 = (int32_t)a;
    i1 = (int32_t)b;
  }
  int c;
  while (i0 <= i1 && (c = conflict(S, t, (double)i0 * IH_SC_UNITS, y)) != 1) {
    if (c < 0) W->undecided[i0] = 1;
    i0++;
  }
  while (i1 >= i0 && (c = conflict(S, t, (double)i1 * IH_SC_UNITS, y)) != 1) {
    if (c < 0) W->undecided[i1] = 1;
    i1--;
  }
  if (i0 > i1) {
    *pi0 = 1, *pi1 = 0;
    return;
  }
  while (i0 > 1 && (c = conflict(S, t, (double)(i0 - 1) * IH_SC_UNITS, y)) != 0) {
    if (c < 0) {
      W->undecided[i0 - 1] = 1;
      break;
    }
    i0--;
  }
  while (i1 < imax && (c = conflict(S, t, (double)(i1 + 1) * IH_SC_UNITS, y)) != 0) {
    if (c < 0) {
      W->undecided[i1 + 1] = 1;
      break;
    }
    i1++;
  }
  *pi0 = i0, *pi1 = i1;
}

static inline void mem_add(sweep *W, int32_t t) {
  if (W->in[t]) return;
  W->in[t] = 1;
  W->pos[t] = (int32_t)W->nmem;
  W->mem[W->nmem++] = t;
}

static inline void mem_remove(sweep *W, int32_t t) {
  if (!W->in[t]) return;
  W->in[t] = 0;
  int32_t p = W->pos[t], last = W->mem[--W->nmem];
  W->mem[p] = last;
  W->pos[last] = p;
}

/* Rebuild the boundary of the member set and its constants, origin (ox, oy). */
static int rebuild(sweep *W, double ox, double oy) {
  const sc_sites *S = W->S;
  W->good = -1;
  if (W->nmem == 0) return -1;
  if (++W->stamp == 0) {
    memset(W->seen, 0, W->nt * sizeof *W->seen);
    W->stamp = 1;
  }
  uint32_t stamp = W->stamp;
  int32_t seed = W->mem[0];
  size_t sn = 0, k = 0, reached = 1;
  double *Ks = W->Ksite;
  W->seen[seed] = stamp;
  for (int i = 2; i >= 0; i--) W->stack[sn++] = 3 * seed + i;
  while (sn) {
    int32_t h = W->stack[--sn];
    int32_t o = S->adj[h];
    if (o >= 0 && W->in[o / 3]) {
      int32_t t = o / 3, t0 = h / 3;
      if (W->seen[t] == stamp) goto bad; /* not a disc */
      W->seen[t] = stamp;
      reached++;
      /* the interior edge h (u -> v) of t0, t across it: going counter-clockwise round v
       * passes from t0 to t, round u from t to t0 */
      double ax = S->cx[t0] - ox, ay = S->cy[t0] - oy, bx = S->cx[t] - ox, by = S->cy[t] - oy;
      double X = ax * by - ay * bx;
      Ks[S->tv[nxt(h)]] += X;
      Ks[S->tv[h]] -= X;
      int32_t o1 = nxt(o);
      W->stack[sn++] = nxt(o1);
      W->stack[sn++] = o1;
    } else {
      if (k >= W->nt + 3) goto bad;
      W->bnd[k++] = h;
    }
  }
  int ok = reached == W->nmem && k == reached + 2;
  for (size_t i = 0; i < k; i++) {
    int32_t h = W->bnd[i], t = h / 3, v = S->tv[h];
    W->site[i] = v;
    W->ctx[i] = S->cx[t] - ox;
    W->cty[i] = S->cy[t] - oy;
    W->K[i] = Ks[v];
    Ks[v] = 0;
    W->sx[i] = S->x[v], W->sy[i] = S->y[v], W->sz[i] = S->z[v];
    W->sgx[i] = S->gx[v], W->sgy[i] = S->gy[v];
  }
  if (!ok) return -1;
  W->k = k;
  W->ox = ox, W->oy = oy;
  for (size_t i = 0; i < k; i++) {
    size_t ip = i == 0 ? k - 1 : i - 1;
    W->ctxp[i] = W->ctx[ip], W->ctyp[i] = W->cty[ip];
  }
  W->site[k] = W->site[0];
  W->sx[k] = W->sx[0], W->sy[k] = W->sy[0];
  W->good = 1;
  return 0;
bad: /* clear what the search added to Ksite */
  for (size_t m = 0; m < W->nmem; m++)
    for (int e = 0; e < 3; e++) Ks[S->tv[3 * W->mem[m] + e]] = 0;
  return -1;
}

/* Z1 at q from the current boundary: elementwise loops over the k boundary vertices
 * (vectorisable: the per-vertex data were gathered into arrays by the rebuild), then the
 * sums in a fixed scalar order, so every build gives the same bits. The areas are left
 * unnormalised (2 A_i): α, Z0 and ζ are ratios, only β needs the total. */
#define SWEEP_Z1_BODY                                                                     \
  {                                                                                       \
    size_t k = W->k;                                                                      \
    double *restrict rx = W->rx, *restrict ry = W->ry, *restrict d2 = W->d2;              \
    double *restrict gx = W->gx, *restrict gy = W->gy, *restrict a = W->w;                \
    const double *restrict sx = W->sx, *restrict sy = W->sy;                              \
    double dqx = qx - W->ox, dqy = qy - W->oy;                                            \
    for (size_t i = 0; i <= k; i++) {                                                     \
      rx[i] = sx[i] - qx;                                                                 \
      ry[i] = sy[i] - qy;                                                                 \
      d2[i] = rx[i] * rx[i] + ry[i] * ry[i];                                              \
    }                                                                                     \
    for (size_t i = 0; i < k; i++) {                                                      \
      double inv = 0.5 / (rx[i] * ry[i + 1] - ry[i] * rx[i + 1]);                         \
      gx[i + 1] = (ry[i + 1] * d2[i] - ry[i] * d2[i + 1]) * inv + dqx;                    \
      gy[i + 1] = (rx[i] * d2[i + 1] - rx[i + 1] * d2[i]) * inv + dqy;                    \
    }                                                                                     \
    gx[0] = gx[k], gy[0] = gy[k];                                                         \
    const double *restrict ctx = W->ctx, *restrict cty = W->cty;                          \
    const double *restrict ctxp = W->ctxp, *restrict ctyp = W->ctyp, *restrict K = W->K;  \
    for (size_t i = 0; i < k; i++)                                                        \
      a[i] = gx[i] * gy[i + 1] - gy[i] * gx[i + 1] + gx[i + 1] * cty[i] -                  \
             gy[i + 1] * ctx[i] + K[i] + ctxp[i] * gy[i] - ctyp[i] * gx[i];               \
    double *restrict di = W->di, *restrict zi = W->zi;                                    \
    const double *restrict sz = W->sz, *restrict sgx = W->sgx, *restrict sgy = W->sgy;    \
    for (size_t i = 0; i < k; i++) {                                                      \
      di[i] = sqrt(d2[i]);                                                                \
      zi[i] = sz[i] - sgx[i] * rx[i] - sgy[i] * ry[i];                                    \
    }                                                                                     \
    double total = 0, swd = 0, swid = 0, swd2 = 0, z0 = 0, zeta = 0;                      \
    for (size_t i = 0; i < k; i++) {                                                      \
      double wid = a[i] / di[i];                                                          \
      total += a[i];                                                                      \
      swd += a[i] * di[i];                                                                \
      swid += wid;                                                                        \
      swd2 += a[i] * d2[i];                                                               \
      z0 += a[i] * sz[i];                                                                 \
      zeta += wid * zi[i];                                                                \
    }                                                                                     \
    double alpha = swd / swid, beta = swd2 / total;                                       \
    return (alpha * (z0 / total) + beta * (zeta / swid)) / (alpha + beta);                \
  }

SC_VECTORISE static double sweep_z1(sweep *W, double qx, double qy) SWEEP_Z1_BODY
#ifdef SC_HAVE_AVX2
SC_VECTORISE __attribute__((target("avx2"))) static double sweep_z1_avx2(sweep *W, double qx,
                                                              double qy) SWEEP_Z1_BODY
#endif

ih_status ih__sc_interp_grid(const sc_sites *S, int exact, const uint8_t *mask, double *out,
                             size_t *fallbacks, ih_error *err) {
  size_t nx = S->nx, ny = S->ny, nfb = 0;
  if (fallbacks) *fallbacks = 0;
  ih_tin_query *Q = NULL;
  ih_status st = ih_tin_query_new(S->tin, &Q, err);
  if (st) return st;
  sweep W;
  int sweep_ok = exact ? 0 : sweep_init(&W, S) == 0;
  if (!exact && !sweep_ok) {
    sweep_free(&W);
    ih_tin_query_free(Q);
    return ih_fail(err, IH_ERR_NOMEM, "score: out of memory");
  }
  /* the border and the sites (both evaluators) */
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      size_t c = j * nx + i;
      if (mask && !mask[c]) continue;
      double qx = (double)i * IH_SC_UNITS, qy = (double)(ny - 1 - j) * IH_SC_UNITS;
      int32_t s = sc_site_at(S, c);
      if (s >= 0) out[c] = S->z[s];
      else if (j == 0 || j == ny - 1 || i == 0 || i == nx - 1)
        out[c] = border_z1(S, j == ny - 1 ? 0 : j == 0 ? 1 : i == 0 ? 2 : 3, qx, qy);
    }
  if (exact) {
    for (size_t j = 1; j + 1 < ny; j++) {
      double qy = (double)(ny - 1 - j) * IH_SC_UNITS;
      for (size_t ii = 1; ii + 1 < nx; ii++) {
        size_t i = (j & 1) ? nx - 1 - ii : ii, c = j * nx + i;
        if ((mask && !mask[c]) || sc_site_at(S, c) >= 0) continue;
        st = exact_cell(S, Q, (double)i * IH_SC_UNITS, qy, &out[c], err);
        if (st) goto done;
      }
    }
    goto done;
  }
  /* the sweep, row by row (frame row r = ny - 1 - j), west to east */
  W.nactive = 0;
  for (size_t r = 1; r + 1 < ny; r++) {
    size_t j = ny - 1 - r;
    double y = (double)r * IH_SC_UNITS;
    /* circles that reach this row */
    size_t na = 0;
    for (size_t a = 0; a < W.nactive; a++)
      if (W.rhi[W.active[a]] >= (int32_t)r) W.active[na++] = W.active[a];
    for (int32_t b = W.rowstart[r]; b < W.rowstart[r + 1]; b++) W.active[na++] = W.byrow[b];
    W.nactive = na;
    /* with a mask: only circles that reach the row's masked span matter (the cavity of a
     * masked cell consists of circles containing it) */
    double xlo = -INFINITY, xhi = INFINITY;
    if (mask) {
      size_t lo = nx, hi = 0;
      for (size_t i = 1; i + 1 < nx; i++)
        if (mask[j * nx + i]) {
          if (lo == nx) lo = i;
          hi = i;
        }
      if (lo == nx) continue;
      xlo = (double)lo * IH_SC_UNITS, xhi = (double)hi * IH_SC_UNITS;
    }
    /* events, bucketed by cell: enter at i0, leave at i1 + 1 */
    memset(W.evcount, 0, (nx + 1) * sizeof *W.evcount);
    memset(W.undecided, 0, nx);
    int32_t *iv = W.stack; /* scratch: 2 per active circle (stack holds 2 nt + 8) */
    for (size_t a = 0; a < na; a++) {
      int32_t i0, i1, t = W.active[a];
      if (mask && (S->cx[t] + W.R[t] < xlo - IH_SC_UNITS || S->cx[t] - W.R[t] > xhi + IH_SC_UNITS)) {
        iv[2 * a] = 1, iv[2 * a + 1] = 0;
        continue;
      }
      row_interval(&W, t, y, &i0, &i1);
      iv[2 * a] = i0, iv[2 * a + 1] = i1;
      if (i0 <= i1) {
        W.evcount[i0]++;
        W.evcount[i1 + 1]++;
      }
    }
    W.evstart[0] = 0;
    for (size_t i = 0; i <= nx; i++) W.evstart[i + 1] = W.evstart[i] + W.evcount[i];
    for (size_t a = 0; a < na; a++) {
      int32_t i0 = iv[2 * a], i1 = iv[2 * a + 1], t = W.active[a];
      if (i0 > i1) continue;
      W.ev[W.evstart[i0] + --W.evcount[i0]] = t;
      W.ev[W.evstart[i1 + 1] + --W.evcount[i1 + 1]] = ~t;
    }
    /* sweep the row */
    for (size_t m = 0; m < W.nmem; m++) W.in[W.mem[m]] = 0;
    W.nmem = 0;
    W.good = 0;
    for (size_t i = 1; i + 1 < nx; i++) {
      int32_t e0 = W.evstart[i], e1 = W.evstart[i + 1];
      for (int32_t e = e0; e < e1; e++) {
        int32_t t = W.ev[e];
        if (t >= 0) mem_add(&W, t);
        else mem_remove(&W, ~t);
      }
      if (e1 > e0) W.good = 0;
      size_t c = j * nx + i;
      if ((mask && !mask[c]) || sc_site_at(S, c) >= 0) continue;
      double qx = (double)i * IH_SC_UNITS;
      if (W.good == 0) rebuild(&W, qx, y);
      if (W.good != 1 || W.undecided[i]) {
        nfb++;
        st = exact_cell(S, Q, qx, y, &out[c], err);
        if (st) goto done;
        continue;
      }
#ifdef SC_HAVE_AVX2
      if (W.avx2) {
        out[c] = sweep_z1_avx2(&W, qx, y);
        continue;
      }
#endif
      out[c] = sweep_z1(&W, qx, y);
    }
  }
done:
  if (fallbacks) *fallbacks = nfb;
  if (!exact) sweep_free(&W);
  ih_tin_query_free(Q);
  return st;
}
