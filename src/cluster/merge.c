/* src/cluster/merge.c: `isohyp merge` (include/isohyp/merge.h): the units of a plan read
 * (merge_read.c), their lines joined across core edges (merge_join.c), their cut areas
 * dissolved, everything clipped to the polygon, and one map written, or one per sheet,
 * each georeferenced at its own centre (merge_write.c), with the units' template GeoTIFFs
 * mosaicked over it beside it and linked (merge_rasters.c; their names and links are
 * isohyp map's, src/pipeline/map_templates.c), all through one output set (all or
 * none). The dissolve and the clips are GEOS's, through OGR (OGR_G_UnionCascaded,
 * OGR_G_Intersection), as the rest of isohyp uses GEOS. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <cpl_error.h>
#include <ogr_srs_api.h>

#include "base/output_set.h"
#include "cluster/merge_internal.h"
#include "pipeline/map_layers.h"
#include "isohyp/georef.h"
#include "isohyp/merge.h"
#include "isohyp/omap.h"
#include "isohyp/raster.h"
#include "isohyp/relief.h"

void ih_merge_options_default(ih_merge_options *o) {
  memset(o, 0, sizeof *o);
  o->scale = 15000;
  o->north_lines = 1;
  o->join_tol = 0.001;
  o->templates = 1;
}

static int code_cmp(const void *a, const void *b) { /* by code: "101" < "101.1" < "102" */
  return strcmp((const char *)a, (const char *)b); /* code is the struct's first member */
}

void ih_merge_codes_text(const ih_merge_summary *s, char *buf, size_t size) {
  size_t len = 0;
  if (size) buf[0] = '\0';
  for (size_t c = 0; c < s->ncodes && len + 1 < size; c++) {
    int w = snprintf(buf + len, size - len, "%s%s %zu", c ? ", " : "", s->codes[c].code, s->codes[c].n);
    if (w < 0) break;
    len += (size_t)w;
  }
}

int ih_merge_sheet_path(const char *out, int r, int c, char *buf, size_t size) {
  const char *slash = strrchr(out, '/'), *dot = strrchr(out, '.');
  if (!dot || (slash && dot < slash)) dot = out + strlen(out);
  return snprintf(buf, size, "%.*s_%d_%d%s", (int)(dot - out), out, r, c, dot);
}

static int ends_with(const char *s, const char *ext) {
  size_t n = strlen(s), m = strlen(ext);
  return n > m && !strcasecmp(s + n - m, ext);
}

/* every unit complete (unit.json), else one message naming the missing ones */
static ih_status check_units(const ih_merge_options *o, ih_error *err) {
  char list[700] = "";
  size_t missing = 0, len = 0;
  for (size_t k = 0; k < o->nunits; k++) {
    char p[4096];
    struct stat sb;
    snprintf(p, sizeof p, "%s/unit.json", o->units[k].dir);
    if (!stat(p, &sb) && S_ISREG(sb.st_mode)) continue;
    if (len + strlen(o->units[k].name) + 3 < sizeof list - 20)
      len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", missing ? ", " : "", o->units[k].name);
    else if (len && list[len - 1] != '.')
      len += (size_t)snprintf(list + len, sizeof list - len, ", ...");
    missing++;
  }
  if (!missing) return IH_OK;
  return ih_fail(err, IH_ERR_EMPTY,
                 "%zu of %zu units missing or incomplete (no unit.json in the unit's folder): %s; run them "
                 "(isohyp run PLAN.json --unit ID) before the merge",
                 missing, o->nunits, list);
}

static OGRGeometryH line_geom(const double *xy, size_t n) {
  OGRGeometryH g = OGR_G_CreateGeometry(wkbLineString);
  for (size_t i = 0; i < n; i++) OGR_G_AddPoint_2D(g, xy[2 * i], xy[2 * i + 1]);
  return g;
}

