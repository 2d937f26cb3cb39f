/* src/pipeline/map_run.c: lidar or DEM to an orienteering map (include/isohyp/mapmaker.h):
 * the stages of the library run one after the other on one in-memory DEM mosaic. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "isohyp/parallel.h"
#include "isohyp/cluster.h"
#include "isohyp/contour.h"
#include "isohyp/cost.h"
#include "isohyp/crs.h"
#include "isohyp/georef.h"
#include "isohyp/las_cache.h"
#include "isohyp/mapmaker.h"
#include "isohyp/method.h"
#include "isohyp/omap.h"
#include "isohyp/score.h"
#include "isohyp/vegetation.h"
#include "pipeline/map_layers.h"
#include "pipeline/map_refresh.h"
#include "pipeline/map_render.h"
#include "pipeline/map_units.h"

void ih_mapmaker_options_default(ih_mapmaker_options *o) {
  memset(o, 0, sizeof *o);
  ih_dem_options_default(&o->dem);
  ih_method_options_default(&o->method);
  ih_carto_options_default(&o->carto);
  ih_relief_options_default(&o->relief);
  o->scale = 15000;
  o->png_dpi = 600;
  o->vegetation = 1;
  ih_veg_options_default(&o->veg);
  o->buildings = 1;
  ih_bld_options_default(&o->bld);
  o->water = 1;
  ih_wat_options_default(&o->wat);
  ih_int_options_default(&o->inten);
  snprintf(o->intensity_symbol, sizeof o->intensity_symbol, "301");
  o->templates = 1;
  o->layers = IH_MAP_LAYERS_ALL;
  o->point_cache = 1;
  o->map_unit = 1000;
}

void ih_mapmaker_summary_free(ih_mapmaker_summary *s) {
  if (s) ih_dem_summary_free(&s->dem);
}

/* ---- the DEM tiles into one raster ------------------------------------------------- */

typedef struct mosaic {
  ih_raster r;
  int32_t min_i, max_j;
  int tile_cells;
  size_t budget; /* bytes (cost.h) */
  size_t full_nx, full_ny; /* the tiles' extent, which places the map's centre */
  int over_budget;
  ih_method method;
  double veg_cell_m; /* > 0: the vegetation layer's cell (metres), for the memory check */
  double bld_cell_m; /* > 0: the building grid's cell (metres) */
  int water;         /* the water grid (src/water), on the DEM's cells; 2 with the lakes */
  const char *png;   /* the picture (src/pipeline/map_render.c), for its size and memory */
  double png_dpi;
  unsigned scale;
  int png_hillshade;
} mosaic;

/* What a map run holds per DEM cell, besides a bounded working set (src/method/mosaic.c:
 * the smoothing in blocks, naive/optimize per window): the DEM mosaic and the method's
 * result (4 + 4 bytes), naive/optimize's first-cover values (4), and the contours and
 * cartography on them; measured with bench/bench_map_memory.sh. */
#define MAP_BYTES_PER_CELL 24.0
#define MAP_BYTES_FIXED (96.0 * 1048576) /* libraries, a smoothing block, GDAL: 60-85 MiB measured */
/* The vegetation layer per cell of its own (src/vegetation): 11 counters and the canopy
 * height (48 bytes), 9 summed-area tables while classifying (72), the class (1). */
#define VEG_BYTES_PER_CELL 121.0
/* The building grid (src/buildings) per cell of its own: the grid and its closing copy;
 * the water grid (src/water) the same per DEM cell. */
#define BLD_BYTES_PER_CELL 2.0
/* the lakes without returns (src/water/wat_gaps.c): their counts, heights, labels and
 * stack, at most 20 bytes a DEM cell */
#define WAT_LAKE_BYTES_PER_CELL 20.0
/* The roof detection's moments (src/buildings/bld_roofs.c) per cell of the building grid. */
#define ROOF_BYTES_PER_CELL 44.0

static ih_status mosaic_begin(void *user, const ih_dem_summary *plan, ih_error *err) {
  mosaic *m = user;
  double T = plan->tile_size_units;
  size_t nx = (size_t)(plan->tile_max_i - plan->tile_min_i + 1) * (size_t)plan->tile_cells;
  size_t ny = (size_t)(plan->tile_max_j - plan->tile_min_j + 1) * (size_t)plan->tile_cells;
  double x0 = plan->origin_x + plan->tile_min_i * T, y1 = plan->origin_y + (plan->tile_max_j + 1) * T;
  m->full_nx = nx;
  m->full_ny = ny;
  /* the tiles' cells beyond the data hold nothing: the mosaic stops at the data's east and
   * south edges (a 100000 x 1 DEM is 100000 cells, not 391 tiles of 256²) */
  if (plan->has_data_box) {
    double res = plan->res_units;
    double cols = ceil((plan->data_box[2] - x0) / res - 1e-6);
    double rows = ceil((y1 - plan->data_box[1]) / res - 1e-6);
    if (cols >= 1 && cols < (double)nx) nx = (size_t)cols;
    if (rows >= 1 && rows < (double)ny) ny = (size_t)rows;
  }
  double need = (double)nx * (double)ny * MAP_BYTES_PER_CELL + MAP_BYTES_FIXED;
  if (m->veg_cell_m > 0) {
    double r = plan->res_units * plan->unit_to_metre / m->veg_cell_m;
    need += (double)nx * (double)ny * r * r * VEG_BYTES_PER_CELL;
  }
  if (m->bld_cell_m > 0) {
    double r = plan->res_units * plan->unit_to_metre / m->bld_cell_m;
    need += (double)nx * (double)ny * r * r * (BLD_BYTES_PER_CELL + ROOF_BYTES_PER_CELL);
  }
  if (m->water) need += (double)nx * (double)ny * (BLD_BYTES_PER_CELL + (m->water > 1 ? WAT_LAKE_BYTES_PER_CELL : 0));
  char detail[160];
  snprintf(detail, sizeof detail, "%zu x %zu cells of %g m, %.0f bytes a cell", nx, ny,
           plan->res_units * plan->unit_to_metre, MAP_BYTES_PER_CELL);
  ih_status st = ih_cost_check_bytes(need, m->budget, "the map", detail, err);
  if (st) {
    m->over_budget = 1;
    return st;
  }
  if (m->png) { /* the picture's pixels, out of what the map leaves of the budget: on the
                  mosaic's extent, a bound of the picture's (the cells with a height) */
    int w, h;
    double u = plan->res_units * plan->unit_to_metre;
    ih_status pst = ih__mapmaker_png_size(m->png, nx * u, ny * u, m->scale, m->png_dpi, m->png_hillshade,
                                          need < (double)m->budget ? (size_t)((double)m->budget - need) : 0,
                                          &w, &h, NULL, err);
    if (pst) {
      m->over_budget = 1;
      return pst;
    }
  }
  m->min_i = plan->tile_min_i;
  m->max_j = plan->tile_max_j;
  m->tile_cells = plan->tile_cells;
  return ih_raster_alloc(&m->r, nx, ny, x0, y1, plan->res_units, plan->res_units, plan->crs_wkt,
                         err);
}

static ih_status mosaic_tile(void *user, const ih_dem_tile *t, ih_error *err) {
  (void)err;
  mosaic *m = user;
  size_t x0 = (size_t)(t->i - m->min_i) * (size_t)m->tile_cells;
  size_t y0 = (size_t)(m->max_j - t->j) * (size_t)m->tile_cells;
  if (x0 >= m->r.nx || y0 >= m->r.ny) return IH_OK;
  size_t cols = m->r.nx - x0 < t->core_n ? m->r.nx - x0 : t->core_n;
  size_t rows = m->r.ny - y0 < t->core_n ? m->r.ny - y0 : t->core_n;
  for (size_t row = 0; row < rows; row++)
    memcpy(m->r.z + (y0 + row) * m->r.nx + x0,
           t->raster->z + (t->core_y0 + row) * t->raster->nx + t->core_x0, cols * sizeof(float));
  return IH_OK;
}

/* ---- carto features into map objects ------------------------------------------------ */

