/* src/method/smooth.c: feature-preserving normal-field smoothing of a DEM (FPDEMS,
 * Lindsay et al. 2019; see include/isohyp/smooth.h for the method and the options).
 *
 * Written here rather than taken from WhiteboxTools (Rust, MIT) because isohyp is C with
 * no Rust toolchain in its build, because it smooths 256-cell tiles with overlap, which
 * wants a tile-local (Jacobi) update, and because the steps are short. The steps follow
 * WhiteboxTools' feature_preserving_smoothing.rs: the same normal representation (a, b, 1)
 * (averaged as (a, b), compared by the cosine of the 3D angle), the same weight
 * (cos θ - cos θt)^2, the same plane update over the 8 neighbours without the centre, the
 * same max_diff rule; the differences (update order, missing 3x3 neighbours) are options.
 *
 * Layout: each stage is a pass over rows run with ih_parallel_for, every cell written by
 * exactly one item and computed in a fixed order, so the result does not depend on the
 * thread count. The window pass (stage 2, filter^2 neighbours a cell, most of the cost)
 * runs 8 centres at a time on zero-padded planes with vector extensions, in an AVX2 and a
 * baseline build of the same code chosen at run time (the same bits either way: no FMA,
 * the same operations in the same order). The update weights depend only on the smoothed
 * normals, so they are computed once (stage 3) and each iteration is an 8-tap stencil.
 * All scratch memory is one block, kept in an ih_smooth_workspace between calls if the
 * caller wants.
 */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "isohyp/parallel.h"
#include "isohyp/smooth.h"

void ih_smooth_options_default(ih_smooth_options *opt) {
  opt->filter = 15;
  opt->threshold_deg = 15.0;
  opt->iterations = 3;
  opt->max_diff = INFINITY;
  opt->wbt_compat = 0;
  opt->midpoint = 0;
  opt->threads = 0;
}

int ih_smooth_radius(const ih_smooth_options *opt) {
  ih_smooth_options d;
  if (!opt) {
    ih_smooth_options_default(&d);
    opt = &d;
  }
  return opt->iterations > 0 ? opt->filter / 2 + 1 + opt->iterations : 0;
}

