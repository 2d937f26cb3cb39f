/* tests/unit/test_buildings.c: buildings (include/isohyp/buildings.h, ISOM 521).
 *   1. ih_bld_square on rectangles turned 0-80°, their outlines traced as the 1 m cell
 *      staircase a raster gives and simplified by GEOS (OGR_G_SimplifyPreserveTopology)
 *      as the stage does: four corners, right angles, the rectangle's own orientation
 *      within 3° (a 1 m staircase on a 13 m side bounds it to about atan(1/13) = 4.4°),
 *      area within 10 % (the closed form).
 *   2. The demo's planted buildings (src/demo/plant_buildings.c: three rectangles, class 6
 *      roofs) through the whole map run (ih_mapmaker_run): its GeoJSON holds exactly
 *      three 521 areas, each with IoU >= 0.8 against its planted footprint (intersection
 *      and union by GEOS through OGR), every corner within 3° of a right angle.
 *   3. The same demo with its roofs unclassified (ih_demo_points_options.unclassified_roofs:
 *      class 1, no class 6 anywhere): the run says it took the roofs (IH_BLD_ROOFS), and
 *      the same three areas with IoU >= 0.8 and nothing else, so none of the demo's
 *      hundreds of tree crowns (conical and ellipsoidal, 8-25 m) became a building. */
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
#include "isohyp/buildings.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"

static const double PI = 3.14159265358979323846;

/* The largest deviation from 90° of the corners of a closed ring (n with the closing one). */
static double worst_corner(const double *xy, size_t n) {
  double worst = 0;
  size_t m = n - 1;
  for (size_t k = 0; k < m; k++) {
    size_t a = (k + m - 1) % m, b = (k + 1) % m;
    double ux = xy[2 * k] - xy[2 * a], uy = xy[2 * k + 1] - xy[2 * a + 1];
    double vx = xy[2 * b] - xy[2 * k], vy = xy[2 * b + 1] - xy[2 * k + 1];
    double ang = fabs(atan2(ux * vy - uy * vx, ux * vx + uy * vy)) * 180 / PI;
    if (fabs(ang - 90) > worst) worst = fabs(ang - 90);
  }
  return worst;
}

static double ring_area(const double *xy, size_t n) {
  double a = 0;
  for (size_t k = 0; k + 1 < n; k++) a += xy[2 * k] * xy[2 * k + 3] - xy[2 * k + 2] * xy[2 * k + 1];
  return fabs(a) / 2;
}

static void test_square(void) {
  for (int deg = 0; deg <= 80; deg += 10) {
    double a = deg * PI / 180, L = 24, W = 13;
    /* cells of 1 m whose centre is inside the rectangle, traced by GDAL's polygonizer
     * stand-in: the union of the cells as OGR polygons */
    OGRGeometryH u = OGR_G_CreateGeometry(wkbMultiPolygon);
    for (int j = -20; j < 20; j++)
      for (int i = -20; i < 20; i++) {
        double x = i + 0.5, y = j + 0.5, p = x * cos(a) + y * sin(a), q = -x * sin(a) + y * cos(a);
        if (fabs(p) > L / 2 || fabs(q) > W / 2) continue;
        OGRGeometryH cell = OGR_G_CreateGeometry(wkbPolygon), ring = OGR_G_CreateGeometry(wkbLinearRing);
        OGR_G_AddPoint_2D(ring, i, j);
        OGR_G_AddPoint_2D(ring, i + 1, j);
        OGR_G_AddPoint_2D(ring, i + 1, j + 1);
        OGR_G_AddPoint_2D(ring, i, j + 1);
        OGR_G_AddPoint_2D(ring, i, j);
        OGR_G_AddGeometryDirectly(cell, ring);
        OGR_G_AddGeometryDirectly(u, cell);
      }
    OGRGeometryH one = OGR_G_UnionCascaded(u);
    OGRGeometryH s = OGR_G_SimplifyPreserveTopology(one, 1.0);
    OGRGeometryH r = OGR_G_GetGeometryRef(s, 0);
    int n = OGR_G_GetPointCount(r);
    double *xy = malloc(2 * (size_t)n * sizeof *xy);
    for (int k = 0; k < n; k++) xy[2 * k] = OGR_G_GetX(r, k), xy[2 * k + 1] = OGR_G_GetY(r, k);
    double *sq = NULL;
    size_t m = ih_bld_square(xy, (size_t)n, 1.0, &sq);
    CHECK_MSG(m == 5, "%d°: %zu vertices", deg, m);
    if (m >= 4) {
      CHECK_MSG(worst_corner(sq, m) < 1e-6, "%d°: corner off by %g°", deg, worst_corner(sq, m));
      double e = fmod(atan2(sq[3] - sq[1], sq[2] - sq[0]) * 180 / PI - deg + 360 + 45, 90) - 45;
      CHECK_MSG(fabs(e) < 3, "%d°: orientation off by %.2f°", deg, e);
      CHECK_MSG(fabs(ring_area(sq, m) - L * W) < 0.1 * L * W, "%d°: area %.1f", deg, ring_area(sq, m));
    }
    free(sq);
    free(xy);
    OGR_G_DestroyGeometry(s);
    OGR_G_DestroyGeometry(one);
    OGR_G_DestroyGeometry(u);
  }
}