static ih_status add_features(ih_map *map, const ih_carto_set *cs, ih_error *err) {
  ih_map_vertex *buf = NULL;
  size_t cap = 0;
  ih_status st = IH_OK;
  for (size_t k = 0; k < cs->count && !st; k++) {
    const ih_carto_feature *f = &cs->features[k];
    if (f->geom == IH_CARTO_POINT) {
      st = ih_map_add_point(map, f->code, f->v[0].x, f->v[0].y, f->angle, err);
      continue;
    }
    if (f->n > cap) {
      ih_map_vertex *nb = realloc(buf, f->n * sizeof *nb);
      if (!nb) {
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
        break;
      }
      buf = nb;
      cap = f->n;
    }
    for (size_t v = 0; v < f->n; v++)
      buf[v] = (ih_map_vertex){f->v[v].x, f->v[v].y, f->v[v].flags & IH_MAP_CURVE_START};
    st = f->geom == IH_CARTO_RING ? ih_map_add_ring(map, f->code, buf, f->n, err)
                                  : ih_map_add_line(map, f->code, buf, f->n, err);
  }
  free(buf);
  return st;
}

static ih_status add_relief(ih_map *map, const ih_relief_set *rs, ih_error *err) {
  ih_status st = IH_OK;
  for (size_t k = 0; k < rs->count && !st; k++) {
    const ih_relief_line *l = &rs->lines[k];
    ih_map_vertex *v = malloc(l->n * sizeof *v);
    if (!v) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < l->n; i++) v[i] = (ih_map_vertex){l->xy[2 * i], l->xy[2 * i + 1], 0};
    st = ih_map_add_line(map, l->code, v, l->n, err);
    free(v);
  }
  for (size_t k = 0; k < rs->npoints && !st; k++)
    st = ih_map_add_point(map, rs->points[k].code, rs->points[k].x, rs->points[k].y, 0, err);
  return st;
}

/* The vegetation areas, by class (401 first: the drawing order of ISOM's colours is
 * Mapper's by colour priority; within a colour the later object is on top). */
/* One polygon with its holes as an area object of `code` (buf: scratch vertices). */
static ih_status add_polygon(ih_map *map, const char *code, const ih_veg_polygon *p,
                             ih_map_vertex **buf, size_t *cap, ih_error *err) {
  ih_status st = IH_OK;
  const double *xy = p->xy;
  for (size_t r = 0; r < p->rings && !st; r++) {
    size_t n = p->ring_n[r];
    if (n > *cap) {
      ih_map_vertex *nb = realloc(*buf, n * sizeof *nb);
      if (!nb) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
      *buf = nb;
      *cap = n;
    }
    for (size_t v = 0; v < n; v++) (*buf)[v] = (ih_map_vertex){xy[2 * v], xy[2 * v + 1], 0};
    xy += 2 * n;
    st = r == 0 ? ih_map_add_ring(map, code, *buf, n, err) : ih_map_add_hole(map, *buf, n, err);
  }
  return st;
}

static ih_status add_vegetation(ih_map *map, const ih_veg_polygons *vp,
                                const ih_symbol_set *symbols, ih_error *err) {
  ih_map_vertex *buf = NULL;
  size_t cap = 0;
  ih_status st = IH_OK;
  /* a user's symbol set without the dotted or striped variants: the plain symbol under
   * them (402 -> 401, 404 -> 403, 407/409 -> 405); none at all: the class is left out */
  static const int fallback[IH_VEG_CLASSES] = {0, 0, IH_VEG_OPEN, 0, IH_VEG_ROUGH, 0, 0,
                                               IH_VEG_FOREST, 0, IH_VEG_FOREST, 0};
  const char *use[IH_VEG_CLASSES] = {0};
  for (int c = 1; c < IH_VEG_CLASSES; c++) {
    ih_symbol_info si;
    ih_error e2 = {0};
    int k = c;
    while (k && ih_symbol_set_find(symbols, ih_veg_code(k), &si, &e2) != IH_OK) k = fallback[k];
    use[c] = k ? ih_veg_code(k) : NULL;
  }
  for (size_t k = 0; k < vp->count && !st; k++)
    if (use[vp->items[k].cls]) st = add_polygon(map, use[vp->items[k].cls], &vp->items[k], &buf, &cap, err);
  free(buf);
  return st;
}

/* The water (301, and 302 for the shallow water's cls 3; left out when the symbol set has
 * no such symbol). */
static ih_status add_water(ih_map *map, const ih_veg_polygons *wp, const ih_symbol_set *symbols,
                           ih_error *err) {
  ih_symbol_info si;
  ih_error e2 = {0};
  if (!wp->count) return IH_OK;
  const int has301 = ih_symbol_set_find(symbols, "301", &si, &e2) == IH_OK;
  const int has302 = ih_symbol_set_find(symbols, "302", &si, &e2) == IH_OK;
  ih_map_vertex *buf = NULL;
  size_t cap = 0;
  ih_status st = IH_OK;
  for (size_t k = 0; k < wp->count && !st; k++) {
    const int sh = wp->items[k].cls == 3;
    if (sh ? has302 : has301) st = add_polygon(map, sh ? "302" : "301", &wp->items[k], &buf, &cap, err);
  }
  free(buf);
  return st;
}

/* The intensity filter's areas (include/isohyp/intensity.h) as `code`; left out when the
 * symbol set has no such symbol. */
static ih_status add_intensity(ih_map *map, const ih_veg_polygons *ip, const char *code,
                               const ih_symbol_set *symbols, ih_error *err) {
  ih_symbol_info si;
  ih_error e2 = {0};
  if (!ip->count || ih_symbol_set_find(symbols, code, &si, &e2) != IH_OK) return IH_OK;
  ih_map_vertex *buf = NULL;
  size_t cap = 0;
  ih_status st = IH_OK;
  for (size_t k = 0; k < ip->count && !st; k++) st = add_polygon(map, code, &ip->items[k], &buf, &cap, err);
  free(buf);
  return st;
}

/* The buildings (521; left out when the symbol set has no 521). */
static ih_status add_buildings(ih_map *map, const ih_bld_set *b, const ih_symbol_set *symbols,
                               ih_error *err) {
  ih_symbol_info si;
  ih_error e2 = {0};
  if (!b->count || ih_symbol_set_find(symbols, "521", &si, &e2) != IH_OK) return IH_OK;
  ih_status st = IH_OK;
  const double *xy = b->xy;
  for (size_t k = 0; k < b->count && !st; k++) {
    ih_map_vertex *v = malloc(b->n[k] * sizeof *v);
    if (!v) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    for (size_t q = 0; q < b->n[k]; q++) v[q] = (ih_map_vertex){xy[2 * q], xy[2 * q + 1], 0};
    st = ih_map_add_ring(map, "521", v, b->n[k], err);
    free(v);
    xy += 2 * b->n[k];
  }
  return st;
}

/* The vector features (vector.h), each with its code; a code the symbol set lacks is left
 * out. Power lines (510, 511) get a pylon bar at each vertex (Mapper's dash points). */
static ih_status add_vector(ih_map *map, const ih_vec_set *v, const ih_symbol_set *symbols,
                            unsigned layers, ih_error *err) {
  ih_map_vertex *buf = NULL;
  size_t cap = 0;
  ih_status st = IH_OK;
  for (size_t k = 0; k < v->count && !st; k++) {
    const ih_vec_feature *f = &v->items[k];
    ih_symbol_info si;
    ih_error e2 = {0};
    if (ih_symbol_set_find(symbols, f->code, &si, &e2) != IH_OK) continue;
    int layer = ih_map_layer_of(f->code); /* --layers: only the named ones' (map_refresh.c) */
    if (layer >= 0 && !(layers & (1u << layer))) continue;
    unsigned fl = !strcmp(f->code, "510") || !strcmp(f->code, "511") ? IH_MAP_DASH_POINT : 0;
    const double *xy = f->xy;
    for (size_t r = 0; r < f->rings && !st; r++) {
      size_t n = f->ring_n[r];
      if (n > cap) {
        ih_map_vertex *nb = realloc(buf, n * sizeof *nb);
        if (!nb) {
          st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
          break;
        }
        buf = nb;
        cap = n;
      }
      for (size_t q = 0; q < n; q++) buf[q] = (ih_map_vertex){xy[2 * q], xy[2 * q + 1], fl};
      xy += 2 * n;
      if (!f->area)
        st = ih_map_add_line(map, f->code, buf, n, err);
      else
        st = r == 0 ? ih_map_add_ring(map, f->code, buf, n, err) : ih_map_add_hole(map, buf, n, err);
    }
  }
  free(buf);
  return st;
}

/* The lidar's buildings that overlap a vector building (521) are dropped: the user's
 * outline replaces them. Returns how many. */
