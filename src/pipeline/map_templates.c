/* src/pipeline/map_templates.c: the rasters a map was made from, as GeoTIFFs beside it that
 * its .omap links as georeferenced templates (issue 13: the mapper opens the map and finds
 * them in OpenOrienteering Mapper's template list, aligned).
 *
 *   MAP.hillshade.tif   Horn/Lambert hillshade of the true DEM (ih_hillshade: gdaldem's
 *                       model, light from 315°, 45° high), its DEM grid
 *   MAP.slope.tif       Horn slope of the true DEM (ih_slope: gdaldem slope), DEM grid:
 *                       gray = 255 - round(min(slope, 60°) * 4.25), white flat, black 60°
 *   MAP.canopy.tif      highest return above the ground in each vegetation cell
 *                       (ih_veg_rasters.canopy): gray = 255 - round(min(h, 51 m) * 5)
 *   MAP.vegdensity.tif  low-vegetation share of the vegetation stage (returns in
 *                       [veg-low-min, veg-low-max) / returns below veg-low-max, what
 *                       decides 406/408/410, vegetation.h) per cell, unsmoothed:
 *                       gray = 255 - round(share * 255)
 * (MAP: the .omap's path without its extension.) Darker is more everywhere but in the
 * hillshade. The last two only for lidar inputs with returns above the ground.
 *
 * Format: 8-bit GeoTIFF, band 1 gray, band 2 alpha (0 where there is no data: the DEM's
 * gaps and edge, cells without returns), deflate. 8 bits because OpenOrienteering Mapper
 * 0.9.5 shows only GDT_Byte rasters (src/gdal/gdal_image_reader.cpp: gray, gray + alpha,
 * palette or RGB(A) of bytes); the mappings above give back the values (slope within
 * 0.12°, height within 0.1 m). Geotransform and CRS are the DEM's (the map's CRS), north
 * up, so Mapper places them by the file itself. The .omap names each by its path relative
 * to the map and by its absolute path, as Mapper itself writes them. Written through GDAL into temporaries of
 * the map's output set (base/output_set.h): all outputs or none.
 *
 * A work unit of a plan (src/cluster/unit_run.c: no .omap, a core) writes the same
 * rasters as DIR/KIND.tif in its folder, cut to the cells of each grid that meet its core
 * (ih__grid_window: a core edge between cells keeps the cell it cuts, which the neighbour
 * keeps too, with the same value); its DEM reaches beyond the core by the plan's overlap,
 * so the hillshade and slope of a core's edge cells see their real neighbours. The merge
 * (src/cluster/merge_rasters.c) mosaics them into MAP.KIND.tif and links them by the
 * names and paths made here (ih__map_template_path, ih__map_templates_link).
 *
 * `--layers` on an existing map (map_refresh.c) writes only the templates of the layers it
 * regenerates (ih__map_templates_of_layers): hillshade and slope with the contours, cliffs
 * or boulders, canopy height and vegetation density with the vegetation; the others stay
 * as they are. Each is the same file a full run with the same options writes, renamed
 * over the old one with the refreshed map in the same output set.
 */
#define _DEFAULT_SOURCE /* realpath */
#include "pipeline/map_layers.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>

#include "isohyp/hillshade.h"

static const char *const KIND[IH_TPL_COUNT] = {"hillshade", "slope", "canopy", "vegdensity"};

const char *ih__map_template_kind(int kind) { return kind >= 0 && kind < IH_TPL_COUNT ? KIND[kind] : "?"; }

ih_status ih__map_template_path(const char *out_omap, const char *dir, int kind, char *buf, size_t size,
                                ih_error *err) {
  int w;
  if (out_omap) {
    size_t n = strlen(out_omap);
    if (n > 5 && (!strcmp(out_omap + n - 5, ".omap") || !strcmp(out_omap + n - 5, ".xmap"))) n -= 5;
    w = snprintf(buf, size, "%.*s.%s.tif", (int)n, out_omap, ih__map_template_kind(kind));
  } else {
    w = snprintf(buf, size, "%s/%s.tif", dir ? dir : ".", ih__map_template_kind(kind));
  }
  if (w < 0 || (size_t)w >= size)
    return ih_fail(err, IH_ERR_ARG, "%s: the path is too long", out_omap ? out_omap : dir ? dir : ".");
  return IH_OK;
}

