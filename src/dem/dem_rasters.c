/* src/dem/dem_rasters.c: DEM work units from rasters already gridded (any GDAL raster:
 * GeoTIFF, VRT, ...). Several inputs are mosaicked with GDALBuildVRT; with `resample`
 * the mosaic is resampled to the requested resolution (bilinear, GDAL's gdal_translate
 * -tr); then the raster is cut into the same tile_cells × tile_cells units plus overlap
 * as lidar is, the tile grid anchored at the raster's north-west corner (with an area
 * polygon, only the tiles whose core touches it, as for lidar). The raster is
 * held in memory whole (4 bytes a cell): for inputs larger than memory, make the DEM
 * from the lidar instead, or cut the raster first. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gdal.h>
#include <gdal_utils.h>
#include <ogr_srs_api.h>

#include "dem/dem_internal.h"

/* Mosaic and resample into an in-memory GeoTIFF; *path_out names it. */
static ih_status prepare(const char *const *inputs, size_t n, const ih_dem_options *o,
                         char *path_out, size_t size, int *made, ih_error *err) {
  *made = 0;
  GDALAllRegister();
  const char *src = inputs[0];
  char vrt[] = "/vsimem/isohyp_dem_inputs.vrt";
  if (n > 1) {
    int usage = 0;
    GDALDatasetH ds = GDALBuildVRT(vrt, (int)n, NULL, (const char *const *)inputs, NULL, &usage);
    if (!ds) return ih_fail(err, IH_ERR_IO, "%s and %zu more: cannot mosaic these rasters (GDAL: %s)",
                            inputs[0], n - 1, CPLGetLastErrorMsg());
    GDALClose(ds);
    src = vrt;
  }
  if (!o->resample) {
    snprintf(path_out, size, "%s", src);
    *made = n > 1;
    return IH_OK;
  }
  GDALDatasetH in = GDALOpen(src, GA_ReadOnly);
  if (!in) return ih_fail(err, IH_ERR_IO, "%s: cannot open as a raster", src);
  double u2m = 1.0;
  const char *wkt = GDALGetProjectionRef(in);
  if (wkt && *wkt) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(wkt);
    if (srs && OSRIsGeographic(srs)) {
      OSRDestroySpatialReference(srs);
      GDALClose(in);
      return ih_fail(err, IH_ERR_CRS, "%s: the raster's CRS is geographic: reproject it to a projected CRS first (gdalwarp -t_srs)", inputs[0]);
    }
    if (srs) u2m = OSRGetLinearUnits(srs, NULL);
    OSRDestroySpatialReference(srs);
  }
  char tr[64];
  snprintf(tr, sizeof tr, "%.17g", o->res / u2m);
  char *argv[] = {"-of", "GTiff", "-tr", tr, tr, "-r", "bilinear", "-ot", "Float32", NULL};
  GDALTranslateOptions *to = GDALTranslateOptionsNew(argv, NULL);
  snprintf(path_out, size, "/vsimem/isohyp_dem_resampled.tif");
  int usage = 0;
  GDALDatasetH out = GDALTranslate(path_out, in, to, &usage);
  GDALTranslateOptionsFree(to);
  GDALClose(in);
  if (n > 1) VSIUnlink(vrt);
  if (!out) return ih_fail(err, IH_ERR_IO, "%s: resampling to %g m failed (GDAL: %s)", inputs[0], o->res,
                           CPLGetLastErrorMsg());
  GDALClose(out);
  *made = 1;
  return IH_OK;
}

