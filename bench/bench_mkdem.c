/* bench/bench_mkdem.c: `bench_mkdem OUT.tif [N [RES [NY]]]`: write an N x N (default 4096;
 * N x NY when NY is given) synthetic DEM of RES m cells (default 1; EPSG:3006) for the
 * contour and memory benchmarks: hills at several scales plus a smooth small-scale
 * roughness, about 250 m of relief (in metres, whatever RES), written with
 * ih_raster_write_geotiff. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <ogr_srs_api.h>
#include <cpl_conv.h>

#include "isohyp/raster.h"

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: bench_mkdem OUT.tif [N]\n");
    return 2;
  }
  size_t n = argc > 2 ? (size_t)atol(argv[2]) : 4096;
  double res = argc > 3 ? atof(argv[3]) : 1.0;
  size_t ny = argc > 4 ? (size_t)atol(argv[4]) : n;
  if (n < 1 || ny < 1 || !(res > 0)) {
    fprintf(stderr, "usage: bench_mkdem OUT.tif [N [RES [NY]]]\n");
    return 2;
  }
  OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
  OSRImportFromEPSG(srs, 3006);
  char *wkt = NULL;
  OSRExportToWkt(srs, &wkt);
  ih_raster r;
  ih_error err = {0};
  if (ih_raster_alloc(&r, n, ny, 400000, 6500000 + (double)ny * res, res, res, wkt, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < n; i++) {
      double x = (double)i * res, y = (double)j * res;
      double z = 300 + 60 * sin(x / 400) * cos(y / 530) + 25 * sin(x / 97 + y / 150) +
                 8 * sin(x / 23) * sin(y / 31) + 1.5 * sin(x / 5.3 + 2 * sin(y / 7.1)) * cos(y / 4.7);
      r.z[j * n + i] = (float)z;
    }
  if (ih_raster_write_geotiff(argv[1], &r, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  ih_raster_free(&r);
  CPLFree(wkt);
  OSRDestroySpatialReference(srs);
  return 0;
}
