/* tests/unit/test_point_bins.c: the DEM stage's per-tile bins hand every tile exactly
 * the points inside its work unit (core + overlap), in arrival order, with and
 * without spilling to disk, and keep memory under the budget. Checked against a
 * brute-force scan of all points for every tile. */
#include <stdint.h>

#include "check.h"
#include "unit/test_util.h"
#include "dem/point_bins.h"

static uint64_t rng = 88172645463325252ull;

static void run(size_t budget) {
  enum { N = 60000 };
  static ih_bin_point pts[N];
  for (int k = 0; k < N; k++) {
    pts[k].x = 1000.0 + test_urand(&rng) * 700.0;
    pts[k].y = -300.0 + test_urand(&rng) * 500.0;
    pts[k].z = k;
  }
  /* a few points exactly on tile and overlap boundaries */
  pts[0].x = 1024.0; pts[0].y = 0.0;
  pts[1].x = 1024.0 + 14.0; pts[1].y = 128.0 - 14.0;
  ih_bins_options o = {.origin_x = 0, .origin_y = 0, .tile_size = 128, .overlap = 14,
                       .memory_budget = budget};
  ih_bins *b;
  ih_error err = {0};
  CHECK(ih__bins_new(&o, &b, &err) == IH_OK);
  size_t peak = 0;
  for (int k = 0; k < N; k += 1000) {
    CHECK(ih__bins_add(b, pts + k, 1000, &err) == IH_OK);
    size_t m = ih__bins_memory_in_use(b);
    if (m > peak) peak = m;
  }
  if (budget < 1000000) {
    CHECK(ih__bins_spilled_bytes(b) > 0);
    CHECK_MSG(peak <= budget + 64 * 1024 * 24, "peak %zu budget %zu", peak, budget);
  } else {
    CHECK(ih__bins_spilled_bytes(b) == 0);
  }
  ih_tile_key *keys;
  size_t nk;
  CHECK(ih__bins_keys(b, &keys, &nk, &err) == IH_OK);
  uint64_t total = 0;
  for (size_t t = 0; t < nk; t++) {
    double x0 = keys[t].i * 128.0 - 14, x1 = (keys[t].i + 1) * 128.0 + 14;
    double y0 = keys[t].j * 128.0 - 14, y1 = (keys[t].j + 1) * 128.0 + 14;
    ih_bin_point *got;
    size_t n;
    CHECK(ih__bins_take(b, keys[t], &got, &n, &err) == IH_OK);
    size_t m = 0;
    int same = 1;
    for (int k = 0; k < N; k++)
      if (pts[k].x >= x0 && pts[k].x <= x1 && pts[k].y >= y0 && pts[k].y <= y1) {
        if (m >= n || got[m].z != pts[k].z) same = 0;
        m++;
      }
    CHECK_MSG(same && m == n, "tile %d,%d: %zu points, brute force %zu", keys[t].i, keys[t].j, n, m);
    total += n;
    free(got);
    CHECK(ih__bins_take(b, keys[t], &got, &n, &err) == IH_OK && n == 0);
  }
  CHECK(total == ih__bins_point_copies(b));
  free(keys);
  ih__bins_free(b);
}

int main(void) {
  run(1u << 30);  /* all in memory */
  run(200000);    /* forced to spill */
  ih_bins *b;
  ih_bins_options bad = {.tile_size = 128, .overlap = 70, .memory_budget = 1000};
  CHECK(ih__bins_new(&bad, &b, NULL) == IH_ERR_ARG);
  ih_bins_options o = {.tile_size = 128, .overlap = 14, .memory_budget = 1000};
  CHECK(ih__bins_new(&o, &b, NULL) == IH_OK);
  ih_bin_point nanp = {NAN, 1, 1};
  ih_error err = {0};
  CHECK(ih__bins_add(b, &nanp, 1, &err) == IH_ERR_FORMAT);
  CHECK(strstr(err.message, "NaN") != NULL);
  ih__bins_free(b);
  return check_summary();
}
