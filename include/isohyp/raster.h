/* isohyp/raster.h: a single-band float raster in memory (a DEM), and reading / writing
 * it with GDAL.
 *
 * Conventions (the same as GDAL's for "pixel is area" GeoTIFFs, which is what GDAL
 * presents for every raster, point-registered ones included):
 *   - z holds nx*ny values, row-major, row 0 is the NORTHERNMOST row: the value of
 *     column i, row j is z[j*nx + i].
 *   - (x0, y0) is the map position of the north-west CORNER of pixel (0,0), i.e. the
 *     GDAL geotransform origin; dx, dy > 0 are the pixel width and height, rows run
 *     south (geotransform {x0, dx, 0, y0, 0, -dy}).
 *   - The value of pixel (i,j) is the elevation AT ITS CENTRE,
 *         x = x0 + (i + 0.5) * dx,   y = y0 - (j + 0.5) * dy,
 *     which is how the contours (contour.h) and GDAL's own gdal_contour read it.
 *   - Missing cells are NaN in memory. ih_raster_read turns the file's nodata value
 *     into NaN and keeps it in `nodata` so that ih_raster_write_geotiff can put it back.
 *     Code that fills z itself may also mark cells with `nodata` (has_nodata = 1):
 *     use ih_raster_missing() to test a value.
 * Rasters with rotation terms in their geotransform are refused (IH_ERR_UNSUPPORTED);
 * south-up rasters (positive pixel height) are flipped on reading so that the above holds.
 */
#ifndef ISOHYP_RASTER_H
#define ISOHYP_RASTER_H

#include <math.h>
#include <stddef.h>

#include "isohyp/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_raster {
  size_t nx, ny;   /* columns, rows */
  double x0, y0;   /* map coordinates of the north-west corner of pixel (0,0) */
  double dx, dy;   /* pixel width and height in map units, both > 0 */
  float *z;        /* nx*ny values, row 0 north; malloc'd, freed by ih_raster_free */
  int has_nodata;  /* 1 when `nodata` is the file's (or the caller's) no-data marker */
  double nodata;   /* the marker; NaN values are missing whatever has_nodata says */
  char *crs_wkt;   /* the CRS as WKT, or NULL when unknown; malloc'd */
} ih_raster;

/* True when v stands for a missing cell of r. */
static inline int ih_raster_missing(const ih_raster *r, float v) {
  return isnan(v) || (r->has_nodata && v == (float)r->nodata);
}

/* Allocate an nx x ny raster with every value NaN and the given georeference
 * (crs_wkt is copied; NULL allowed). Fails with IH_ERR_ARG on a zero size or a
 * non-positive pixel size, IH_ERR_NOMEM when it does not fit. */
ih_status ih_raster_alloc(ih_raster *r, size_t nx, size_t ny, double x0, double y0, double dx,
                          double dy, const char *crs_wkt, ih_error *err);

/* Read band `band` (1-based) of any GDAL raster at `path` into *out (which the caller
 * frees with ih_raster_free). Values are converted to float; nodata becomes NaN. */
ih_status ih_raster_read(const char *path, int band, ih_raster *out, ih_error *err);

/* Write r as a single-band Float32 GeoTIFF (tiled, DEFLATE with the floating-point
 * predictor), with r->crs_wkt as its CRS and r->nodata (or NaN when has_nodata is 0)
 * as its nodata value. The file is written under a temporary name in the same folder
 * and renamed over `path` only when complete. */
ih_status ih_raster_write_geotiff(const char *path, const ih_raster *r, ih_error *err);

/* r at (x, y) in its CRS: bilinear between the four cell centres around the point, the
 * nearest defined centre where some of them are missing; NaN outside r or with none of
 * the four defined (src/dem/raster_sample.c). */
double ih_raster_bilinear(const ih_raster *r, double x, double y);

/* Free what r owns and zero it; NULL and already-freed rasters are fine. */
void ih_raster_free(ih_raster *r);

#ifdef __cplusplus
}
#endif
#endif