static size_t drop_overlapped_buildings(ih_bld_set *b, const ih_vec_set *v) {
  size_t kept = 0, dropped = 0, src = 0, dst = 0;
  for (size_t k = 0; k < b->count; k++) {
    size_t n = b->n[k];
    if (ih_vec_overlaps(v, "521", &n, 1, b->xy + 2 * src)) {
      dropped++;
    } else {
      memmove(b->xy + 2 * dst, b->xy + 2 * src, 2 * n * sizeof *b->xy);
      b->n[kept++] = n;
      dst += n;
    }
    src += n;
  }
  b->count = kept;
  return dropped;
}

/* The same for the lidar's water areas (301) under vector water. */
static size_t drop_overlapped_water(ih_veg_polygons *w, const ih_vec_set *v) {
  size_t kept = 0, dropped = 0;
  for (size_t k = 0; k < w->count; k++) {
    ih_veg_polygon *p = &w->items[k];
    if (ih_vec_overlaps(v, "301", p->ring_n, p->rings, p->xy)) {
      dropped++;
      free(p->xy);
      free(p->ring_n);
    } else {
      w->items[kept++] = *p;
    }
  }
  w->count = kept;
  return dropped;
}

/* ---- every object as GeoJSON, or GeoPackage by the .gpkg extension (Bézier segments
 * flattened to 8 chords each). Fields: code, level, angle_deg, and on every contour line
 * (101, 102, 103; closed ones as polygons, whose ring keeps the line's vertex order) the
 * declared direction "higher": "right" (contour.h, IH_CONTOUR_HIGHER_FIELD), as `isohyp
 * contours` writes it: the lines are the contour stage's isolines of the method's surface
 * (higher ground on the right, contour.h), cut, simplified and fitted by the cartography
 * without being turned (carto.h), so `isohyp score` keeps them as they are. (The base
 * map's 101.2 helper contours are in the .omap only.) ------------------------------------ */

static void flatten(const ih_carto_feature *f, OGRGeometryH line) {
  for (size_t v = 0; v < f->n;) {
    if ((f->v[v].flags & 1u) && v + 3 < f->n) {
      const ih_carto_vertex *p = &f->v[v];
      for (int s = 0; s < 8; s++) {
        double t = s / 8.0, u = 1 - t;
        double x = u * u * u * p[0].x + 3 * u * u * t * p[1].x + 3 * u * t * t * p[2].x + t * t * t * p[3].x;
        double y = u * u * u * p[0].y + 3 * u * u * t * p[1].y + 3 * u * t * t * p[2].y + t * t * t * p[3].y;
        OGR_G_AddPoint_2D(line, x, y);
      }
      v += 3;
    } else {
      OGR_G_AddPoint_2D(line, f->v[v].x, f->v[v].y);
      v++;
    }
  }
}

/* With a core (a plan's work unit): areas cut at it (OGR's intersection), points kept
 * where it holds them; contours, their cartography and cliffs were cut before (map run,
 * ih_relief_cliffs_core). */
static int in_core(const double *core, double x, double y) {
  return !core || (x >= core[0] && x < core[2] && y >= core[1] && y < core[3]);
}

static OGRGeometryH core_cut(OGRGeometryH g, OGRGeometryH box) {
  if (!box) return g;
  CPLPushErrorHandler(CPLQuietErrorHandler);
  OGRGeometryH c = OGR_G_Intersection(g, box);
  if (!c) { /* GEOS refuses an invalid polygon (a ring touching itself): made valid first */
    OGRGeometryH v = OGR_G_MakeValid(g);
    if (v) c = OGR_G_Intersection(v, box);
    if (v) OGR_G_DestroyGeometry(v);
  }
  CPLPopErrorHandler();
  CPLErrorReset();
  int dim = OGR_G_GetDimension(g);
  if (c && wkbFlatten(OGR_G_GetGeometryType(c)) == wkbGeometryCollection) {
    /* an area's cut can touch the box in points or lines: keep the parts of the area's own
     * dimension (a polygon's polygons, a line's lines), as one multi-geometry */
    OGRGeometryH m = OGR_G_CreateGeometry(dim == 2 ? wkbMultiPolygon : wkbMultiLineString);
    for (int k = 0; k < OGR_G_GetGeometryCount(c); k++) {
      OGRGeometryH part = OGR_G_GetGeometryRef(c, k);
      if (OGR_G_GetDimension(part) != dim) continue;
      OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(part));
      if (t == wkbMultiPolygon || t == wkbMultiLineString)
        for (int q = 0; q < OGR_G_GetGeometryCount(part); q++) OGR_G_AddGeometry(m, OGR_G_GetGeometryRef(part, q));
      else
        OGR_G_AddGeometry(m, part);
    }
    OGR_G_DestroyGeometry(c);
    c = m;
  }
  if (c && OGR_G_GetDimension(c) != dim) { /* an area that only touches the core */
    OGR_G_DestroyGeometry(c);
    c = NULL;
  }
  OGR_G_DestroyGeometry(g);
  if (c && OGR_G_IsEmpty(c)) {
    OGR_G_DestroyGeometry(c);
    c = NULL;
  }
  return c;
}