static void test_demo(int unclassified) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "bld", 0)) return;
  ih_demo_terrain *t = fx.t;
  ih_error err = {0};
  char las[512], omap[512], gj[512];
  demo_fixture_path(&fx, "demo.omap", omap, sizeof omap);
  demo_fixture_path(&fx, "demo.geojson", gj, sizeof gj);
  ih_demo_points_options po;
  ih_demo_points_options_default(&po);
  po.unclassified_roofs = unclassified;
  demo_fixture_las(&fx, "demo.las", &po, las, sizeof las);
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.out_omap = omap;
  mo.out_geojson = gj;
  mo.vegetation = 0;
  ih_mapmaker_summary s;
  const char *in[] = {las};
  CHECK_MSG(ih_mapmaker_run(in, 1, &mo, &s, &err) == IH_OK, "%s", err.message);
  CHECK_MSG(s.buildings == 3, "%s roofs: %zu buildings", unclassified ? "unclassified" : "class 6", s.buildings);
  CHECK(s.building_source == (unclassified ? IH_BLD_ROOFS : IH_BLD_CLASS6));
  CHECK(unclassified ? s.building_returns == 0 && s.roof_returns > 0 : s.building_returns > 0);
  ih_mapmaker_summary_free(&s);
  double corners[3 * 8];
  size_t nb = ih_demo_buildings(t, corners);
  CHECK(nb == 3);
  GDALAllRegister();
  GDALDatasetH v = GDALOpenEx(gj, GDAL_OF_VECTOR, NULL, NULL, NULL);
  CHECK(v != NULL);
  if (v && nb == 3) {
    OGRLayerH layer = GDALDatasetGetLayer(v, 0);
    OGR_L_SetAttributeFilter(layer, "code = '521'");
    CHECK(OGR_L_GetFeatureCount(layer, 1) == 3);
    double best[3] = {0};
    OGRFeatureH f;
    while ((f = OGR_L_GetNextFeature(layer))) {
      OGRGeometryH g = OGR_F_GetGeometryRef(f), r = OGR_G_GetGeometryRef(g, 0);
      int n = OGR_G_GetPointCount(r);
      double *xy = malloc(2 * (size_t)n * sizeof *xy);
      for (int k = 0; k < n; k++) xy[2 * k] = OGR_G_GetX(r, k), xy[2 * k + 1] = OGR_G_GetY(r, k);
      CHECK_MSG(worst_corner(xy, (size_t)n) < 3, "a corner %.1f° off square", worst_corner(xy, (size_t)n));
      free(xy);
      for (size_t b = 0; b < nb; b++) {
        OGRGeometryH tp = OGR_G_CreateGeometry(wkbPolygon), tr = OGR_G_CreateGeometry(wkbLinearRing);
        for (int q = 0; q <= 4; q++) OGR_G_AddPoint_2D(tr, corners[8 * b + 2 * (q % 4)], corners[8 * b + 2 * (q % 4) + 1]);
        OGR_G_AddGeometryDirectly(tp, tr);
        OGRGeometryH in_ = OGR_G_Intersection(g, tp), un = OGR_G_Union(g, tp);
        double iou = in_ && un ? OGR_G_Area(in_) / OGR_G_Area(un) : 0;
        if (iou > best[b]) best[b] = iou;
        if (in_) OGR_G_DestroyGeometry(in_);
        if (un) OGR_G_DestroyGeometry(un);
        OGR_G_DestroyGeometry(tp);
      }
      OGR_F_Destroy(f);
    }
    for (size_t b = 0; b < nb; b++) {
      printf("%s roofs: building %zu: IoU %.3f\n", unclassified ? "unclassified" : "class 6", b + 1, best[b]);
      CHECK_MSG(best[b] >= 0.8, "building %zu: IoU %.3f", b + 1, best[b]);
    }
    GDALClose(v);
  }
  demo_fixture_close(&fx);
}

int main(void) {
  test_square();
  test_demo(0);
  test_demo(1);
  return check_summary();
}
