/* src/cluster/merge_read.c: the merge's input: every unit's objects.gpkg (read with OGR)
 * sorted into line pieces, areas cut at the unit's core and whole objects, and the mean
 * height of the units' surface.tif over their cores (for the elevation factor of the
 * georeferencing, as isohyp map takes the DEM's mean). The folder layout is the one of
 * docs/cluster.md (the issue-14 contract). A contour's declared direction (field "higher",
 * contour.h IH_CONTOUR_HIGHER_FIELD, which isohyp map writes on every contour line) is
 * kept: "left" lines are reversed as they are read, and carry "right" from then on. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <cpl_error.h>

#include "cluster/merge_internal.h"
#include "isohyp/contour.h"
#include "isohyp/merge.h"
#include "isohyp/omap.h"

#define IH_PI 3.14159265358979323846

ih_status ih__mobjs_push(ih__mobjs *s, const char *code, double level, double angle_rad,
                         ih__mkind kind, OGRGeometryH g, ih_error *err) {
  if (s->n == s->cap) {
    size_t nc = s->cap ? 2 * s->cap : 256;
    ih__mobj *nv = realloc(s->v, nc * sizeof *nv);
    if (!nv) {
      OGR_G_DestroyGeometry(g);
      return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
    }
    s->v = nv;
    s->cap = nc;
  }
  ih__mobj *m = &s->v[s->n++];
  memset(m, 0, sizeof *m);
  snprintf(m->code, sizeof m->code, "%s", code);
  m->level = level;
  m->angle_rad = angle_rad;
  m->kind = kind;
  m->g = g;
  return IH_OK;
}

void ih__mobjs_free(ih__mobjs *s) {
  for (size_t k = 0; k < s->n; k++) OGR_G_DestroyGeometry(s->v[k].g);
  free(s->v);
  memset(s, 0, sizeof *s);
}

void ih__munits_free(ih__munits *u) {
  for (size_t k = 0; k < u->npieces; k++) free(u->pieces[k].xy);
  free(u->pieces);
  ih__mobjs_free(&u->whole);
  ih__mobjs_free(&u->cut_areas);
  memset(u, 0, sizeof *u);
}

static ih_status push_piece(ih__munits *u, const char *code, double level, size_t unit, int higher,
                            OGRGeometryH line, ih_error *err) {
  int n = OGR_G_GetPointCount(line);
  if (n < 2) return IH_OK;
  if (u->npieces == u->cappieces) {
    size_t nc = u->cappieces ? 2 * u->cappieces : 1024;
    ih__mline *np = realloc(u->pieces, nc * sizeof *np);
    if (!np) return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
    u->pieces = np;
    u->cappieces = nc;
  }
  ih__mline *p = &u->pieces[u->npieces];
  memset(p, 0, sizeof *p);
  snprintf(p->code, sizeof p->code, "%s", code);
  p->level = level;
  p->unit = unit;
  p->higher = higher != 0;
  p->n = (size_t)n;
  if (!(p->xy = malloc(2 * p->n * sizeof *p->xy))) return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
  for (int i = 0; i < n; i++) {
    int v = higher < 0 ? n - 1 - i : i; /* declared "left": turned to "right" */
    p->xy[2 * i] = OGR_G_GetX(line, v);
    p->xy[2 * i + 1] = OGR_G_GetY(line, v);
  }
  u->npieces++;
  return IH_OK;
}

/* 1 when the polygon's envelope reaches an edge of the core (within tol). */
static int reaches_edge(OGRGeometryH g, const double c[4], double tol) {
  OGREnvelope e;
  OGR_G_GetEnvelope(g, &e);
  return e.MinX <= c[0] + tol || e.MaxX >= c[2] - tol || e.MinY <= c[1] + tol || e.MaxY >= c[3] - tol;
}

/* A closed line (a ring of a contour) as a whole object; higher: its declared direction
 * (+1 right, -1 left: reversed, 0 none). */
static ih_status push_ring(ih__munits *u, const char *code, double level, int higher, OGRGeometryH ring,
                           ih_error *err) {
  OGRGeometryH l = OGR_G_CreateGeometry(wkbLineString);
  for (int i = 0, n = OGR_G_GetPointCount(ring); i < n; i++) { /* declared "left": turned */
    int v = higher < 0 ? n - 1 - i : i;
    OGR_G_AddPoint_2D(l, OGR_G_GetX(ring, v), OGR_G_GetY(ring, v));
  }
  ih_status st = ih__mobjs_push(&u->whole, code, level, 0, IH__MK_RING, l, err);
  if (!st) u->whole.v[u->whole.n - 1].higher = higher != 0;
  return st;
}

