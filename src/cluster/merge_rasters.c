/* src/cluster/merge_rasters.c: the merge's rasters (include/isohyp/merge.h): one raster file
 * of every unit (units/NAME/hillshade.tif, slope.tif, canopy.tif, vegdensity.tif, the
 * template GeoTIFFs that src/pipeline/map_templates.c writes cut at the unit's core, and
 * surface.tif, dem.tif over the unit's extent) as one mosaic of the units' cores, written as
 * a GeoTIFF beside the merged map.
 *
 * The mosaic is a GDAL VRT (GDAL's "VRT -- GDAL Virtual Format" specification: a
 * VRTDataset whose bands are ComplexSources, each a SrcRect of a unit's file placed at a
 * DstRect), written here as XML text rather than by GDALBuildVRT because each source is a
 * window of its file, the cells that meet the unit's core (ih__grid_window, the rule the
 * units' own templates are cut by), which GDALBuildVRT cannot cut; GDALTranslate then copies
 * the whole VRT (or a sheet's window of it) into a deflate-compressed, tiled GeoTIFF
 * (BIGTIFF=IF_SAFER), gray + alpha bytes for a template, float32 with NaN as no data for
 * surface and DEM. GDAL streams that copy through its block cache, in swaths, so the
 * mosaic is never held whole: the cache is held at 16 MiB (or less, when it was set lower)
 * while it runs. The mosaic's grid is the first unit's (plan order); the units of a plan
 * share the DEM's fixed tile grid, so their cells fall on it. A cell that two cores share
 * (a core edge that is not on a cell edge) is in both units' windows with the same value
 * (the DEM cell is the same in every unit that holds it, and its 3 x 3 neighbours lie in
 * both overlaps); the source later in plan order is drawn last. A cell a unit has no data
 * in (alpha 0, or NaN) does not cover another unit's (the sources' mask band, or NODATA).
 */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_utils.h>

#include "cluster/merge_internal.h"
#include "pipeline/map_layers.h"

/* the growing text of the VRT */
typedef struct sbuf {
  char *s;
  size_t n, cap;
  int bad;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...) {
  if (b->bad) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? b->cap - b->n : 0, fmt, ap);
    va_end(ap);
    if (w < 0) {
      b->bad = 1;
      return;
    }
    if (b->s && b->n + (size_t)w < b->cap) {
      b->n += (size_t)w;
      return;
    }
    size_t nc = b->cap ? 2 * b->cap : 4096;
    while (nc < b->n + (size_t)w + 1) nc *= 2;
    char *ns = realloc(b->s, nc);
    if (!ns) {
      b->bad = 1;
      return;
    }
    b->s = ns;
    b->cap = nc;
  }
}

/* text as XML character data (a path) */
static void sb_xml(sbuf *b, const char *text) {
  for (const char *p = text; *p; p++) switch (*p) {
      case '&': sb_printf(b, "&amp;"); break;
      case '<': sb_printf(b, "&lt;"); break;
      case '>': sb_printf(b, "&gt;"); break;
      case '"': sb_printf(b, "&quot;"); break;
      default: sb_printf(b, "%c", *p);
    }
}

/* one unit's file: its window and where that lies */
typedef struct tile {
  const char *path;
  size_t win[4];
  double x0, y0; /* the window's north-west corner */
} tile;

void ih__merge_mosaic_free(ih__mmosaic *m) {
  free(m->vrt);
  memset(m, 0, sizeof *m);
}

