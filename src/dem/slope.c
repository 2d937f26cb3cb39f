/* src/dem/slope.c: the slope of a DEM in degrees (ih_slope, include/isohyp/hillshade.h),
 * by Horn's (1981) 3x3 gradient, the model of GDAL's `gdaldem slope` (its default
 * algorithm): slope = atan(sqrt(p² + q²)) with p, q Horn's 1-2-1 weighted differences
 * east and north over 8 pixel sizes. Written here for the same reason as hillshade.c
 * (the DEM is in memory; no GDAL dataset round trip); GDAL is what the map-template test
 * (tests/map/test_map_templates.sh) compares it with. Rows run in parallel. */
#include "base/ih_base.h"
#include "isohyp/hillshade.h"

#include <math.h>

#include "isohyp/parallel.h"
#include "dem/horn.h"

typedef struct slope_ctx {
  const ih_raster *dem;
  float *out;
  double inv8dx, inv8dy;
} slope_ctx;

static int slope_row(void *vctx, size_t j, int worker) {
  (void)worker;
  const slope_ctx *c = vctx;
  const ih_raster *r = c->dem;
  size_t nx = r->nx, ny = r->ny;
  float *o = c->out + j * nx;
  for (size_t i = 0; i < nx; i++) o[i] = NAN;
  if (j == 0 || j + 1 >= ny) return 0;
  const float *n = r->z + (j - 1) * nx, *m = r->z + j * nx, *s = r->z + (j + 1) * nx;
  for (size_t i = 1; i + 1 < nx; i++) {
    double p, q;
    if (!ih__horn_gradient(r, n, m, s, i, c->inv8dx, c->inv8dy, &p, &q)) continue;
    o[i] = (float)(atan(sqrt(p * p + q * q)) / IH_DEG_TO_RAD);
  }
  return 0;
}

ih_status ih_slope(const ih_raster *dem, double scale, int threads, float *out, ih_error *err) {
  if (!dem || !dem->z || dem->nx == 0 || dem->ny == 0 || !out)
    return ih_fail(err, IH_ERR_ARG, "slope: empty DEM");
  if (!(dem->dx > 0) || !(dem->dy > 0) || !(scale > 0) || !isfinite(scale))
    return ih_fail(err, IH_ERR_ARG, "slope: pixel size and scale must be positive");
  slope_ctx c = {dem, out, 1.0 / (8 * dem->dx * scale), 1.0 / (8 * dem->dy * scale)};
  ih_parallel_for(dem->ny, ih_threads_resolve(threads), slope_row, &c);
  return IH_OK;
}
