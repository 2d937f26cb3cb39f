/* src/dem/raster_io.c: reading any GDAL raster band into an ih_raster and writing one
 * as a Float32 GeoTIFF (see include/isohyp/raster.h for the conventions).
 *
 * GDAL does the file formats; this file only maps GDAL's geotransform and nodata
 * conventions onto ih_raster (north-up, NaN for missing cells), keeps GDAL from
 * printing (a quiet error handler for the duration of each call, GDAL's handler stack
 * is per thread) and turns its errors into ih_error messages that name the file.
 */
#define _DEFAULT_SOURCE
#include "isohyp/raster.h"
#include "base/output_set.h"

#include <gdal.h>
#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <ogr_srs_api.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The last GDAL message, or a fallback. */
static const char *gdal_msg(void) {
  const char *m = CPLGetLastErrorMsg();
  return (m && *m) ? m : "no detail from GDAL";
}

ih_status ih_raster_alloc(ih_raster *r, size_t nx, size_t ny, double x0, double y0, double dx,
                          double dy, const char *crs_wkt, ih_error *err) {
  memset(r, 0, sizeof *r);
  if (nx == 0 || ny == 0) return ih_fail(err, IH_ERR_ARG, "raster size %zux%zu is empty", nx, ny);
  if (!(dx > 0) || !(dy > 0) || !isfinite(dx) || !isfinite(dy))
    return ih_fail(err, IH_ERR_ARG, "raster pixel size %g x %g is not positive", dx, dy);
  if (nx > SIZE_MAX / sizeof(float) / ny)
    return ih_fail(err, IH_ERR_NOMEM, "raster size %zux%zu is too large", nx, ny);
  r->z = malloc(nx * ny * sizeof(float));
  if (!r->z) return ih_fail(err, IH_ERR_NOMEM, "no memory for a %zux%zu raster", nx, ny);
  for (size_t i = 0; i < nx * ny; i++) r->z[i] = NAN;
  if (crs_wkt && !(r->crs_wkt = strdup(crs_wkt))) {
    free(r->z);
    r->z = NULL;
    return ih_fail(err, IH_ERR_NOMEM, "no memory for the CRS text");
  }
  r->nx = nx;
  r->ny = ny;
  r->x0 = x0;
  r->y0 = y0;
  r->dx = dx;
  r->dy = dy;
  r->nodata = NAN;
  return IH_OK;
}

void ih_raster_free(ih_raster *r) {
  if (!r) return;
  free(r->z);
  free(r->crs_wkt);
  memset(r, 0, sizeof *r);
}

/* The dataset's CRS as WKT2 (malloc'd), or NULL when it has none. */
static char *crs_of(GDALDatasetH ds) {
  OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
  if (!srs) return NULL;
  char *wkt = NULL;
  const char *opts[] = {"FORMAT=WKT2_2019", NULL};
  if (OSRExportToWktEx(srs, &wkt, opts) != OGRERR_NONE || !wkt) {
    CPLFree(wkt);
    return NULL;
  }
  char *copy = strdup(wkt);
  CPLFree(wkt);
  return copy;
}

static ih_status read_band(const char *path, int band, ih_raster *out, ih_error *err) {
  /* GTiff decodes blocks on all cores with NUM_THREADS (GDAL >= 3.6); other drivers
   * ignore the option (with a warning, which the quiet handler swallows). */
  const char *oo[] = {"NUM_THREADS=ALL_CPUS", NULL};
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, oo, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot open as a raster: %s", path, gdal_msg());
  ih_status st = IH_OK;
  int nb = GDALGetRasterCount(ds);
  int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds);
  double gt[6];
  if (band < 1 || band > nb) {
    st = ih_fail(err, IH_ERR_ARG, "%s: has %d band(s), band %d asked for", path, nb, band);
    goto done;
  }
  if (GDALGetGeoTransform(ds, gt) != CE_None) {
    st = ih_fail(err, IH_ERR_FORMAT, "%s: has no geotransform (not georeferenced)", path);
    goto done;
  }
  if (gt[2] != 0 || gt[4] != 0) {
    st = ih_fail(err, IH_ERR_UNSUPPORTED, "%s: rotated geotransform (terms %g, %g) is not supported",
                 path, gt[2], gt[4]);
    goto done;
  }
  if (!(gt[1] > 0) || gt[5] == 0) {
    st = ih_fail(err, IH_ERR_UNSUPPORTED, "%s: pixel size %g x %g is not supported", path, gt[1],
                 gt[5]);
    goto done;
  }
  int south_up = gt[5] > 0;
  double dy = fabs(gt[5]);
  double y0 = south_up ? gt[3] + ny * gt[5] : gt[3];
  char *wkt = crs_of(ds);
  st = ih_raster_alloc(out, (size_t)nx, (size_t)ny, gt[0], y0, gt[1], dy, wkt, err);
  free(wkt);
  if (st) {
    ih_error_prefix(err, "%s: ", path);
    goto done;
  }
  GDALRasterBandH b = GDALGetRasterBand(ds, band);
  int has = 0;
  double nd = GDALGetRasterNoDataValue(b, &has);
  out->has_nodata = has;
  out->nodata = has ? nd : NAN;
  if (GDALRasterIO(b, GF_Read, 0, 0, nx, ny, out->z, nx, ny, GDT_Float32, 0, 0) != CE_None) {
    st = ih_fail(err, IH_ERR_IO, "%s: reading band %d failed: %s", path, band, gdal_msg());
    ih_raster_free(out);
    goto done;
  }
  if (has) {
    float ndf = (float)nd;
    size_t n = (size_t)nx * (size_t)ny;
    for (size_t i = 0; i < n; i++)
      if (out->z[i] == ndf) out->z[i] = NAN;
  }
  if (south_up) {
    size_t w = (size_t)nx;
    float *tmp = malloc(w * sizeof(float));
    if (!tmp) {
      st = ih_fail(err, IH_ERR_NOMEM, "%s: no memory to flip rows", path);
      ih_raster_free(out);
      goto done;
    }
    for (size_t j = 0; j < (size_t)ny / 2; j++) {
      float *a = out->z + j * w, *c = out->z + ((size_t)ny - 1 - j) * w;
      memcpy(tmp, a, w * sizeof(float));
      memcpy(a, c, w * sizeof(float));
      memcpy(c, tmp, w * sizeof(float));
    }
    free(tmp);
  }
