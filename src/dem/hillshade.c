/* src/dem/hillshade.c: Horn-gradient Lambert hillshade (include/isohyp/hillshade.h).
 * Written here rather than taken from GDAL's DEMProcessing so that it works on a DEM in
 * memory (a preview tile, smoothed or not) without a GDAL dataset round trip; GDAL is
 * the reference it is tested against. Rows run in parallel (ih_parallel_for). */
#include "base/ih_base.h"
#include "isohyp/hillshade.h"

#include <math.h>
#include <string.h>

#include "isohyp/parallel.h"
#include "dem/horn.h"

void ih_hillshade_options_default(ih_hillshade_options *o) {
  o->azimuth = 315;
  o->altitude = 45;
  o->z_factor = 1;
  o->scale = 1;
  o->threads = 0;
}

typedef struct shade_ctx {
  const ih_raster *dem;
  uint8_t *out;
  double inv8dx, inv8dy; /* 1 / (8 * pixel size) in vertical units */
  double zf, sin_alt, lx, ly; /* light: lx = sin(az) cos(alt), ly = cos(az) cos(alt) */
} shade_ctx;

static int shade_row(void *vctx, size_t j, int worker) {
  (void)worker;
  const shade_ctx *c = vctx;
  const ih_raster *r = c->dem;
  size_t nx = r->nx, ny = r->ny;
  uint8_t *o = c->out + j * nx;
  memset(o, 0, nx);
  if (j == 0 || j + 1 >= ny) return 0;
  const float *n = r->z + (j - 1) * nx, *m = r->z + j * nx, *s = r->z + (j + 1) * nx;
  for (size_t i = 1; i + 1 < nx; i++) {
    double p, q;
    if (!ih__horn_gradient(r, n, m, s, i, c->inv8dx, c->inv8dy, &p, &q)) continue;
    p *= c->zf;
    q *= c->zf;
    double shade = (c->sin_alt - p * c->lx - q * c->ly) / sqrt(1 + p * p + q * q);
    double v = shade <= 0 ? 1.0 : 1.0 + 254.0 * shade;
    o[i] = (uint8_t)(v + 0.5 > 255 ? 255 : v + 0.5);
  }
  return 0;
}

ih_status ih_hillshade(const ih_raster *dem, const ih_hillshade_options *opt, uint8_t *out,
                       ih_error *err) {
  ih_hillshade_options d;
  if (!opt) {
    ih_hillshade_options_default(&d);
    opt = &d;
  }
  if (!dem || !dem->z || dem->nx == 0 || dem->ny == 0 || !out)
    return ih_fail(err, IH_ERR_ARG, "hillshade: empty DEM");
  if (!(dem->dx > 0) || !(dem->dy > 0))
    return ih_fail(err, IH_ERR_ARG, "hillshade: pixel size must be positive");
  if (!isfinite(opt->azimuth) || !(opt->altitude >= 0 && opt->altitude <= 90) ||
      !(opt->z_factor > 0) || !isfinite(opt->z_factor) || !(opt->scale > 0) ||
      !isfinite(opt->scale))
    return ih_fail(err, IH_ERR_ARG,
                   "hillshade: wants an azimuth, an altitude 0..90 and positive z factor and scale");
  const double rad = IH_DEG_TO_RAD;
  shade_ctx c = {dem, out, 1.0 / (8 * dem->dx * opt->scale), 1.0 / (8 * dem->dy * opt->scale),
                 opt->z_factor, sin(opt->altitude * rad),
                 sin(opt->azimuth * rad) * cos(opt->altitude * rad),
                 cos(opt->azimuth * rad) * cos(opt->altitude * rad)};
  ih_parallel_for(dem->ny, ih_threads_resolve(opt->threads), shade_row, &c);
  return IH_OK;
}
