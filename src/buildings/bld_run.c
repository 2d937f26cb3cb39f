/* src/buildings/bld_run.c: the building stage (ih_bld_run, include/isohyp/buildings.h):
 * one pass over the points marks the class 6 returns in a grid over the DEM and gathers
 * the roof detection's moments (bld_roofs.c); where no input has a class 6 return, the
 * roofs are the grid. Then a 3 x 3 closing, GDALPolygonize, and each outline
 * simplified (OGR_G_SimplifyPreserveTopology, GEOS) and squared (bld_square.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gdal.h>
#include <gdal_alg.h>
#include <ogr_api.h>

#include "bld_internal.h"
#include "isohyp/buildings.h"
#include "isohyp/las.h"

void ih_bld_options_default(ih_bld_options *o) {
  memset(o, 0, sizeof *o);
  o->cell = 1;
  o->min_area = 56.25;
  o->simplify = 1;
  o->roof_height = 2;
  o->roof_rms = 0.15;
  o->roof_single = 0.85;
}

/* The pass over one file's points: class 6 into the grid, every return to the roofs. */
typedef struct bld_pass {
  uint8_t *g;
  size_t nx, ny;
  double x0, y0, cell;
  size_t class6;
  ih__bld_roofs *roofs;
} bld_pass;

static void each_point(void *user, const ih_point *p) {
  bld_pass *b = user;
  if (b->roofs) ih__bld_roofs_add(b->roofs, p);
  if (p->classification != 6 || (p->flags & 4u)) return;
  double fx = (p->x - b->x0) / b->cell, fy = (b->y0 - p->y) / b->cell;
  if (!(fx >= 0 && fy >= 0 && fx < (double)b->nx && fy < (double)b->ny)) return;
  b->g[(size_t)fy * b->nx + (size_t)fx] = 1;
  b->class6++;
}

void ih_bld_set_free(ih_bld_set *s) {
  if (!s) return;
  free(s->n);
  free(s->xy);
  memset(s, 0, sizeof *s);
}

/* Whether a squared outline (xy: n vertices, closed) is thin and long: under `width` wide
 * and over 5 times as long, measured along its longest edge and across it (buildings.h:
 * a bridge or a wall, not a roof). */
static int thin_and_long(const double *xy, size_t n, double width) {
  double ux = 1, uy = 0, best = -1;
  for (size_t k = 0; k + 1 < n; k++) {
    double dx = xy[2 * k + 2] - xy[2 * k], dy = xy[2 * k + 3] - xy[2 * k + 1], l = hypot(dx, dy);
    if (l > best) best = l, ux = dx / l, uy = dy / l;
  }
  double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
  for (size_t k = 0; k < n; k++) {
    double a = xy[2 * k] * ux + xy[2 * k + 1] * uy, b = -xy[2 * k] * uy + xy[2 * k + 1] * ux;
    a0 = fmin(a0, a), a1 = fmax(a1, a), b0 = fmin(b0, b), b1 = fmax(b1, b);
  }
  double L = fmax(a1 - a0, b1 - b0), W = fmin(a1 - a0, b1 - b0);
  return W < width && L > 5 * W;
}

/* Whether an outline reaches the edge of the survey (a DEM cell without data, or the DEM's
 * border, within two grid cells of one of its vertices): such a building goes on beyond
 * the data, so ISOM's minimum size, which is the whole building's, does not apply. */
static int at_edge(OGRGeometryH ring, const ih_raster *dem, double cell) {
  int n = OGR_G_GetPointCount(ring);
  for (int k = 0; k < n; k++) {
    double x = OGR_G_GetX(ring, k), y = OGR_G_GetY(ring, k);
    for (int d = 0; d < 4; d++) {
      double px = x + (d == 0 ? 2 : d == 1 ? -2 : 0) * cell, py = y + (d == 2 ? 2 : d == 3 ? -2 : 0) * cell;
      double fx = (px - dem->x0) / dem->dx, fy = (dem->y0 - py) / dem->dy;
      if (!(fx >= 0 && fy >= 0 && fx < (double)dem->nx && fy < (double)dem->ny)) return 1;
      if (ih_raster_missing(dem, dem->z[(size_t)fy * dem->nx + (size_t)fx])) return 1;
    }
  }
  return 0;
}