void ih__grid_window(double x0, double y0, double dx, double dy, size_t nx, size_t ny, const double *box,
                     size_t win[4]) {
  win[0] = win[1] = 0;
  win[2] = nx;
  win[3] = ny;
  if (!box) return;
  const double e = 1e-6;
  /* a cell holds [x0 + c dx, x0 + (c + 1) dx) x (y0 - (r + 1) dy, y0 - r dy]: a point on
   * the box's south edge (which the half-open box holds) is in the row below that edge
   * when the edge is a cell edge */
  double c[4] = {floor((box[0] - x0) / dx + e), floor((y0 - box[3]) / dy + e), ceil((box[2] - x0) / dx - e),
                 floor((y0 - box[1]) / dy + e) + 1};
  const double lim[4] = {(double)nx, (double)ny, (double)nx, (double)ny};
  for (int k = 0; k < 4; k++) win[k] = c[k] <= 0 ? 0 : c[k] >= lim[k] ? (size_t)lim[k] : (size_t)c[k];
}

/* the window win (ih__grid_window) of gray + alpha bytes (rows of nx each) as a GeoTIFF at
 * tmp (final: the name for messages); x0, y0 the grid's north-west corner */
static ih_status write_gray_alpha(const char *tmp, const char *final, const uint8_t *gray,
                                  const uint8_t *alpha, size_t nx, const size_t win[4], double x0, double y0,
                                  double dx, double dy, const char *crs_wkt, ih_error *err) {
  const size_t wx = win[2] - win[0], wy = win[3] - win[1];
  GDALAllRegister();
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  if (!drv) return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: GDAL has no GTiff driver", final);
  if (nx > INT32_MAX || wy > INT32_MAX) return ih_fail(err, IH_ERR_ARG, "%s: too large", final);
  char **opts = NULL;
  opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
  opts = CSLSetNameValue(opts, "PHOTOMETRIC", "MINISBLACK");
  opts = CSLSetNameValue(opts, "ALPHA", "YES"); /* band 2: unassociated alpha */
  opts = CSLSetNameValue(opts, "TILED", "YES");
  CPLErrorReset();
  GDALDatasetH ds = GDALCreate(drv, tmp, (int)wx, (int)wy, 2, GDT_Byte, opts);
  CSLDestroy(opts);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot create it (GDAL: %s)", final, CPLGetLastErrorMsg());
  double gt[6] = {x0 + (double)win[0] * dx, dx, 0, y0 - (double)win[1] * dy, 0, -dy};
  ih_status st = IH_OK;
  if (GDALSetGeoTransform(ds, gt) != CE_None || (crs_wkt && GDALSetProjection(ds, crs_wkt) != CE_None))
    st = ih_fail(err, IH_ERR_IO, "%s: cannot set its georeferencing (GDAL: %s)", final, CPLGetLastErrorMsg());
  const uint8_t *band[2] = {gray, alpha};
  for (int b = 0; b < 2 && !st; b++) {
    GDALRasterBandH h = GDALGetRasterBand(ds, b + 1);
    const uint8_t *first = band[b] + win[1] * nx + win[0]; /* rows of nx bytes: line spacing nx */
    if (GDALRasterIO(h, GF_Write, 0, 0, (int)wx, (int)wy, (void *)first, (int)wx, (int)wy, GDT_Byte, 1,
                     (int)nx) != CE_None)
      st = ih_fail(err, IH_ERR_IO, "%s: writing failed (GDAL: %s)", final, CPLGetLastErrorMsg());
  }
  CPLErrorReset();
  GDALClose(ds);
  if (!st && CPLGetLastErrorType() >= CE_Failure)
    st = ih_fail(err, IH_ERR_IO, "%s: writing failed (GDAL: %s)", final, CPLGetLastErrorMsg());
  return st;
}

