/* src/pipeline/map_refresh_geojson.c: the GeoJSON (or GeoPackage) of `isohyp map --layers
 * LIST --geojson FILE` (map_refresh.h): the features of the named layers are the run's, the
 * others are those FILE held before, as the refreshed .omap keeps its other objects.
 *
 * The run writes its GeoJSON as a full run does (map_run.c's writer, so the features of a
 * refreshed layer are the same as a full run's with the same options, in the same order);
 * this file then merges: every feature of the existing FILE whose ISOM code ("code") is in
 * a named layer (src/map/isom_layers.c, the table the .omap's merge uses) is dropped, and
 * at the first of each such layer the run's features of that layer are put in its place;
 * the run's features of named layers FILE did not have go at the end, in the run's order. Features of a code
 * in no layer are kept. The run's features of layers not named (water polygons made only
 * to blank contours, contours made only to keep boulders off knolls) are not written.
 * Without an existing FILE the result holds the named layers only, as the .omap of
 * `--layers` on no map does. The existing FILE must be in the run's CRS (same_crs) and
 * have the field "code", else IH_ERR_FORMAT / IH_ERR_ARG naming it; nothing is written.
 *
 * Coordinates are copied as doubles through OGR (GDAL's GeoJSON writer prints 17
 * significant digits: a copy is exact). Written here: GDAL has no "replace the features
 * matching a key" operation; OGR does the reading and writing. */
#include "pipeline/map_refresh.h"

#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include <cpl_error.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

/* The layer of a feature by its code field (-1: none or no such field). */
static int layer_of(OGRFeatureH f, int field) {
  if (field < 0 || !OGR_F_IsFieldSetAndNotNull(f, field)) return -1;
  return ih_map_layer_of(OGR_F_GetFieldAsString(f, field));
}

/* The same horizontal CRS: the projected CRS's EPSG codes where both have one (a compound
 * CRS read back from GeoJSON's "crs" member differs from the run's in details OSRIsSame
 * sees), else OSRIsSame. */
static int same_crs(OGRSpatialReferenceH a, OGRSpatialReferenceH b) {
  const char *ca = OSRGetAuthorityCode(a, "PROJCS"), *cb = OSRGetAuthorityCode(b, "PROJCS");
  const char *na = OSRGetAuthorityName(a, "PROJCS"), *nb = OSRGetAuthorityName(b, "PROJCS");
  if (ca && cb && na && nb) return !strcmp(ca, cb) && !strcasecmp(na, nb);
  return OSRIsSame(a, b);
}

typedef struct src {
  GDALDatasetH ds;
  OGRLayerH l;
  int code;
} src;

static ih_status open_src(const char *path, const char *what, src *s, ih_error *err) {
  CPLErrorReset();
  s->ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!s->ds)
    return ih_fail(err, IH_ERR_FORMAT, "--layers: %s %s cannot be read as vector data (GDAL: %s): "
                   "remove it to write the named layers only", what, path, CPLGetLastErrorMsg());
  s->l = GDALDatasetGetLayerCount(s->ds) == 1 ? GDALDatasetGetLayer(s->ds, 0) : NULL;
  s->code = s->l ? OGR_FD_GetFieldIndex(OGR_L_GetLayerDefn(s->l), "code") : -1;
  /* no field "code" is no isohyp map's, but where there is no feature at all (GDAL's
   * GeoJSON reader knows fields only from features: an empty layer has none) */
  if (!s->l || (s->code < 0 && OGR_L_GetFeatureCount(s->l, TRUE) > 0))
    return ih_fail(err, IH_ERR_FORMAT, "--layers: %s %s is not an isohyp map's (%s)", what, path,
                   s->l ? "no field \"code\"" : "not one layer");
  return IH_OK;
}

/* a copy of f (fields by name, geometry) into out */
static ih_status put(OGRLayerH out, OGRFeatureH f, const char *path, ih_error *err) {
  OGRFeatureH c = OGR_F_Create(OGR_L_GetLayerDefn(out));
  ih_status st = IH_OK;
  if (!c || OGR_F_SetFrom(c, f, TRUE) != OGRERR_NONE || OGR_L_CreateFeature(out, c) != OGRERR_NONE)
    st = ih_fail(err, IH_ERR_IO, "%s: writing a feature failed (GDAL: %s)", path, CPLGetLastErrorMsg());
  if (c) OGR_F_Destroy(c);
  return st;
}

/* every feature of the run of the layer k into out */
static ih_status put_layer(src *fresh, OGRLayerH out, int k, const char *path, size_t *added, ih_error *err) {
  ih_status st = IH_OK;
  OGR_L_ResetReading(fresh->l);
  OGRFeatureH f;
  while (!st && (f = OGR_L_GetNextFeature(fresh->l))) {
    if (layer_of(f, fresh->code) == k) {
      st = put(out, f, path, err);
      ++*added;
    }
    OGR_F_Destroy(f);
  }
  return st;
}