done:
  GDALClose(ds);
  return st;
}

ih_status ih_raster_read(const char *path, int band, ih_raster *out, ih_error *err) {
  memset(out, 0, sizeof *out);
  GDALAllRegister();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  CPLErrorReset();
  ih_status st = read_band(path, band, out, err);
  CPLPopErrorHandler();
  return st;
}

static ih_status write_tiff(const char *tmp, const char *path, const ih_raster *r, ih_error *err) {
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  if (!drv) return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: GDAL has no GTiff driver", path);
  if (r->nx > INT32_MAX || r->ny > INT32_MAX)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: raster %zux%zu is too large for GDAL", path, r->nx,
                   r->ny);
  char **opts = NULL;
  opts = CSLSetNameValue(opts, "TILED", "YES");
  opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
  opts = CSLSetNameValue(opts, "PREDICTOR", "3");
  opts = CSLSetNameValue(opts, "BIGTIFF", "IF_SAFER");
  GDALDatasetH ds = GDALCreate(drv, tmp, (int)r->nx, (int)r->ny, 1, GDT_Float32, opts);
  CSLDestroy(opts);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot create: %s", path, gdal_msg());
  ih_status st = IH_OK;
  double gt[6] = {r->x0, r->dx, 0, r->y0, 0, -r->dy};
  GDALSetGeoTransform(ds, gt);
  if (r->crs_wkt && GDALSetProjection(ds, r->crs_wkt) != CE_None) {
    st = ih_fail(err, IH_ERR_CRS, "%s: GDAL does not accept the CRS: %s", path, gdal_msg());
    GDALClose(ds);
    return st;
  }
  GDALRasterBandH b = GDALGetRasterBand(ds, 1);
  double nd = r->has_nodata ? r->nodata : NAN;
  GDALSetRasterNoDataValue(b, nd);
  float ndf = (float)nd;
  /* Write in bands of rows, putting the nodata marker back where z is NaN. */
  size_t rows = 256, w = r->nx;
  float *buf = malloc(rows * w * sizeof(float));
  if (!buf) {
    GDALClose(ds);
    return ih_fail(err, IH_ERR_NOMEM, "%s: no memory for a write buffer", path);
  }
  for (size_t j0 = 0; j0 < r->ny && !st; j0 += rows) {
    size_t nr = r->ny - j0 < rows ? r->ny - j0 : rows;
    for (size_t k = 0; k < nr * w; k++) {
      float v = r->z[j0 * w + k];
      buf[k] = ih_raster_missing(r, v) ? ndf : v;
    }
    if (GDALRasterIO(b, GF_Write, 0, (int)j0, (int)w, (int)nr, buf, (int)w, (int)nr, GDT_Float32, 0,
                     0) != CE_None)
      st = ih_fail(err, IH_ERR_IO, "%s: writing rows %zu.. failed: %s", path, j0, gdal_msg());
  }
  free(buf);
  CPLErrorReset();
  GDALClose(ds);
  if (!st && CPLGetLastErrorType() >= CE_Failure)
    st = ih_fail(err, IH_ERR_IO, "%s: finishing the file failed: %s", path, gdal_msg());
  return st;
}

ih_status ih_raster_write_geotiff(const char *path, const ih_raster *r, ih_error *err) {
  if (!r || !r->z || r->nx == 0 || r->ny == 0)
    return ih_fail(err, IH_ERR_ARG, "%s: nothing to write (empty raster)", path);
  ih__temp_file tf;
  ih_status st = ih__temp_file_begin(&tf, path, err);
  if (st) return st;
  GDALAllRegister();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  CPLErrorReset();
  st = write_tiff(tf.path, path, r, err);
  CPLPopErrorHandler();
  if (!st) st = ih__temp_file_commit(&tf, err);
  else ih__temp_file_discard(&tf);
  return st;
}
