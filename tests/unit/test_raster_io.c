/* tests/unit/test_raster_io.c: ih_raster_read / ih_raster_write_geotiff against GDAL's
 * own view of the files: the shared DTM's georeference and CRS as gdalinfo reports them,
 * a write/read round trip (values, NaN and the nodata marker, geotransform, CRS, no
 * temporary file left), a south-up raster made with GDAL read north-up, and the errors
 * naming the file. */
#define _DEFAULT_SOURCE
#include <cpl_conv.h>
#include <cpl_error.h>
#include <dirent.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/raster.h"

static int epsg_of(const char *wkt) {
  if (!wkt) return -1;
  OGRSpatialReferenceH s = OSRNewSpatialReference(wkt);
  if (!s) return -1;
  OSRAutoIdentifyEPSG(s);
  const char *c = OSRGetAuthorityCode(s, NULL);
  int e = c ? atoi(c) : -1;
  OSRDestroySpatialReference(s);
  return e;
}

int main(void) {
  CPLPushErrorHandler(CPLQuietErrorHandler);
  ih_error err = {0};
  char dir[] = "/tmp/ih_raster_testXXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  char path[256];

  /* the shared DTM: gdalinfo says 1000x1000, origin (296000, 5501000), 1 m, EPSG:2948,
   * nodata -3.4e38 and no cell at it, min 387.57 max 463.91 */
  const char *shared = check_shared();
  char dtm[1024];
  snprintf(dtm, sizeof dtm, "%s/data/dem/alsroads_j5gr_dtm_north.tif", shared);
  ih_raster r;
  CHECK_MSG(ih_raster_read(dtm, 1, &r, &err) == IH_OK, "%s", err.message);
  CHECK(r.nx == 1000 && r.ny == 1000);
  CHECK(r.x0 == 296000 && r.y0 == 5501000 && r.dx == 1 && r.dy == 1);
  CHECK(epsg_of(r.crs_wkt) == 2948);
  CHECK(r.has_nodata && r.nodata < -3e38);
  float mn = INFINITY, mx = -INFINITY;
  size_t nan = 0;
  for (size_t q = 0; q < r.nx * r.ny; q++) {
    if (isnan(r.z[q])) nan++;
    else mn = fminf(mn, r.z[q]), mx = fmaxf(mx, r.z[q]);
  }
  CHECK(nan == 0);
  CHECK_NEAR(mn, 387.57, 1e-4);
  CHECK_NEAR(mx, 463.91, 1e-4);
  /* the value gdallocationinfo reports at pixel (0,0): 440.44 */
  CHECK_NEAR(r.z[0], 440.44, 1e-4);
  ih_raster_free(&r);

  /* round trip with NaN, a nodata marker and a CRS */
  OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
  OSRImportFromEPSG(srs, 3006);
  char *wkt = NULL;
  OSRExportToWkt(srs, &wkt);
  CHECK(ih_raster_alloc(&r, 37, 23, 100000.5, 6400000.25, 0.5, 0.75, wkt, &err) == IH_OK);
  for (size_t q = 0; q < r.nx * r.ny; q++) r.z[q] = (float)(q * 0.37 - 100);
  r.z[5] = NAN;
  r.z[100] = NAN;
  r.has_nodata = 1;
  r.nodata = -9999;
  snprintf(path, sizeof path, "%s/dem.tif", dir);
  CHECK_MSG(ih_raster_write_geotiff(path, &r, &err) == IH_OK, "%s", err.message);
  CHECK(test_files_in(dir) == 1);
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
  CHECK(ds != NULL);
  if (ds) {
    double gt[6];
    GDALGetGeoTransform(ds, gt);
    CHECK(gt[0] == 100000.5 && gt[1] == 0.5 && gt[3] == 6400000.25 && gt[5] == -0.75);
    int has;
    double nd = GDALGetRasterNoDataValue(GDALGetRasterBand(ds, 1), &has);
    CHECK(has && nd == -9999);
    CHECK(GDALGetRasterDataType(GDALGetRasterBand(ds, 1)) == GDT_Float32);
    float v;
    CHECK(GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Read, 5, 0, 1, 1, &v, 1, 1, GDT_Float32, 0, 0) ==
          CE_None);
    CHECK(v == -9999);
    GDALClose(ds);
  }
  ih_raster b;
  CHECK(ih_raster_read(path, 1, &b, &err) == IH_OK);
  CHECK(b.nx == 37 && b.ny == 23 && b.x0 == 100000.5 && b.y0 == 6400000.25 && b.dx == 0.5 &&
        b.dy == 0.75);
  CHECK(epsg_of(b.crs_wkt) == 3006);
  size_t diff = 0;
  for (size_t q = 0; q < r.nx * r.ny; q++)
    if (!(r.z[q] == b.z[q] || (isnan(r.z[q]) && isnan(b.z[q])))) diff++;
  CHECK(diff == 0);
  ih_raster_free(&b);
  /* writing over an existing file */
  r.z[0] = 42;
  CHECK(ih_raster_write_geotiff(path, &r, &err) == IH_OK);
  CHECK(ih_raster_read(path, 1, &b, &err) == IH_OK && b.z[0] == 42);
  ih_raster_free(&b);
  CHECK(test_files_in(dir) == 1);
  ih_raster_free(&r);
  CPLFree(wkt);
  OSRDestroySpatialReference(srs);

  /* a south-up raster (positive pixel height) written by GDAL reads north-up */
  snprintf(path, sizeof path, "%s/southup.tif", dir);
  ds = GDALCreate(GDALGetDriverByName("GTiff"), path, 3, 2, 1, GDT_Float32, NULL);
  double gt[6] = {10, 1, 0, 20, 0, 1}; /* row 0 at y 20..21, row 1 at 21..22 (north) */
  GDALSetGeoTransform(ds, gt);
  float rows[6] = {1, 2, 3, 4, 5, 6};
  CHECK(GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Write, 0, 0, 3, 2, rows, 3, 2, GDT_Float32, 0, 0) ==
        CE_None);
  GDALClose(ds);
  CHECK(ih_raster_read(path, 1, &b, &err) == IH_OK);
  CHECK(b.y0 == 22 && b.dy == 1 && b.z[0] == 4 && b.z[3] == 1);
  ih_raster_free(&b);

  /* errors name the file */
  CHECK(ih_raster_read("/nonexistent/x.tif", 1, &b, &err) == IH_ERR_IO);
  CHECK(strstr(err.message, "/nonexistent/x.tif") != NULL);
  CHECK(ih_raster_read(dtm, 2, &b, &err) == IH_ERR_ARG);
  CHECK(ih_raster_alloc(&r, 4, 4, 0, 0, 1, 1, NULL, &err) == IH_OK);
  CHECK(ih_raster_write_geotiff("/nonexistent/y.tif", &r, &err) == IH_ERR_IO);
  CHECK(strstr(err.message, "/nonexistent/y.tif") != NULL);
  ih_raster_free(&r);
  CHECK(ih_raster_alloc(&r, 0, 4, 0, 0, 1, 1, NULL, &err) == IH_ERR_ARG);

  unlink(path);
  snprintf(path, sizeof path, "%s/dem.tif", dir);
  unlink(path);
  rmdir(dir);
  return check_summary();
}