static ih_status append(ih_bld_set *s, const double *xy, size_t n, size_t *cap_n, size_t *cap_xy,
                        size_t *len_xy, ih_error *err) {
  if (s->count == *cap_n) {
    size_t nc = *cap_n ? *cap_n * 2 : 16;
    size_t *nn = realloc(s->n, nc * sizeof *nn);
    if (!nn) return ih_fail(err, IH_ERR_NOMEM, "buildings: out of memory");
    s->n = nn;
    *cap_n = nc;
  }
  if (*len_xy + 2 * n > *cap_xy) {
    size_t nc = (*len_xy + 2 * n) * 2;
    double *nx = realloc(s->xy, nc * sizeof *nx);
    if (!nx) return ih_fail(err, IH_ERR_NOMEM, "buildings: out of memory");
    s->xy = nx;
    *cap_xy = nc;
  }
  memcpy(s->xy + *len_xy, xy, 2 * n * sizeof *xy);
  *len_xy += 2 * n;
  s->n[s->count++] = n;
  return IH_OK;
}

ih_status ih_bld_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_bld_options *o, ih_bld_set *out,
                     ih_error *err) {
  memset(out, 0, sizeof *out);
  if (!(o->cell > 0)) return ih_fail(err, IH_ERR_ARG, "buildings: cell %g m must be > 0", o->cell);
  double u2m = unit_to_metre > 0 ? unit_to_metre : 1;
  double cell = o->cell / u2m;
  size_t nx = (size_t)ceil(dem->nx * dem->dx / cell - 1e-9), ny = (size_t)ceil(dem->ny * dem->dy / cell - 1e-9);
  if (!nx || !ny) return IH_OK;
  if (!(o->roof_height > 0 && o->roof_rms > 0 && o->roof_single >= 0 && o->roof_single <= 1))
    return ih_fail(err, IH_ERR_ARG, "buildings: roof height %g m, RMS %g m and single share %g: "
                   "the first two must be > 0, the share within 0..1", o->roof_height, o->roof_rms,
                   o->roof_single);
  uint8_t *g = calloc(nx * ny, 1), *t = malloc(nx * ny);
  /* the roofs' moments unless class 6 alone is asked for */
  int want_roofs = o->source != IH_BLD_CLASS6;
  ih__bld_roofs *roofs = g && t && want_roofs ? ih__bld_roofs_new(dem, nx, ny, dem->x0, dem->y0, cell, u2m, o) : NULL;
  if (!g || !t || (want_roofs && !roofs)) {
    free(g);
    free(t);
    return ih_fail(err, IH_ERR_NOMEM, "buildings: out of memory for %zu cells", nx * ny);
  }
  ih_status st = IH_OK;
  ih_las_open_options lo = {.threads = o->threads,
                            .skip = IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE |
                                    IH_SKIP_GPS_TIME | IH_SKIP_RGB | IH_SKIP_NIR |
                                    IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET | IH_SKIP_INTENSITY};
  /* only the points that the grid can place (widened by a cell; ih_las_restrict) */
  ih_las_box_of_grid(&lo, dem->x0, dem->y0, cell, nx, ny);
  bld_pass pass = {g, nx, ny, dem->x0, dem->y0, cell, 0, roofs};
  for (size_t f = 0; f < n_inputs && !st; f++)
    if ((st = ih_las_each_point(inputs[f], &lo, each_point, &pass, err)))
      ih_error_prefix(err, "buildings: ");
  out->class6 = pass.class6;
  if (!st && (o->source == IH_BLD_CLASS6 || (o->source == IH_BLD_AUTO && out->class6)))
    out->source = IH_BLD_CLASS6;
  else if (!st) {
    memset(g, 0, nx * ny); /* IH_BLD_ROOFS asked for: the class 6 marks go */
    out->source = IH_BLD_ROOFS;
    out->roof_returns = ih__bld_roofs_mark(roofs, g);
  }
  ih__bld_roofs_free(roofs);
  if (st) {
    free(g);
    free(t);
    return st;
  }
  ih_grid_morph3(g, t, nx, ny, 1);
  ih_grid_morph3(t, g, nx, ny, 0);
  free(t);
  GDALAllRegister();
  GDALDatasetH ds = GDALCreate(GDALGetDriverByName("MEM"), "", (int)nx, (int)ny, 1, GDT_Byte, NULL);
  GDALDatasetH vs = GDALCreate(GDALGetDriverByName("Memory"), "bld", 0, 0, 0, GDT_Unknown, NULL);
  if (!ds || !vs) {
    if (ds) GDALClose(ds);
    if (vs) GDALClose(vs);
    free(g);
    return ih_fail(err, IH_ERR_NOMEM, "buildings: GDAL could not make its in-memory datasets");
  }
  double gt[6] = {dem->x0, cell, 0, dem->y0, 0, -cell};
  GDALSetGeoTransform(ds, gt);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  if (GDALRasterIO(band, GF_Write, 0, 0, (int)nx, (int)ny, g, (int)nx, (int)ny, GDT_Byte, 0, 0) != CE_None)
    st = ih_fail(err, IH_ERR_IO, "buildings: GDAL: %s", CPLGetLastErrorMsg());
  free(g);
  OGRLayerH layer = st ? NULL : GDALDatasetCreateLayer(vs, "bld", NULL, wkbPolygon, NULL);
  if (!st && !layer) st = ih_fail(err, IH_ERR_IO, "buildings: GDAL: cannot make a layer");
  if (!st && GDALPolygonize(band, band, layer, -1, NULL, NULL, NULL) != CE_None)
    st = ih_fail(err, IH_ERR_IO, "buildings: GDALPolygonize: %s", CPLGetLastErrorMsg());
  size_t cap_n = 0, cap_xy = 0, len_xy = 0;
  double min_area = o->min_area / (u2m * u2m), tol = o->simplify / u2m;
  if (!st) {
    OGR_L_ResetReading(layer);
    OGRFeatureH f;
    while (!st && (f = OGR_L_GetNextFeature(layer))) {
      OGRGeometryH geom = OGR_F_GetGeometryRef(f);
      OGRGeometryH ring = geom && OGR_G_GetGeometryCount(geom) > 0 ? OGR_G_GetGeometryRef(geom, 0) : NULL;
      if (ring) { /* the outline alone, its area with any courtyard */
        OGRGeometryH outline = OGR_G_CreateGeometry(wkbPolygon);
        OGR_G_AddGeometry(outline, ring);
        /* the edge's exemption is class 6's only: a patch of flat returns at the edge is
         * as likely a piece of a crown as a cut roof (bld_roofs.c finds such patches a few
         * m² large in forest), so a roof must have the minimum size within the data */
        int edge = out->source == IH_BLD_CLASS6 && at_edge(ring, dem, cell);
        if (edge || OGR_G_Area(outline) >= min_area) {
          OGRGeometryH sg = OGR_G_SimplifyPreserveTopology(outline, tol);
          OGRGeometryH sr = sg && OGR_G_GetGeometryCount(sg) > 0 ? OGR_G_GetGeometryRef(sg, 0) : NULL;
          int n = sr ? OGR_G_GetPointCount(sr) : 0;
          double *xy = n > 0 ? malloc(2 * (size_t)n * sizeof *xy) : NULL;
          if (xy) {
            for (int k = 0; k < n; k++) xy[2 * k] = OGR_G_GetX(sr, k), xy[2 * k + 1] = OGR_G_GetY(sr, k);
            double *sq = NULL;
            size_t m = ih_bld_square(xy, (size_t)n, tol, &sq);
            /* the squared outline must still be a building of the minimum size */
            double a = 0;
            for (size_t k = 0; k + 1 < m; k++) a += sq[2 * k] * sq[2 * k + 3] - sq[2 * k + 2] * sq[2 * k + 1];
            int thin = out->source == IH_BLD_ROOFS && m && thin_and_long(sq, m, 5 / u2m);
            if (m && !thin && (edge || fabs(a) / 2 >= min_area))
              st = append(out, sq, m, &cap_n, &cap_xy, &len_xy, err);
            free(sq);
            free(xy);
          }
          if (sg) OGR_G_DestroyGeometry(sg);
        }
        OGR_G_DestroyGeometry(outline);
      }
      OGR_F_Destroy(f);
    }
  }
  GDALClose(ds);
  GDALClose(vs);
  if (st) ih_bld_set_free(out);
  return st;
}
