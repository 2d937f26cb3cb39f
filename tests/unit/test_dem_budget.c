/* tests/unit/test_dem_budget.c: the DEM plan is checked against the memory limit before
 * any unit is gridded (include/isohyp/dem.h memory_limit, cost.h; issue 12 item 6: `dem
 * --res 0.01 --tile 4096` grew past 1.7 GB). On lasR_bcts_1.laz:
 *  - res 0.01 m with 4096-cell tiles (and 1 m of overlap, so that the tile is wide enough)
 *    under a 256 MiB limit: refused with IH_ERR_ARG, the message giving the estimate and
 *    the unit size, and neither begin() nor any tile() called (nothing written); the
 *    estimate counts (4096 + 2·100)² cells at 16 bytes for each of the 2 threads, about
 *    563 MiB, which the same run measured at 616 MiB after 25 s (bench note in the report);
 *  - the default run under the default limit (half the physical memory) grids as before. */
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "isohyp/dem.h"

static int begun, tiles;
static ih_status on_begin(void *u, const ih_dem_summary *s, ih_error *e) {
  (void)u, (void)s, (void)e;
  begun++;
  return IH_OK;
}
static ih_status on_tile(void *u, const ih_dem_tile *t, ih_error *e) {
  (void)u, (void)t, (void)e;
  tiles++;
  return IH_OK;
}

int main(void) {
  const char *shared = check_shared();
  char a[1024];
  snprintf(a, sizeof a, "%s/data/lidar/lasR_bcts_1.laz", shared);
  const char *in[1] = {a};
  ih_dem_callbacks cb = {on_begin, on_tile};
  ih_dem_options o;
  ih_dem_options_default(&o);
  o.threads = 2;
  o.res = 0.01;
  o.tile_cells = 4096;
  o.overlap = 1;
  o.memory_limit = (size_t)256 << 20;
  ih_dem_summary s;
  ih_error err = {0};
  CHECK(ih_dem_build(in, 1, &o, &cb, NULL, &s, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "the DEM needs about") && strstr(err.message, "4296 x 4296 cells") &&
        strstr(err.message, "budget of 256 MiB"));
  CHECK(begun == 0 && tiles == 0);
  ih_dem_summary_free(&s);
  ih_dem_options_default(&o);
  o.threads = 2;
  CHECK(ih_dem_build(in, 1, &o, &cb, NULL, &s, &err) == IH_OK);
  CHECK(begun == 1 && tiles > 0);
  ih_dem_summary_free(&s);
  return check_summary();
}