/* One geometry of a feature (a part of a multi-geometry), sorted by type; higher: the
 * feature's declared direction (+1 "right", -1 "left", 0 none). */
static ih_status take(ih__munits *u, const ih_merge_options *o, size_t unit, const char *code,
                      double level, double angle_rad, int higher, ih_symbol_type type, OGRGeometryH g,
                      const char *path, ih_error *err) {
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  const double *core = o->units[unit].core;
  switch (t) {
  case wkbPoint: /* a point of a line or an area is where a clip touched it: dropped */
    if (type != IH_SYMBOL_POINT) return IH_OK;
    return ih__mobjs_push(&u->whole, code, level, angle_rad, IH__MK_POINT, OGR_G_Clone(g), err);
  case wkbLineString:
  case wkbLinearRing: {
    if (type == IH_SYMBOL_POINT || type == IH_SYMBOL_AREA) return IH_OK; /* a clip's edge */
    int n = OGR_G_GetPointCount(g);
    if (n >= 4 && OGR_G_GetX(g, 0) == OGR_G_GetX(g, n - 1) && OGR_G_GetY(g, 0) == OGR_G_GetY(g, n - 1))
      return push_ring(u, code, level, higher, g, err);
    return push_piece(u, code, level, unit, higher, g, err);
  }
  case wkbPolygon:
    if (type == IH_SYMBOL_POINT) return IH_OK;
    if (type == IH_SYMBOL_LINE) { /* a closed contour as the map's GeoPackage writes it */
      OGRGeometryH ring = OGR_G_GetGeometryRef(g, 0);
      if (!ring || OGR_G_GetPointCount(ring) < 4) return IH_OK;
      return push_ring(u, code, level, higher, ring, err);
    }
    if (OGR_G_IsEmpty(g)) return IH_OK;
    return ih__mobjs_push(reaches_edge(g, core, o->join_tol) ? &u->cut_areas : &u->whole, code,
                          level, 0, IH__MK_AREA, OGR_G_Clone(g), err);
  case wkbMultiPoint:
  case wkbMultiLineString:
  case wkbMultiPolygon:
  case wkbGeometryCollection: {
    ih_status st = IH_OK;
    for (int i = 0; i < OGR_G_GetGeometryCount(g) && !st; i++)
      st = take(u, o, unit, code, level, angle_rad, higher, type, OGR_G_GetGeometryRef(g, i), path, err);
    return st;
  }
  default:
    return ih_fail(err, IH_ERR_FORMAT, "%s: a %s feature of code %s: not a point, line or polygon",
                   path, OGRGeometryTypeToName(t), code);
  }
}

static ih_status read_objects(ih__munits *u, const ih_merge_options *o, size_t unit,
                              const ih_symbol_set *symbols, ih_error *err) {
  char path[4096];
  snprintf(path, sizeof path, "%s/objects.gpkg", o->units[unit].dir);
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot open (unit %s; GDAL: %s)", path, o->units[unit].name,
                          CPLGetLastErrorMsg());
  ih_status st = IH_OK;
  OGRLayerH layer = GDALDatasetGetLayerByName(ds, "map");
  if (!layer) layer = GDALDatasetGetLayerCount(ds) > 0 ? GDALDatasetGetLayer(ds, 0) : NULL;
  OGRFeatureDefnH defn = layer ? OGR_L_GetLayerDefn(layer) : NULL;
  int fcode = defn ? OGR_FD_GetFieldIndex(defn, "code") : -1, flevel = defn ? OGR_FD_GetFieldIndex(defn, "level") : -1,
      fangle = defn ? OGR_FD_GetFieldIndex(defn, "angle_deg") : -1,
      fhigher = defn ? OGR_FD_GetFieldIndex(defn, IH_CONTOUR_HIGHER_FIELD) : -1;
  if (!layer || fcode < 0) {
    GDALClose(ds);
    return ih_fail(err, IH_ERR_FORMAT, "%s: no layer \"map\" with a \"code\" field (unit %s)", path,
                   o->units[unit].name);
  }
  OGR_L_ResetReading(layer);
  OGRFeatureH f;
  while (!st && (f = OGR_L_GetNextFeature(layer))) {
    u->features++;
    const char *code = OGR_F_GetFieldAsString(f, fcode);
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    if (g && strcmp(code, "601")) {
      double level = flevel >= 0 && OGR_F_IsFieldSetAndNotNull(f, flevel) ? OGR_F_GetFieldAsDouble(f, flevel) : 0;
      double angle = fangle >= 0 && OGR_F_IsFieldSetAndNotNull(f, fangle)
                         ? OGR_F_GetFieldAsDouble(f, fangle) * IH_PI / 180.0
                         : IH_PI / 2;
      ih_symbol_info si;
      ih_error e2;
      if (ih_symbol_set_find(symbols, code, &si, &e2))
        st = ih_fail(err, IH_ERR_FORMAT, "%s: feature %lld: code \"%s\" is not in the symbol set %s", path,
                     (long long)OGR_F_GetFID(f), code, ih_symbol_set_name(symbols));
      else {
        if (si.type == IH_SYMBOL_LINE && (!strncmp(code, "101", 3) || !strncmp(code, "102", 3) ||
                                          !strncmp(code, "103", 3))) {
          u->level_sum += level;
          u->level_n += 1;
        }
        const char *h = fhigher >= 0 && OGR_F_IsFieldSetAndNotNull(f, fhigher) ? OGR_F_GetFieldAsString(f, fhigher) : "";
        int higher = si.type != IH_SYMBOL_LINE                       ? 0
                     : !strcasecmp(h, IH_CONTOUR_HIGHER_RIGHT) ? 1
                     : !strcasecmp(h, "left")                  ? -1
                                                               : 0;
        st = take(u, o, unit, code, level, angle, higher, si.type, g, path, err);
      }
    }
    OGR_F_Destroy(f);
  }
  GDALClose(ds);
  return st;
}

