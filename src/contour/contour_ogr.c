/* src/contour/contour_ogr.c: writing a contour set with GDAL/OGR (GeoPackage, ESRI
 * Shapefile, DXF), the driver picked by the output's extension; GeoJSON has its own
 * streaming writer (contour_geojson.c: OGR's GeoJSON driver was 80-90% of the run time).
 *
 * No partial output: single-file formats are written to a temporary beside the target
 * and renamed over it; a shapefile (several files) is written into a temporary folder
 * beside the target, then each of its files is renamed into place. The temporaries are
 * named and registered as base/output_set.h says (a signal handler removes them). GDAL's error
 * printing is silenced for the duration (the handler stack is per thread) and its
 * messages end up in the ih_error.
 */
#define _DEFAULT_SOURCE
#include <cpl_error.h>
#include <cpl_string.h>
#include <dirent.h>
#include <errno.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "contour/contour_internal.h"
#include "isohyp/contour.h"

static const char *gdal_msg(void) {
  const char *m = CPLGetLastErrorMsg();
  return (m && *m) ? m : "no detail from GDAL";
}

/* The OGR driver for the extension of path, or NULL. */
static const char *driver_for(const char *path, const char **ext) {
  const char *dot = strrchr(path, '.');
  const char *slash = strrchr(path, '/');
  if (!dot || (slash && dot < slash)) return NULL;
  *ext = dot;
  if (!strcasecmp(dot, ".geojson") || !strcasecmp(dot, ".json")) return "GeoJSON";
  if (!strcasecmp(dot, ".gpkg")) return "GPKG";
  if (!strcasecmp(dot, ".shp")) return "ESRI Shapefile";
  if (!strcasecmp(dot, ".dxf")) return "DXF";
  return NULL;
}

