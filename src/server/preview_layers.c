/* src/server/preview_layers.c: the base-map layers of a preview (preview_layers.h): the
 * map run of `isohyp map` (ih_mapmaker_run) on the previewed area, its GeoJSON read back
 * with OGR, reprojected to EPSG:4326 and split into the page's layers by ISOM code. */
#define _DEFAULT_SOURCE
#include "server/preview_layers.h"

#include <gdal.h>
#include <ogr_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "isohyp/crs.h"
#include "isohyp/mapmaker.h"

const char *const preview_layer_names[PREVIEW_LAYERS] = {
    "vegetation", "water", "buildings", "vector", "cliffs", "boulders", "north-lines"};

int preview_layer_of(const char *code) {
  if (!code || !code[0]) return -1;
  if (code[0] == '4') return 0;                          /* 401-410 vegetation, open land */
  if (code[0] == '3') return 1;                          /* 301-310 water, marsh */
  if (!strncmp(code, "521", 3)) return 2;                /* buildings */
  if (code[0] == '5') return 3;                          /* roads, paths, railways, power lines, fences */
  if (!strncmp(code, "201", 3) || !strncmp(code, "202", 3)) return 4; /* cliffs */
  if (code[0] == '2') return 5;                          /* boulders and other rock */
  if (code[0] == '6') return 6;                          /* 601 magnetic north lines */
  return -1;                                             /* 1xx: the preview's own contours */
}

typedef struct pl_progress {
  serve_job *job;
} pl_progress;

static int run_progress(void *user, uint64_t done, uint64_t total) {
  (void)done, (void)total;
  return job_stale(((pl_progress *)user)->job);
}

/* The vertices of a simple geometry (point, line string, ring) into a JSON array of
 * [lon, lat] (a point: one pair), reprojected by tr. */
