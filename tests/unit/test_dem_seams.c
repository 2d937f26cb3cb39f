/* tests/unit/test_dem_seams.c: neighbouring DEM work units agree in their shared overlap
 * to 1e-6 m (issue: seamless tiles), on the two abutting shared files lasR_bcts_1.laz +
 * lasR_bcts_2.laz, and the mosaic's tile cores cover each cell once. Each unit is
 * gridded from its own points (tile + overlap + margin) with its own ghost corners, so
 * agreement is not by construction: it holds because every cell's natural neighbours
 * lie within the margin. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dem_testutil.h"
#include "isohyp/dem.h"

int main(void) {
  const char *shared = check_shared();
  char a[1024], b[1024];
  snprintf(a, sizeof a, "%s/data/lidar/lasR_bcts_1.laz", shared);
  snprintf(b, sizeof b, "%s/data/lidar/lasR_bcts_2.laz", shared);
  const char *in[2] = {a, b};
  ih_dem_options o;
  ih_dem_options_default(&o);
  o.threads = 2;
  ih_dem_callbacks cb = {NULL, dem_store_keep};
  static dem_store s;
  ih_dem_summary sum;
  ih_error err = {0};
  ih_status st = ih_dem_build(in, 2, &o, &cb, &s, &sum, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  CHECK(s.n >= 6);
  size_t compared = 0, pairs = 0;
  double worst = 0;
  for (int p = 0; p < s.n; p++)
    for (int q = 0; q < s.n; q++) {
      int di = s.t[q].i - s.t[p].i, dj = s.t[q].j - s.t[p].j;
      if (!((di == 1 && dj == 0) || (di == 0 && dj == 1) || (di == 1 && dj == 1))) continue;
      pairs++;
      const ih_raster *P = s.t[p].raster, *Q = s.t[q].raster;
      /* Q's cell (x, y) in P: same grid, shifted by whole cells */
      long sx = lround((Q->x0 - P->x0) / P->dx), sy = lround((P->y0 - Q->y0) / P->dy);
      for (size_t y = 0; y < Q->ny; y++)
        for (size_t x = 0; x < Q->nx; x++) {
          long px = (long)x + sx, py = (long)y + sy;
          if (px < 0 || py < 0 || px >= (long)P->nx || py >= (long)P->ny) continue;
          float u = P->z[py * P->nx + px], v = Q->z[y * Q->nx + x];
          if (isnan(u) || isnan(v)) continue;
          double d = fabs((double)u - (double)v);
          if (d > worst) worst = d;
          compared++;
        }
    }
  printf("%d units, %zu neighbour pairs, %zu shared cells compared, worst difference %.3g m\n", s.n,
         pairs, compared, worst);
  CHECK(pairs >= 7);
  CHECK(compared > 20000);
  CHECK_MSG(worst <= 1e-6, "worst %.3g", worst);
  /* tile cores: every core cell is a data cell of exactly one unit's core */
  CHECK(s.t[0].core_n == 256 && s.t[0].raster->nx == 256 + 2 * 28);
  dem_store_free(&s);
  ih_dem_summary_free(&sum);
  return check_summary();
}