static OGRGeometryH box_geom(const double b[4]) {
  OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing), g = OGR_G_CreateGeometry(wkbPolygon);
  OGR_G_AddPoint_2D(ring, b[0], b[1]);
  OGR_G_AddPoint_2D(ring, b[2], b[1]);
  OGR_G_AddPoint_2D(ring, b[2], b[3]);
  OGR_G_AddPoint_2D(ring, b[0], b[3]);
  OGR_G_AddPoint_2D(ring, b[0], b[1]);
  OGR_G_AddGeometryDirectly(g, ring);
  return g;
}

static int cmp_code(const void *pa, const void *pb) {
  const ih__mobj *a = pa, *b = pb;
  return strcmp(a->code, b->code);
}

/* The cut areas, same code united (GEOS cascaded union), into out. */
static ih_status dissolve(ih__mobjs *cut, ih__mobjs *out, size_t *n_out, ih_error *err) {
  ih_status st = IH_OK;
  qsort(cut->v, cut->n, sizeof *cut->v, cmp_code); /* stable enough: the union is order-free */
  for (size_t a = 0; a < cut->n && !st;) {
    size_t b = a;
    while (b < cut->n && !strcmp(cut->v[b].code, cut->v[a].code)) b++;
    OGRGeometryH multi = OGR_G_CreateGeometry(wkbMultiPolygon);
    for (size_t k = a; k < b; k++) {
      OGRGeometryH g = cut->v[k].g;
      if (!OGR_G_IsValid(g)) {
        OGRGeometryH v = OGR_G_MakeValid(g);
        if (v) g = v, OGR_G_DestroyGeometry(cut->v[k].g), cut->v[k].g = v;
      }
      OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
      if (t == wkbPolygon) OGR_G_AddGeometry(multi, g);
      else
        for (int i = 0; i < OGR_G_GetGeometryCount(g); i++)
          if (wkbFlatten(OGR_G_GetGeometryType(OGR_G_GetGeometryRef(g, i))) == wkbPolygon)
            OGR_G_AddGeometry(multi, OGR_G_GetGeometryRef(g, i));
    }
    CPLErrorReset();
    OGRGeometryH u = OGR_G_UnionCascaded(multi);
    OGR_G_DestroyGeometry(multi);
    if (!u) {
      st = ih_fail(err, IH_ERR_FORMAT, "merge: uniting the %zu cut areas of code %s failed (GEOS: %s)", b - a,
                   cut->v[a].code, CPLGetLastErrorMsg());
      break;
    }
    OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(u));
    *n_out += t == wkbPolygon ? 1 : (size_t)OGR_G_GetGeometryCount(u);
    st = ih__mobjs_push(out, cut->v[a].code, cut->v[a].level, 0, IH__MK_AREA, u, err);
    a = b;
  }
  return st;
}

/* The polygon file, united. Its coordinates are taken to be in the plan's CRS, as isohyp
 * map --polygon takes them to be the data's (src/dem/dem_area.c): a GeoJSON file has no
 * CRS but WGS84 by its specification, and an area is drawn over the data. */
static ih_status read_polygon(const char *path, OGRGeometryH *out, ih_error *err) {
  *out = NULL;
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot open as a vector file (GDAL: %s)", path, CPLGetLastErrorMsg());
  OGRLayerH layer = GDALDatasetGetLayerCount(ds) > 0 ? GDALDatasetGetLayer(ds, 0) : NULL;
  OGRGeometryH acc = OGR_G_CreateGeometry(wkbMultiPolygon);
  ih_status st = IH_OK;
  OGRFeatureH f;
  while (layer && (f = OGR_L_GetNextFeature(layer))) {
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    OGRwkbGeometryType t = g ? wkbFlatten(OGR_G_GetGeometryType(g)) : wkbUnknown;
    if (t == wkbPolygon) OGR_G_AddGeometry(acc, g);
    else if (t == wkbMultiPolygon)
      for (int i = 0; i < OGR_G_GetGeometryCount(g); i++) OGR_G_AddGeometry(acc, OGR_G_GetGeometryRef(g, i));
    OGR_F_Destroy(f);
  }
  GDALClose(ds);
  if (OGR_G_GetGeometryCount(acc) == 0) st = ih_fail(err, IH_ERR_FORMAT, "%s: no polygon in its first layer", path);
  if (!st) {
    OGRGeometryH u = OGR_G_UnionCascaded(acc);
    if (!u || OGR_G_IsEmpty(u))
      st = ih_fail(err, IH_ERR_FORMAT, "%s: the polygons cannot be united (GEOS: %s)", path, CPLGetLastErrorMsg());
    *out = u;
  }
  OGR_G_DestroyGeometry(acc);
  return st;
}