static ih_status points_json(json_w *w, OGRGeometryH g, ih_crs_transformer *tr, int point,
                             ih_error *err) {
  int n = OGR_G_GetPointCount(g);
  double *x = malloc((size_t)(n > 0 ? n : 1) * sizeof *x), *y = malloc((size_t)(n > 0 ? n : 1) * sizeof *y);
  if (!x || !y) {
    free(x), free(y);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  for (int k = 0; k < n; k++) x[k] = OGR_G_GetX(g, k), y[k] = OGR_G_GetY(g, k);
  ih_status st = n > 0 ? ih_crs_transformer_apply(tr, x, y, (size_t)n, err) : IH_OK;
  if (!st) {
    if (!point) json_w_array(w);
    for (int k = 0; k < n; k++) {
      json_w_array(w);
      json_w_fixed(w, x[k], 7);
      json_w_fixed(w, y[k], 7);
      json_w_array_end(w);
    }
    if (!point) json_w_array_end(w);
  }
  free(x), free(y);
  return st;
}

/* A geometry as GeoJSON's "geometry" value (points, lines, polygons and their multis). */
static ih_status geometry_json(json_w *w, OGRGeometryH g, ih_crs_transformer *tr, ih_error *err) {
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  ih_status st = IH_OK;
  json_w_object(w);
  switch (t) {
  case wkbPoint:
    json_w_kv_str(w, "type", "Point");
    json_w_key(w, "coordinates");
    st = points_json(w, g, tr, 1, err);
    break;
  case wkbLineString:
    json_w_kv_str(w, "type", "LineString");
    json_w_key(w, "coordinates");
    st = points_json(w, g, tr, 0, err);
    break;
  case wkbPolygon:
  case wkbMultiLineString:
  case wkbMultiPolygon:
    json_w_kv_str(w, "type", t == wkbPolygon ? "Polygon" : t == wkbMultiLineString ? "MultiLineString"
                                                                                  : "MultiPolygon");
    json_w_key(w, "coordinates");
    json_w_array(w);
    for (int k = 0; k < OGR_G_GetGeometryCount(g) && !st; k++) {
      OGRGeometryH part = OGR_G_GetGeometryRef(g, k);
      if (t != wkbMultiPolygon) {
        st = points_json(w, part, tr, 0, err);
        continue;
      }
      json_w_array(w);
      for (int r = 0; r < OGR_G_GetGeometryCount(part) && !st; r++)
        st = points_json(w, OGR_G_GetGeometryRef(part, r), tr, 0, err);
      json_w_array_end(w);
    }
    json_w_array_end(w);
    break;
  default:
    st = ih_fail(err, IH_ERR_UNSUPPORTED, "preview layers: a geometry of type %s",
                 OGRGeometryTypeToName(t));
  }
  json_w_object_end(w);
  return st;
}

/* The GeoJSON the run wrote, one FeatureCollection a layer, into out->json. */
static ih_status read_back(const char *path, const char *crs_wkt, preview_layers *out, ih_error *err) {
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "preview layers: cannot read the map run's GeoJSON (GDAL: %s)",
                          CPLGetLastErrorMsg());
  ih_crs *crs = NULL, *wgs = NULL;
  ih_crs_transformer *tr = NULL;
  ih_status st = ih_crs_from_user_string(crs_wkt, &crs, err);
  if (!st) st = ih_crs_from_user_string("EPSG:4326", &wgs, err);
  if (!st) st = ih_crs_transformer_new(crs, wgs, &tr, err);
  OGRLayerH layer = GDALDatasetGetLayer(ds, 0);
  json_w lw[PREVIEW_LAYERS];
  for (int k = 0; k < PREVIEW_LAYERS; k++) {
    json_w_init(&lw[k]);
    json_w_array(&lw[k]);
  }
  if (!st && layer) {
    OGRFeatureDefnH def = OGR_L_GetLayerDefn(layer);
    int fcode = OGR_FD_GetFieldIndex(def, "code"), flevel = OGR_FD_GetFieldIndex(def, "level"),
        fangle = OGR_FD_GetFieldIndex(def, "angle_deg");
    OGR_L_ResetReading(layer);
    OGRFeatureH f;
    while (!st && (f = OGR_L_GetNextFeature(layer))) {
      const char *code = fcode >= 0 ? OGR_F_GetFieldAsString(f, fcode) : "";
      int L = preview_layer_of(code);
      OGRGeometryH g = OGR_F_GetGeometryRef(f);
      if (L >= 0 && g && !OGR_G_IsEmpty(g)) {
        json_w *w = &lw[L];
        json_w_object(w);
        json_w_kv_str(w, "type", "Feature");
        json_w_key(w, "properties");
        json_w_object(w);
        json_w_kv_str(w, "code", code);
        if (flevel >= 0 && OGR_F_IsFieldSetAndNotNull(f, flevel))
          json_w_kv_num(w, "level", OGR_F_GetFieldAsDouble(f, flevel));
        if (fangle >= 0 && OGR_F_IsFieldSetAndNotNull(f, fangle))
          json_w_kv_num(w, "angle_deg", OGR_F_GetFieldAsDouble(f, fangle));
        json_w_object_end(w);
        json_w_key(w, "geometry");
        st = geometry_json(w, g, tr, err);
        json_w_object_end(w);
        out->count[L]++;
      }
      OGR_F_Destroy(f);
    }
  }
  json_w all;
  json_w_init(&all);
  json_w_object(&all);
  for (int k = 0; k < PREVIEW_LAYERS; k++) {
    json_w_array_end(&lw[k]);
    size_t n = 0;
    char *text = json_w_take(&lw[k], &n);
    json_w_key(&all, preview_layer_names[k]);
    json_w_object(&all);
    json_w_kv_str(&all, "type", "FeatureCollection");
    json_w_key(&all, "features");
    if (text) json_w_raw(&all, text, n);
    else json_w_null(&all);
    json_w_object_end(&all);
    free(text);
    json_w_free(&lw[k]);
  }
  json_w_object_end(&all);
  if (!st && !(out->json = json_w_take(&all, NULL))) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  json_w_free(&all);
  ih_crs_transformer_free(tr);
  ih_crs_free(crs);
  ih_crs_free(wgs);
  GDALClose(ds);
  return st;
}

