/* tests/unit/test_ghost.c: ghost corners are the IDW (power 2) mean of the four nearest
 * points, checked against a brute-force sort of all distances; a corner on a data point
 * takes its height; a plane far away flattens to the mean of the four. */
#include <stdlib.h>

#include "check.h"
#include "dem/ghost.h"

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(void) {
  enum { N = 500 };
  ih_bin_point p[N];
  srand(3);
  for (int k = 0; k < N; k++) p[k] = (ih_bin_point){rand() % 1000 / 7.0, rand() % 1000 / 9.0, rand() % 100};
  ih_bin_point g[4];
  ih__ghost_corners(p, N, -10, -10, 150, 120, g);
  const double cx[4] = {-10, 150, 150, -10}, cy[4] = {-10, -10, 120, 120};
  for (int c = 0; c < 4; c++) {
    double d[N][2];
    for (int k = 0; k < N; k++) {
      d[k][0] = (p[k].x - cx[c]) * (p[k].x - cx[c]) + (p[k].y - cy[c]) * (p[k].y - cy[c]);
      d[k][1] = p[k].z;
    }
    qsort(d, N, sizeof d[0], cmp);
    double sw = 0, sz = 0;
    for (int k = 0; k < 4; k++) {
      sw += 1 / d[k][0];
      sz += d[k][1] / d[k][0];
    }
    CHECK_NEAR(g[c].z, sz / sw, 1e-9);
    CHECK(g[c].x == cx[c] && g[c].y == cy[c]);
  }
  p[17] = (ih_bin_point){0, 0, 42};
  ih__ghost_corners(p, N, 0, 0, 100, 100, g);
  CHECK(g[0].z == 42);
  ih_bin_point few[2] = {{0, 0, 1}, {1, 0, 3}};
  ih__ghost_corners(few, 2, 1000, 1000, 2000, 2000, g);
  CHECK_NEAR(g[2].z, 2.0, 1e-3);
  return check_summary();
}
