/* tests/unit/test_water_demo.c: water (include/isohyp/water.h, ISOM 301) on the demo's
 * planted lake (src/demo/terrain.c: its surface returns are class 9, src/demo/points.c)
 * through the whole map run (ih_mapmaker_run): the GeoJSON holds at least one 301 area;
 * on a 0.5 m grid of samples over the lake's surroundings, the union of the 301 areas
 * (GEOS through OGR, point-in-polygon) against the demo's own truth
 * (ih_demo_terrain_is_water) has IoU >= 0.8; and no vertex of a contour, index contour or
 * form line (101, 102, 103) lies inside a 301 area. The demo's lake surface is level
 * (its class 9 returns are in the DEM), so its contours would stay out of it even without
 * the water mask: the control that the mask matters is tests/water/test_water_lidar.sh. */
#define _DEFAULT_SOURCE
#include <gdal.h>
#include <math.h>
#include <ogr_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "demo_fixture.h"
#include "geojson_areas.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"

/* Map the demo; returns the GeoJSON dataset (caller closes). */
static GDALDatasetH run(const char *dir, const char *las, const char *tag) {
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.vegetation = 0;
  ih_mapmaker_summary s;
  GDALDatasetH v = demo_map_geojson(dir, las, tag, &mo, &s);
  CHECK_MSG(s.water_areas >= 1 && s.water_returns > 0, "%zu areas", s.water_areas);
  ih_mapmaker_summary_free(&s);
  return v;
}

int main(void) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "wat", 0)) return check_summary();
  const char *dir = fx.dir;
  const ih_demo_terrain *t = fx.t;
  const ih_demo_terrain_options to = fx.to;
  char las[512];
  demo_fixture_las(&fx, "demo.las", NULL, las, sizeof las);
  GDALAllRegister();
  GDALDatasetH v = run(dir, las, "on");
  CHECK(v != NULL);
  if (!v) return check_summary();
  OGRGeometryH w = geojson_areas(v, "code = '301'");
  CHECK(OGR_G_GetGeometryCount(w) >= 1);
  /* IoU on 0.5 m samples over the whole tile where either says water */
  size_t inter = 0, uni = 0, truth = 0;
  OGRGeometryH pt = OGR_G_CreateGeometry(wkbPoint);
  OGREnvelope e;
  OGR_G_GetEnvelope(w, &e);
  for (double y = to.y0 + 0.25; y < to.y0 + to.height; y += 0.5)
    for (double x = to.x0 + 0.25; x < to.x0 + to.width; x += 0.5) {
      int a = ih_demo_terrain_is_water(t, x, y), b = 0;
      if (x >= e.MinX && x <= e.MaxX && y >= e.MinY && y <= e.MaxY) {
        OGR_G_SetPoint_2D(pt, 0, x, y);
        b = OGR_G_Contains(w, pt) != 0;
      }
      truth += a;
      inter += a && b;
      uni += a || b;
    }
  OGR_G_DestroyGeometry(pt);
  double iou = uni ? (double)inter / (double)uni : 0;
  printf("lake: %.0f m² planted, IoU %.3f\n", truth * 0.25, iou);
  CHECK(truth > 0);
  CHECK_MSG(iou >= 0.8, "IoU %.3f", iou);
  size_t all = 0, in_on = geojson_contour_vertices_in(v, w, &all);
  CHECK(all > 0);
  printf("contour vertices inside 301: %zu with water on\n", in_on);
  CHECK(in_on == 0);
  GDALClose(v);
  OGR_G_DestroyGeometry(w);
  demo_fixture_close(&fx);
  return check_summary();
}