static ih_status write_geojson(const char *path, const ih_carto_set *cs, const ih_veg_polygons *veg,
                               const ih_veg_polygons *wat, const ih_veg_polygons *ins, const char *ins_code,
                               const ih_bld_set *bld, const ih_vec_set *vec,
                               const ih_relief_set *rs, const char *wkt,
                               const double *core, size_t *written, ih_error *err) {
  GDALAllRegister();
  const char *dot = strrchr(path, '.');
  int gpkg = dot && !strcasecmp(dot, ".gpkg");
  ih__temp_file tf;
  ih_status st = ih__temp_file_begin(&tf, path, err);
  if (st) return st;
  const char *tmp = tf.path;
  GDALDriverH drv = GDALGetDriverByName(gpkg ? "GPKG" : "GeoJSON");
  GDALDatasetH ds = drv ? GDALCreate(drv, tmp, 0, 0, 0, GDT_Unknown, NULL) : NULL;
  if (!ds) {
    ih__temp_file_discard(&tf);
    return ih_fail(err, IH_ERR_IO, "%s: cannot create (GDAL: %s)", path, CPLGetLastErrorMsg());
  }
  OGRSpatialReferenceH srs = wkt ? OSRNewSpatialReference(wkt) : NULL;
  OGRLayerH layer = GDALDatasetCreateLayer(ds, "map", srs, wkbUnknown, NULL);
  if (srs) OSRDestroySpatialReference(srs);
  OGRFieldDefnH fc = OGR_Fld_Create("code", OFTString), fl = OGR_Fld_Create("level", OFTReal),
                fa = OGR_Fld_Create("angle_deg", OFTReal), fh = OGR_Fld_Create(IH_CONTOUR_HIGHER_FIELD, OFTString);
  OGR_L_CreateField(layer, fc, 1);
  OGR_L_CreateField(layer, fl, 1);
  OGR_L_CreateField(layer, fa, 1);
  OGR_L_CreateField(layer, fh, 1);
  OGR_Fld_Destroy(fc);
  OGR_Fld_Destroy(fl);
  OGR_Fld_Destroy(fa);
  OGR_Fld_Destroy(fh);
  OGRGeometryH box = NULL;
  if (core) {
    OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
    OGR_G_AddPoint_2D(ring, core[0], core[1]);
    OGR_G_AddPoint_2D(ring, core[2], core[1]);
    OGR_G_AddPoint_2D(ring, core[2], core[3]);
    OGR_G_AddPoint_2D(ring, core[0], core[3]);
    OGR_G_AddPoint_2D(ring, core[0], core[1]);
    box = OGR_G_CreateGeometry(wkbPolygon);
    OGR_G_AddGeometryDirectly(box, ring);
  }
  *written = 0;
  for (size_t k = 0; k < veg->count + wat->count + ins->count && !st; k++) { /* the areas first, as in the map */
    size_t kw = k - veg->count, ki = kw - wat->count;
    const ih_veg_polygon *p = k < veg->count ? &veg->items[k] : kw < wat->count ? &wat->items[kw] : &ins->items[ki];
    OGRFeatureH feat = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    OGR_F_SetFieldString(feat, 0, k < veg->count ? ih_veg_code(p->cls) : kw < wat->count ? (p->cls == 3 ? "302" : "301") : ins_code);
    OGRGeometryH g = OGR_G_CreateGeometry(wkbPolygon);
    const double *xy = p->xy;
    for (size_t r = 0; r < p->rings; r++) {
      OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
      for (size_t v = 0; v < p->ring_n[r]; v++, xy += 2) OGR_G_AddPoint_2D(ring, xy[0], xy[1]);
      OGR_G_AddGeometryDirectly(g, ring);
    }
    if ((g = core_cut(g, box))) {
      OGR_F_SetGeometryDirectly(feat, g);
      if (OGR_L_CreateFeature(layer, feat) != OGRERR_NONE)
        st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed", path);
      ++*written;
    }
    OGR_F_Destroy(feat);
  }
  const double *bxy = bld->xy;
  for (size_t k = 0; k < bld->count && !st; k++) { /* then the buildings */
    OGRFeatureH feat = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    OGR_F_SetFieldString(feat, 0, "521");
    OGRGeometryH g = OGR_G_CreateGeometry(wkbPolygon), ring = OGR_G_CreateGeometry(wkbLinearRing);
    for (size_t v = 0; v < bld->n[k]; v++, bxy += 2) OGR_G_AddPoint_2D(ring, bxy[0], bxy[1]);
    OGR_G_AddGeometryDirectly(g, ring);
    if ((g = core_cut(g, box))) {
      OGR_F_SetGeometryDirectly(feat, g);
      if (OGR_L_CreateFeature(layer, feat) != OGRERR_NONE)
        st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed", path);
      ++*written;
    }
    OGR_F_Destroy(feat);
  }
  for (size_t k = 0; k < vec->count && !st; k++) { /* then the user's vector features */
    const ih_vec_feature *f = &vec->items[k];
    OGRFeatureH feat = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    OGR_F_SetFieldString(feat, 0, f->code);
    OGRGeometryH g = OGR_G_CreateGeometry(f->area ? wkbPolygon : wkbLineString);
    const double *xy = f->xy;
    for (size_t r = 0; r < f->rings; r++) {
      OGRGeometryH ring = f->area ? OGR_G_CreateGeometry(wkbLinearRing) : g;
      for (size_t v = 0; v < f->ring_n[r]; v++, xy += 2) OGR_G_AddPoint_2D(ring, xy[0], xy[1]);
      if (f->area) OGR_G_AddGeometryDirectly(g, ring);
    }
    if ((g = core_cut(g, box))) { /* a unit's share (a line cut at its core, as the cliffs) */
      OGR_F_SetGeometryDirectly(feat, g);
      if (OGR_L_CreateFeature(layer, feat) != OGRERR_NONE)
        st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed", path);
      ++*written;
    }
    OGR_F_Destroy(feat);
  }
  for (size_t k = 0; k < cs->count && !st; k++) {
    const ih_carto_feature *f = &cs->features[k];
    OGRFeatureH feat = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    OGR_F_SetFieldString(feat, 0, f->code);
    OGR_F_SetFieldDouble(feat, 1, f->level);
    if (f->geom != IH_CARTO_POINT &&
        (f->kind == IH_CARTO_CONTOUR || f->kind == IH_CARTO_INDEX_CONTOUR || f->kind == IH_CARTO_FORM_LINE))
      OGR_F_SetFieldString(feat, 3, IH_CONTOUR_HIGHER_RIGHT);
    OGRGeometryH g;
    if (f->geom == IH_CARTO_POINT) {
      g = OGR_G_CreateGeometry(wkbPoint);
      OGR_G_SetPoint_2D(g, 0, f->v[0].x, f->v[0].y);
      OGR_F_SetFieldDouble(feat, 2, f->angle * 180.0 / IH_PI);
    } else if (f->geom == IH_CARTO_RING) {
      OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
      flatten(f, ring);
      OGR_G_CloseRings(ring);
      g = OGR_G_CreateGeometry(wkbPolygon);
      OGR_G_AddGeometryDirectly(g, ring);
    } else {
      g = OGR_G_CreateGeometry(wkbLineString);
      flatten(f, g);
    }
    OGR_F_SetGeometryDirectly(feat, g);
    if (OGR_L_CreateFeature(layer, feat) != OGRERR_NONE)
      st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed", path);
    ++*written;
    OGR_F_Destroy(feat);
  }
  for (size_t k = 0; k < rs->count && !st; k++) { /* cliffs (level: their height), north lines */
    const ih_relief_line *l = &rs->lines[k];
    OGRFeatureH feat = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    OGR_F_SetFieldString(feat, 0, l->code);
    OGR_F_SetFieldDouble(feat, 1, l->height);
    OGRGeometryH g = OGR_G_CreateGeometry(wkbLineString);
    for (size_t v = 0; v < l->n; v++) OGR_G_AddPoint_2D(g, l->xy[2 * v], l->xy[2 * v + 1]);
    if ((g = strcmp(l->code, "601") ? g : core_cut(g, box))) { /* cliffs: cut at the core already */
      OGR_F_SetGeometryDirectly(feat, g);
      if (OGR_L_CreateFeature(layer, feat) != OGRERR_NONE)
        st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed", path);
      ++*written;
    }
    OGR_F_Destroy(feat);
  }
  for (size_t k = 0; k < rs->npoints && !st; k++) { /* boulders (level: their height) */
    const ih_relief_point *q = &rs->points[k];
    if (!in_core(core, q->x, q->y)) continue;
    ++*written;
    OGRFeatureH feat = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    OGR_F_SetFieldString(feat, 0, q->code);
    OGR_F_SetFieldDouble(feat, 1, q->height);
    OGRGeometryH g = OGR_G_CreateGeometry(wkbPoint);
    OGR_G_SetPoint_2D(g, 0, q->x, q->y);
    OGR_F_SetGeometryDirectly(feat, g);
    if (OGR_L_CreateFeature(layer, feat) != OGRERR_NONE)
      st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed", path);
    OGR_F_Destroy(feat);
  }
  if (box) OGR_G_DestroyGeometry(box);
  CPLErrorReset();
  GDALClose(ds);
  if (!st && CPLGetLastErrorType() >= CE_Failure)
    st = ih_fail(err, IH_ERR_IO, "%s: writing failed (GDAL: %s)", path, CPLGetLastErrorMsg());
  if (!st) st = ih__temp_file_commit(&tf, err);
  else ih__temp_file_discard(&tf);
  return st;
}

/* ---- form lines: the re-interpolation error |I(C) - T| that decides them ------------- */

static ih_status form_error(void *user, const ih_contour_set *set, const ih_raster *dem,
                            ih_raster *out, ih_error *err) {
  const ih_score_options *so = user;
  ih_status st = ih_raster_alloc(out, dem->nx, dem->ny, dem->x0, dem->y0, dem->dx, dem->dy, NULL, err);
  if (st) return st;
  if ((st = ih_score_interpolate(dem, set, so, out->z, err))) {
    ih_raster_free(out);
    return ih_error_prefix(err, "form lines: ");
  }
  for (size_t k = 0; k < dem->nx * dem->ny; k++)
    out->z[k] = isnan(dem->z[k]) || isnan(out->z[k]) ? NAN : fabsf(out->z[k] - dem->z[k]);
  return IH_OK;
}

/* The picture of the whole map (src/pipeline/map_render.c), timed. */
static ih_status render_png(const char *path, const ih_raster *dem, double u2m, const ih_map *map,
                            const ih_mapmaker_options *o, double grivation, size_t budget,
                            double *seconds, ih_error *err) {
  double t = ih_now_seconds();
  ih_status st = ih__mapmaker_render_png(path, dem, u2m, map, o->scale, o->png_dpi, grivation,
                                         o->png_hillshade, budget, err);
  *seconds = ih_now_seconds() - t;
  return st;
}

/* --layers on an existing map: the new layers into it (map_refresh.c), counted; with a
 * picture to draw, the merged map's objects for it (merged). */
static ih_status refresh_merge(ih__map_refresh *ref, const char *t_omap, unsigned layers,
                               ih_mapmaker_summary *s, ih_map **merged, ih_error *err) {
  ih__map_refresh_stats rs;
  ih_status st = ih__map_refresh_merge(ref, t_omap, layers, t_omap, &rs, err);
  if (st) return st;
  if (merged && (st = ih__map_refresh_objects(ref, merged, &s->refresh_unpictured, err))) return st;
  s->refreshed = 1;
  s->refresh_kept = rs.kept;
  s->refresh_removed = rs.removed;
  s->refresh_templates = rs.templates_linked;
  s->objects = rs.added;
  return IH_OK;
}

/* ---- the run ----------------------------------------------------------------------- */

static int progress(const ih_mapmaker_options *o, uint64_t permille) {
  return o->progress.fn ? o->progress.fn(o->progress.user, permille, 1000) : 0;
}

static const uint64_t ends_fast[5] = {250, 500, 600, 700, 800},
                      ends_naive[5] = {150, 350, 700, 800, 900},
                      ends_opt[5] = {60, 150, 900, 930, 960};