/* The objects within clip (a polygon; env its envelope) into out. rect: clip is that box
 * (points then by the half-open rule, so that a point on a sheet edge is on one sheet). */
static ih_status clip_objs(const ih__mobjs *in, OGRGeometryH clip, const double *rect, ih__mobjs *out,
                           ih_error *err) {
  OGREnvelope ce;
  OGR_G_GetEnvelope(clip, &ce);
  ih_status st = IH_OK;
  for (size_t k = 0; k < in->n && !st; k++) {
    const ih__mobj *o = &in->v[k];
    OGREnvelope e;
    OGR_G_GetEnvelope(o->g, &e);
    if (e.MaxX < ce.MinX || e.MinX > ce.MaxX || e.MaxY < ce.MinY || e.MinY > ce.MaxY) continue;
    OGRGeometryH r = NULL;
    if (o->kind == IH__MK_POINT) {
      double x = OGR_G_GetX(o->g, 0), y = OGR_G_GetY(o->g, 0);
      int in_it = rect ? x >= rect[0] && x < rect[2] && y >= rect[1] && y < rect[3] : OGR_G_Intersects(clip, o->g);
      if (in_it) r = OGR_G_Clone(o->g);
    } else if (rect && e.MinX >= rect[0] && e.MaxX <= rect[2] && e.MinY >= rect[1] && e.MaxY <= rect[3]) {
      r = OGR_G_Clone(o->g);
    } else {
      r = OGR_G_Intersection(o->g, clip);
      if (r && OGR_G_IsEmpty(r)) {
        OGR_G_DestroyGeometry(r);
        r = NULL;
      }
    }
    if (r && !(st = ih__mobjs_push(out, o->code, o->level, o->angle_rad, o->kind, r, err)))
      out->v[out->n - 1].higher = o->higher; /* GEOS's overlay keeps a line's direction */
  }
  return st;
}

/* North lines (601) through (ref_x, ref_y) across box, clipped to clip when given. */
static ih_status add_north_lines(ih__mobjs *objs, const double box[4], const ih_georef *g, OGRGeometryH clip,
                                 ih_error *err) {
  ih_relief_options ro;
  ih_relief_options_default(&ro);
  ih_raster r = {.nx = 1, .ny = 1, .x0 = box[0], .y0 = box[3], .dx = box[2] - box[0], .dy = box[3] - box[1]};
  ih_relief_set rs = {0};
  ih_status st = ih_relief_north_lines(&r, g->ref_x, g->ref_y, g->grivation, ro.north_spacing, &rs, err);
  ih__mobjs tmp = {0};
  for (size_t k = 0; k < rs.count && !st; k++)
    st = ih__mobjs_push(clip ? &tmp : objs, "601", 0, 0, IH__MK_LINE, line_geom(rs.lines[k].xy, rs.lines[k].n), err);
  if (!st && clip) st = clip_objs(&tmp, clip, NULL, objs, err);
  ih__mobjs_free(&tmp);
  ih_relief_set_free(&rs);
  return st;
}

