/* src/dem/raster_sample.c: a DEM's height at any point (ih_raster_bilinear,
 * include/isohyp/raster.h): bilinear between the four cell centres around it, the nearest
 * defined centre where one of them is missing. Used wherever a return's height above
 * ground is needed (the vegetation rasters, src/vegetation/veg_rasters.c; the roofs of
 * the building stage, src/buildings/bld_roofs.c), so that both layers measure the same
 * height. Written here: a dozen lines, and GDAL samples only whole pixels. */
#include "isohyp/raster.h"

#include <math.h>

double ih_raster_bilinear(const ih_raster *d, double x, double y) {
  double fx = (x - d->x0) / d->dx - 0.5, fy = (d->y0 - y) / d->dy - 0.5;
  if (!(fx > -0.5 && fy > -0.5 && fx < (double)d->nx - 0.5 && fy < (double)d->ny - 0.5)) return NAN;
  long i0 = (long)floor(fx), j0 = (long)floor(fy);
  double tx = fx - (double)i0, ty = fy - (double)j0;
  double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
  double sum = 0, ws = 0, best = NAN, bw = -1;
  for (int k = 0; k < 4; k++) {
    long i = i0 + (k & 1), j = j0 + (k >> 1);
    if (i < 0 || j < 0 || i >= (long)d->nx || j >= (long)d->ny) continue;
    float z = d->z[(size_t)j * d->nx + (size_t)i];
    if (ih_raster_missing(d, z)) continue;
    sum += w[k] * z;
    ws += w[k];
    if (w[k] > bw) bw = w[k], best = z;
  }
  if (ws >= 0.999) return sum / ws;
  return best; /* at a gap's edge: the nearest defined centre */
}