ih_status ih__merge_mosaic_open(const ih_merge_options *o, const char *file, ih__mmosaic *m, ih_error *err) {
  memset(m, 0, sizeof *m);
  GDALAllRegister();
  char (*paths)[4096] = malloc(o->nunits * sizeof *paths);
  tile *t = malloc(o->nunits * sizeof *t);
  if (!paths || !t) {
    free(paths);
    free(t);
    return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
  }
  size_t nt = 0;
  int bands = 0;
  GDALDataType type = GDT_Unknown;
  char *wkt = NULL;
  ih_status st = IH_OK;
  for (size_t k = 0; k < o->nunits && !st; k++) {
    struct stat sb;
    snprintf(paths[k], sizeof paths[k], "%s/%s", o->units[k].dir, file);
    if (stat(paths[k], &sb) || !S_ISREG(sb.st_mode)) continue; /* this unit has none */
    CPLErrorReset();
    GDALDatasetH ds = GDALOpen(paths[k], GA_ReadOnly);
    double gt[6];
    if (!ds || GDALGetGeoTransform(ds, gt) != CE_None || gt[2] != 0 || gt[4] != 0 || !(gt[1] > 0) || !(gt[5] < 0)) {
      st = ih_fail(err, IH_ERR_FORMAT, "%s: not a north-up GeoTIFF (GDAL: %s)", paths[k],
                   ds ? "no plain geotransform" : CPLGetLastErrorMsg());
      if (ds) GDALClose(ds);
      break;
    }
    int nb = GDALGetRasterCount(ds);
    GDALDataType ty = nb ? GDALGetRasterDataType(GDALGetRasterBand(ds, 1)) : GDT_Unknown;
    size_t nx = (size_t)GDALGetRasterXSize(ds), ny = (size_t)GDALGetRasterYSize(ds);
    if (!nt) {
      bands = nb;
      type = ty;
      m->dx = gt[1];
      m->dy = -gt[5];
      const char *p = GDALGetProjectionRef(ds);
      wkt = p && *p ? strdup(p) : NULL;
      if (!((ty == GDT_Byte && nb == 2) || (ty == GDT_Float32 && nb == 1)))
        st = ih_fail(err, IH_ERR_FORMAT, "%s: %d bands of %s: a unit's raster is gray + alpha bytes or one float32 band",
                     paths[k], nb, GDALGetDataTypeName(ty));
    } else if (nb != bands || ty != type || fabs(gt[1] - m->dx) > 1e-9 * m->dx || fabs(-gt[5] - m->dy) > 1e-9 * m->dy) {
      st = ih_fail(err, IH_ERR_FORMAT, "%s: %d bands of %s, cells %g x %g: the first unit's %s has %d of %s, cells %g x %g",
                   paths[k], nb, GDALGetDataTypeName(ty), gt[1], -gt[5], file, bands, GDALGetDataTypeName(type), m->dx,
                   m->dy);
    }
    GDALClose(ds);
    if (st) break;
    tile *u = &t[nt];
    u->path = paths[k];
    ih__grid_window(gt[0], gt[3], gt[1], -gt[5], nx, ny, o->units[k].core, u->win);
    if (u->win[0] >= u->win[2] || u->win[1] >= u->win[3]) continue; /* no cell in its core */
    u->x0 = gt[0] + (double)u->win[0] * gt[1];
    u->y0 = gt[3] + (double)u->win[1] * gt[5];
    nt++;
  }
  if (st || !nt) {
    free(paths);
    free(t);
    free(wkt);
    return st;
  }
  /* the grid: the first tile's cells, grown over every tile */
  double x0 = t[0].x0, y0 = t[0].y0, x1 = -INFINITY, y1 = INFINITY;
  for (size_t k = 0; k < nt; k++) {
    double kx0 = t[0].x0 + floor((t[k].x0 - t[0].x0) / m->dx + 1e-6) * m->dx;
    double ky0 = t[0].y0 - floor((t[0].y0 - t[k].y0) / m->dy + 1e-6) * m->dy;
    x0 = fmin(x0, kx0);
    y0 = fmax(y0, ky0);
    x1 = fmax(x1, t[k].x0 + (double)(t[k].win[2] - t[k].win[0]) * m->dx);
    y1 = fmin(y1, t[k].y0 - (double)(t[k].win[3] - t[k].win[1]) * m->dy);
  }
  m->x0 = x0;
  m->y0 = y0;
  m->nx = (size_t)ceil((x1 - x0) / m->dx - 1e-6);
  m->ny = (size_t)ceil((y0 - y1) / m->dy - 1e-6);
  m->bytes = type == GDT_Byte;
  if (m->nx > INT32_MAX || m->ny > INT32_MAX) {
    st = ih_fail(err, IH_ERR_ARG, "merge: the mosaic of %s is %zu x %zu cells, too large for GDAL", file, m->nx, m->ny);
    free(paths);
    free(t);
    free(wkt);
    return st;
  }
  sbuf b = {0};
  sb_printf(&b, "<VRTDataset rasterXSize=\"%zu\" rasterYSize=\"%zu\">\n", m->nx, m->ny);
  if (wkt) {
    sb_printf(&b, "  <SRS>");
    sb_xml(&b, wkt);
    sb_printf(&b, "</SRS>\n");
  }
  sb_printf(&b, "  <GeoTransform>%.17g, %.17g, 0, %.17g, 0, %.17g</GeoTransform>\n", m->x0, m->dx, m->y0, -m->dy);
  for (int band = 1; band <= bands; band++) {
    sb_printf(&b, "  <VRTRasterBand dataType=\"%s\" band=\"%d\">\n", m->bytes ? "Byte" : "Float32", band);
    if (m->bytes) sb_printf(&b, "    <ColorInterp>%s</ColorInterp>\n", band == 1 ? "Gray" : "Alpha");
    else sb_printf(&b, "    <NoDataValue>nan</NoDataValue>\n");
    for (size_t k = 0; k < nt; k++) {
      const tile *u = &t[k];
      /* a fraction of a cell off the first tile's grid (a vegetation cell that does not
       * divide the DEM tile): GDAL places it by nearest neighbour, within half a cell */
      double dx = (u->x0 - m->x0) / m->dx, dy = (m->y0 - u->y0) / m->dy;
      if (fabs(dx - round(dx)) < 1e-6) dx = round(dx);
      if (fabs(dy - round(dy)) < 1e-6) dy = round(dy);
      size_t w = u->win[2] - u->win[0], h = u->win[3] - u->win[1];
      sb_printf(&b, "    <ComplexSource>\n      <SourceFilename relativeToVRT=\"0\">");
      sb_xml(&b, u->path);
      sb_printf(&b, "</SourceFilename>\n      <SourceBand>%d</SourceBand>\n", band);
      sb_printf(&b, "      <SrcRect xOff=\"%zu\" yOff=\"%zu\" xSize=\"%zu\" ySize=\"%zu\"/>\n", u->win[0], u->win[1], w, h);
      sb_printf(&b, "      <DstRect xOff=\"%.17g\" yOff=\"%.17g\" xSize=\"%zu\" ySize=\"%zu\"/>\n", dx, dy, w, h);
      if (m->bytes) sb_printf(&b, "      <UseMaskBand>true</UseMaskBand>\n");
      else sb_printf(&b, "      <NODATA>nan</NODATA>\n");
      sb_printf(&b, "    </ComplexSource>\n");
    }
    sb_printf(&b, "  </VRTRasterBand>\n");
  }
  sb_printf(&b, "</VRTDataset>\n");
  free(paths);
  free(t);
  free(wkt);
  if (b.bad) {
    free(b.s);
    return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
  }
  m->vrt = b.s;
  m->tiles = nt;
  return IH_OK;
}

