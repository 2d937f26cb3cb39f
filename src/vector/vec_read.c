/* src/vector/vec_read.c: the vector stage (include/isohyp/vector.h): a user's vector files
 * read through GDAL's OGR C API (every layer, GDALDatasetGetNextFeature, which the OSM
 * driver needs for its interleaved layers), each feature matched against the mapping table
 * (vec_mapping.c) by its fields or OSM's other_tags, reprojected to the map's CRS
 * (OCTNewCoordinateTransformation, PROJ, x east / y north on both sides) and clipped to the
 * map's area (OGR_G_Intersection, GEOS); and the overlap test the map run uses for the
 * precedence of vector buildings and water over the lidar's. Reading, reprojection and
 * clipping are GDAL's; only the tag matching is written here. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include "isohyp/vector.h"

void ih_vec_set_free(ih_vec_set *s) {
  if (!s) return;
  for (size_t k = 0; k < s->count; k++) {
    free(s->items[k].ring_n);
    free(s->items[k].xy);
  }
  free(s->items);
  memset(s, 0, sizeof *s);
}

ih_status ih_vec_check(const char *const *paths, size_t n, ih_error *err) {
  GDALAllRegister();
  for (size_t i = 0; i < n; i++) {
    FILE *f = fopen(paths[i], "rb");
    if (!f) return ih_fail(err, IH_ERR_IO, "%s: cannot open: %s", paths[i], strerror(errno));
    fclose(f);
    CPLErrorReset();
    CPLPushErrorHandler(CPLQuietErrorHandler);
    GDALDatasetH ds = GDALOpenEx(paths[i], GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
    CPLPopErrorHandler();
    if (!ds) {
      const char *m = CPLGetLastErrorMsg();
      return ih_fail(err, IH_ERR_IO, "%s: not a vector file GDAL/OGR can read%s%s", paths[i],
                     *m ? ": " : "", m);
    }
    GDALClose(ds);
  }
  return IH_OK;
}

/* The value of OSM's other_tags key ("k"=>"v","k2"=>"v2", GDAL's hstore form) into buf. */
static const char *hstore_get(const char *h, const char *key, char *buf, size_t size) {
  size_t klen = strlen(key);
  const char *p = h;
  while ((p = strchr(p, '"'))) {
    p++;
    const char *k = p;
    while (*p && !(*p == '"' && p[-1] != '\\')) p++;
    if (!*p) return NULL;
    size_t kl = (size_t)(p - k);
    p++;
    if (strncmp(p, "=>\"", 3)) return NULL;
    p += 3;
    size_t o = 0;
    while (*p && *p != '"') {
      if (*p == '\\' && p[1]) p++;
      if (o + 1 < size) buf[o++] = *p;
      p++;
    }
    buf[o] = '\0';
    if (!*p) return NULL;
    p++;
    if (kl == klen && !strncmp(k, key, klen)) return buf;
  }
  return NULL;
}

static const char *tag(OGRFeatureH f, OGRFeatureDefnH defn, const char *key, char *buf, size_t size) {
  int i = OGR_FD_GetFieldIndex(defn, key);
  if (i < 0 && strlen(key) > 10) { /* a Shapefile's field names stop at 10 characters */
    char shortk[11];
    memcpy(shortk, key, 10);
    shortk[10] = '\0';
    i = OGR_FD_GetFieldIndex(defn, shortk);
  }
  if (i >= 0 && OGR_F_IsFieldSetAndNotNull(f, i)) return OGR_F_GetFieldAsString(f, i);
  int o = OGR_FD_GetFieldIndex(defn, "other_tags");
  if (o >= 0 && OGR_F_IsFieldSetAndNotNull(f, o)) return hstore_get(OGR_F_GetFieldAsString(f, o), key, buf, size);
  return NULL;
}

static int matches(const ih_vec_rule *r, OGRFeatureH f, OGRFeatureDefnH defn) {
  char buf[256];
  for (size_t t = 0; t < r->nterms; t++) {
    const char *v = tag(f, defn, r->keys[t], buf, sizeof buf);
    if (!v || !*v) return 0;
    if (!strcmp(r->values[t], "*") ? !strcmp(v, "no") : strcmp(v, r->values[t])) return 0;
  }
  return 1;
}