/* The window of mosaic m that holds box (ih__grid_window) as the GeoTIFF `final`, a
 * member of outs; *written 0 when no cell of m does (nothing added). box is taken closed
 * on its east edge too: a return on the inputs' maximum x (which the headers' bounds hold)
 * is in the cell east of that edge when it is a cell edge, and that cell is kept. */
static ih_status add_raster(ih__output_set *outs, const ih__mmosaic *m, const double box[4], const char *final,
                            int *written, ih_error *err) {
  size_t win[4];
  *written = 0;
  const double closed[4] = {box[0], box[1], box[2] + 1e-3 * m->dx, box[3]};
  ih__grid_window(m->x0, m->y0, m->dx, m->dy, m->nx, m->ny, closed, win);
  if (win[0] >= win[2] || win[1] >= win[3]) return IH_OK;
  const char *tmp;
  ih_status st = ih__output_set_add(outs, final, &tmp, err);
  if (!st) st = ih__merge_mosaic_write(m, win, tmp, final, err);
  *written = !st;
  return st;
}

/* The templates of the map map_path over box: each kind the units have (tpl[k].vrt), as
 * MAP.KIND.tif beside it in outs, listed in t for the map to link, in the order of
 * isohyp map's */
static ih_status add_templates(ih__output_set *outs, const ih__mmosaic *tpl, const char *map_path,
                               const double box[4], ih__map_templates *t, ih_error *err) {
  memset(t, 0, sizeof *t);
  ih_status st = IH_OK;
  for (int k = 0; k < IH_TPL_COUNT && !st; k++) {
    if (!tpl[k].vrt) continue;
    char final[IH_PATH_MAX];
    int w = 0;
    if (!(st = ih__map_template_path(map_path, NULL, k, final, sizeof final, err)) &&
        !(st = add_raster(outs, &tpl[k], box, final, &w, err)) && w)
      ih__map_templates_link(t, final, k);
  }
  return st;
}

static ih_status georef_at(const ih_merge_options *o, double cx, double cy, double h, ih_georef *g, ih_error *err) {
  ih_georef_params gp = {.scale = o->scale, .epsg = o->epsg, .center_x = cx, .center_y = cy, .height_m = h,
                         .decimal_year = o->decimal_year, .wmm = o->wmm, .declination_deg = o->declination_deg};
  return ih_georef_compute(&gp, g, err);
}

