/* tests/unit/geojson_areas.h: reading a map's GeoJSON back through OGR for the tests that
 * check areas against planted truth (test_water_demo.c, test_water_lakes.c,
 * test_water_shallow.c): the union
 * of the features an attribute filter picks, and how many contour vertices (101-103) lie
 * inside an area. Test-only; GDAL/OGR are the independent reader. */
#ifndef IH_TEST_GEOJSON_AREAS_H
#define IH_TEST_GEOJSON_AREAS_H

#include <stddef.h>

#include <gdal.h>
#include <ogr_api.h>

/* The features of layer 0 that `filter` (an OGR attribute filter, e.g. "code = '301'")
 * picks, as one multipolygon (the caller destroys it). */
static inline OGRGeometryH geojson_areas(GDALDatasetH v, const char *filter) {
  OGRLayerH layer = GDALDatasetGetLayer(v, 0);
  OGR_L_SetAttributeFilter(layer, filter);
  OGR_L_ResetReading(layer);
  OGRGeometryH w = OGR_G_CreateGeometry(wkbMultiPolygon);
  OGRFeatureH ft;
  while ((ft = OGR_L_GetNextFeature(layer))) {
    OGR_G_AddGeometry(w, OGR_F_GetGeometryRef(ft));
    OGR_F_Destroy(ft);
  }
  return w;
}

/* How many vertices of the contour lines (codes 101, 102, 103) lie inside w; *all (when
 * not NULL) gets how many there are in all. */
static inline size_t geojson_contour_vertices_in(GDALDatasetH v, OGRGeometryH w, size_t *all) {
  OGRLayerH layer = GDALDatasetGetLayer(v, 0);
  OGR_L_SetAttributeFilter(layer, "code IN ('101', '102', '103')");
  OGR_L_ResetReading(layer);
  size_t in = 0, n_all = 0;
  OGRFeatureH f;
  OGRGeometryH pt = OGR_G_CreateGeometry(wkbPoint);
  while ((f = OGR_L_GetNextFeature(layer))) {
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    int n = g ? OGR_G_GetPointCount(g) : 0;
    for (int k = 0; k < n; k++) {
      OGR_G_SetPoint_2D(pt, 0, OGR_G_GetX(g, k), OGR_G_GetY(g, k));
      in += OGR_G_Contains(w, pt) != 0;
      n_all++;
    }
    OGR_F_Destroy(f);
  }
  OGR_G_DestroyGeometry(pt);
  if (all) *all = n_all;
  return in;
}

#endif