/* The absolute path of final (its folder exists: the map goes there) into out
 * (IH_PATH_MAX); "" when it cannot be made. */
static void absolute(const char *final, char *out) {
  out[0] = '\0';
  const char *slash = strrchr(final, '/');
  char dir[IH_PATH_MAX], real[PATH_MAX];
  snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - final) + (slash == final) : 1, slash ? final : ".");
  if (!realpath(dir, real)) return;
  int w = snprintf(out, IH_PATH_MAX, "%s/%s", strcmp(real, "/") ? real : "", slash ? slash + 1 : final);
  if (w < 0 || w >= IH_PATH_MAX) out[0] = '\0';
}

static uint8_t darker(double v, double per_unit, double max_v) {
  if (v < 0) v = 0;
  if (v > max_v) v = max_v;
  double g = 255.0 - floor(v * per_unit + 0.5);
  return (uint8_t)(g < 0 ? 0 : g);
}

/* the gray and alpha of one template into g, a (n bytes each) */
static ih_status fill(int kind, const ih_raster *dem, const ih_veg_rasters *veg, int threads,
                      uint8_t *g, uint8_t *a, ih_error *err) {
  size_t n = kind <= IH_TPL_SLOPE ? dem->nx * dem->ny : veg->nx * veg->ny;
  ih_status st = IH_OK;
  if (kind == IH_TPL_HILLSHADE) {
    ih_hillshade_options ho;
    ih_hillshade_options_default(&ho);
    ho.threads = threads;
    if ((st = ih_hillshade(dem, &ho, g, err))) return st;
    for (size_t k = 0; k < n; k++) a[k] = g[k] ? 255 : 0;
  } else if (kind == IH_TPL_SLOPE) {
    float *s = malloc(n * sizeof *s);
    if (!s) return ih_fail(err, IH_ERR_NOMEM, "slope template: out of memory");
    if (!(st = ih_slope(dem, 1.0, threads, s, err)))
      for (size_t k = 0; k < n; k++) {
        a[k] = isnan(s[k]) ? 0 : 255;
        g[k] = isnan(s[k]) ? 0 : darker(s[k], 255.0 / 60.0, 60.0);
      }
    free(s);
  } else if (kind == IH_TPL_CANOPY) {
    for (size_t k = 0; k < n; k++) {
      float h = veg->canopy[k];
      a[k] = isnan(h) ? 0 : 255;
      g[k] = isnan(h) ? 0 : darker(h, 5.0, 51.0);
    }
  } else {
    for (size_t k = 0; k < n; k++) {
      uint32_t below = veg->n_below[k];
      a[k] = below ? 255 : 0;
      g[k] = below ? darker((double)veg->n_low[k] / below, 255.0, 1.0) : 0;
    }
  }
  return st;
}

unsigned ih__map_templates_of_layers(unsigned layers) {
  unsigned k = 0;
  if (layers & ((1u << IH_MAP_LAYER_CONTOURS) | (1u << IH_MAP_LAYER_CLIFFS) | (1u << IH_MAP_LAYER_BOULDERS)))
    k |= (1u << IH_TPL_HILLSHADE) | (1u << IH_TPL_SLOPE);
  if (layers & (1u << IH_MAP_LAYER_VEGETATION)) k |= (1u << IH_TPL_CANOPY) | (1u << IH_TPL_VEGDENSITY);
  return k;
}

