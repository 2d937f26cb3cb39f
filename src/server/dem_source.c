/* src/server/dem_source.c: where a preview's DEM comes from (preview.h).
 *
 * A DEM input (GeoTIFF or any raster GDAL reads) is read window by window with GDAL, so a
 * large DEM costs only the tiles previewed. A lidar input is gridded by the library's DEM
 * builder (include/isohyp/dem.h) at the `res` option: the window, as a box in the
 * file's CRS handed to the builder in memory (ih_dem_area_shape), selects the builder's
 * tiles, and their cores are copied into the window.
 */
#include <gdal.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/dem.h"
#include "server/preview.h"

ih_status dem_source_grid(serve_snapshot *in, double res_m, ih_error *err) {
  if (in->kind == SERVE_DEM) return IH_OK;
  if (!(in->unit_to_metre > 0))
    return ih_fail(err, IH_ERR_CRS, "%s: gridding lidar in a geographic CRS is not supported",
                   in->name);
  double r = res_m / in->unit_to_metre;
  double x0 = floor(in->min[0] / r) * r, y1 = ceil(in->max[1] / r) * r;
  double w = ceil((in->max[0] - x0) / r), h = ceil((y1 - in->min[1]) / r);
  if (!(w >= 1 && h >= 1) || w * h > 4e8)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: the bounds give a grid of %.0f x %.0f cells at %g m",
                   in->name, w, h, res_m);
  in->gt[0] = x0, in->gt[1] = r, in->gt[2] = 0, in->gt[3] = y1, in->gt[4] = 0, in->gt[5] = -r;
  in->width = w < 2 ? 2 : (int)w, in->height = h < 2 ? 2 : (int)h;
  in->tile_px = (int)lround(in->tile_size / r);
  if (in->tile_px < 16) in->tile_px = 16;
  return IH_OK;
}

typedef struct copy_ctx {
  ih_raster *win;
} copy_ctx;

/* A finished DEM tile: its core cells that fall in the window. */
static ih_status copy_tile(void *user, const ih_dem_tile *t, ih_error *err) {
  (void)err;
  copy_ctx *c = user;
  const ih_raster *r = t->raster;
  ih_raster *w = c->win;
  long dc = lround((r->x0 - w->x0) / w->dx), dr = lround((w->y0 - r->y0) / w->dy);
  for (size_t y = t->core_y0; y < t->core_y0 + t->core_n; y++) {
    long wr = dr + (long)y;
    if (wr < 0 || wr >= (long)w->ny) continue;
    for (size_t x = t->core_x0; x < t->core_x0 + t->core_n; x++) {
      long wc = dc + (long)x;
      if (wc < 0 || wc >= (long)w->nx) continue;
      float v = r->z[y * r->nx + x];
      w->z[(size_t)wr * w->nx + (size_t)wc] = ih_raster_missing(r, v) ? NAN : v;
    }
  }
  return IH_OK;
}

static ih_status check_plan(void *user, const ih_dem_summary *plan, ih_error *err) {
  copy_ctx *c = user;
  if (fabs(plan->res_units - c->win->dx) > 1e-9 * c->win->dx)
    return ih_fail(err, IH_ERR_ARG, "the DEM builder's cells (%g) are not the preview's (%g)",
                   plan->res_units, c->win->dx);
  return IH_OK;
}

static ih_status lidar_window(const serve_snapshot *in, ih_raster *out, double res_m, int threads,
                              ih_progress progress, ih_error *err) {
  /* the window (pixel-is-area extent of its samples) as a box in the file's CRS */
  double x0 = out->x0, y1 = out->y0, x1 = x0 + out->nx * out->dx, y0 = y1 - out->ny * out->dy;
  ih_dem_options o;
  ih_dem_options_default(&o);
  o.res = res_m;
  o.threads = threads;
  o.area = (ih_dem_area_shape){.kind = IH_DEM_AREA_BOX, .box = {x0, y0, x1, y1},
                               .name = "the preview window"};
  if (in->crs_from_user) o.crs = in->crs_wkt;
  o.progress_grid = progress;
  copy_ctx c = {out};
  ih_dem_callbacks cb = {check_plan, copy_tile};
  ih_dem_summary sum;
  memset(&sum, 0, sizeof sum);
  const char *inputs[1] = {in->path};
  ih_status st = ih_dem_build(inputs, 1, &o, &cb, &c, &sum, err);
  ih_dem_summary_free(&sum);
  if (st && st != IH_ERR_CANCELLED) ih_error_prefix(err, "building the DEM of %s: ", in->name);
  return st;
}

ih_status dem_source_read(const serve_snapshot *in, int c0, int r0, int nx, int ny, double res_m,
                          int threads, ih_progress progress, ih_raster *out, ih_error *err) {
  memset(out, 0, sizeof *out);
  if (nx <= 0 || ny <= 0 || c0 < 0 || r0 < 0 || c0 + nx > in->width || r0 + ny > in->height)
    return ih_fail(err, IH_ERR_ARG, "%s: window %d,%d %dx%d outside the %dx%d grid", in->name,
                   c0, r0, nx, ny, in->width, in->height);
  if (in->kind == SERVE_LIDAR) {
    double r = in->gt[1]; /* cells of the builder's grid: edges at multiples of r */
    ih_status st = ih_raster_alloc(out, (size_t)nx, (size_t)ny, in->gt[0] + c0 * r,
                                   in->gt[3] - r0 * r, r, r, in->crs_wkt, err);
    if (st) return st;
    st = lidar_window(in, out, res_m, threads, progress, err);
    if (st) ih_raster_free(out);
    return st;
  }
  GDALAllRegister();
  GDALDatasetH ds = GDALOpenEx(in->path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot open the raster again", in->name);
  ih_status st = ih_raster_alloc(out, (size_t)nx, (size_t)ny, in->gt[0] + c0 * in->gt[1],
                                 in->gt[3] + r0 * in->gt[5], in->gt[1], -in->gt[5], in->crs_wkt,
                                 err);
  if (st == IH_OK) {
    GDALRasterBandH b = GDALGetRasterBand(ds, 1);
    if (GDALRasterIO(b, GF_Read, c0, r0, nx, ny, out->z, nx, ny, GDT_Float32, 0, 0) != CE_None) {
      st = ih_fail(err, IH_ERR_IO, "%s: reading pixels %d,%d %dx%d failed: %s", in->name, c0, r0,
                   nx, ny, CPLGetLastErrorMsg());
    } else {
      int has = 0;
      double nd = GDALGetRasterNoDataValue(b, &has);
      if (has) {
        float f = (float)nd;
        for (size_t k = 0; k < (size_t)nx * ny; k++)
          if (out->z[k] == f || (isnan(nd) && isnan(out->z[k]))) out->z[k] = NAN;
      }
    }
    if (st) ih_raster_free(out);
  }
  GDALClose(ds);
  return st;
}