static ih_status write_layer(const ih_contour_set *set, const char *drvname, const char *file,
                             const char *path, const char *crs_wkt, ih_error *err) {
  GDALDriverH drv = GDALGetDriverByName(drvname);
  if (!drv) return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: GDAL has no %s driver", path, drvname);
  int dxf = !strcmp(drvname, "DXF");
  GDALDatasetH ds = GDALCreate(drv, file, 0, 0, 0, GDT_Unknown, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot create: %s", path, gdal_msg());
  ih_status st = IH_OK;
  OGRSpatialReferenceH srs = NULL;
  if (crs_wkt && *crs_wkt) {
    srs = OSRNewSpatialReference(crs_wkt);
    if (!srs) {
      GDALClose(ds);
      return ih_fail(err, IH_ERR_CRS, "%s: the CRS is not understood: %s", path, gdal_msg());
    }
    OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
  }
  OGRLayerH lyr = GDALDatasetCreateLayer(ds, dxf ? "entities" : "contours", srs,
                                         dxf ? wkbLineString25D : wkbLineString, NULL);
  if (srs) OSRRelease(srs);
  if (!lyr) {
    st = ih_fail(err, IH_ERR_IO, "%s: cannot create the layer: %s", path, gdal_msg());
    GDALClose(ds);
    return st;
  }
  if (!dxf) {
    OGRFieldDefnH fl = OGR_Fld_Create("level", OFTReal);
    OGRFieldDefnH fc = OGR_Fld_Create("closed", OFTInteger);
    OGRFieldDefnH fh = OGR_Fld_Create(IH_CONTOUR_HIGHER_FIELD, OFTString); /* contour.h */
    OGR_Fld_SetWidth(fh, 5);
    int bad = OGR_L_CreateField(lyr, fl, TRUE) != OGRERR_NONE ||
              OGR_L_CreateField(lyr, fc, TRUE) != OGRERR_NONE ||
              OGR_L_CreateField(lyr, fh, TRUE) != OGRERR_NONE;
    OGR_Fld_Destroy(fl);
    OGR_Fld_Destroy(fc);
    OGR_Fld_Destroy(fh);
    if (bad) {
      st = ih_fail(err, IH_ERR_IO, "%s: cannot create the fields: %s", path, gdal_msg());
      GDALClose(ds);
      return st;
    }
  }
  int tx = GDALDatasetTestCapability(ds, ODsCTransactions) &&
           GDALDatasetStartTransaction(ds, FALSE) == OGRERR_NONE;
  OGRFeatureDefnH defn = OGR_L_GetLayerDefn(lyr);
  double *z = NULL;
  size_t zcap = 0;
  for (size_t i = 0; i < set->count && !st; i++) {
    const ih_polyline *l = &set->lines[i];
    OGRFeatureH f = OGR_F_Create(defn);
    OGRGeometryH g = OGR_G_CreateGeometry(dxf ? wkbLineString25D : wkbLineString);
    if (!f || !g || l->n > (size_t)INT32_MAX) {
      if (f) OGR_F_Destroy(f);
      if (g) OGR_G_DestroyGeometry(g);
      st = ih_fail(err, IH_ERR_NOMEM, "%s: cannot make feature %zu", path, i);
      break;
    }
    if (dxf) {
      if (l->n > zcap) {
        double *nz = realloc(z, l->n * sizeof *nz);
        if (!nz) {
          OGR_F_Destroy(f);
          OGR_G_DestroyGeometry(g);
          st = ih_fail(err, IH_ERR_NOMEM, "no memory");
          break;
        }
        z = nz;
        zcap = l->n;
      }
      for (size_t k = 0; k < l->n; k++) z[k] = l->level;
      OGR_G_SetPoints(g, (int)l->n, l->xy, 2 * sizeof(double), l->xy + 1, 2 * sizeof(double), z,
                      sizeof(double));
    } else {
      OGR_G_SetPoints(g, (int)l->n, l->xy, 2 * sizeof(double), l->xy + 1, 2 * sizeof(double), NULL,
                      0);
      OGR_F_SetFieldDouble(f, 0, l->level);
      OGR_F_SetFieldInteger(f, 1, l->closed ? 1 : 0);
      OGR_F_SetFieldString(f, 2, IH_CONTOUR_HIGHER_RIGHT);
    }
    OGR_F_SetGeometryDirectly(f, g);
    if (OGR_L_CreateFeature(lyr, f) != OGRERR_NONE)
      st = ih_fail(err, IH_ERR_IO, "%s: writing feature %zu failed: %s", path, i, gdal_msg());
    OGR_F_Destroy(f);
  }
  free(z);
  if (tx && !st && GDALDatasetCommitTransaction(ds) != OGRERR_NONE)
    st = ih_fail(err, IH_ERR_IO, "%s: committing failed: %s", path, gdal_msg());
  CPLErrorReset();
  GDALClose(ds);
  if (!st && CPLGetLastErrorType() >= CE_Failure)
    st = ih_fail(err, IH_ERR_IO, "%s: finishing the file failed: %s", path, gdal_msg());
  return st;
}

/* "dir/" (with the slash, or "" for the current folder) and the base name of path. */
static void split_path(const char *path, char *dir, size_t dn, const char **base) {
  const char *slash = strrchr(path, '/');
  if (slash) {
    size_t n = (size_t)(slash - path) + 1;
    if (n >= dn) n = dn - 1;
    memcpy(dir, path, n);
    dir[n] = '\0';
    *base = slash + 1;
  } else {
    dir[0] = '\0';
    *base = path;
  }
}

/* Remove a temporary folder and the files in it. */
static void remove_dir(const char *d) {
  DIR *dh = opendir(d);
  if (dh) {
    struct dirent *e;
    char f[8400];
    while ((e = readdir(dh))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      snprintf(f, sizeof f, "%s/%s", d, e->d_name);
      unlink(f);
    }
    closedir(dh);
  }
  rmdir(d);
}

static ih_status write_shapefile(const ih_contour_set *set, const char *path, const char *crs_wkt,
                                 ih_error *err) {
  char dir[IH_PATH_MAX], tdir[IH_PATH_MAX], file[4400];
  const char *base;
  split_path(path, dir, sizeof dir, &base);
  ih_status st = ih__temp_name(path, tdir, sizeof tdir, err);
  if (st) return st;
  if (mkdir(tdir, 0777) != 0)
    return ih_fail(err, IH_ERR_IO, "%s: cannot make a temporary folder: %s", path, strerror(errno));
  /* the folder and the files the driver makes in it, for a signal handler */
  static const char *const parts[] = {".shp", ".shx", ".dbf", ".prj", ".cpg", ".qix"};
  enum { NPARTS = sizeof parts / sizeof *parts };
  ih__temp *regs[NPARTS + 1] = {ih__temp_register(tdir, 1)};
  size_t stem = strlen(base) - 4; /* base ends in .shp */
  for (int k = 0; k < NPARTS; k++) {
    snprintf(file, sizeof file, "%s/%.*s%s", tdir, (int)stem, base, parts[k]);
    regs[k + 1] = ih__temp_register(file, 0);
  }
  snprintf(file, sizeof file, "%s/%s", tdir, base);
  st = write_layer(set, "ESRI Shapefile", file, path, crs_wkt, err);
  if (!st) {
    DIR *dh = opendir(tdir);
    struct dirent *e;
    if (!dh) st = ih_fail(err, IH_ERR_IO, "%s: cannot list %s: %s", path, tdir, strerror(errno));
    while (!st && (e = readdir(dh))) {
      if (e->d_name[0] == '.') continue;
      char from[4700], to[4400];
      snprintf(from, sizeof from, "%s/%s", tdir, e->d_name);
      snprintf(to, sizeof to, "%s%s", dir, e->d_name);
      if (rename(from, to) != 0)
        st = ih_fail(err, IH_ERR_IO, "%s: renaming %s into place failed: %s", path, from,
                     strerror(errno));
    }
    if (dh) closedir(dh);
  }
  remove_dir(tdir);
  for (int k = 0; k <= NPARTS; k++) ih__temp_release(regs[k]);
  return st;
}

ih_status ih_contours_write(const ih_contour_set *set, const char *path, const char *crs_wkt,
                            ih_error *err) {
  const char *ext = NULL;
  const char *drv = driver_for(path, &ext);
  if (!drv)
    return ih_fail(err, IH_ERR_ARG,
                   "%s: unknown output format (the extension must be .geojson, .json, .gpkg, "
                   ".shp or .dxf)",
                   path);
  if (strlen(path) > 4000) return ih_fail(err, IH_ERR_ARG, "output path too long");
  GDALAllRegister();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  CPLErrorReset();
  ih_status st;
  if (!strcmp(drv, "ESRI Shapefile")) {
    st = write_shapefile(set, path, crs_wkt, err);
  } else {
    ih__temp_file tf;
    st = ih__temp_file_begin(&tf, path, err);
    if (!st) {
      st = !strcmp(drv, "GeoJSON") ? ih__contours_write_geojson_file(set, tf.path, path, crs_wkt, err)
                                   : write_layer(set, drv, tf.path, path, crs_wkt, err);
      if (!st) st = ih__temp_file_commit(&tf, err);
      else ih__temp_file_discard(&tf);
    }
  }
  CPLPopErrorHandler();
  return st;
}