void ih__map_templates_link(ih__map_templates *t, const char *final, int kind) {
  if (t->count >= IH_TPL_COUNT) return;
  const char *slash = strrchr(final, '/');
  snprintf(t->names[t->count], IH_PATH_MAX, "%s", slash ? slash + 1 : final);
  absolute(final, t->abs[t->count]);
  t->items[t->count] = (ih_omap_template){t->names[t->count], t->abs[t->count][0] ? t->abs[t->count] : NULL,
                                          kind == IH_TPL_HILLSHADE};
  t->count++;
}

ih_status ih__map_templates_write(const char *out_omap, const char *dir, const double *core, unsigned kinds,
                                  const ih_raster *dem, const ih_veg_rasters *veg, const char *crs_wkt,
                                  int threads, ih__output_set *outs, ih__map_templates *t, ih_error *err) {
  memset(t, 0, sizeof *t);
  int nk = veg && veg->nx && veg->ny && veg->canopy && veg->n_below ? IH_TPL_COUNT : IH_TPL_CANOPY;
  if (!(kinds & IH_TPL_ALL)) return IH_OK;
  /* with a core, hillshade and slope of the core's cells and one more on each side (their
   * 3 x 3 neighbours), not of the whole DEM: the same values, a unit's work on its core */
  ih_raster sub = {0};
  size_t dw[4];
  ih__grid_window(dem->x0, dem->y0, dem->dx, dem->dy, dem->nx, dem->ny, core, dw);
  if (core && dw[0] < dw[2] && dw[1] < dw[3]) {
    size_t c0 = dw[0] ? dw[0] - 1 : 0, r0 = dw[1] ? dw[1] - 1 : 0;
    size_t c1 = dw[2] < dem->nx ? dw[2] + 1 : dw[2], r1 = dw[3] < dem->ny ? dw[3] + 1 : dw[3];
    ih_status sst = ih_raster_alloc(&sub, c1 - c0, r1 - r0, dem->x0 + (double)c0 * dem->dx,
                                    dem->y0 - (double)r0 * dem->dy, dem->dx, dem->dy, NULL, err);
    if (sst) return sst;
    sub.has_nodata = dem->has_nodata;
    sub.nodata = dem->nodata;
    for (size_t r = r0; r < r1; r++)
      memcpy(sub.z + (r - r0) * sub.nx, dem->z + r * dem->nx + c0, sub.nx * sizeof *sub.z);
    dem = &sub;
  }
  size_t most = dem->nx * dem->ny;
  if (nk == IH_TPL_COUNT && veg->nx * veg->ny > most) most = veg->nx * veg->ny;
  uint8_t *g = malloc(most), *a = malloc(most);
  ih_status st = g && a ? IH_OK : ih_fail(err, IH_ERR_NOMEM, "templates: out of memory");
  char final[IH_PATH_MAX];
  for (int k = 0; k < nk && !st; k++) {
    if (!(kinds & (1u << k))) continue;
    const int on_dem = k <= IH_TPL_SLOPE;
    size_t win[4];
    if (on_dem) ih__grid_window(dem->x0, dem->y0, dem->dx, dem->dy, dem->nx, dem->ny, core, win);
    else ih__grid_window(veg->x0, veg->y0, veg->cell, veg->cell, veg->nx, veg->ny, core, win);
    if (win[0] >= win[2] || win[1] >= win[3]) continue; /* the core holds none of its cells */
    const char *tmp;
    if ((st = ih__map_template_path(out_omap, dir, k, final, sizeof final, err))) break;
    if ((st = ih__output_set_add(outs, final, &tmp, err))) break;
    if ((st = fill(k, dem, veg, threads, g, a, err))) break;
    if (on_dem)
      st = write_gray_alpha(tmp, final, g, a, dem->nx, win, dem->x0, dem->y0, dem->dx, dem->dy, crs_wkt, err);
    else
      st = write_gray_alpha(tmp, final, g, a, veg->nx, win, veg->x0, veg->y0, veg->cell, veg->cell, crs_wkt, err);
    if (st) break;
    ih__map_templates_link(t, final, k);
  }
  free(g);
  free(a);
  ih_raster_free(&sub);
  return st;
}
