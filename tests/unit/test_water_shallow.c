/* tests/unit/test_water_shallow.c: shallow water, ISOM 2017-2 302 (src/water/wat_shallow.c),
 * on the demo's planted truth, through the whole map run (ih_mapmaker_run), areas read back
 * from its GeoJSON and compared on a 0.5 m grid of samples by GEOS point-in-polygon
 * (through OGR) with the demo's own truth (src/demo/terrain.c, ih_demo_terrain_is_shallow:
 * the lake less than IH_DEMO_SHALLOW_DEPTH deep, a closed form of the basin):
 *   1. the demo with reed_margin (reeds, class 3, in 45 % of the pulses on the shallow
 *      margin): the 302 areas against the shallow margin with IoU >= 0.8 (issue 13), the
 *      301 areas against the deep rest of the lake (printed), 301 and 302 together against
 *      the whole lake with IoU >= 0.8, no contour vertex (101-103) inside the 302 areas;
 *   2. the control: the default demo (the margin is open water, no reeds) has no 302, and
 *      its 301 covers the whole lake; the same reed file with water-shallow off has no 302
 *      either (so the 302 of 1 is the rule's).
 * With IH_SHALLOW_OMAP set, the map of 1 is copied there (tests/water/test_water_shallow_lidar.sh
 * opens it in OpenOrienteering Mapper). */
#define _DEFAULT_SOURCE
#include <gdal.h>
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

static GDALDatasetH run(const char *dir, const char *las, const char *tag, int shallow, ih_mapmaker_summary *s) {
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.vegetation = 0;
  mo.buildings = 0;
  mo.templates = 0;
  mo.wat.shallow = shallow;
  return demo_map_geojson(dir, las, tag, &mo, s);
}


enum { SHALLOW, DEEP, LAKE };

static int truth(const ih_demo_terrain *t, int what, double x, double y) {
  int wet = ih_demo_terrain_is_water(t, x, y), sh = ih_demo_terrain_is_shallow(t, x, y);
  return what == SHALLOW ? sh : what == DEEP ? wet && !sh : wet;
}

/* IoU on 0.5 m samples over the lake's box and 30 m around it. */
static double iou_of(const ih_demo_terrain *t, const ih_demo_feature *lake, OGRGeometryH w, int what,
                     size_t *n_truth) {
  size_t inter = 0, uni = 0, tr = 0;
  OGRGeometryH pt = OGR_G_CreateGeometry(wkbPoint);
  double R = lake->sigma_a + 30;
  for (double y = lake->y - R + 0.25; y < lake->y + R; y += 0.5)
    for (double x = lake->x - R + 0.25; x < lake->x + R; x += 0.5) {
      int a = truth(t, what, x, y), b = 0;
      if (OGR_G_GetGeometryCount(w)) {
        OGR_G_SetPoint_2D(pt, 0, x, y);
        b = OGR_G_Contains(w, pt) != 0;
      }
      tr += a;
      inter += a && b;
      uni += a || b;
    }
  OGR_G_DestroyGeometry(pt);
  if (n_truth) *n_truth = tr;
  return uni ? (double)inter / (double)uni : 0;
}

int main(void) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "shallow", 0)) return check_summary();
  const char *dir = fx.dir;
  const ih_demo_terrain *t = fx.t;
  const ih_demo_feature *f = NULL, *lake = NULL;
  size_t nf = ih_demo_terrain_features(t, &f);
  for (size_t k = 0; k < nf; k++)
    if (f[k].kind == IH_DEMO_LAKE) lake = &f[k];
  CHECK(lake != NULL);
  if (!lake) {
    demo_fixture_close(&fx);
    return check_summary();
  }
  char reeds[512], plain[512];
  ih_demo_points_options po;
  ih_demo_points_options_default(&po);
  po.reed_margin = 1;
  demo_fixture_las(&fx, "reeds.las", &po, reeds, sizeof reeds);
  demo_fixture_las(&fx, "demo.las", NULL, plain, sizeof plain);
  GDALAllRegister();

  /* 1. the reed margin */
  ih_mapmaker_summary s;
  GDALDatasetH v = run(dir, reeds, "reeds", 1, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  printf("reed margin: %zu water areas, of them %zu shallow (302, %.0f m² of %.0f m²)\n", s.water_areas,
         s.shallow_areas, s.shallow_area_m2, s.water_area_m2);
  CHECK(s.shallow_areas >= 1);
  ih_mapmaker_summary_free(&s);
  OGRGeometryH w302 = geojson_areas(v, "code = '302'"), w301 = geojson_areas(v, "code = '301'"), wall = geojson_areas(v, "code IN ('301', '302')");
  size_t nt;
  double i302 = iou_of(t, lake, w302, SHALLOW, &nt);
  printf("reed margin: 302 IoU %.3f against the margin under %.1f m deep (%.0f m² of truth)\n", i302,
         IH_DEMO_SHALLOW_DEPTH, nt * 0.25);
  CHECK_MSG(i302 >= 0.8, "302 IoU %.3f", i302);
  double i301 = iou_of(t, lake, w301, DEEP, &nt);
  printf("reed margin: 301 IoU %.3f against the deeper water (%.0f m² of truth)\n", i301, nt * 0.25);
  CHECK_MSG(i301 >= 0.8, "301 IoU %.3f", i301);
  double iall = iou_of(t, lake, wall, LAKE, NULL);
  printf("reed margin: 301 + 302 IoU %.3f against the whole lake\n", iall);
  CHECK_MSG(iall >= 0.8, "water IoU %.3f", iall);
  size_t in302 = geojson_contour_vertices_in(v, w302, NULL);
  printf("reed margin: %zu contour vertices inside the 302 areas\n", in302);
  CHECK(in302 == 0);
  OGR_G_DestroyGeometry(w302);
  OGR_G_DestroyGeometry(w301);
  OGR_G_DestroyGeometry(wall);
  GDALClose(v);
  const char *keep = getenv("IH_SHALLOW_OMAP"); /* tests/water/test_water_shallow_lidar.sh opens it in Mapper */
  if (keep) {
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "cp '%s/reeds.omap' '%s'", dir, keep);
    CHECK(system(cmd) == 0);
  }

  /* 2. the controls */
  v = run(dir, plain, "plain", 1, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  printf("open margin: %zu water areas, %zu shallow\n", s.water_areas, s.shallow_areas);
  CHECK(s.shallow_areas == 0 && s.water_areas >= 1);
  ih_mapmaker_summary_free(&s);
  w302 = geojson_areas(v, "code = '302'");
  CHECK(OGR_G_GetGeometryCount(w302) == 0);
  OGR_G_DestroyGeometry(w302);
  w301 = geojson_areas(v, "code = '301'");
  iall = iou_of(t, lake, w301, LAKE, NULL);
  printf("open margin: 301 IoU %.3f against the whole lake\n", iall);
  CHECK_MSG(iall >= 0.8, "301 IoU %.3f", iall);
  OGR_G_DestroyGeometry(w301);
  GDALClose(v);
  v = run(dir, reeds, "reeds_off", 0, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  CHECK(s.shallow_areas == 0);
  ih_mapmaker_summary_free(&s);
  w302 = geojson_areas(v, "code = '302'");
  CHECK(OGR_G_GetGeometryCount(w302) == 0);
  OGR_G_DestroyGeometry(w302);
  GDALClose(v);

  demo_fixture_close(&fx);
  return check_summary();
}