ih_status ih__dem_build_rasters(const char *const *inputs, size_t n_inputs, const ih_dem_options *o,
                                const ih_dem_callbacks *cb, void *user, ih_dem_summary *s,
                                ih_error *err) {
  char path[512];
  int made = 0;
  ih_status st = prepare(inputs, n_inputs, o, path, sizeof path, &made, err);
  if (st) return st;
  ih_raster in = {0};
  st = ih_raster_read(path, 1, &in, err);
  if (made) VSIUnlink(path);
  if (st) return st;
  const size_t tc = (size_t)o->tile_cells;
  double u2m = 1.0;
  if (in.crs_wkt) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(in.crs_wkt);
    if (srs) {
      char *name = NULL;
      u2m = OSRGetLinearUnits(srs, &name);
      snprintf(s->unit_name, sizeof s->unit_name, "%s", name ? name : "metre");
      if (OSRIsGeographic(srs)) {
        OSRDestroySpatialReference(srs);
        ih_raster_free(&in);
        return ih_fail(err, IH_ERR_CRS, "%s: the raster's CRS is geographic (degrees): a DEM for a map "
                       "needs a projected CRS (gdalwarp -t_srs EPSG:nnnn)", inputs[0]);
      }
      OSRDestroySpatialReference(srs);
    }
    s->crs_wkt = strdup(in.crs_wkt);
  } else {
    snprintf(s->unit_name, sizeof s->unit_name, "metre (assumed)");
    strcat(s->warnings, "the raster has no CRS\n");
  }
  if (fabs(in.dx - in.dy) > 1e-9 * in.dx) {
    ih_raster_free(&in);
    return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: cells are %g × %g: isohyp needs square cells (use --res)",
                   inputs[0], in.dx, in.dy);
  }
  s->unit_to_metre = u2m;
  s->res_units = in.dx;
  s->tile_cells = o->tile_cells;
  s->tile_size_units = in.dx * (double)tc;
  size_t ov = (size_t)ceil(o->overlap / (in.dx * u2m) - 1e-9);
  s->overlap_units = ov * in.dx;
  size_t nti = (in.nx + tc - 1) / tc, ntj = (in.ny + tc - 1) / tc;
  s->origin_x = in.x0;
  s->origin_y = in.y0 - (double)ntj * s->tile_size_units;
  s->tile_min_i = s->tile_min_j = 0;
  s->tile_max_i = (int32_t)nti - 1;
  s->tile_max_j = (int32_t)ntj - 1;
  s->has_data_box = 1;
  s->data_box[0] = in.x0;
  s->data_box[1] = in.y0 - (double)in.ny * in.dy;
  s->data_box[2] = in.x0 + (double)in.nx * in.dx;
  s->data_box[3] = in.y0;
  for (size_t k = 0; k < in.nx * in.ny; k++)
    if (!ih_raster_missing(&in, in.z[k])) s->points_read++;
  if (s->points_read == 0) {
    ih_raster_free(&in);
    return ih_fail(err, IH_ERR_EMPTY, "%s: every cell is nodata", inputs[0]);
  }
  /* the area polygon: only the tiles whose core touches it (as for lidar, dem_build.c) */
  unsigned char *keep = NULL;
  ih_dem_area *area = NULL;
  st = ih__dem_area_open(o, &area, err);
  if (st) {
    ih_raster_free(&in);
    return st;
  }
  if (area) {
    keep = calloc(nti * ntj, 1);
    if (!keep) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
    size_t kept = 0;
    for (size_t tj = 0; !st && tj < ntj; tj++)
      for (size_t ti = 0; ti < nti; ti++) {
        double x0 = s->origin_x + (double)ti * s->tile_size_units;
        double y0 = s->origin_y + (double)tj * s->tile_size_units;
        if (!ih__dem_area_touches(area, x0, y0, x0 + s->tile_size_units, y0 + s->tile_size_units))
          continue;
        if (!kept++) {
          s->tile_min_i = s->tile_max_i = (int32_t)ti;
          s->tile_min_j = s->tile_max_j = (int32_t)tj;
        }
        keep[tj * nti + ti] = 1;
        if ((int32_t)ti < s->tile_min_i) s->tile_min_i = (int32_t)ti;
        if ((int32_t)ti > s->tile_max_i) s->tile_max_i = (int32_t)ti;
        if ((int32_t)tj < s->tile_min_j) s->tile_min_j = (int32_t)tj;
        if ((int32_t)tj > s->tile_max_j) s->tile_max_j = (int32_t)tj;
      }
    ih__dem_area_free(area);
    if (!st && !kept)
      st = ih_fail(err, IH_ERR_EMPTY, "%s: the area polygon does not touch the data",
                   ih__dem_area_label(o));
    if (st) {
      free(keep);
      ih_raster_free(&in);
      return st;
    }
  }
  if (cb && cb->begin && (st = cb->begin(user, s, err))) {
    free(keep);
    ih_raster_free(&in);
    return st;
  }
  size_t cells = tc + 2 * ov;
  ih_raster r = {0};
  for (size_t tj = 0; tj < ntj && !st; tj++)
    for (size_t ti = 0; ti < nti && !st; ti++) {
      if (keep && !keep[tj * nti + ti]) continue;
      /* tile row tj counts from the south; raster rows from the north */
      size_t top = (ntj - 1 - tj) * tc; /* first core row in the input */
      st = ih_raster_alloc(&r, cells, cells, in.x0 + (double)(ti * tc) * in.dx - (double)ov * in.dx,
                           in.y0 - (double)top * in.dy + (double)ov * in.dy, in.dx, in.dy, in.crs_wkt, err);
      if (st) break;
      size_t filled = 0;
      for (size_t row = 0; row < cells; row++) {
        long sr = (long)top + (long)row - (long)ov;
        if (sr < 0 || sr >= (long)in.ny) continue;
        for (size_t col = 0; col < cells; col++) {
          long sc = (long)(ti * tc) + (long)col - (long)ov;
          if (sc < 0 || sc >= (long)in.nx) continue;
          float v = in.z[(size_t)sr * in.nx + (size_t)sc];
          if (!ih_raster_missing(&in, v)) {
            r.z[row * cells + col] = v;
            filled++;
          }
        }
      }
      if (filled) {
        ih_dem_tile t = {.i = (int32_t)ti, .j = (int32_t)tj, .raster = &r, .core_x0 = ov, .core_y0 = ov,
                         .core_n = tc, .points = filled};
        if (cb && cb->tile) st = cb->tile(user, &t, err);
        s->tiles++;
        if (!st && o->progress_grid.fn &&
            o->progress_grid.fn(o->progress_grid.user, tj * nti + ti + 1, nti * ntj))
          st = ih_fail(err, IH_ERR_CANCELLED, "cancelled");
      }
      ih_raster_free(&r);
    }
  free(keep);
  ih_raster_free(&in);
  return st;
}
