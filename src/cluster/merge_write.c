/* src/cluster/merge_write.c: the merge's outputs: the objects through isohyp's map model
 * and .omap writer (include/isohyp/omap.h), or a GeoPackage or GeoJSON of every object in
 * the layout of isohyp map --geojson (layer "map": code, level, angle_deg, and "higher":
 * "right" on the contour lines whose units declared it, contour.h; closed contours as
 * polygons, their ring in the line's order), written with OGR's GPKG or GeoJSON driver.
 * The GeoJSON is the in-memory map's (src/pipeline/map_run.c write_geojson): the same
 * driver with its defaults, coordinates in the map's CRS (not RFC 7946's WGS84; GDAL
 * names the CRS in the "crs" member), the same fields. The .omap links the mosaicked
 * templates it is given (merge.c, merge_rasters.c) as isohyp map links its own. Both write where they are told (the caller's temporaries:
 * src/base/output_set.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cpl_error.h>
#include <ogr_srs_api.h>

#include "cluster/merge_internal.h"
#include "isohyp/contour.h"
#include "isohyp/georef.h"
#include "isohyp/omap.h"

#define IH_PI 3.14159265358979323846

typedef struct vbuf {
  ih_map_vertex *v;
  size_t cap;
} vbuf;

/* The vertices of a curve into b (consecutive duplicates dropped); returns the count, or
 * (size_t)-1 when out of memory. */
static size_t to_vertices(OGRGeometryH line, vbuf *b) {
  int n = OGR_G_GetPointCount(line);
  if ((size_t)n > b->cap) {
    ih_map_vertex *nv = realloc(b->v, (size_t)n * sizeof *nv);
    if (!nv) return (size_t)-1;
    b->v = nv;
    b->cap = (size_t)n;
  }
  size_t m = 0;
  for (int i = 0; i < n; i++) {
    double x = OGR_G_GetX(line, i), y = OGR_G_GetY(line, i);
    if (m && b->v[m - 1].x == x && b->v[m - 1].y == y) continue;
    b->v[m++] = (ih_map_vertex){x, y, 0};
  }
  return m;
}

/* A ring the map accepts: at least three distinct vertices and some area (a sliver a
 * clip leaves is dropped). */
static int ring_ok(const ih_map_vertex *v, size_t n) {
  if (n < 4) return 0;
  double a = 0;
  for (size_t i = 0; i + 1 < n; i++) a += v[i].x * v[i + 1].y - v[i + 1].x * v[i].y;
  return fabs(a) > 1e-8;
}

static ih_status add_geom(ih_map *map, const ih__mobj *o, OGRGeometryH g, vbuf *b, size_t *added,
                          ih_error *err) {
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  ih_status st = IH_OK;
  if (t == wkbPoint) {
    if (o->kind != IH__MK_POINT) return IH_OK; /* a line's or area's touch of a clip */
    st = ih_map_add_point(map, o->code, OGR_G_GetX(g, 0), OGR_G_GetY(g, 0), o->angle_rad, err);
    if (!st) (*added)++;
    return st;
  }
  if (t == wkbLineString || t == wkbLinearRing) {
    if (o->kind != IH__MK_LINE && o->kind != IH__MK_RING) return IH_OK;
    size_t n = to_vertices(g, b);
    if (n == (size_t)-1) return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
    if (n < 2) return IH_OK;
    int closed = n >= 4 && b->v[0].x == b->v[n - 1].x && b->v[0].y == b->v[n - 1].y;
    if (closed && ring_ok(b->v, n)) st = ih_map_add_ring(map, o->code, b->v, n, err);
    else st = ih_map_add_line(map, o->code, b->v, n, err);
    if (!st) (*added)++;
    return st;
  }
  if (t == wkbPolygon) {
    if (o->kind != IH__MK_AREA) return IH_OK;
    int nr = OGR_G_GetGeometryCount(g), outer = 0;
    for (int r = 0; r < nr && !st; r++) {
      size_t n = to_vertices(OGR_G_GetGeometryRef(g, r), b);
      if (n == (size_t)-1) return ih_fail(err, IH_ERR_NOMEM, "merge: out of memory");
      if (!ring_ok(b->v, n)) {
        if (r == 0) return IH_OK;
        continue;
      }
      st = r == 0 ? ih_map_add_ring(map, o->code, b->v, n, err) : ih_map_add_hole(map, b->v, n, err);
      outer |= r == 0;
    }
    if (!st && outer) (*added)++;
    return st;
  }
  for (int i = 0; i < OGR_G_GetGeometryCount(g) && !st; i++)
    st = add_geom(map, o, OGR_G_GetGeometryRef(g, i), b, added, err);
  return st;
}

ih_status ih__merge_write_omap(const char *path, const ih__mobjs *objs, const ih_symbol_set *symbols,
                               const ih_georef *g, const char *notes, const ih_omap_template *templates,
                               size_t ntemplates, size_t *written, ih_error *err) {
  ih_map *map = NULL;
  vbuf b = {0};
  size_t added = 0;
  ih_status st = ih_map_new(&map, err);
  /* areas first, as isohyp map orders them; then lines, then points */
  static const ih__mkind order[] = {IH__MK_AREA, IH__MK_RING, IH__MK_LINE, IH__MK_POINT};
  for (int pass = 0; pass < 4 && !st; pass++)
    for (size_t k = 0; k < objs->n && !st; k++)
      if (objs->v[k].kind == order[pass])
        st = add_geom(map, &objs->v[k], objs->v[k].g, &b, &added, err);
  ih_omap_options oo = {.georef = g, .symbols = symbols, .notes = notes, .templates = templates,
                        .ntemplates = ntemplates};
  if (!st) st = ih_omap_write(path, map, &oo, err);
  free(b.v);
  ih_map_free(map);
  if (!st && written) *written = added;
  return st;
}