ih_status ih_merge_run(const ih_merge_options *o, ih_merge_summary *s, ih_error *err) {
  ih_merge_summary dummy;
  if (!s) s = &dummy;
  memset(s, 0, sizeof *s);
  if (!o || !o->out || !o->units || !o->nunits) return ih_fail(err, IH_ERR_ARG, "merge: no units or no output");
  int gpkg = ends_with(o->out, ".gpkg"), geojson = ends_with(o->out, ".geojson") || ends_with(o->out, ".json");
  if (!gpkg && !geojson && !ends_with(o->out, ".omap"))
    return ih_fail(err, IH_ERR_ARG, "%s: the output must be an .omap, a .gpkg or a .geojson", o->out);
  int sheets = o->sheet_w > 0 || o->sheet_h > 0;
  if (sheets && !(o->sheet_w > 0 && o->sheet_h > 0 && isfinite(o->sheet_w) && isfinite(o->sheet_h)))
    return ih_fail(err, IH_ERR_ARG, "merge: a sheet needs a width and a height > 0");
  if (sheets && (gpkg || geojson))
    return ih_fail(err, IH_ERR_ARG, "%s: sheets are .omap files (a %s has no size limit)", o->out,
                   gpkg ? "GeoPackage" : "GeoJSON");
  if (o->epsg <= 0) return ih_fail(err, IH_ERR_CRS, "merge: the plan has no EPSG code: a map must be georeferenced");
  double tol = o->join_tol > 0 ? o->join_tol : 0.001;
  ih_merge_options oo = *o;
  oo.join_tol = tol;
  ih_status st = check_units(o, err);
  if (st) return st;

  ih_symbol_set *symbols = NULL;
  ih__munits u = {0};
  ih__mjoined *joined = NULL;
  size_t njoined = 0;
  ih__mobjs objs = {0}, clipped = {0};
  OGRGeometryH poly = NULL;
  double (*cores)[4] = NULL;
  ih__mmosaic tpl_m[IH_TPL_COUNT] = {{0}}, dem_m = {0}, surf_m = {0};
  ih__map_templates *tpls = NULL; /* one map's templates (each sheet's in turn) */
  st = o->symbols ? ih_symbol_set_load(o->symbols, &symbols, err) : ih_symbol_set_isom2017(o->scale, &symbols, err);
  if (st) return st;
  if ((st = ih__merge_read_units(&oo, symbols, &u, err))) goto out;
  s->units = o->nunits;
  s->features_in = u.features;
  s->line_pieces = u.npieces;

  /* lines */
  if (!(cores = malloc(o->nunits * sizeof *cores))) {
    st = ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
    goto out;
  }
  for (size_t k = 0; k < o->nunits; k++) memcpy(cores[k], o->units[k].core, sizeof cores[k]);
  ih__mjoin_stats js;
  if ((st = ih__merge_join(u.pieces, u.npieces, (const double(*)[4])cores, tol, &joined, &njoined, &js, err))) goto out;
  s->joins = js.joins;
  s->rings_closed = js.closed;
  s->lines_out = njoined;
  for (size_t k = 0; k < njoined && !st; k++)
    if (!(st = ih__mobjs_push(&objs, joined[k].code, joined[k].level, 0, joined[k].closed ? IH__MK_RING : IH__MK_LINE,
                              line_geom(joined[k].xy, joined[k].n), err)))
      objs.v[objs.n - 1].higher = joined[k].higher;
  /* areas */
  for (size_t k = 0; k < u.whole.n; k++) s->areas_in += u.whole.v[k].kind == IH__MK_AREA;
  s->areas_in += u.cut_areas.n;
  s->areas_cut = u.cut_areas.n;
  s->areas_out = s->areas_in - s->areas_cut;
  if (!st) st = dissolve(&u.cut_areas, &objs, &s->areas_out, err);
  if (st) goto out;
  for (size_t k = 0; k < u.whole.n && !st; k++) { /* move the whole objects over */
    ih__mobj *w = &u.whole.v[k];
    st = ih__mobjs_push(&objs, w->code, w->level, w->angle_rad, w->kind, w->g, err);
    if (!st) objs.v[objs.n - 1].higher = w->higher;
    w->g = NULL;
  }
  if (st) goto out;

  /* the merged area: the inputs' extent within the cores, within the polygon */
  double area[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (size_t k = 0; k < o->nunits; k++) {
    area[0] = fmin(area[0], cores[k][0]);
    area[1] = fmin(area[1], cores[k][1]);
    area[2] = fmax(area[2], cores[k][2]);
    area[3] = fmax(area[3], cores[k][3]);
  }
  if (o->ninputs) {
    double ib[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (size_t k = 0; k < o->ninputs; k++) {
      ib[0] = fmin(ib[0], o->input_bounds[4 * k]);
      ib[1] = fmin(ib[1], o->input_bounds[4 * k + 1]);
      ib[2] = fmax(ib[2], o->input_bounds[4 * k + 2]);
      ib[3] = fmax(ib[3], o->input_bounds[4 * k + 3]);
    }
    area[0] = fmax(area[0], ib[0]), area[1] = fmax(area[1], ib[1]);
    area[2] = fmin(area[2], ib[2]), area[3] = fmin(area[3], ib[3]);
  }
  if (o->polygon) {
    if ((st = read_polygon(o->polygon, &poly, err))) goto out;
    OGREnvelope pe;
    OGR_G_GetEnvelope(poly, &pe);
    area[0] = fmax(area[0], pe.MinX), area[1] = fmax(area[1], pe.MinY);
    area[2] = fmin(area[2], pe.MaxX), area[3] = fmin(area[3], pe.MaxY);
    if ((st = clip_objs(&objs, poly, NULL, &clipped, err))) goto out;
    ih__mobjs_free(&objs);
    objs = clipped;
    memset(&clipped, 0, sizeof clipped);
  }
  for (size_t k = 0; k < objs.n; k++) { /* the objects by code, for the summary */
    size_t c = 0;
    while (c < s->ncodes && strcmp(s->codes[c].code, objs.v[k].code)) c++;
    if (c == s->ncodes && c < sizeof s->codes / sizeof s->codes[0])
      snprintf(s->codes[s->ncodes++].code, sizeof s->codes[0].code, "%s", objs.v[k].code);
    if (c < s->ncodes) s->codes[c].n++;
  }
  qsort(s->codes, s->ncodes, sizeof s->codes[0], code_cmp);
  if (!(area[2] > area[0] && area[3] > area[1])) {
    st = ih_fail(err, IH_ERR_EMPTY, "merge: the units%s do not cover the data", o->polygon ? " within the polygon" : "");
    goto out;
  }
  memcpy(s->area, area, sizeof area);
  s->height_m = u.zn > 0 ? u.zsum / u.zn : u.level_n > 0 ? u.level_sum / u.level_n : 0;
  s->center_x = 0.5 * (area[0] + area[2]);
  s->center_y = 0.5 * (area[1] + area[3]);
  ih_georef g;
  if ((st = georef_at(o, s->center_x, s->center_y, s->height_m, &g, err))) goto out;
  s->declination = g.declination;
  s->grivation = g.grivation;

  char notes[256];
  snprintf(notes, sizeof notes, "Made by isohyp merge from %zu work units.", o->nunits);
  /* the units' rasters: the templates (an .omap links them), the DEM and surface asked for */
  for (int k = 0; k < IH_TPL_COUNT && !st && o->templates && !gpkg; k++) {
    char file[64];
    snprintf(file, sizeof file, "%s.tif", ih__map_template_kind(k));
    st = ih__merge_mosaic_open(o, file, &tpl_m[k], err);
  }
  if (!st && o->out_dem) st = ih__merge_mosaic_open(o, "dem.tif", &dem_m, err);
  if (!st && o->out_surface) st = ih__merge_mosaic_open(o, "surface.tif", &surf_m, err);
  if (st) goto out;
  if ((o->out_dem && !dem_m.vrt) || (o->out_surface && !surf_m.vrt)) {
    st = ih_fail(err, IH_ERR_EMPTY, "%s: no unit has a %s to mosaic", o->out_dem && !dem_m.vrt ? o->out_dem : o->out_surface,
                 o->out_dem && !dem_m.vrt ? "dem.tif" : "surface.tif");
    goto out;
  }
  if (!(tpls = calloc(1, sizeof *tpls))) {
    st = ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
    goto out;
  }
  ih__output_set outs;
  ih__output_set_init(&outs);
  int wd = 0, ws = 0; /* the DEM and the surface: the whole area, one file each */
  if ((o->out_dem && (st = add_raster(&outs, &dem_m, area, o->out_dem, &wd, err))) ||
      (o->out_surface && (st = add_raster(&outs, &surf_m, area, o->out_surface, &ws, err))) ||
      (((o->out_dem && !wd) || (o->out_surface && !ws)) &&
       (st = ih_fail(err, IH_ERR_EMPTY, "%s: the units' cells do not meet the merged area",
                     o->out_dem && !wd ? o->out_dem : o->out_surface)))) {
    ih__output_set_abort(&outs);
    goto out;
  }
  if (!sheets) {
    const char *tmp = NULL;
    if (o->north_lines && (st = add_north_lines(&objs, area, &g, poly, err))) {
      ih__output_set_abort(&outs);
      goto out;
    }
    if (!(st = gpkg || geojson ? IH_OK : add_templates(&outs, tpl_m, o->out, area, tpls, err)) &&
        !(st = ih__output_set_add(&outs, o->out, &tmp, err)) &&
        !(st = gpkg      ? ih__merge_write_gpkg(tmp, &objs, o->epsg, o->crs_wkt, &s->objects, err)
               : geojson ? ih__merge_write_geojson(tmp, &objs, o->epsg, o->crs_wkt, &s->objects, err)
                         : ih__merge_write_omap(tmp, &objs, symbols, &g, notes, tpls->items, tpls->count, &s->objects,
                                           err)))
      st = ih__output_set_commit(&outs, err);
    else
      ih__output_set_abort(&outs);
    if (!st) s->sheets = 1, s->templates = tpls->count;
    goto out;
  }
  /* sheets, from the area's north-west corner */
  double W = o->sheet_w, H = o->sheet_h;
  long cols = (long)ceil((area[2] - area[0]) / W - 1e-9), rows = (long)ceil((area[3] - area[1]) / H - 1e-9);
  if (cols < 1) cols = 1;
  if (rows < 1) rows = 1;
  if ((double)cols * (double)rows > 100000) {
    st = ih_fail(err, IH_ERR_ARG, "merge: %ld x %ld sheets of %g x %g m: too many", rows, cols, W, H);
    ih__output_set_abort(&outs);
    goto out;
  }
  for (long r = 0; r < rows && !st; r++)
    for (long c = 0; c < cols && !st; c++) {
      double rect[4] = {area[0] + c * W, area[3] - (r + 1) * H, area[0] + (c + 1) * W, area[3] - r * H};
      OGRGeometryH box = box_geom(rect);
      ih__mobjs sh = {0};
      st = clip_objs(&objs, box, rect, &sh, err);
      if (!st && sh.n) {
        ih_georef sg;
        double ext[4] = {fmax(rect[0], area[0]), fmax(rect[1], area[1]), fmin(rect[2], area[2]), fmin(rect[3], area[3])};
        OGRGeometryH nclip = box;
        if (poly) nclip = OGR_G_Intersection(box, poly);
        char path[4096], sn[400];
        ih_merge_sheet_path(o->out, (int)r, (int)c, path, sizeof path);
        snprintf(sn, sizeof sn, "%s Sheet row %ld, column %ld.", notes, r, c);
        const char *tmp = NULL;
        size_t written = 0;
        if (!(st = georef_at(o, 0.5 * (rect[0] + rect[2]), 0.5 * (rect[1] + rect[3]), s->height_m, &sg, err)) &&
            !(st = o->north_lines ? add_north_lines(&sh, ext, &sg, nclip, err) : IH_OK) &&
            !(st = add_templates(&outs, tpl_m, path, ext, tpls, err)) &&
            !(st = ih__output_set_add(&outs, path, &tmp, err)) &&
            !(st = ih__merge_write_omap(tmp, &sh, symbols, &sg, sn, tpls->items, tpls->count, &written, err))) {
          s->objects += written;
          s->sheets++;
          s->templates += tpls->count;
        }
        if (nclip != box && nclip) OGR_G_DestroyGeometry(nclip);
      }
      ih__mobjs_free(&sh);
      OGR_G_DestroyGeometry(box);
    }
  if (!st) st = ih__output_set_commit(&outs, err);
  else ih__output_set_abort(&outs);
out:
  for (int k = 0; k < IH_TPL_COUNT; k++) ih__merge_mosaic_free(&tpl_m[k]);
  ih__merge_mosaic_free(&dem_m);
  ih__merge_mosaic_free(&surf_m);
  free(tpls);
  if (poly) OGR_G_DestroyGeometry(poly);
  ih__mobjs_free(&objs);
  ih__mobjs_free(&clipped);
  ih__mjoined_free(joined, njoined);
  free(cores);
  ih__munits_free(&u);
  ih_symbol_set_free(symbols);
  return st;
}