/* Append one clipped polygon or line to out. */
static ih_status push(ih_vec_set *out, size_t *cap, const char *code, OGRGeometryH g, int area,
                      ih_error *err) {
  if (area && OGR_G_GetGeometryCount(g) < 1) return IH_OK;
  size_t rings = area ? (size_t)OGR_G_GetGeometryCount(g) : 1;
  size_t total = 0;
  for (size_t r = 0; r < rings; r++) {
    OGRGeometryH ring = area ? OGR_G_GetGeometryRef(g, (int)r) : g;
    total += (size_t)OGR_G_GetPointCount(ring);
  }
  if (total < (area ? 4u : 2u)) return IH_OK;
  if (out->count == *cap) {
    size_t nc = *cap ? 2 * *cap : 64;
    ih_vec_feature *ni = realloc(out->items, nc * sizeof *ni);
    if (!ni) return ih_fail(err, IH_ERR_NOMEM, "vector data: out of memory");
    out->items = ni;
    *cap = nc;
  }
  ih_vec_feature *vf = &out->items[out->count];
  memset(vf, 0, sizeof *vf);
  snprintf(vf->code, sizeof vf->code, "%s", code);
  vf->area = area;
  vf->rings = rings;
  vf->ring_n = malloc(rings * sizeof *vf->ring_n);
  vf->xy = malloc(2 * total * sizeof *vf->xy);
  if (!vf->ring_n || !vf->xy) {
    free(vf->ring_n);
    free(vf->xy);
    return ih_fail(err, IH_ERR_NOMEM, "vector data: out of memory");
  }
  vf->box[0] = vf->box[1] = INFINITY;
  vf->box[2] = vf->box[3] = -INFINITY;
  double *xy = vf->xy;
  for (size_t r = 0; r < rings; r++) {
    OGRGeometryH ring = area ? OGR_G_GetGeometryRef(g, (int)r) : g;
    int np = OGR_G_GetPointCount(ring);
    vf->ring_n[r] = (size_t)np;
    for (int i = 0; i < np; i++, xy += 2) {
      xy[0] = OGR_G_GetX(ring, i);
      xy[1] = OGR_G_GetY(ring, i);
      if (xy[0] < vf->box[0]) vf->box[0] = xy[0];
      if (xy[1] < vf->box[1]) vf->box[1] = xy[1];
      if (xy[0] > vf->box[2]) vf->box[2] = xy[0];
      if (xy[1] > vf->box[3]) vf->box[3] = xy[1];
    }
  }
  out->count++;
  return IH_OK;
}

/* Every polygon (area) or line (not area) in g, however nested in collections. */
static ih_status explode(ih_vec_set *out, size_t *cap, const char *code, OGRGeometryH g, int area,
                         ih_error *err) {
  OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
  if (t == wkbPolygon) return area ? push(out, cap, code, g, 1, err) : IH_OK;
  if (t == wkbLineString || t == wkbLinearRing) return area ? IH_OK : push(out, cap, code, g, 0, err);
  if (t == wkbMultiPolygon || t == wkbMultiLineString || t == wkbGeometryCollection) {
    ih_status st = IH_OK;
    for (int i = 0; i < OGR_G_GetGeometryCount(g) && !st; i++)
      st = explode(out, cap, code, OGR_G_GetGeometryRef(g, i), area, err);
    return st;
  }
  return IH_OK; /* points */
}

typedef struct layer_ct {
  OGRLayerH layer;
  OGRCoordinateTransformationH ct; /* NULL: the layer is in the map's CRS */
} layer_ct;

