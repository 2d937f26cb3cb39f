/* src/method/box_filter.c: NaN-skipping box mean from summed-area tables (Crow 1984,
 * "Summed-area tables for texture mapping"), the averaging step of the thesis's naive
 * update (§4.1.3: the error T - I averaged over a shrinking region). See
 * include/isohyp/smooth.h. Small enough to write here; image libraries' box filters
 * either do not skip NaN or are not in isohyp's dependencies.
 *
 * The tables have (nx + 1) x (ny + 1) entries, S[r][c] = sum of the cells above and left
 * of (r, c) (exclusive); values in double, counts in uint32 (a window holds at most
 * nx * ny cells, checked). Building is sequential, the look-ups run in parallel by rows.
 * Every output depends only on its window, so the result is independent of threads.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "isohyp/parallel.h"
#include "isohyp/smooth.h"

typedef struct {
  const double *s;
  const uint32_t *k;
  float *out;
  size_t nx, ny, r;
} box_job;

static int box_row(void *ctx, size_t row, int worker) {
  (void)worker;
  box_job *j = ctx;
  const size_t w = j->nx + 1, r = j->r;
  size_t r0 = row > r ? row - r : 0, r1 = row + r + 1 < j->ny ? row + r + 1 : j->ny;
  for (size_t c = 0; c < j->nx; c++) {
    size_t c0 = c > r ? c - r : 0, c1 = c + r + 1 < j->nx ? c + r + 1 : j->nx;
    /* the cell itself: its count is k(row+1,c+1) - k(row,c+1) - k(row+1,c) + k(row,c) */
    uint32_t self = j->k[(row + 1) * w + c + 1] - j->k[row * w + c + 1] - j->k[(row + 1) * w + c] +
                    j->k[row * w + c];
    if (!self) {
      j->out[row * j->nx + c] = NAN;
      continue;
    }
    uint32_t cnt = j->k[r1 * w + c1] - j->k[r0 * w + c1] - j->k[r1 * w + c0] + j->k[r0 * w + c0];
    double sum = j->s[r1 * w + c1] - j->s[r0 * w + c1] - j->s[r1 * w + c0] + j->s[r0 * w + c0];
    j->out[row * j->nx + c] = (float)(sum / cnt);
  }
  return 0;
}

ih_status ih_box_mean(const float *in, size_t nx, size_t ny, int r, float *out, int threads,
                      ih_error *err) {
  if (!in || !out) return ih_fail(err, IH_ERR_ARG, "box mean: no input or output grid");
  if (nx == 0 || ny == 0) return ih_fail(err, IH_ERR_ARG, "box mean: empty grid (%zu x %zu)", nx, ny);
  if (r < 0) return ih_fail(err, IH_ERR_ARG, "box mean: radius %d is negative", r);
  if (nx >= UINT32_MAX / ny || nx + 1 > SIZE_MAX / 16 / (ny + 1))
    return ih_fail(err, IH_ERR_NOMEM, "box mean: grid %zu x %zu is too large", nx, ny);
  const size_t w = nx + 1, n1 = w * (ny + 1);
  double *s = malloc(n1 * sizeof *s);
  uint32_t *k = malloc(n1 * sizeof *k);
  if (!s || !k) {
    free(s);
    free(k);
    return ih_fail(err, IH_ERR_NOMEM, "box mean: no memory for a %zu x %zu grid", nx, ny);
  }
  for (size_t c = 0; c < w; c++) {
    s[c] = 0.0;
    k[c] = 0;
  }
  for (size_t row = 0; row < ny; row++) {
    double rs = 0.0;
    uint32_t rk = 0;
    double *sp = s + row * w, *sc = sp + w;
    uint32_t *kp = k + row * w, *kc = kp + w;
    sc[0] = 0.0;
    kc[0] = 0;
    for (size_t c = 0; c < nx; c++) {
      float v = in[row * nx + c];
      if (!isnan(v)) {
        rs += v;
        rk++;
      }
      sc[c + 1] = sp[c + 1] + rs;
      kc[c + 1] = kp[c + 1] + rk;
    }
  }
  /* the look-ups read only the tables (a cell is NaN where its own count is 0), so out may
   * equal in */
  box_job j = {.s = s, .k = k, .out = out, .nx = nx, .ny = ny, .r = (size_t)r};
  ih_parallel_for(ny, threads, box_row, &j);
  free(s);
  free(k);
  return IH_OK;
}