ih_status ih__merge_mosaic_write(const ih__mmosaic *m, const size_t win[4], const char *tmp, const char *final,
                                 ih_error *err) {
  if (!m->vrt || win[0] >= win[2] || win[1] >= win[3]) return ih_fail(err, IH_ERR_ARG, "%s: nothing to write", final);
  CPLErrorReset();
  GDALDatasetH vrt = GDALOpen(m->vrt, GA_ReadOnly);
  if (!vrt) return ih_fail(err, IH_ERR_FORMAT, "%s: the units' mosaic does not open (GDAL: %s)", final, CPLGetLastErrorMsg());
  char c0[32], r0[32], w[32], h[32];
  snprintf(c0, sizeof c0, "%zu", win[0]);
  snprintf(r0, sizeof r0, "%zu", win[1]);
  snprintf(w, sizeof w, "%zu", win[2] - win[0]);
  snprintf(h, sizeof h, "%zu", win[3] - win[1]);
  char *argv_b[] = {"-of", "GTiff", "-srcwin", c0, r0, w, h, "-co", "COMPRESS=DEFLATE", "-co", "TILED=YES",
                    "-co", "BIGTIFF=IF_SAFER", "-co", "PHOTOMETRIC=MINISBLACK", "-co", "ALPHA=YES", NULL};
  char *argv_f[] = {"-of", "GTiff", "-srcwin", c0, r0, w, h, "-co", "COMPRESS=DEFLATE", "-co", "TILED=YES",
                    "-co", "BIGTIFF=IF_SAFER", "-co", "PREDICTOR=3", NULL};
  GDALTranslateOptions *to = GDALTranslateOptionsNew(m->bytes ? argv_b : argv_f, NULL);
  ih_status st = IH_OK;
  if (!to) st = ih_fail(err, IH_ERR_ARG, "%s: GDAL refuses the copy's options (%s)", final, CPLGetLastErrorMsg());
  /* bounded memory: GDAL's block cache (default 5 % of the physical memory) held at
   * 16 MiB while the copy streams (at 64 MiB the cache filled: a 1600 m map in units
   * peaked 21 MiB above --templates=off, at 16 MiB 3 MiB, no slower;
   * bench/bench_map_area.sh --compare templates); process-wide, as GDAL's cache is, and
   * set back after */
  GIntBig cache = GDALGetCacheMax64();
  if (!st && cache > ((GIntBig)16 << 20)) GDALSetCacheMax64((GIntBig)16 << 20);
  int usage = 0;
  GDALDatasetH out = st ? NULL : GDALTranslate(tmp, vrt, to, &usage);
  if (!st && !out) st = ih_fail(err, IH_ERR_IO, "%s: writing the mosaic failed (GDAL: %s)", final, CPLGetLastErrorMsg());
  if (out) {
    CPLErrorReset();
    GDALClose(out);
    if (!st && CPLGetLastErrorType() >= CE_Failure)
      st = ih_fail(err, IH_ERR_IO, "%s: writing the mosaic failed (GDAL: %s)", final, CPLGetLastErrorMsg());
  }
  GDALSetCacheMax64(cache);
  GDALTranslateOptionsFree(to);
  GDALClose(vrt);
  return st;
}