static ih_status gpkg_feature(OGRLayerH layer, const ih__mobj *o, OGRGeometryH g, const char *path,
                              size_t *added, ih_error *err) {
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  ih_status st = IH_OK;
  if (t == wkbMultiPoint || t == wkbMultiLineString || t == wkbMultiPolygon || t == wkbGeometryCollection) {
    for (int i = 0; i < OGR_G_GetGeometryCount(g) && !st; i++)
      st = gpkg_feature(layer, o, OGR_G_GetGeometryRef(g, i), path, added, err);
    return st;
  }
  int want = o->kind == IH__MK_POINT ? t == wkbPoint
             : o->kind == IH__MK_AREA ? t == wkbPolygon
                                       : t == wkbLineString || t == wkbLinearRing;
  if (!want || OGR_G_IsEmpty(g)) return IH_OK;
  OGRFeatureH f = OGR_F_Create(OGR_L_GetLayerDefn(layer));
  OGR_F_SetFieldString(f, 0, o->code);
  OGR_F_SetFieldDouble(f, 1, o->level);
  if (o->higher && (o->kind == IH__MK_LINE || o->kind == IH__MK_RING)) OGR_F_SetFieldString(f, 3, IH_CONTOUR_HIGHER_RIGHT);
  OGRGeometryH out;
  if (t == wkbPoint) {
    out = OGR_G_Clone(g);
    OGR_F_SetFieldDouble(f, 2, o->angle_rad * 180.0 / IH_PI);
  } else if (t == wkbPolygon) {
    out = OGR_G_Clone(g);
  } else {
    int n = OGR_G_GetPointCount(g);
    int closed = n >= 4 && OGR_G_GetX(g, 0) == OGR_G_GetX(g, n - 1) && OGR_G_GetY(g, 0) == OGR_G_GetY(g, n - 1);
    if (closed) { /* a closed contour: a polygon, as the map's writer puts it */
      OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
      for (int i = 0; i < n; i++) OGR_G_AddPoint_2D(ring, OGR_G_GetX(g, i), OGR_G_GetY(g, i));
      out = OGR_G_CreateGeometry(wkbPolygon);
      OGR_G_AddGeometryDirectly(out, ring);
    } else {
      out = OGR_G_ForceToLineString(OGR_G_Clone(g));
    }
  }
  OGR_F_SetGeometryDirectly(f, out);
  if (OGR_L_CreateFeature(layer, f) != OGRERR_NONE)
    st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed (GDAL: %s)", path, CPLGetLastErrorMsg());
  else (*added)++;
  OGR_F_Destroy(f);
  return st;
}

static ih_status write_vector(const char *path, int gpkg, const ih__mobjs *objs, int epsg, const char *crs_wkt,
                              size_t *written, ih_error *err) {
  GDALAllRegister();
  GDALDriverH drv = GDALGetDriverByName(gpkg ? "GPKG" : "GeoJSON");
  GDALDatasetH ds = drv ? GDALCreate(drv, path, 0, 0, 0, GDT_Unknown, NULL) : NULL;
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot create (GDAL: %s)", path, CPLGetLastErrorMsg());
  OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
  if ((crs_wkt && OSRImportFromWkt(srs, (char **)&crs_wkt) != OGRERR_NONE) ||
      (!crs_wkt && OSRImportFromEPSG(srs, epsg) != OGRERR_NONE)) {
    OSRDestroySpatialReference(srs);
    srs = NULL;
  }
  const char *lco[] = {"SPATIAL_INDEX=YES", NULL};
  OGRLayerH layer = GDALDatasetCreateLayer(ds, "map", srs, wkbUnknown, gpkg ? (char **)lco : NULL);
  if (srs) OSRDestroySpatialReference(srs);
  ih_status st = IH_OK;
  size_t added = 0;
  if (!layer) st = ih_fail(err, IH_ERR_IO, "%s: cannot create the layer (GDAL: %s)", path, CPLGetLastErrorMsg());
  if (!st) {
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
    if (gpkg) GDALDatasetStartTransaction(ds, 0); /* GeoJSON has none: written as it goes */
    static const ih__mkind order[] = {IH__MK_AREA, IH__MK_RING, IH__MK_LINE, IH__MK_POINT};
    for (int pass = 0; pass < 4 && !st; pass++)
      for (size_t k = 0; k < objs->n && !st; k++)
        if (objs->v[k].kind == order[pass]) st = gpkg_feature(layer, &objs->v[k], objs->v[k].g, path, &added, err);
    if (gpkg && GDALDatasetCommitTransaction(ds) != OGRERR_NONE && !st)
      st = ih_fail(err, IH_ERR_IO, "%s: writing failed (GDAL: %s)", path, CPLGetLastErrorMsg());
  }
  CPLErrorReset();
  GDALClose(ds);
  if (!st && CPLGetLastErrorType() >= CE_Failure)
    st = ih_fail(err, IH_ERR_IO, "%s: writing failed (GDAL: %s)", path, CPLGetLastErrorMsg());
  if (!st && written) *written = added;
  return st;
}

ih_status ih__merge_write_gpkg(const char *path, const ih__mobjs *objs, int epsg, const char *crs_wkt,
                               size_t *written, ih_error *err) {
  return write_vector(path, 1, objs, epsg, crs_wkt, written, err);
}

ih_status ih__merge_write_geojson(const char *path, const ih__mobjs *objs, int epsg, const char *crs_wkt,
                                  size_t *written, ih_error *err) {
  return write_vector(path, 0, objs, epsg, crs_wkt, written, err);
}