/* The surface's cells within the core: their sum and count. A unit without surface.tif
 * adds nothing. */
static ih_status read_surface(ih__munits *u, const ih_merge_unit *un, ih_error *err) {
  char path[4096];
  struct stat sb;
  snprintf(path, sizeof path, "%s/surface.tif", un->dir);
  if (stat(path, &sb)) return IH_OK;
  GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot open (unit %s; GDAL: %s)", path, un->name, CPLGetLastErrorMsg());
  double gt[6];
  int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds);
  ih_status st = IH_OK;
  if (GDALGetGeoTransform(ds, gt) != CE_None || gt[2] != 0 || gt[4] != 0 || gt[1] <= 0 || gt[5] >= 0) {
    GDALClose(ds);
    return ih_fail(err, IH_ERR_FORMAT, "%s: not a north-up raster (unit %s)", path, un->name);
  }
  int c0 = (int)fmax(0, floor((un->core[0] - gt[0]) / gt[1])), c1 = (int)fmin(nx, ceil((un->core[2] - gt[0]) / gt[1]));
  int r0 = (int)fmax(0, floor((gt[3] - un->core[3]) / -gt[5])), r1 = (int)fmin(ny, ceil((gt[3] - un->core[1]) / -gt[5]));
  GDALRasterBandH b = GDALGetRasterBand(ds, 1);
  int has_nd = 0;
  double nd = GDALGetRasterNoDataValue(b, &has_nd);
  if (c1 > c0 && r1 > r0) {
    float *row = malloc((size_t)(c1 - c0) * sizeof *row);
    if (!row) st = ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
    for (int r = r0; r < r1 && !st; r++) {
      if (GDALRasterIO(b, GF_Read, c0, r, c1 - c0, 1, row, c1 - c0, 1, GDT_Float32, 0, 0) != CE_None) {
        st = ih_fail(err, IH_ERR_IO, "%s: reading failed (GDAL: %s)", path, CPLGetLastErrorMsg());
        break;
      }
      for (int c = 0; c < c1 - c0; c++) {
        double x = gt[0] + (c0 + c + 0.5) * gt[1], y = gt[3] + (r + 0.5) * gt[5];
        if (isnan(row[c]) || (has_nd && row[c] == (float)nd)) continue;
        if (x < un->core[0] || x >= un->core[2] || y < un->core[1] || y >= un->core[3]) continue;
        u->zsum += row[c];
        u->zn += 1;
      }
    }
    free(row);
  }
  GDALClose(ds);
  return st;
}

ih_status ih__merge_read_units(const ih_merge_options *o, const ih_symbol_set *symbols, ih__munits *u,
                               ih_error *err) {
  memset(u, 0, sizeof *u);
  GDALAllRegister();
  ih_status st = IH_OK;
  for (size_t k = 0; k < o->nunits && !st; k++) {
    st = read_objects(u, o, k, symbols, err);
    if (!st) st = read_surface(u, &o->units[k], err);
  }
  if (st) ih__munits_free(u);
  return st;
}
