/* src/dem/ghost.c: IDW ghost corners (see ghost.h). A linear scan per corner keeps the
 * four nearest points in a small sorted list; ties in distance go to the earlier point,
 * so the result depends only on the input order, which the bins keep stable. */
#include "dem/ghost.h"

void ih__ghost_corners(const ih_bin_point *pts, size_t n, double x0, double y0, double x1, double y1,
                       ih_bin_point corners[4]) {
  const double cx[4] = {x0, x1, x1, x0}, cy[4] = {y0, y0, y1, y1};
  for (int c = 0; c < 4; c++) {
    double best_d[4] = {0, 0, 0, 0};
    size_t best_i[4] = {0, 0, 0, 0};
    int m = 0;
    for (size_t k = 0; k < n; k++) {
      double dx = pts[k].x - cx[c], dy = pts[k].y - cy[c], d = dx * dx + dy * dy;
      if (m == 4 && d >= best_d[3]) continue;
      int pos = m < 4 ? m++ : 3;
      while (pos > 0 && best_d[pos - 1] > d) {
        best_d[pos] = best_d[pos - 1];
        best_i[pos] = best_i[pos - 1];
        pos--;
      }
      best_d[pos] = d;
      best_i[pos] = k;
    }
    double z;
    if (best_d[0] == 0.0) {
      z = pts[best_i[0]].z;
    } else {
      double sw = 0, sz = 0;
      for (int k = 0; k < m; k++) {
        double w = 1.0 / best_d[k];
        sw += w;
        sz += w * pts[best_i[k]].z;
      }
      z = sz / sw;
    }
    corners[c] = (ih_bin_point){cx[c], cy[c], z};
  }
}
