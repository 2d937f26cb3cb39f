/* src/dem/dem_area.c: the optional area of a DEM or map run: read with OGR (GDAL's
 * vector library) from any vector file it opens (every polygon of the first layer,
 * unioned), or built from a box or polygon rings handed over in memory
 * (ih_dem_area_shape, dem.h). Both become the same OGR geometry, a MultiPolygon, so a
 * tile touches the area in memory exactly when it touches the same area read from a
 * file. The CRS is taken to be the data's (a polygon in another CRS would need
 * reprojecting: refused when the file says it is geographic but the values are not
 * degrees is left to the caller's message). */
#include <math.h>
#include <stdlib.h>

#include <gdal.h>
#include <ogr_api.h>

#include "dem/dem_internal.h"

struct ih_dem_area {
  OGRGeometryH geom;
};

static ih_status ih_dem_area_read(const char *path, ih_dem_area **out, ih_error *err) {
  *out = NULL;
  GDALAllRegister();
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  if (!ds) return ih_fail(err, IH_ERR_IO, "%s: cannot open as a vector file (GeoJSON, GeoPackage, ...)", path);
  OGRLayerH layer = GDALDatasetGetLayerCount(ds) > 0 ? GDALDatasetGetLayer(ds, 0) : NULL;
  OGRGeometryH all = OGR_G_CreateGeometry(wkbMultiPolygon);
  int polygons = 0;
  if (layer) {
    OGR_L_ResetReading(layer);
    OGRFeatureH f;
    while ((f = OGR_L_GetNextFeature(layer))) {
      OGRGeometryH g = OGR_F_GetGeometryRef(f);
      if (g) {
        OGRwkbGeometryType t = wkbFlatten(OGR_G_GetGeometryType(g));
        if (t == wkbPolygon) {
          OGR_G_AddGeometry(all, g);
          polygons++;
        } else if (t == wkbMultiPolygon) {
          for (int k = 0; k < OGR_G_GetGeometryCount(g); k++) {
            OGR_G_AddGeometry(all, OGR_G_GetGeometryRef(g, k));
            polygons++;
          }
        }
      }
      OGR_F_Destroy(f);
    }
  }
  GDALClose(ds);
  if (!polygons) {
    OGR_G_DestroyGeometry(all);
    return ih_fail(err, IH_ERR_FORMAT, "%s: holds no polygon", path);
  }
  ih_dem_area *a = malloc(sizeof *a);
  if (!a) {
    OGR_G_DestroyGeometry(all);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  a->geom = all;
  *out = a;
  return IH_OK;
}

/* One closed ring of n vertices (closed here when the last is not the first). */
static OGRGeometryH ring_of(const double *xy, size_t n) {
  OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
  for (size_t k = 0; k < n; k++) OGR_G_AddPoint_2D(ring, xy[2 * k], xy[2 * k + 1]);
  if (xy[0] != xy[2 * (n - 1)] || xy[1] != xy[2 * (n - 1) + 1]) OGR_G_AddPoint_2D(ring, xy[0], xy[1]);
  return ring;
}

static ih_status area_from_shape(const ih_dem_area_shape *a, ih_dem_area **out, ih_error *err) {
  const char *name = a->name ? a->name : "the area";
  OGRGeometryH poly = OGR_G_CreateGeometry(wkbPolygon);
  if (a->kind == IH_DEM_AREA_BOX) {
    const double *b = a->box;
    if (!(isfinite(b[0]) && isfinite(b[1]) && isfinite(b[2]) && isfinite(b[3]) && b[0] <= b[2] &&
          b[1] <= b[3])) {
      OGR_G_DestroyGeometry(poly);
      return ih_fail(err, IH_ERR_ARG, "%s: a box is xmin, ymin, xmax, ymax (finite, min <= max)", name);
    }
    const double xy[10] = {b[0], b[1], b[2], b[1], b[2], b[3], b[0], b[3], b[0], b[1]};
    OGR_G_AddGeometryDirectly(poly, ring_of(xy, 5));
  } else {
    if (a->rings < 1 || !a->xy || !a->ring_n) {
      OGR_G_DestroyGeometry(poly);
      return ih_fail(err, IH_ERR_ARG, "%s: a polygon needs at least one ring", name);
    }
    const double *xy = a->xy;
    for (size_t r = 0; r < a->rings; r++) {
      size_t n = a->ring_n[r];
      int finite = 1;
      for (size_t k = 0; k < 2 * n; k++) finite &= isfinite(xy[k]) != 0;
      if (n < 3 || !finite) {
        OGR_G_DestroyGeometry(poly);
        return ih_fail(err, IH_ERR_ARG, "%s: ring %zu needs at least 3 finite vertices", name, r + 1);
      }
      OGR_G_AddGeometryDirectly(poly, ring_of(xy, n));
      xy += 2 * n;
    }
  }
  OGRGeometryH all = OGR_G_CreateGeometry(wkbMultiPolygon);
  OGR_G_AddGeometryDirectly(all, poly);
  ih_dem_area *d = malloc(sizeof *d);
  if (!d) {
    OGR_G_DestroyGeometry(all);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  d->geom = all;
  *out = d;
  return IH_OK;
}

ih_status ih__dem_area_open(const ih_dem_options *o, ih_dem_area **out, ih_error *err) {
  *out = NULL;
  if (o->polygon && o->area.kind != IH_DEM_AREA_NONE)
    return ih_fail(err, IH_ERR_ARG, "an area is given both as a file (%s) and in memory: give one",
                   o->polygon);
  if (o->polygon) return ih_dem_area_read(o->polygon, out, err);
  if (o->area.kind == IH_DEM_AREA_BOX || o->area.kind == IH_DEM_AREA_POLYGON)
    return area_from_shape(&o->area, out, err);
  if (o->area.kind != IH_DEM_AREA_NONE) return ih_fail(err, IH_ERR_ARG, "unknown kind of area %d", (int)o->area.kind);
  return IH_OK;
}

const char *ih__dem_area_label(const ih_dem_options *o) {
  if (o->polygon) return o->polygon;
  return o->area.name ? o->area.name : "the area";
}

int ih__dem_area_touches(const ih_dem_area *a, double x0, double y0, double x1, double y1) {
  OGRGeometryH ring = OGR_G_CreateGeometry(wkbLinearRing);
  OGR_G_AddPoint_2D(ring, x0, y0);
  OGR_G_AddPoint_2D(ring, x1, y0);
  OGR_G_AddPoint_2D(ring, x1, y1);
  OGR_G_AddPoint_2D(ring, x0, y1);
  OGR_G_AddPoint_2D(ring, x0, y0);
  OGRGeometryH rect = OGR_G_CreateGeometry(wkbPolygon);
  OGR_G_AddGeometryDirectly(rect, ring);
  int hit = OGR_G_Intersects(a->geom, rect);
  OGR_G_DestroyGeometry(rect);
  return hit;
}

void ih__dem_area_envelope(const ih_dem_area *a, double box[4]) {
  OGREnvelope e;
  OGR_G_GetEnvelope(a->geom, &e);
  box[0] = e.MinX;
  box[1] = e.MinY;
  box[2] = e.MaxX;
  box[3] = e.MaxY;
}

void ih__dem_area_free(ih_dem_area *a) {
  if (!a) return;
  OGR_G_DestroyGeometry(a->geom);
  free(a);
}