static ih_status read_one(const char *path, OGRSpatialReferenceH map_srs, OGRGeometryH clip,
                          const ih_vec_rule *rules, size_t nrules, ih_vec_set *out, size_t *cap,
                          ih_error *err) {
  CPLErrorReset();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) {
    CPLPopErrorHandler();
    const char *m = CPLGetLastErrorMsg();
    return ih_fail(err, IH_ERR_IO, "%s: not a vector file GDAL/OGR can read%s%s", path, *m ? ": " : "", m);
  }
  layer_ct cts[64];
  int ncts = 0;
  ih_status st = IH_OK;
  OGRLayerH layer = NULL;
  OGRFeatureH f;
  GDALDatasetResetReading(ds);
  for (;;) {
    CPLErrorReset(); /* what is left after the loop is the reader's own */
    if (st || !(f = GDALDatasetGetNextFeature(ds, &layer, NULL, NULL, NULL))) break;
    out->read++;
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    OGRFeatureDefnH defn = OGR_F_GetDefnRef(f);
    int area = 0, line = 0;
    if (g) {
      OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
      area = t == wkbPolygon || t == wkbMultiPolygon || t == wkbCurvePolygon || t == wkbMultiSurface;
      line = t == wkbLineString || t == wkbMultiLineString || t == wkbCompoundCurve ||
             t == wkbCircularString || t == wkbMultiCurve;
    }
    const ih_vec_rule *r = NULL;
    int as_area = 0;
    for (size_t k = 0; k < nrules && !r && (area || line); k++)
      if (rules[k].area == area && matches(&rules[k], f, defn)) r = &rules[k];
    as_area = r && area;
    for (size_t k = 0; k < nrules && !r && area; k++) /* a polygon a line rule takes: its outline */
      if (!rules[k].area && matches(&rules[k], f, defn)) r = &rules[k];
    if (!r) {
      out->unmapped++;
      OGR_F_Destroy(f);
      continue;
    }
    int li = 0;
    while (li < ncts && cts[li].layer != layer) li++;
    if (li == ncts) {
      OGRSpatialReferenceH ls = OGR_L_GetSpatialRef(layer);
      if (!ls) {
        st = ih_fail(err, IH_ERR_CRS, "%s: layer '%s' has no CRS: its coordinates cannot be placed on the map",
                     path, OGR_L_GetName(layer));
        OGR_F_Destroy(f);
        break;
      }
      OGRCoordinateTransformationH ct = NULL;
      if (!OSRIsSame(ls, map_srs)) {
        OGRSpatialReferenceH src = OSRClone(ls);
        OSRSetAxisMappingStrategy(src, OAMS_TRADITIONAL_GIS_ORDER);
        ct = OCTNewCoordinateTransformation(src, map_srs);
        OSRDestroySpatialReference(src);
        if (!ct) {
          st = ih_fail(err, IH_ERR_CRS, "%s: layer '%s': no transformation to the map's CRS (%s)", path,
                       OGR_L_GetName(layer), CPLGetLastErrorMsg());
          OGR_F_Destroy(f);
          break;
        }
      }
      if (ncts < (int)(sizeof cts / sizeof *cts)) cts[ncts++] = (layer_ct){layer, ct};
      else {
        st = ih_fail(err, IH_ERR_UNSUPPORTED, "%s: more than %d layers", path, (int)(sizeof cts / sizeof *cts));
        if (ct) OCTDestroyCoordinateTransformation(ct);
        OGR_F_Destroy(f);
        break;
      }
    }
    OGRGeometryH lin = OGR_G_GetLinearGeometry(g, 0, NULL);
    OGRGeometryH use = as_area || !area ? lin : OGR_G_Boundary(lin);
    if (use != lin) OGR_G_DestroyGeometry(lin);
    if (!use || (cts[li].ct && OGR_G_Transform(use, cts[li].ct) != OGRERR_NONE)) {
      /* beyond where PROJ can take it to the map's CRS (far from the map): left out, counted */
      out->invalid++;
      if (use) OGR_G_DestroyGeometry(use);
      OGR_F_Destroy(f);
      continue;
    }
    int hits = OGR_G_Intersects(use, clip);
    OGRGeometryH part = hits ? OGR_G_Intersection(use, clip) : NULL;
    if (hits && !part) { /* GEOS refused an invalid polygon (a self-crossing ring): made valid */
      OGRGeometryH valid = OGR_G_MakeValid(use);
      part = valid ? OGR_G_Intersection(valid, clip) : NULL;
      if (valid) OGR_G_DestroyGeometry(valid);
    }
    if (hits && !part)
      out->invalid++;
    else if (!part || OGR_G_IsEmpty(part))
      out->outside++;
    else
      st = explode(out, cap, r->code, part, as_area, err);
    if (part) OGR_G_DestroyGeometry(part);
    OGR_G_DestroyGeometry(use);
    OGR_F_Destroy(f);
  }
  /* the drivers stop at a parse error as at the end: a file read in part is an error */
  if (!st && CPLGetLastErrorType() >= CE_Failure)
    st = ih_fail(err, IH_ERR_FORMAT, "%s: reading failed after %zu features: %s", path, out->read,
                 CPLGetLastErrorMsg());
  CPLPopErrorHandler();
  for (int i = 0; i < ncts; i++)
    if (cts[i].ct) OCTDestroyCoordinateTransformation(cts[i].ct);
  GDALClose(ds);
  return st;
}