/* 3x3 neighbours k = 0..7: NW N NE W E SW S SE; the opposite of k is 7 - k. */
static const int NB_DR[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
static const int NB_DC[8] = {-1, 0, 1, -1, 1, -1, 0, 1};

typedef struct {
  const float *in;
  size_t nx, ny;
  double res;
  int half, wbt, midpoint;
  float cos_t;
  double max_diff;
  /* stage 1: Horn normals (a, b) and their unit vectors; valid = 1 for data cells; padded
   * planes of W = nx + 2 half + 8 columns and ny + 2 half rows, zero outside the grid */
  size_t W, nxr; /* nxr: nx rounded up to a multiple of 8 */
  int avx2;
  float *acc; /* per worker 3 x nxr window sums */
  float *a0, *b0, *ux, *uy, *uz, *valid;
  /* stage 2: smoothed (a, b) and unit vectors, unpadded */
  float *as, *bs, *sx, *sy, *sz;
  /* stage 3: per cell the 8 normalised weights and the constant term of the update;
   * active = 0 where no neighbour qualifies (or the cell is NaN) */
  float *w8;
  double *k0;
  uint8_t *active;
  /* stage 4: elevations being iterated */
  const double *zsrc;
  double *zdst;
} smooth_job;

/* Stage 1: Horn's normal for one row. */
static int stage_normals(void *ctx, size_t row, int worker) {
  (void)worker;
  smooth_job *j = ctx;
  const size_t nx = j->nx, ny = j->ny;
  const float *in = j->in;
  for (size_t c = 0; c < nx; c++) {
    float zc = in[row * nx + c];
    size_t i = (row + (size_t)j->half) * j->W + c + (size_t)j->half; /* padded */
    if (isnan(zc)) continue; /* the planes start zeroed */
    double v[9];
    int have[9];
    for (int k = 0; k < 8; k++) {
      long r = (long)row + NB_DR[k], cc = (long)c + NB_DC[k];
      v[k] = zc; /* a missing neighbour reads as the centre (WBT); Horn skips it by have[] */
      have[k] = 0;
      if (r >= 0 && r < (long)ny && cc >= 0 && cc < (long)nx) {
        float z = in[(size_t)r * nx + (size_t)cc];
        if (!isnan(z)) {
          v[k] = z;
          have[k] = 1;
        }
      }
    }
    double dzdx, dzdy;
    if (j->wbt) {
      double r8 = 8.0 * j->res;
      dzdx = ((v[2] + 2.0 * v[4] + v[7]) - (v[0] + 2.0 * v[3] + v[5])) / r8;
      dzdy = ((v[0] + 2.0 * v[1] + v[2]) - (v[5] + 2.0 * v[6] + v[7])) / r8;
    } else {
      /* Horn's estimate is the 1-2-1 weighted mean of the central differences of the three
       * rows (for dz/dx) or columns (dz/dy). Here each line's difference is central where
       * both ends are there, one-sided where one end and the middle are, and the line is
       * left out of the mean otherwise: the same as Horn's formula inside the grid, exact
       * for any plane wherever one difference exists, and no reflection through a break
       * of slope at an edge. */
      v[8] = zc;
      have[8] = 1;
      /* lines as (low end, middle, high end, weight) in the index order of v[] with the
       * centre as 8: rows west->east from north to south, columns south->north */
      static const int rows[3][4] = {{0, 1, 2, 1}, {3, 8, 4, 2}, {5, 6, 7, 1}};
      static const int cols[3][4] = {{5, 3, 0, 1}, {6, 8, 1, 2}, {7, 4, 2, 1}};
      double g[2];
      for (int axis = 0; axis < 2; axis++) {
        const int(*ln)[4] = axis == 0 ? rows : cols;
        double sum = 0.0, wsum = 0.0;
        for (int q = 0; q < 3; q++) {
          int lo = ln[q][0], mid = ln[q][1], hi = ln[q][2];
          double d;
          if (have[lo] && have[hi]) d = (v[hi] - v[lo]) * 0.5;
          else if (have[hi] && have[mid]) d = v[hi] - v[mid];
          else if (have[mid] && have[lo]) d = v[mid] - v[lo];
          else continue;
          sum += ln[q][3] * d;
          wsum += ln[q][3];
        }
        g[axis] = wsum > 0.0 ? sum / (wsum * j->res) : 0.0;
      }
      dzdx = g[0];
      dzdy = g[1];
    }
    double a = -dzdx, b = -dzdy, m = 1.0 / sqrt(a * a + b * b + 1.0);
    j->a0[i] = (float)a;
    j->b0[i] = (float)b;
    j->ux[i] = (float)(a * m);
    j->uy[i] = (float)(b * m);
    j->uz[i] = (float)m;
    j->valid[i] = 1.0f;
  }
  return 0;
}

/* Stage 2 works on 8 centres at a time with GCC/Clang vector extensions (two SSE registers
 * on baseline x86-64, NEON on ARM): the same operations in the same order for every lane,
 * so a cell's result does not depend on which lane or block it falls in. The stage-1 planes
 * are padded with `half` rows and columns of zero (invalid) normals on every side, plus 8
 * columns on the right, so the window needs no bounds checks. */
typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v8i __attribute__((vector_size(32)));

/* a macro, not a function: passing or returning 32-byte vectors changes the ABI without AVX */
#define LOAD8(v, p) memcpy(&(v), (p), sizeof(v8f))

/* The window sums for the centres c0..c0+7 of one row. With USE_VALID 0 (cos θt > 0) the
 * validity plane is not read: an invalid cell's zero normal gives cos θ = 0 < cos θt and so
 * weight 0 anyway, the same result bit for bit. Instantiated for baseline and for AVX2. */
#define WINDOW_ROW(NAME, ATTR, USE_VALID)                                                   \
  ATTR static void NAME(const smooth_job *j, size_t row, float *sw_out, float *sa_out,     \
                        float *sb_out) {                                                    \
    const size_t nx = j->nx, W = j->W, h = (size_t)j->half, span = 2 * h + 1;              \
    const v8f zero = {0, 0, 0, 0, 0, 0, 0, 0}, ct = zero + j->cos_t;                       \
    for (size_t c0 = 0; c0 < nx; c0 += 8) {                                                 \
      size_t ci = (row + h) * W + c0 + h;                                                   \
      v8f cx, cy, cz;                                                                       \
      LOAD8(cx, j->ux + ci);                                                                \
      LOAD8(cy, j->uy + ci);                                                                \
      LOAD8(cz, j->uz + ci);                                                                \
      v8f sw = zero, sa = zero, sb = zero;                                                  \
      for (size_t r = row; r < row + span; r++) { /* padded rows */                         \
        const size_t base = r * W + c0;                                                     \
        for (size_t k = 0; k < span; k++) {                                                 \
          const size_t q = base + k;                                                        \
          v8f nx_, ny_, nz_, na, nb;                                                        \
          LOAD8(nx_, j->ux + q);                                                            \
          LOAD8(ny_, j->uy + q);                                                            \
          LOAD8(nz_, j->uz + q);                                                            \
          LOAD8(na, j->a0 + q);                                                             \
          LOAD8(nb, j->b0 + q);                                                             \
          v8f d = cx * nx_ + cy * ny_ + cz * nz_ - ct;                                      \
          d = (v8f)((v8i)d & (d > zero));                                                   \
          v8f w = d * d;                                                                    \
          if (USE_VALID) {                                                                  \
            v8f nv;                                                                         \
            LOAD8(nv, j->valid + q);                                                        \
            w = w * nv;                                                                     \
          }                                                                                 \
          sw += w;                                                                          \
          sa += w * na;                                                                     \
          sb += w * nb;                                                                     \
        }                                                                                   \
      }                                                                                     \
      memcpy(sw_out + c0, &sw, sizeof sw);                                                  \
      memcpy(sa_out + c0, &sa, sizeof sa);                                                  \
      memcpy(sb_out + c0, &sb, sizeof sb);                                                  \
    }                                                                                       \
  }

WINDOW_ROW(window_row, , 0)
WINDOW_ROW(window_row_valid, , 1)
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SMOOTH_AVX2 1
WINDOW_ROW(window_row_avx2, __attribute__((target("avx2"))), 0)
WINDOW_ROW(window_row_valid_avx2, __attribute__((target("avx2"))), 1)
#endif

/* Stage 2: smoothed normals for one row. */
static int stage_window(void *ctx, size_t row, int worker) {
  smooth_job *j = ctx;
  const size_t nx = j->nx, h = (size_t)j->half;
  float *sw = j->acc + (size_t)worker * 3 * j->nxr, *sa = sw + j->nxr, *sb = sa + j->nxr;
  int use_valid = !(j->cos_t > 0.0f);
#ifdef SMOOTH_AVX2
  if (j->avx2)
    (use_valid ? window_row_valid_avx2 : window_row_avx2)(j, row, sw, sa, sb);
  else
#endif
    (use_valid ? window_row_valid : window_row)(j, row, sw, sa, sb);
  for (size_t c = 0; c < nx; c++) {
    size_t i = row * nx + c, pi = (row + h) * j->W + c + h;
    float a = 0.0f, b = 0.0f;
    if (j->valid[pi] != 0.0f) {
      if (sw[c] > 0.0f) {
        a = sa[c] / sw[c];
        b = sb[c] / sw[c];
      } else { /* only when cos θt rounds to 1 in float: keep the cell's own normal */
        a = j->a0[pi];
        b = j->b0[pi];
      }
    }
    double m = 1.0 / sqrt((double)a * a + (double)b * b + 1.0);
    j->as[i] = a;
    j->bs[i] = b;
    j->sx[i] = (float)(a * m);
    j->sy[i] = (float)(b * m);
    j->sz[i] = (float)m;
  }
  return 0;
}

/* Stage 3: the update's weights for one row. z_new = sum_k w8[k] z[nb k] + k0. */
static int stage_weights(void *ctx, size_t row, int worker) {
  (void)worker;
  smooth_job *j = ctx;
  const size_t nx = j->nx, ny = j->ny;
  for (size_t c = 0; c < nx; c++) {
    size_t i = row * nx + c;
    float *w8 = j->w8 + 8 * i;
    memset(w8, 0, 8 * sizeof *w8);
    j->k0[i] = 0.0;
    j->active[i] = 0;
    if (isnan(j->in[i])) continue;
    double w[8], off[8], sum = 0.0;
    for (int k = 0; k < 8; k++) {
      w[k] = 0.0;
      long r = (long)row + NB_DR[k], cc = (long)c + NB_DC[k];
      if (r < 0 || r >= (long)ny || cc < 0 || cc >= (long)nx) continue;
      size_t n = (size_t)r * nx + (size_t)cc;
      if (isnan(j->in[n])) continue;
      float d = j->sx[i] * j->sx[n] + j->sy[i] * j->sy[n] + j->sz[i] * j->sz[n] - j->cos_t;
      if (!(d > 0.0f)) continue;
      w[k] = (double)d * d;
      sum += w[k];
      /* the plane through neighbour n with normal (a, b, 1), at the centre:
       * z = z_n + a (x_n - x_c) + b (y_n - y_c), with x east and y north; with midpoint,
       * (a, b) is the mean of the neighbour's and the cell's */
      double a = j->as[n], b = j->bs[n];
      if (j->midpoint) {
        a = 0.5 * (a + j->as[i]);
        b = 0.5 * (b + j->bs[i]);
      }
      off[k] = j->res * (a * NB_DC[k] - b * NB_DR[k]);
    }
    if (!(sum > 0.0)) continue;
    double k0 = 0.0;
    for (int k = 0; k < 8; k++) {
      if (w[k] == 0.0) continue;
      w8[k] = (float)(w[k] / sum);
      k0 += w[k] * off[k];
    }
    j->k0[i] = k0 / sum;
    j->active[i] = 1;
  }
  return 0;
}

/* One cell's update from the grid z (which may be the grid being written, in WBT mode). */
static inline double update_cell(const smooth_job *j, const double *z, size_t row, size_t c) {
  size_t i = row * j->nx + c;
  const float *w8 = j->w8 + 8 * i;
  double s = j->k0[i];
  for (int k = 0; k < 8; k++)
    if (w8[k] != 0.0f) s += w8[k] * z[(size_t)((long)i + NB_DR[k] * (long)j->nx + NB_DC[k])];
  double z_in = j->in[i];
  return fabs(s - z_in) <= j->max_diff ? s : z_in;
}

/* Stage 4 (Jacobi): one iteration for one row, zsrc -> zdst. */
static int stage_update(void *ctx, size_t row, int worker) {
  (void)worker;
  smooth_job *j = ctx;
  const size_t nx = j->nx;
  for (size_t c = 0; c < nx; c++) {
    size_t i = row * nx + c;
    j->zdst[i] = j->active[i] ? update_cell(j, j->zsrc, row, c) : j->zsrc[i];
  }
  return 0;
}

struct ih_smooth_workspace {
  void *buf;
  size_t cap;
};

ih_smooth_workspace *ih_smooth_workspace_new(void) { return calloc(1, sizeof(ih_smooth_workspace)); }

void ih_smooth_workspace_free(ih_smooth_workspace *ws) {
  if (!ws) return;
  free(ws->buf);
  free(ws);
}

/* Carve `count` elements of `size` bytes, 64-byte aligned, from *at. */
static void *carve(char **at, size_t count, size_t size) {
  char *p = *at;
  *at += (count * size + 63) & ~(size_t)63;
  return p;
}

ih_status ih_smooth_normals(const float *in, size_t nx, size_t ny, double res,
                            const ih_smooth_options *opt, float *out, ih_error *err) {
  ih_smooth_workspace ws = {0};
  ih_status st = ih_smooth_normals_ws(&ws, in, nx, ny, res, opt, out, err);
  free(ws.buf);
  return st;
}

ih_status ih_smooth_normals_ws(ih_smooth_workspace *ws, const float *in, size_t nx, size_t ny,
                               double res, const ih_smooth_options *opt, float *out, ih_error *err) {
  ih_smooth_options d;
  if (!opt) {
    ih_smooth_options_default(&d);
    opt = &d;
  }
  if (!ws) return ih_fail(err, IH_ERR_ARG, "smoothing: no workspace");
  if (!in || !out) return ih_fail(err, IH_ERR_ARG, "smoothing: no input or output grid");
  if (nx == 0 || ny == 0) return ih_fail(err, IH_ERR_ARG, "smoothing: empty grid (%zu x %zu)", nx, ny);
  if (nx > SIZE_MAX / 128 / ny || nx > (size_t)LONG_MAX / 4 || ny > (size_t)LONG_MAX / 4)
    return ih_fail(err, IH_ERR_NOMEM, "smoothing: grid %zu x %zu is too large", nx, ny);
  size_t n = nx * ny;
  uintptr_t pi = (uintptr_t)in, po = (uintptr_t)out, bytes = n * sizeof(float);
  if (pi < po + bytes && po < pi + bytes)
    return ih_fail(err, IH_ERR_ARG, "smoothing: the output grid overlaps the input grid");
  if (!(res > 0.0) || !isfinite(res))
    return ih_fail(err, IH_ERR_ARG, "smoothing: cell size %g is not a positive number", res);
  if (opt->filter < 3 || opt->filter % 2 == 0 || opt->filter > 1001)
    return ih_fail(err, IH_ERR_ARG, "smoothing: filter size %d is not an odd number in [3, 1001]",
                   opt->filter);
  if (!(opt->threshold_deg > 0.0 && opt->threshold_deg <= 180.0))
    return ih_fail(err, IH_ERR_ARG, "smoothing: normal threshold %g degrees is not in (0, 180]",
                   opt->threshold_deg);
  if (opt->iterations < 0)
    return ih_fail(err, IH_ERR_ARG, "smoothing: iterations %d is negative", opt->iterations);
  if (!(opt->max_diff > 0.0))
    return ih_fail(err, IH_ERR_ARG, "smoothing: max_diff %g is not positive", opt->max_diff);
  if (opt->wbt_compat != 0 && opt->wbt_compat != 1)
    return ih_fail(err, IH_ERR_ARG, "smoothing: wbt_compat %d is not 0 or 1", opt->wbt_compat);
  if (opt->midpoint != 0 && opt->midpoint != 1)
    return ih_fail(err, IH_ERR_ARG, "smoothing: midpoint %d is not 0 or 1", opt->midpoint);
  if (opt->iterations == 0) {
    memcpy(out, in, n * sizeof *out);
    return IH_OK;
  }

  int threads = ih_threads_resolve(opt->threads);
  if ((size_t)threads > ny) threads = (int)ny;
  smooth_job j = {.in = in,
                  .nx = nx,
                  .ny = ny,
                  .res = res,
                  .half = opt->filter / 2,
                  .wbt = opt->wbt_compat,
                  .midpoint = opt->midpoint,
                  .cos_t = (float)cos(opt->threshold_deg * (IH_PI / 180.0)),
                  .max_diff = opt->max_diff};
  /* 6 padded planes; 5 smoothed planes + 8 weights; k0 + 2 z grids; active; window sums */
  j.W = nx + 2 * (size_t)j.half + 8;
  j.nxr = (nx + 7) & ~(size_t)7;
  size_t np = j.W * (ny + 2 * (size_t)j.half);
  size_t need = 64 + (np * 6 + 64) * sizeof(float) + (n * 13 + 64) * sizeof(float) +
                (n * 3 + 64) * sizeof(double) + n + 64 + ((size_t)threads * 3 * j.nxr + 64) * sizeof(float);
  if (ws->cap < need) {
    free(ws->buf);
    ws->cap = 0;
    ws->buf = malloc(need);
    if (!ws->buf)
      return ih_fail(err, IH_ERR_NOMEM, "smoothing: no memory for a %zu x %zu grid", nx, ny);
    ws->cap = need;
  }
  char *at = (char *)(((uintptr_t)ws->buf + 63) & ~(uintptr_t)63);
  float *padded = carve(&at, np * 6, sizeof(float));
  memset(padded, 0, np * 6 * sizeof(float)); /* pads and NaN cells stay zero */
  float **pp[] = {&j.a0, &j.b0, &j.ux, &j.uy, &j.uz, &j.valid};
  for (size_t q = 0; q < 6; q++) *pp[q] = padded + q * np;
  float **p[] = {&j.as, &j.bs, &j.sx, &j.sy, &j.sz};
  for (size_t q = 0; q < 5; q++) *p[q] = carve(&at, n, sizeof(float));
  j.w8 = carve(&at, n * 8, sizeof(float));
  j.k0 = carve(&at, n, sizeof(double));
  double *za = carve(&at, n, sizeof(double)), *zb = carve(&at, n, sizeof(double));
  uint8_t *active = carve(&at, n, 1);
  j.active = active;
  j.acc = carve(&at, (size_t)threads * 3 * j.nxr, sizeof(float));
#ifdef SMOOTH_AVX2
  j.avx2 = __builtin_cpu_supports("avx2");
#endif

  ih_parallel_for(ny, threads, stage_normals, &j);
  ih_parallel_for(ny, threads, stage_window, &j);
  ih_parallel_for(ny, threads, stage_weights, &j);

  for (size_t i = 0; i < n; i++) za[i] = in[i];
  if (j.wbt) {
    for (int it = 0; it < opt->iterations; it++)
      for (size_t r = 0; r < ny; r++)
        for (size_t c = 0; c < nx; c++) {
          size_t i = r * nx + c;
          if (active[i]) za[i] = update_cell(&j, za, r, c);
        }
  } else {
    for (int it = 0; it < opt->iterations; it++) {
      j.zsrc = za;
      j.zdst = zb;
      ih_parallel_for(ny, threads, stage_update, &j);
      double *t = za;
      za = zb;
      zb = t;
    }
  }
  for (size_t i = 0; i < n; i++) out[i] = (float)za[i];
  return IH_OK;
}