static const uint64_t *stage_ends(ih_method m) {
  return m == IH_METHOD_OPTIMIZE ? ends_opt : m == IH_METHOD_NAIVE ? ends_naive : ends_fast;
}

const char *ih_mapmaker_stage_at(ih_method method, uint64_t permille) {
  static const char *const names[] = {"reading the points", "building the DEM",
                                      "contour method",     "contours",
                                      "cartography",        "writing"};
  if (permille >= 1000) return "done";
  const uint64_t *E = stage_ends(method);
  int k = 0;
  while (k < 5 && permille >= E[k]) k++;
  return names[k];
}

typedef struct stage_progress {
  const ih_mapmaker_options *o;
  uint64_t from, span;
} stage_progress;

static int stage_cb(void *user, uint64_t done, uint64_t total) {
  stage_progress *p = user;
  return total ? progress(p->o, p->from + p->span * done / total) : 0;
}

/* The lidar passes are over: the calling thread's cache back as it was, this run's counts
 * into the summary, and the cache's file (already unlinked) closed. */
static void end_point_cache(ih_las_cache **pc, ih_las_cache *prev, ih_mapmaker_summary *s) {
  if (!*pc) return;
  ih_las_cache_stats cs;
  ih_las_cache_get_stats(*pc, &cs);
  s->lidar_decodes = cs.decodes;
  s->lidar_cache_served = cs.served;
  s->lidar_cache_bytes = cs.file_bytes;
  ih_las_cache_use(prev);
  ih_las_cache_free(*pc);
  *pc = NULL;
}

/* Step 1 from a DEM the caller already made (o->dem_given): the same budget checks and
 * mosaic as a built one (mosaic_begin, as one tile over the raster), its cells copied. */
static ih_status given_dem(const ih_mapmaker_options *o, mosaic *m, ih_dem_summary *s, ih_error *err) {
  const ih_raster *r = o->dem_given;
  const ih_dem_summary *g = o->dem_given_summary;
  if (!g || !r->z || r->nx < 2 || r->ny < 2 || !(r->dx > 0) || fabs(r->dx - r->dy) > 1e-9 * r->dx)
    return ih_fail(err, IH_ERR_ARG, "the given DEM: %zu x %zu cells of %g x %g%s", r->nx, r->ny, r->dx, r->dy,
                   g ? "" : ", without its summary");
  *s = *g;
  s->crs_wkt = NULL;
  const char *wkt = g->crs_wkt ? g->crs_wkt : r->crs_wkt;
  if (wkt && !(s->crs_wkt = strdup(wkt))) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  size_t side = r->nx > r->ny ? r->nx : r->ny;
  ih_dem_summary plan = *s;
  plan.tiles = 1;
  plan.tile_min_i = plan.tile_min_j = plan.tile_max_i = plan.tile_max_j = 0;
  plan.tile_cells = (int)side;
  plan.res_units = r->dx;
  plan.tile_size_units = (double)side * r->dx;
  plan.origin_x = r->x0;
  plan.origin_y = r->y0 - plan.tile_size_units;
  plan.has_data_box = 1; /* the mosaic is the raster's cells, not the tile's square */
  plan.data_box[0] = r->x0, plan.data_box[1] = r->y0 - (double)r->ny * r->dy;
  plan.data_box[2] = r->x0 + (double)r->nx * r->dx, plan.data_box[3] = r->y0;
  ih_status st = mosaic_begin(m, &plan, err);
  if (st) return st;
  if (m->r.nx != r->nx || m->r.ny != r->ny)
    return ih_fail(err, IH_ERR_ARG, "the given DEM: a mosaic of %zu x %zu cells for %zu x %zu", m->r.nx,
                   m->r.ny, r->nx, r->ny);
  m->full_nx = r->nx, m->full_ny = r->ny;
  for (size_t k = 0; k < r->nx * r->ny; k++) m->r.z[k] = ih_raster_missing(r, r->z[k]) ? NAN : r->z[k];
  return IH_OK;
}

/* The cells where no contours are drawn (o->out_blank): the water's (and its margin) and
 * the vector water's, blanked by the same two steps that blank the method's surface. */
static ih_status blank_cells(const ih_raster *dem, const ih_wat_set *wat, const ih_vec_set *vec,
                             ih_raster *out, ih_error *err) {
  ih_status st = ih_raster_alloc(out, dem->nx, dem->ny, dem->x0, dem->y0, dem->dx, dem->dy, dem->crs_wkt, err);
  if (st) return st;
  memset(out->z, 0, out->nx * out->ny * sizeof *out->z);
  if (wat->mask)
    for (size_t k = 0; k < out->nx * out->ny; k++)
      if (wat->mask[k]) out->z[k] = NAN;
  if (vec->count && (st = ih_vec_blank(vec, "301", out, NULL, err))) ih_raster_free(out);
  return st;
}

