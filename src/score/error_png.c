/* src/score/error_png.c: a picture of the re-interpolation error T − I (isohyp/score.h,
 * ih_score_error_png): a diverging blue-white-red ramp (the end colours of ColorBrewer's
 * RdBu) multiplied onto a hillshade of T (Horn's gradient, sun at azimuth 315°, altitude
 * 45°), written with GDAL's PNG driver (a MEM dataset copied to PNG; no new dependency). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>

#include "base/output_set.h"
#include "isohyp/score.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double tz(const ih_raster *T, long i, long j, double fallback) {
  if (i < 0) i = 0;
  if (j < 0) j = 0;
  if (i >= (long)T->nx) i = (long)T->nx - 1;
  if (j >= (long)T->ny) j = (long)T->ny - 1;
  float v = T->z[(size_t)j * T->nx + (size_t)i];
  return ih_raster_missing(T, v) ? fallback : v;
}

ih_status ih_score_error_png(const char *path, const ih_raster *T, const float *interp, double clip,
                             ih_error *err) {
  size_t nx = T->nx, ny = T->ny, nc = nx * ny;
  if (nx > 65500 || ny > 65500)
    return ih_fail(err, IH_ERR_ARG, "%s: %zu x %zu pixels is too large for a PNG", path, nx, ny);
  unsigned char *rgb = malloc(3 * nc);
  double *e = malloc(nc * sizeof *e);
  if (!rgb || !e) {
    free(rgb), free(e);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  }
  if (!(clip > 0)) {
    size_t m = 0;
    for (size_t c = 0; c < nc; c++)
      if (!ih_raster_missing(T, T->z[c]) && isfinite(interp[c]))
        e[m++] = fabs((double)T->z[c] - interp[c]);
    qsort(e, m, sizeof *e, cmp_double);
    clip = m ? e[(size_t)(0.99 * (double)(m - 1))] : 1;
    if (!(clip > 0)) clip = 1;
  }
  const double lx = -0.5, ly = 0.5, lz = sqrt(0.5); /* towards the sun: NW, 45° up */
  const double red[3] = {0.70, 0.09, 0.17}, blue[3] = {0.13, 0.40, 0.67};
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      size_t c = j * nx + i;
      unsigned char *p = rgb + 3 * c;
      double z = T->z[c];
      if (ih_raster_missing(T, T->z[c]) || !isfinite(interp[c])) {
        p[0] = p[1] = p[2] = 128;
        continue;
      }
      long li = (long)i, lj = (long)j;
      /* Horn: 1-2-1 weighted differences; rows run south, so dz/dy(north) = -d/drow */
      double dzdx = ((tz(T, li + 1, lj - 1, z) + 2 * tz(T, li + 1, lj, z) + tz(T, li + 1, lj + 1, z)) -
                     (tz(T, li - 1, lj - 1, z) + 2 * tz(T, li - 1, lj, z) + tz(T, li - 1, lj + 1, z))) /
                    (8 * T->dx);
      double dzdy = ((tz(T, li - 1, lj - 1, z) + 2 * tz(T, li, lj - 1, z) + tz(T, li + 1, lj - 1, z)) -
                     (tz(T, li - 1, lj + 1, z) + 2 * tz(T, li, lj + 1, z) + tz(T, li + 1, lj + 1, z))) /
                    (8 * T->dy);
      double nrm = sqrt(dzdx * dzdx + dzdy * dzdy + 1);
      double sh = (-dzdx * lx - dzdy * ly + lz) / nrm;
      if (sh < 0) sh = 0;
      sh = 0.35 + 0.65 * sh;
      double t = (z - interp[c]) / clip;
      if (t > 1) t = 1;
      if (t < -1) t = -1;
      const double *end = t >= 0 ? red : blue;
      double a = fabs(t);
      for (int k = 0; k < 3; k++) {
        double v = ((1 - a) + a * end[k]) * sh;
        p[k] = (unsigned char)lrint(255 * (v < 0 ? 0 : v > 1 ? 1 : v));
      }
    }
  free(e);
  GDALAllRegister();
  GDALDriverH mem = GDALGetDriverByName("MEM"), png = GDALGetDriverByName("PNG");
  if (!mem || !png) {
    free(rgb);
    return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: GDAL has no PNG driver", path);
  }
  GDALDatasetH ds = GDALCreate(mem, "", (int)nx, (int)ny, 3, GDT_Byte, NULL);
  ih_status st = IH_OK;
  if (!ds) st = ih_fail(err, IH_ERR_NOMEM, "%s: cannot create the image", path);
  for (int b = 0; b < 3 && !st; b++) {
    GDALRasterBandH band = GDALGetRasterBand(ds, b + 1);
    if (GDALRasterIOEx(band, GF_Write, 0, 0, (int)nx, (int)ny, rgb + b, (int)nx, (int)ny, GDT_Byte,
                       3, (GSpacing)(3 * nx), NULL) != CE_None)
      st = ih_fail(err, IH_ERR_IO, "%s: writing the image failed", path);
  }
  ih__temp_file tf; /* named and registered as base/output_set.h says */
  if (!st) st = ih__temp_file_begin(&tf, path, err);
  if (!st) {
    const char *tmp = tf.path;
    char *opts[] = {"WORLDFILE=NO", NULL};
    GDALDatasetH out = GDALCreateCopy(png, tmp, ds, FALSE, opts, NULL, NULL);
    if (!out) st = ih_fail(err, IH_ERR_IO, "%s: %s", path, CPLGetLastErrorMsg());
    else {
      CPLErrorReset();
      GDALClose(out);
      if (CPLGetLastErrorType() >= CE_Failure)
        st = ih_fail(err, IH_ERR_IO, "%s: writing failed (%s)", path, CPLGetLastErrorMsg());
    }
    if (!st) st = ih__temp_file_commit(&tf, err);
    else ih__temp_file_discard(&tf);
  }
  if (ds) GDALClose(ds);
  free(rgb);
  return st;
}