ih_status ih_vec_read(const char *const *paths, size_t n, const char *map_crs, const double box[4],
                      ih_vec_set *out, ih_error *err) {
  memset(out, 0, sizeof *out);
  const ih_vec_rule *rules;
  size_t nrules;
  ih_status st = ih_vec_rules(&rules, &nrules, err);
  if (st) return st;
  if (!map_crs) return ih_fail(err, IH_ERR_CRS, "vector data: the map has no CRS to reproject to");
  GDALAllRegister();
  OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
  if (OSRSetFromUserInput(srs, map_crs) != OGRERR_NONE) {
    OSRDestroySpatialReference(srs);
    return ih_fail(err, IH_ERR_CRS, "vector data: the map's CRS is not one GDAL reads");
  }
  OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
  OGRGeometryH clip = OGR_G_CreateGeometry(wkbPolygon), ring = OGR_G_CreateGeometry(wkbLinearRing);
  OGR_G_AddPoint_2D(ring, box[0], box[1]);
  OGR_G_AddPoint_2D(ring, box[2], box[1]);
  OGR_G_AddPoint_2D(ring, box[2], box[3]);
  OGR_G_AddPoint_2D(ring, box[0], box[3]);
  OGR_G_AddPoint_2D(ring, box[0], box[1]);
  OGR_G_AddGeometryDirectly(clip, ring);
  size_t cap = 0;
  for (size_t i = 0; i < n && !st; i++) st = read_one(paths[i], srs, clip, rules, nrules, out, &cap, err);
  OGR_G_DestroyGeometry(clip);
  OSRDestroySpatialReference(srs);
  if (st) ih_vec_set_free(out);
  return st;
}

static OGRGeometryH polygon(const size_t *ring_n, size_t rings, const double *xy) {
  OGRGeometryH g = OGR_G_CreateGeometry(wkbPolygon);
  for (size_t r = 0; r < rings; r++) {
    OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
    for (size_t v = 0; v < ring_n[r]; v++, xy += 2) OGR_G_AddPoint_2D(ring, xy[0], xy[1]);
    OGR_G_CloseRings(ring);
    OGR_G_AddGeometryDirectly(g, ring);
  }
  return g;
}

int ih_vec_overlaps(const ih_vec_set *v, const char *code, const size_t *ring_n, size_t rings,
                    const double *xy) {
  if (!v || !rings || !ring_n[0]) return 0;
  double b[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (size_t k = 0; k < ring_n[0]; k++) {
    b[0] = fmin(b[0], xy[2 * k]);
    b[1] = fmin(b[1], xy[2 * k + 1]);
    b[2] = fmax(b[2], xy[2 * k]);
    b[3] = fmax(b[3], xy[2 * k + 1]);
  }
  OGRGeometryH a = NULL;
  int hit = 0;
  for (size_t k = 0; k < v->count && !hit; k++) {
    const ih_vec_feature *f = &v->items[k];
    if (!f->area || strcmp(f->code, code) || f->box[0] >= b[2] || f->box[2] <= b[0] ||
        f->box[1] >= b[3] || f->box[3] <= b[1])
      continue;
    if (!a) a = polygon(ring_n, rings, xy);
    OGRGeometryH fg = polygon(f->ring_n, f->rings, f->xy);
    OGRGeometryH i = OGR_G_Intersects(a, fg) ? OGR_G_Intersection(a, fg) : NULL;
    hit = i && OGR_G_Area(i) > 0;
    if (i) OGR_G_DestroyGeometry(i);
    OGR_G_DestroyGeometry(fg);
  }
  if (a) OGR_G_DestroyGeometry(a);
  return hit;
}