ih_status ih_mapmaker_run(const char *const *inputs, size_t n_inputs,
                          const ih_mapmaker_options *o, ih_mapmaker_summary *s, ih_error *err) {
  ih_status st;
  memset(s, 0, sizeof *s);
  if (!o->out_omap && !(o->has_core && o->out_geojson)) return ih_fail(err, IH_ERR_ARG, "no output .omap given");
  if (!(o->method.score.interval > 0))
    return ih_fail(err, IH_ERR_ARG, "the contour interval must be > 0");
  if (o->scale != 15000 && o->scale != 10000)
    return ih_fail(err, IH_ERR_ARG, "scale 1:%u: isohyp's ISOM 2017-2 symbols are for 1:15000 and 1:10000", o->scale);
  /* the vector files first: one that cannot be read fails the run before any work */
  if (o->n_vector && (st = ih_vec_check(o->vector, o->n_vector, err))) return st;
  double t0 = ih_now_seconds();
  mosaic m = {0};
  ih_map *map = NULL;
  ih_symbol_set *symbols = NULL;
  ih_crs *crs = NULL;
  ih_contour_set cs_lines = {0};
  ih_carto_set cs = {0};
  ih_raster method_r = {0};
  ih_relief_set rs = {0};
  ih_veg_polygons veg = {0};
  ih_veg_rasters veg_r = {0}; /* kept for the templates */
  ih_bld_set bld = {0};
  ih_wat_set wat = {0};
  ih_veg_polygons ins = {0}; /* the intensity filter's areas */
  ih_vec_set vec = {0};
  int have_lines = 0, have_carto = 0;
  /* --layers (map_refresh.c): which layers this run makes, and whether it refreshes an
   * existing map; the stages a named layer needs run, the others not */
  const unsigned L = o->layers ? o->layers & IH_MAP_LAYERS_ALL : IH_MAP_LAYERS_ALL;
#define LAYER(k) ((L >> IH_MAP_LAYER_##k) & 1u)
  ih__map_refresh ref = {0};
  const int refresh = o->refresh && o->out_omap && access(o->out_omap, F_OK) == 0;
  if (!refresh) { /* a survey larger than map_unit: in work units, merged (map_units.c) */
    int in_units = 0;
    st = ih__map_units_run(inputs, n_inputs, o, s, &in_units, err);
    if (in_units || st) return st;
  }
  if (refresh && (st = ih__map_refresh_open(o->out_omap, &ref, err))) return st;
  const int do_veg = o->vegetation && LAYER(VEGETATION), do_bld = o->buildings && LAYER(BUILDINGS);
  const int do_wat = o->water && (LAYER(WATER) || LAYER(CONTOURS)); /* no contours in water */
  /* the intensity filter's areas belong to the layer of the symbol they are written as */
  const int int_layer = ih_map_layer_of(o->intensity_symbol);
  const int int_water = !strcmp(o->intensity_symbol, "301") || !strcmp(o->intensity_symbol, "302");
  const int int_drawn = int_layer >= 0 && ((L >> int_layer) & 1u);
  /* as water they also keep contours out (ih_int_blank), so they run for the contours too */
  const int do_intensity = o->intensity && int_layer >= 0 && (int_drawn || (int_water && LAYER(CONTOURS)));
  const int do_method = LAYER(CONTOURS) || LAYER(BOULDERS) || o->out_surface; /* boulders: clear of knolls */

  /* Where each stage ends on the progress bar (per mille: read, grid, method, contours,
   * cartography; writing ends at 1000), in proportion to the time the stages take on the
   * shared lidar tiles, so that a caller's estimate of the time left (the web app's
   * Generate) is about right: the naive and optimize methods take most of a run. */
  const uint64_t *E = stage_ends(o->method.method);
  /* 0. the lidar decoded once (las_cache.h): the first pass over each input (the DEM's)
   * keeps its points in a temporary file beside the output, which every later pass of
   * this run streams back; with point_cache off it only counts the decodes */
  ih_las_cache *pc = NULL, *pc_prev = ih_las_cache_current();
  ih_error e_pc;
  /* where the output's folder cannot take it, every pass decodes, and writing the outputs
   * fails as it would have without the cache */
  if (!o->point_cache || ih_las_cache_new(o->out_omap ? o->out_omap : o->out_geojson, &pc, &e_pc)) {
    if ((st = ih_las_cache_new(NULL, &pc, err))) {
      ih__map_refresh_close(&ref);
      return st;
    }
  }
  ih_las_cache_use(pc);
  /* 1. DEM */
  ih_dem_options dopt = o->dem;
  m.budget = o->memory_budget ? o->memory_budget : ih_cost_memory_budget(0);
  m.method = o->method.method;
  m.veg_cell_m = do_veg ? o->veg.cell : 0;
  m.bld_cell_m = do_bld ? o->bld.cell : 0;
  m.water = do_wat ? (o->wat.lakes ? 2 : 1) : 0;
  m.png = o->out_png;
  m.png_dpi = o->png_dpi;
  m.scale = o->scale;
  m.png_hillshade = o->png_hillshade;
  if (!dopt.memory_limit) dopt.memory_limit = m.budget;
  /* a fine res: tiles wide enough for the overlap and margin (dem.h), which a map user
   * does not choose */
  if (dopt.res > 0 && dopt.overlap + dopt.margin >= 0.5 * dopt.res * dopt.tile_cells) {
    double cells = floor(2 * (dopt.overlap + dopt.margin) / dopt.res) + 1;
    cells = ceil(cells / 16) * 16;
    if (cells <= 8192) dopt.tile_cells = (int)cells;
  }
  stage_progress p_read = {o, 0, E[0]}, p_grid = {o, E[0], E[1] - E[0]};
  dopt.progress_read = (ih_progress){stage_cb, &p_read};
  dopt.progress_grid = (ih_progress){stage_cb, &p_grid};
  ih_dem_callbacks cb = {mosaic_begin, mosaic_tile};
  st = o->dem_given ? given_dem(o, &m, &s->dem, err) : ih_dem_build(inputs, n_inputs, &dopt, &cb, &m, &s->dem, err);
  if (st) {
    s->refused = st == IH_ERR_ARG && (m.over_budget || strstr(err->message, "memory budget"));
    goto out;
  }
  s->seconds_dem = ih_now_seconds() - t0;
  /* the CRS, which Mapper needs as an EPSG code */
  if (!s->dem.crs_wkt) {
    st = ih_fail(err, IH_ERR_CRS, "%s: no CRS: a map must be georeferenced; give the CRS with --crs EPSG:nnnn",
                 inputs[0]);
    goto out;
  }
  st = ih_crs_from_user_string(o->dem.crs ? o->dem.crs : s->dem.crs_wkt, &crs, err);
  if (st) goto out;
  s->epsg = ih_crs_epsg(crs);
  if (s->epsg <= 0) {
    st = ih_fail(err, IH_ERR_CRS, "%s: the CRS '%s' has no EPSG code, which OpenOrienteering Mapper needs: "
                 "give it with --crs EPSG:nnnn", inputs[0], ih_crs_name(crs));
    goto out;
  }
  const double u2m = s->dem.unit_to_metre > 0 ? s->dem.unit_to_metre : 1.0;

  /* 1b. vegetation and open land from the same points (lidar inputs: the rasters that
   * ih_dem_build reads know their data box, point clouds do not) */
  if (do_veg && !s->dem.has_data_box) {
    double tv = ih_now_seconds();
    ih_veg_options vo = o->veg;
    vo.threads = o->dem.threads;
    vo.scale = o->scale;
    st = ih_veg_run_keep(inputs, n_inputs, &m.r, u2m, &vo, &veg, s->veg_note, sizeof s->veg_note,
                         o->templates ? &veg_r : NULL, err);
    if (st) goto out;
    s->veg_polygons = veg.count;
    memcpy(s->veg_area_m2, veg.area_m2, sizeof s->veg_area_m2);
    s->seconds_veg = ih_now_seconds() - tv;
  } else if (do_veg) {
    snprintf(s->veg_note, sizeof s->veg_note, "%s: a DEM has no vegetation: the map has none", inputs[0]);
  }
  /* 1c. buildings from class 6 */
  if (do_bld && !s->dem.has_data_box) {
    double tb = ih_now_seconds();
    ih_bld_options bo = o->bld;
    bo.threads = o->dem.threads;
    if ((st = ih_bld_run(inputs, n_inputs, &m.r, u2m, &bo, &bld, err))) goto out;
    s->buildings = bld.count;
    s->building_returns = bld.class6;
    s->building_source = bld.source;
    s->roof_returns = bld.roof_returns;
    s->seconds_buildings = ih_now_seconds() - tb;
  }
  /* 1d. water from class 9, on the DEM's grid */
  if (do_wat && !s->dem.has_data_box) {
    double tw = ih_now_seconds();
    ih_wat_options wo = o->wat;
    wo.threads = o->dem.threads;
    wo.lake_block_cells = m.tile_cells; /* the lakes' density per DEM tile: alike in every unit */
    if ((st = ih_wat_run(inputs, n_inputs, &m.r, u2m, &wo, &wat, err))) goto out;
    s->water_areas = wat.polygons.count;
    s->water_returns = wat.class9;
    s->water_area_m2 = wat.area_m2;
    s->shallow_areas = wat.shallow_areas;
    s->shallow_area_m2 = wat.shallow_area_m2;
    s->lakes = wat.lakes;
    s->gaps_not_level = wat.gaps_not_level;
    for (size_t k = 0; k < wat.lakes; k++) {
      if (!k || wat.lake[k].confidence < s->lake_confidence_min) s->lake_confidence_min = wat.lake[k].confidence;
      if (wat.lake[k].rim_spread_m > s->lake_spread_max) s->lake_spread_max = wat.lake[k].rim_spread_m;
    }
    s->seconds_water = ih_now_seconds() - tw;
  }
  /* 1d'. the intensity filter (thesis fig. 5.10), on its own cells */
  if (do_intensity && !s->dem.has_data_box) {
    double ti = ih_now_seconds();
    ih_int_options io = o->inten;
    io.threads = o->dem.threads;
    if ((st = ih_int_run(inputs, n_inputs, &m.r, u2m, &io, &ins, &s->intensity_singles, &s->intensity_picked, err)))
      goto out;
    s->intensity_areas = ins.count;
    s->seconds_intensity = ih_now_seconds() - ti;
  }
  end_point_cache(&pc, pc_prev, s); /* no pass reads the lidar after this */

  /* 1e. the user's vector data, clipped to the mosaic, over the lidar's buildings and water */
  if (o->n_vector && (LAYER(VECTOR) || LAYER(BUILDINGS) || LAYER(WATER) || LAYER(CONTOURS))) {
    double tv = ih_now_seconds();
    /* the map's area: the extent of the DEM's cells with data (the tiles' cells beyond the
     * survey hold nothing, and nothing is drawn there) */
    size_t c0 = m.r.nx, c1 = 0, r0 = m.r.ny, r1 = 0;
    for (size_t r = 0; r < m.r.ny; r++)
      for (size_t c = 0; c < m.r.nx; c++)
        if (!isnan(m.r.z[r * m.r.nx + c])) {
          if (c < c0) c0 = c;
          if (c > c1) c1 = c;
          if (r < r0) r0 = r;
          if (r > r1) r1 = r;
        }
    if (c0 > c1) c0 = c1 = r0 = r1 = 0;
    const double box[4] = {m.r.x0 + c0 * m.r.dx, m.r.y0 - (r1 + 1) * m.r.dy, m.r.x0 + (c1 + 1) * m.r.dx,
                           m.r.y0 - r0 * m.r.dy};
    if ((st = ih_vec_read(o->vector, o->n_vector, o->dem.crs ? o->dem.crs : s->dem.crs_wkt, box, &vec, err)))
      goto out;
    s->vector_objects = vec.count;
    s->vector_read = vec.read;
    s->vector_unmapped = vec.unmapped;
    s->vector_outside = vec.outside;
    s->vector_invalid = vec.invalid;
    s->vector_replaced_buildings = drop_overlapped_buildings(&bld, &vec);
    s->buildings = bld.count;
    s->vector_replaced_water = drop_overlapped_water(&wat.polygons, &vec);
    s->water_areas = wat.polygons.count;
    s->seconds_vector = ih_now_seconds() - tv;
  }

  /* 2. the contour method, window by window from the centre, seamless (ih_method_run as a
   * mosaic, thesis §4.1.2; raw and smooth on the whole DEM at once), with the options'
   * lengths in the DEM's units (mu: the one conversion, ih_method_options_in_units) */
  double t1 = ih_now_seconds();
  const ih_method_units units = ih_method_units_of(u2m, 0);
  ih_method_options mu;
  if ((st = ih_method_options_in_units(&o->method, units, &mu, err))) goto out;
  const ih_method m_id = o->method.method;
  /* bounded work: the contour levels in the DEM's heights, before the method runs */
  if ((st = ih_cost_check_raster_levels(&m.r, mu.score.base, mu.score.interval,
                                        u2m == 1 ? "m" : s->dem.unit_name, err))) {
    s->refused = 1;
    goto out;
  }
  /* bounded work for the base map too (its levels on the true DEM) */
  if (o->basemap > 0 && (st = ih_cost_check_raster_levels(&m.r, mu.score.base, o->basemap / u2m,
                                                          u2m == 1 ? "m" : s->dem.unit_name, err))) {
    ih_error_prefix(err, "--basemap %g: ", o->basemap);
    s->refused = 1;
    goto out;
  }

  if (o->out_blank && (st = blank_cells(&m.r, &wat, &vec, o->out_blank, err))) goto out;
  if (!do_method) goto relief; /* --layers without contours or boulders */
  st = ih_raster_alloc(&method_r, m.r.nx, m.r.ny, m.r.x0, m.r.y0, m.r.dx, m.r.dy, m.r.crs_wkt, err);
  if (st) goto out;
  {
    ih_method_options meo = o->method;
    if (meo.smooth.threads == 0) meo.smooth.threads = o->dem.threads;
    ih_mosaic_options mzo;
    ih_mosaic_options_default(&mzo);
    mzo.threads = o->dem.threads;
    stage_progress p_method = {o, E[1], E[2] - E[1]};
    mzo.progress = (ih_progress){stage_cb, &p_method};
    float *pin = NULL, *pin_w = NULL;
    if (o->pin && (m_id == IH_METHOD_NAIVE || m_id == IH_METHOD_OPTIMIZE)) {
      size_t nc = m.r.nx * m.r.ny;
      pin = malloc(nc * sizeof *pin);
      pin_w = malloc(nc * sizeof *pin_w);
      if (!pin || !pin_w) st = ih_fail(err, IH_ERR_NOMEM, "out of memory for the pinned cells");
      for (size_t c = 0; !st && c < nc; c++) pin[c] = NAN, pin_w[c] = 0;
      if (!st) st = o->pin(o->pin_user, &m.r, pin, pin_w, err);
      mzo.pin = pin;
      mzo.pin_weight = pin_w;
    }
    if (!st) st = ih_method_run(&m.r, units, &meo, &mzo, method_r.z, NULL, err);
    free(pin);
    free(pin_w);
    if (st) {
      if (st != IH_ERR_CANCELLED) ih_error_prefix(err, "%s method: ", ih_method_name(m_id));
      goto out;
    }
  }
  if (wat.mask) /* no contours inside water: its cells (and a margin) blanked */
    for (size_t k = 0; k < method_r.nx * method_r.ny; k++)
      if (wat.mask[k]) method_r.z[k] = NAN;
  if (vec.count && (st = ih_vec_blank(&vec, "301", &method_r, NULL, err))) goto out; /* nor in vector water */
  if (int_water && ins.count && /* nor in the intensity filter's water, with the lidar water's margin */
      (st = ih_int_blank(&ins, (int)ceil(o->inten.simplify / u2m / m.r.dx) + 1, &method_r, NULL, err)))
    goto out;
  const ih_raster *A = &method_r;
  s->seconds_method = ih_now_seconds() - t1;
  if (progress(o, E[2])) {
    st = ih_fail(err, IH_ERR_CANCELLED, "cancelled");
    goto out;
  }

  /* 3. contours */
  double t2 = ih_now_seconds();
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = mu.score.interval;
  co.base = mu.score.base;
  co.saddle = mu.score.saddle;
  st = ih_contours_extract(A, &co, &cs_lines, err);
  if (st) goto out;
  have_lines = 1;
  /* a plan's unit: cut at the core before simplifying, which keeps the ends */
  if (o->has_core && (st = ih_contours_cut_box(&cs_lines, o->core, o->core_whole, err))) goto out;
  ih_simplify_stats ss;
  if (mu.score.simplify > 0 && (st = ih_contours_simplify(&cs_lines, mu.score.simplify, &ss, err)))
    goto out;
  s->seconds_contours = ih_now_seconds() - t2;
  if (progress(o, E[3])) {
    st = ih_fail(err, IH_ERR_CANCELLED, "cancelled");
    goto out;
  }

  /* 4. cartography, on the true DEM for knoll/depression decisions */
  double t3 = ih_now_seconds();
  ih_carto_options ca = o->carto;
  ca.knoll_min_area /= u2m * u2m;
  ca.knoll_max_area /= u2m * u2m;
  ca.bezier_error /= u2m;
  ca.form_threshold /= u2m;
  ca.form_open_radius /= u2m;
  ca.form_close_radius /= u2m;
  ca.form_min_length /= u2m;
  ih_carto_stats cst;
  ih_contour_set half = {0};
  int have_half = 0;
  ih_score_options so;
  ih_score_options_default(&so);
  so.interval = co.interval;
  so.base = co.base;
  ih_carto_formline_input forms = {.candidates = &half, .error_fn = form_error, .user = &so};
  if (o->form_lines) {
    ih_contour_options ho = co;
    ho.interval = co.interval / 2;
    if ((st = ih_contours_extract(A, &ho, &half, err))) goto out;
    have_half = 1;
    if (o->has_core && (st = ih_contours_cut_box(&half, o->core, o->core_whole, err))) {
      ih_contour_set_free(&half);
      goto out;
    }
    if (mu.score.simplify > 0 && (st = ih_contours_simplify(&half, mu.score.simplify, &ss, err))) {
      ih_contour_set_free(&half);
      goto out;
    }
  }
  st = ih_carto_build(&cs_lines, &m.r, o->form_lines ? &forms : NULL, &ca, &cs, &cst, err);
  if (have_half) ih_contour_set_free(&half);
  if (st) goto out;
  s->form_lines = cst.form_lines;
  have_carto = 1;
  s->contours = cst.contours;
  s->index_contours = cst.index_contours;
  s->knolls = cst.knolls;
  s->elongated_knolls = cst.elongated_knolls;
  s->depressions = cst.depressions;
  s->slope_lines = cst.slope_lines;
  s->seconds_carto = ih_now_seconds() - t3;
  if (progress(o, E[4])) {
    st = ih_fail(err, IH_ERR_CANCELLED, "cancelled");
    goto out;
  }

relief:;
  /* 4b. cliffs and boulders on the true DEM, in its units */
  double t5 = ih_now_seconds();
  if (o->relief.cliffs && LAYER(CLIFFS)) {
    ih_relief_options ro = o->relief;
    ro.cliff_small /= u2m;
    ro.cliff_large /= u2m;
    ro.cliff_reach /= u2m;
    ro.cliff_min_length /= u2m;
    if ((st = o->has_core ? ih_relief_cliffs_core(&m.r, &ro, o->core, &rs, err) : ih_relief_cliffs(&m.r, &ro, &rs, err)))
      goto out;
    for (size_t k = 0; k < rs.count; k++) {
      s->cliffs++;
      s->impassable_cliffs += !strcmp(rs.lines[k].code, "201");
    }
  }
  if (o->relief.boulders && LAYER(BOULDERS)) { /* clear of the knoll dots the cartography made */
    ih_relief_options ro = o->relief;
    ro.boulder_min /= u2m;
    ro.boulder_large /= u2m;
    ro.boulder_reach /= u2m;
    ro.boulder_clear /= u2m;
    double *avoid = malloc((cs.count + 1) * 2 * sizeof *avoid);
    if (!avoid) {
      st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
      goto out;
    }
    size_t na = 0;
    for (size_t k = 0; k < cs.count; k++)
      if (cs.features[k].kind == IH_CARTO_KNOLL || cs.features[k].kind == IH_CARTO_ELONGATED_KNOLL) {
        avoid[2 * na] = cs.features[k].v[0].x;
        avoid[2 * na + 1] = cs.features[k].v[0].y;
        na++;
      }
    st = ih_relief_boulders(&m.r, &ro, avoid, na, &rs, err);
    free(avoid);
    if (st) goto out;
    for (size_t k = 0; k < rs.npoints; k++) {
      s->boulders++;
      s->large_boulders += !strcmp(rs.points[k].code, "205");
    }
  }
  s->seconds_relief = ih_now_seconds() - t5;

  /* 5. the map file */
  double t4 = ih_now_seconds();
  st = o->symbols ? ih_symbol_set_load(o->symbols, &symbols, err)
                  : ih_symbol_set_isom2017(o->scale, &symbols, err);
  if (st) goto out;
  if ((st = ih_map_new(&map, err)) || (st = add_vegetation(map, &veg, symbols, err)) ||
      (LAYER(WATER) && (st = add_water(map, &wat.polygons, symbols, err))) ||
      (do_intensity && int_drawn && (st = add_intensity(map, &ins, o->intensity_symbol, symbols, err))) ||
      (st = add_buildings(map, &bld, symbols, err)) ||
      (st = add_vector(map, &vec, symbols, L, err)) ||
      (LAYER(CONTOURS) && (st = add_features(map, &cs, err))))
    goto out;
  double zsum = 0;
  size_t zn = 0;
  for (size_t k = 0; k < m.r.nx * m.r.ny; k++)
    if (!isnan(m.r.z[k])) {
      zsum += m.r.z[k];
      zn++;
    }
  ih_georef_params gp = {.scale = o->scale, .epsg = s->epsg,
                         .center_x = m.r.x0 + 0.5 * m.full_nx * m.r.dx,
                         .center_y = m.r.y0 - 0.5 * m.full_ny * m.r.dy,
                         .height_m = zn ? zsum / zn * u2m : 0, .decimal_year = o->decimal_year,
                         .wmm = o->wmm, .declination_deg = o->declination};
  ih_georef g;
  if ((st = ih_georef_compute(&gp, &g, err))) goto out;
  if (refresh && (st = ih__map_refresh_georef(&ref, &g, err))) goto out; /* the map's own rotation */
  s->declination = g.declination;
  s->convergence = g.convergence;
  s->grivation = g.grivation;
  if (o->relief.north_lines && LAYER(NORTH)) {
    double t6 = ih_now_seconds();
    size_t before = rs.count;
    if ((st = ih_relief_north_lines(&m.r, g.ref_x, g.ref_y, g.grivation,
                                    o->relief.north_spacing / u2m, &rs, err)))
      goto out;
    s->north_lines = rs.count - before;
    s->seconds_relief += ih_now_seconds() - t6;
  }
  if ((st = add_relief(map, &rs, err))) goto out;
  /* the base map (thesis fig. 5.10): raw contours of the true DEM under the helper 101.2 */
  if (o->basemap > 0 && LAYER(BASEMAP)) {
    ih_symbol_info si;
    if ((st = ih_symbol_set_find(symbols, "101.2", &si, err))) {
      ih_error_prefix(err, "--basemap: the base map's contours need the helper symbol 101.2: ");
      goto out;
    }
    if ((st = ih__map_basemap(&m.r, o->basemap / u2m, mu.score.base, mu.score.simplify, map,
                              &s->basemap_contours, err)))
      goto out;
  }
  s->objects = map->count;
  char notes[256];
  snprintf(notes, sizeof notes, "Made by isohyp from %s%s: %g m contours, method %s.", inputs[0],
           n_inputs > 1 ? " and more" : "", o->method.score.interval, ih_method_name(m_id));
  ih_omap_options oo = {.georef = &g, .symbols = symbols, .notes = notes};
  /* all outputs or none: each is written to its temporary, then all are renamed; the
   * template GeoTIFFs first, so that the map that links them comes last */
  ih__output_set outs;
  ih__output_set_init(&outs);
  const char *t_omap = NULL, *t_geojson = NULL, *t_dem = NULL, *t_png = NULL;
  ih__map_templates tpl = {0};
  /* a unit (o->out_omap NULL) has no map to link them to: it writes them cut at its core
   * into o->templates_dir, for the merge to mosaic; a refreshed map gets those of its
   * refreshed layers anew, the others stay (map_templates.c) */
  const unsigned tpl_kinds = refresh ? ih__map_templates_of_layers(L) : IH_TPL_ALL;
  if (o->templates && (o->out_omap || o->templates_dir) && tpl_kinds) {
    if ((st = ih__map_templates_write(o->out_omap, o->templates_dir, o->has_core && !o->out_omap ? o->core : NULL,
                                      tpl_kinds, &m.r, &veg_r, ih_crs_wkt(crs), o->dem.threads, &outs, &tpl, err))) {
      ih__output_set_abort(&outs);
      goto out;
    }
    if (o->out_omap) {
      oo.templates = tpl.items;
      oo.ntemplates = tpl.count;
    }
    s->templates = tpl.count;
  }
  const char *t_surface = NULL;
  ih_map *merged = NULL; /* a refreshed map's objects, for the picture */
  /* --geojson with --layers: the run's GeoJSON to a temporary, then the named layers' of
   * it merged with the other layers of the one there (map_refresh_geojson.c) */
  const int gj_part = o->out_geojson && (refresh || L != IH_MAP_LAYERS_ALL);
  ih__temp_file gj_run = {0};
  if (!(st = o->out_omap ? ih__output_set_add(&outs, o->out_omap, &t_omap, err) : IH_OK) &&
      !(st = o->out_geojson ? ih__output_set_add(&outs, o->out_geojson, &t_geojson, err) : IH_OK) &&
      !(st = o->out_dem ? ih__output_set_add(&outs, o->out_dem, &t_dem, err) : IH_OK) &&
      !(st = o->out_png ? ih__output_set_add(&outs, o->out_png, &t_png, err) : IH_OK) &&
      !(st = o->out_surface ? ih__output_set_add(&outs, o->out_surface, &t_surface, err) : IH_OK) &&
      !(st = t_omap ? ih_omap_write(t_omap, map, &oo, err) : IH_OK) &&
      !(st = refresh ? refresh_merge(&ref, t_omap, L, s, t_png ? &merged : NULL, err) : IH_OK) &&
      !(st = gj_part ? ih__temp_file_begin(&gj_run, o->out_geojson, err) : IH_OK) &&
      !(st = t_geojson ? write_geojson(gj_part ? gj_run.path : t_geojson, &cs, &veg, &wat.polygons, &ins, o->intensity_symbol, &bld, &vec, &rs, s->dem.crs_wkt,
                                       o->has_core ? o->core : NULL, &s->geojson_objects, err) : IH_OK) &&
      !(st = gj_part ? ih__map_refresh_geojson(refresh ? o->out_geojson : NULL, gj_run.path, L, t_geojson,
                                               o->out_geojson, s->dem.crs_wkt, &s->geojson_kept,
                                               &s->geojson_objects, err) : IH_OK) &&
      !(st = t_dem ? ih_raster_write_geotiff(t_dem, &m.r, err) : IH_OK) &&
      !(st = t_surface ? ih_raster_write_geotiff(t_surface, &method_r, err) : IH_OK) &&
      !(st = t_png ? render_png(t_png, &m.r, u2m, merged ? merged : map, o, g.grivation, m.budget, &s->seconds_png, err)
                   : IH_OK))
    st = ih__output_set_commit(&outs, err);
  else
    ih__output_set_abort(&outs);
  if (gj_part && gj_run.path[0]) ih__temp_file_discard(&gj_run);
  if (gj_part && !st) s->geojson_objects += s->geojson_kept;
  ih_map_free(merged);
  if (st) goto out;
  s->seconds_write = ih_now_seconds() - t4;
  progress(o, 1000);
out:
#undef LAYER
  end_point_cache(&pc, pc_prev, s);
  ih__map_refresh_close(&ref);
  ih_veg_polygons_free(&veg);
  ih_veg_rasters_free(&veg_r);
  ih_bld_set_free(&bld);
  ih_wat_set_free(&wat);
  ih_veg_polygons_free(&ins);
  ih_vec_set_free(&vec);
  if (have_carto) ih_carto_set_free(&cs);
  ih_relief_set_free(&rs);
  if (have_lines) ih_contour_set_free(&cs_lines);
  ih_map_free(map);
  ih_symbol_set_free(symbols);
  ih_crs_free(crs);
  ih_raster_free(&method_r);
  ih_raster_free(&m.r);
  return st;
}
