/* tests/unit/test_contour_write.c: ih_contours_write read back by OGR (the independent
 * reader): for GeoJSON (isohyp's own writer), GeoPackage, Shapefile and DXF, the
 * features, their "level" and "closed" fields (DXF: z = level), every coordinate
 * (GeoJSON and DXF print decimals: 15 significant digits; the binary formats exact),
 * the CRS, nothing left behind but the output, and the errors. The coordinates include
 * the awkward cases of the GeoJSON number formatter: 0, negative, tiny, 1e15-1, 1e20. */
#define _DEFAULT_SOURCE
#include <cpl_conv.h>
#include <cpl_error.h>
#include <dirent.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/contour.h"

static void rm_dir(const char *dir) {
  DIR *d = opendir(dir);
  struct dirent *e;
  char p[512];
  while (d && (e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
    unlink(p);
  }
  if (d) closedir(d);
  rmdir(dir);
}

int main(void) {
  CPLPushErrorHandler(CPLQuietErrorHandler);
  GDALAllRegister();
  /* three lines: a ring, an open line with awkward numbers, a long line */
  static double ring[] = {100.25, 200.5, 101.5, 201, 100.75, 199.125, 100.25, 200.5};
  static double odd[] = {0,     -0.5,   -123.456789012345, 1e-4, 999999999999999.0, 3.5e-7,
                         -1e20, 6502485.76556123, 12.0000000001,  -7};
  double *lng = malloc(2 * 5000 * sizeof(double));
  for (int k = 0; k < 5000; k++) lng[2 * k] = 404000.5 + k * 0.731, lng[2 * k + 1] = 6500000.5 - k * 0.377;
  ih_polyline lines[3] = {{417.5, 1, 4, ring}, {-20, 0, 5, odd}, {1e-3, 0, 5000, lng}};
  ih_contour_set set = {3, lines, 1, 0, NULL};
  OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
  OSRImportFromEPSG(srs, 3006);
  char *wkt = NULL;
  OSRExportToWkt(srs, &wkt);
  char dir[] = "/tmp/ih_cwrite_testXXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  const char *exts[] = {"geojson", "gpkg", "shp", "dxf"};
  const size_t nfiles[] = {1, 1, 4, 1}; /* .shp .shx .dbf .prj */
  size_t before = 0;
  for (int e = 0; e < 4; e++) {
    char path[512];
    snprintf(path, sizeof path, "%s/out.%s", dir, exts[e]);
    ih_error err = {0};
    ih_status st = ih_contours_write(&set, path, wkt, &err);
    CHECK_MSG(st == IH_OK, "%s: %s", exts[e], err.message);
    CHECK_MSG(test_files_in(dir) == before + nfiles[e], "%s: %zu files in the folder", exts[e],
              test_files_in(dir));
    before = test_files_in(dir);
    GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR, NULL, NULL, NULL);
    CHECK_MSG(ds != NULL, "%s: OGR cannot open it", exts[e]);
    if (!ds) continue;
    OGRLayerH l = GDALDatasetGetLayer(ds, 0);
    int dxf = e == 3;
    CHECK(OGR_L_GetFeatureCount(l, TRUE) == 3);
    if (!dxf) {
      OGRSpatialReferenceH s2 = OGR_L_GetSpatialRef(l);
      if (s2) OSRAutoIdentifyEPSG(s2);
      const char *code = s2 ? OSRGetAuthorityCode(s2, NULL) : NULL;
      CHECK_MSG(code && !strcmp(code, "3006"), "%s: CRS not EPSG:3006 (%s)", exts[e],
                code ? code : "none");
    }
    OGR_L_ResetReading(l);
    OGRFeatureH f;
    size_t idx = 0, bad = 0;
    while ((f = OGR_L_GetNextFeature(l))) {
      const ih_polyline *pl = idx < 3 ? &lines[idx] : NULL;
      OGRGeometryH g = OGR_F_GetGeometryRef(f);
      if (!pl || !g || (size_t)OGR_G_GetPointCount(g) != pl->n) {
        bad++;
      } else {
        if (!dxf) {
          if (OGR_F_GetFieldAsDouble(f, OGR_F_GetFieldIndex(f, "level")) != pl->level) bad++;
          if (OGR_F_GetFieldAsInteger(f, OGR_F_GetFieldIndex(f, "closed")) != pl->closed) bad++;
        }
        for (size_t k = 0; k < pl->n; k++) {
          double x = OGR_G_GetX(g, (int)k), y = OGR_G_GetY(g, (int)k);
          double tx = e == 0 || dxf ? 1e-14 * fabs(pl->xy[2 * k]) : 0;
          double ty = e == 0 || dxf ? 1e-14 * fabs(pl->xy[2 * k + 1]) : 0;
          if (fabs(x - pl->xy[2 * k]) > tx || fabs(y - pl->xy[2 * k + 1]) > ty) {
            if (bad < 3) fprintf(stderr, "%s: vertex %zu of line %zu: %.17g %.17g read as %.17g %.17g\n",
                                 exts[e], k, idx, pl->xy[2 * k], pl->xy[2 * k + 1], x, y);
            bad++;
          }
          if (dxf && OGR_G_GetZ(g, (int)k) != pl->level) bad++;
        }
      }
      OGR_F_Destroy(f);
      idx++;
    }
    CHECK_MSG(bad == 0 && idx == 3, "%s: %zu features read, %zu differences", exts[e], idx, bad);
    GDALClose(ds);
  }
  /* an empty set is a valid, empty file */
  char path[512];
  snprintf(path, sizeof path, "%s/empty.geojson", dir);
  ih_contour_set empty = {0};
  ih_error err = {0};
  CHECK(ih_contours_write(&empty, path, NULL, &err) == IH_OK);
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR, NULL, NULL, NULL);
  CHECK(ds && OGR_L_GetFeatureCount(GDALDatasetGetLayer(ds, 0), TRUE) == 0);
  if (ds) GDALClose(ds);
  /* errors */
  snprintf(path, sizeof path, "%s/out.kml", dir);
  CHECK(ih_contours_write(&set, path, wkt, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "out.kml") != NULL);
  CHECK(ih_contours_write(&set, "/nonexistent/dir/x.geojson", wkt, &err) == IH_ERR_IO);
  CHECK(ih_contours_write(&set, "/nonexistent/dir/x.gpkg", wkt, &err) == IH_ERR_IO);
  CHECK(ih_contours_write(&set, "/nonexistent/dir/x.shp", wkt, &err) == IH_ERR_IO);
  CHECK(strstr(err.message, "/nonexistent/dir/x.shp") != NULL);
  rm_dir(dir);
  free(lng);
  CPLFree(wkt);
  OSRDestroySpatialReference(srs);
  return check_summary();
}