ih_status ih__map_refresh_geojson(const char *existing, const char *fresh_path, unsigned layers,
                                  const char *out_path, const char *final_path, const char *wkt,
                                  size_t *kept, size_t *added, ih_error *err) {
  *kept = *added = 0;
  GDALAllRegister();
  src old = {0}, fresh = {0};
  GDALDatasetH ds = NULL;
  OGRSpatialReferenceH srs = wkt ? OSRNewSpatialReference(wkt) : NULL;
  ih_status st = IH_OK;
  int have_old = existing && access(existing, F_OK) == 0;
  if (have_old && (st = open_src(existing, "the existing GeoJSON", &old, err))) goto out;
  if (have_old) {
    OGRSpatialReferenceH os = OGR_L_GetSpatialRef(old.l);
    if (srs && (!os || !same_crs(os, srs))) {
      const char *name = os ? OSRGetName(os) : NULL;
      st = ih_fail(err, IH_ERR_ARG, "--layers: the existing GeoJSON %s is in another CRS (%s) than this run "
                   "(%s): a refresh does not reproject it; nothing was written", existing,
                   name ? name : "none given", OSRGetName(srs) ? OSRGetName(srs) : "?");
      goto out;
    }
  }
  if ((st = open_src(fresh_path, "the run's GeoJSON", &fresh, err))) goto out;
  const char *dot = strrchr(final_path, '.');
  GDALDriverH drv = GDALGetDriverByName(dot && !strcasecmp(dot, ".gpkg") ? "GPKG" : "GeoJSON");
  CPLErrorReset();
  ds = drv ? GDALCreate(drv, out_path, 0, 0, 0, GDT_Unknown, NULL) : NULL;
  OGRLayerH out = ds ? GDALDatasetCreateLayer(ds, "map", srs, wkbUnknown, NULL) : NULL;
  if (!out) {
    st = ih_fail(err, IH_ERR_IO, "%s: cannot create (GDAL: %s)", final_path, CPLGetLastErrorMsg());
    goto out;
  }
  /* the fields: the run's, then those of the old file the run's lacks (GDAL's GeoJSON
   * reader knows a field only from features that have it: a vegetation run has no "level") */
  for (int q = 0; q < 2 && !st; q++) {
    OGRFeatureDefnH fd = q == 0 ? OGR_L_GetLayerDefn(fresh.l) : have_old ? OGR_L_GetLayerDefn(old.l) : NULL;
    for (int k = 0; fd && k < OGR_FD_GetFieldCount(fd) && !st; k++) {
      OGRFieldDefnH fk = OGR_FD_GetFieldDefn(fd, k);
      if (OGR_FD_GetFieldIndex(OGR_L_GetLayerDefn(out), OGR_Fld_GetNameRef(fk)) >= 0) continue;
      if (OGR_L_CreateField(out, fk, 1) != OGRERR_NONE)
        st = ih_fail(err, IH_ERR_IO, "%s: cannot create its fields (GDAL: %s)", final_path, CPLGetLastErrorMsg());
    }
  }
  unsigned done = 0; /* the named layers already written */
  if (have_old) {
    OGRFeatureH f;
    OGR_L_ResetReading(old.l);
    while (!st && (f = OGR_L_GetNextFeature(old.l))) {
      int k = layer_of(f, old.code);
      if (k < 0 || !(layers & (1u << k))) {
        st = put(out, f, final_path, err);
        ++*kept;
      } else if (!(done & (1u << k))) {
        done |= 1u << k;
        st = put_layer(&fresh, out, k, final_path, added, err);
      }
      OGR_F_Destroy(f);
    }
  }
  if (!st) { /* the named layers the old one lacked, in the run's order */
    const unsigned rest = layers & ~done;
    OGRFeatureH f;
    OGR_L_ResetReading(fresh.l);
    while (!st && (f = OGR_L_GetNextFeature(fresh.l))) {
      int k = layer_of(f, fresh.code);
      if (k >= 0 && (rest & (1u << k))) {
        st = put(out, f, final_path, err);
        ++*added;
      }
      OGR_F_Destroy(f);
    }
  }
out:
  if (ds) {
    CPLErrorReset();
    GDALClose(ds);
    if (!st && CPLGetLastErrorType() >= CE_Failure)
      st = ih_fail(err, IH_ERR_IO, "%s: writing failed (GDAL: %s)", final_path, CPLGetLastErrorMsg());
  }
  if (old.ds) GDALClose(old.ds);
  if (fresh.ds) GDALClose(fresh.ds);
  if (srs) OSRDestroySpatialReference(srs);
  return st;
}