ih_status preview_layers_run(serve_job *job, const serve_snapshot *in, const ih_params *opt,
                             const double box[4], const ih_raster *win, int threads,
                             const ih_wmm_model *wmm, double declination, preview_layers *out,
                             ih_error *err) {
  memset(out, 0, sizeof *out);
  double t0 = ih_now_seconds();
  ih_params p = *opt;
  p.method = IH_METHOD_RAW; /* the contours are the preview's own (preview_layers.h) */
  p.form_lines = 0;
  p.basemap = 0;
  p.templates = 0;
  ih_mapmaker_options o;
  ih_mapmaker_options_default(&o);
  ih_status st = ih_params_apply(&p, &o, err);
  if (st) return st;
  /* the DEM over the union and a margin of 30 m, so that cliffs and boulders at its edge
   * see the ground around them; the objects are cut at the union. A lidar input: the
   * preview's window, which holds them (preview.c), rather than a second build */
  double margin = PREVIEW_LAYERS_MARGIN_M / (in->unit_to_metre > 0 ? in->unit_to_metre : 1.0);
  ih_dem_summary given;
  memset(&given, 0, sizeof given);
  if (win && in->kind == SERVE_LIDAR) {
    given.unit_to_metre = in->unit_to_metre;
    snprintf(given.unit_name, sizeof given.unit_name, "%s", in->unit_to_metre == 1 ? "m" : "CRS units");
    given.crs_wkt = (char *)in->crs_wkt;
    given.res_units = win->dx;
    given.res_m = win->dx * in->unit_to_metre;
    o.dem_given = win;
    o.dem_given_summary = &given;
  }
  o.out_blank = &out->blank;
  o.dem.area.kind = IH_DEM_AREA_BOX;
  o.dem.area.box[0] = box[0] - margin;
  o.dem.area.box[1] = box[1] - margin;
  o.dem.area.box[2] = box[2] + margin;
  o.dem.area.box[3] = box[3] + margin;
  o.dem.area.name = "the preview's area";
  o.dem.crs = in->crs_wkt;
  o.dem.threads = threads;
  o.has_core = 1;
  memcpy(o.core, box, sizeof o.core);
  o.core_whole = 0;
  o.wmm = wmm;
  o.declination = declination;
  {
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    ih_error e;
    if (ih_decimal_year(tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, &o.decimal_year, &e))
      o.decimal_year = 2025.0;
  }
  pl_progress pp = {job};
  o.progress = (ih_progress){run_progress, &pp};
  const char *tmpdir = getenv("TMPDIR");
  char dir[512], file[600];
  snprintf(dir, sizeof dir, "%s/isohyp-layers-XXXXXX", tmpdir && *tmpdir ? tmpdir : "/tmp");
  if (!mkdtemp(dir)) return ih_fail(err, IH_ERR_IO, "preview layers: cannot make a temporary folder in %s",
                                    tmpdir && *tmpdir ? tmpdir : "/tmp");
  snprintf(file, sizeof file, "%s/layers.geojson", dir);
  o.out_geojson = file;
  const char *inputs[1] = {in->path};
  ih_mapmaker_summary s;
  st = ih_mapmaker_run(inputs, 1, &o, &s, err);
  if (!st) {
    if (s.veg_note[0]) snprintf(out->note, sizeof out->note, "%s", s.veg_note);
    out->declination = s.declination;
    out->dem_reused = o.dem_given != NULL;
    st = read_back(file, in->crs_wkt, out, err);
  } else if (st == IH_ERR_CANCELLED || job_stale(job)) {
    st = IH_ERR_CANCELLED;
  } else {
    ih_error_prefix(err, "the map run: ");
  }
  ih_mapmaker_summary_free(&s);
  unlink(file);
  rmdir(dir);
  out->ms = 1e3 * (ih_now_seconds() - t0);
  return st;
}

int preview_layers_copy(const preview_layers *l, preview_layers *out) {
  *out = *l;
  out->json = l->json ? strdup(l->json) : NULL;
  memset(&out->blank, 0, sizeof out->blank);
  ih_error e;
  int bad = (l->json && !out->json) ||
            (l->blank.z && ih_raster_alloc(&out->blank, l->blank.nx, l->blank.ny, l->blank.x0, l->blank.y0,
                                           l->blank.dx, l->blank.dy, NULL, &e));
  if (!bad && l->blank.z) memcpy(out->blank.z, l->blank.z, l->blank.nx * l->blank.ny * sizeof *l->blank.z);
  if (bad) preview_layers_free(out);
  return bad ? -1 : 0;
}

void preview_layers_free(preview_layers *l) {
  free(l->json);
  l->json = NULL;
  ih_raster_free(&l->blank);
}
