/* tests/unit/test_water_lakes.c: lakes without returns (src/water/wat_gaps.c) and the
 * intensity filter (src/intensity/int_run.c) on the demo's planted truth, through the
 * whole map run (ih_mapmaker_run), areas read back from its GeoJSON and compared on a
 * 0.5 m grid of samples by GEOS point-in-polygon (through OGR) with the demo's own truth:
 *   1. the demo with lake_no_returns (its lake gives no return at all, no class 9): at
 *      least one lake without returns, the 301 areas against ih_demo_terrain_is_water
 *      with IoU >= 0.8 (issue 13), no contour vertex (101-103) inside them, and the
 *      lake's confidence in (0.5, 1];
 *   2. the control: the same file with the lakes off has no 301 at all and contour
 *      vertices would be drawn where the lake is (the IoU above is the detection's);
 *   3. the intensity filter on the default demo, range 12000..27000 (the wet stream
 *      bed's single ground returns: reflectance 0.18 x 1.7 x 65535 = 20000 +-10 %, dry
 *      ground 0.38: 42000 +-15 %; src/demo/points.c), symbol 302: the 302 areas against
 *      the stream bed (|across| < 2.5 m of the valley's axis, ih_demo_valley_frame, off
 *      the lake and the buildings): precision >= 0.75 (the stream bed is 5 m wide and
 *      the filter's cells 2 m, so a cell's width of margin costs precision), and recall
 *      >= 0.9 of the bed outside the planted thickets (low vegetation or undergrowth met
 *      by half the pulses or more: there the ground never returns alone, and the filter,
 *      which reads single returns only, cannot see the bed); the recall of the whole bed
 *      is printed (0.73 at the demo's seed); written as 302 (water) the areas hold no
 *      contour vertex, where the map without the filter has some (ih_int_blank). */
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
#include "demo/terrain_internal.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"

static GDALDatasetH run(const char *dir, const char *las, const char *tag, int lakes, int intensity,
                        ih_mapmaker_summary *s) {
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.vegetation = 0;
  mo.templates = 0;
  mo.wat.lakes = lakes;
  if (intensity) {
    mo.intensity = 1;
    mo.inten.lo = 12000;
    mo.inten.hi = 27000;
    snprintf(mo.intensity_symbol, sizeof mo.intensity_symbol, "302");
  }
  return demo_map_geojson(dir, las, tag, &mo, s);
}

static OGRGeometryH areas(GDALDatasetH v, const char *code) {
  char f[64];
  snprintf(f, sizeof f, "code = '%s'", code);
  return geojson_areas(v, f);
}

typedef int (*truth_fn)(const ih_demo_terrain *t, double x, double y);

static int stream_bed(const ih_demo_terrain *t, double x, double y) {
  double a, d;
  ih_demo_valley_frame(t, x - t->o.x0, y - t->o.y0, &a, &d);
  return fabs(d) < 2.5 && !ih_demo_terrain_is_water(t, x, y) && !ih_demo_building_truth(t, x, y);
}

/* The stream bed where a pulse mostly reaches the ground alone: not in the planted
 * thickets (low vegetation or undergrowth met by half the pulses or more), where the
 * ground's returns are never single and the filter cannot see the bed. */
static int open_stream_bed(const ih_demo_terrain *t, double x, double y) {
  ih_demo_plant p;
  ih__demo_plant_at(t, x - t->o.x0, y - t->o.y0, &p);
  return stream_bed(t, x, y) && p.low_p < 0.5 && p.under_p < 0.5;
}

/* inter, truth, found sample counts on 0.5 m samples over the tile. */
static void compare(const ih_demo_terrain *t, const ih_demo_terrain_options *to, OGRGeometryH w,
                    truth_fn fn, double *iou, double *recall, double *precision) {
  size_t inter = 0, uni = 0, truth = 0, found = 0;
  OGRGeometryH pt = OGR_G_CreateGeometry(wkbPoint);
  OGREnvelope e;
  OGR_G_GetEnvelope(w, &e);
  for (double y = to->y0 + 0.25; y < to->y0 + to->height; y += 0.5)
    for (double x = to->x0 + 0.25; x < to->x0 + to->width; x += 0.5) {
      int a = fn(t, x, y), b = 0;
      if (OGR_G_GetGeometryCount(w) && x >= e.MinX && x <= e.MaxX && y >= e.MinY && y <= e.MaxY) {
        OGR_G_SetPoint_2D(pt, 0, x, y);
        b = OGR_G_Contains(w, pt) != 0;
      }
      truth += a;
      found += b;
      inter += a && b;
      uni += a || b;
    }
  OGR_G_DestroyGeometry(pt);
  *iou = uni ? (double)inter / (double)uni : 0;
  *recall = truth ? (double)inter / (double)truth : 0;
  *precision = found ? (double)inter / (double)found : 0;
  CHECK(truth > 0);
}

int main(void) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "lakes", 0)) return check_summary();
  const char *dir = fx.dir;
  const ih_demo_terrain *t = fx.t;
  const ih_demo_terrain_options to = fx.to;
  char dry[512], wet[512];
  ih_demo_points_options po;
  ih_demo_points_options_default(&po);
  po.lake_no_returns = 1;
  demo_fixture_las(&fx, "dark_lake.las", &po, dry, sizeof dry);
  demo_fixture_las(&fx, "demo.las", NULL, wet, sizeof wet);
  GDALAllRegister();
  double iou, rec, prec;

  /* 1. the lake without returns */
  ih_mapmaker_summary s;
  GDALDatasetH v = run(dir, dry, "lakes", 1, 0, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  printf("dark lake: %zu class 9 returns, %zu lakes without returns (least confidence %.2f, rim spread up to "
         "%.3f m), %zu gaps not level\n", s.water_returns, s.lakes, s.lake_confidence_min, s.lake_spread_max,
         s.gaps_not_level);
  CHECK(s.water_returns == 0);
  CHECK(s.lakes >= 1);
  CHECK(s.lake_confidence_min > 0.5 && s.lake_confidence_min <= 1);
  ih_mapmaker_summary_free(&s);
  OGRGeometryH w = areas(v, "301");
  compare(t, &to, w, ih_demo_terrain_is_water, &iou, &rec, &prec);
  printf("dark lake: 301 IoU %.3f (recall %.3f, precision %.3f)\n", iou, rec, prec);
  CHECK_MSG(iou >= 0.8, "IoU %.3f", iou);
  size_t in_on = geojson_contour_vertices_in(v, w, NULL);
  printf("dark lake: %zu contour vertices inside the 301 areas\n", in_on);
  CHECK(in_on == 0);
  GDALClose(v);

  /* 2. the control: lakes off */
  v = run(dir, dry, "nolakes", 0, 0, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  CHECK(s.lakes == 0 && s.water_areas == 0);
  ih_mapmaker_summary_free(&s);
  OGRGeometryH w0 = areas(v, "301");
  CHECK(OGR_G_GetGeometryCount(w0) == 0);
  OGR_G_DestroyGeometry(w0);
  size_t in_off = geojson_contour_vertices_in(v, w, NULL);
  printf("dark lake, lakes off: no 301, %zu contour vertices where the lake is\n", in_off);
  GDALClose(v);
  OGR_G_DestroyGeometry(w);

  /* 3. the intensity filter picks the wet stream bed */
  v = run(dir, wet, "intensity", 1, 1, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  printf("intensity: %zu areas from %zu of %zu single ground returns in range\n", s.intensity_areas,
         s.intensity_picked, s.intensity_singles);
  CHECK(s.intensity_areas >= 1);
  ih_mapmaker_summary_free(&s);
  w = areas(v, "302");
  compare(t, &to, w, stream_bed, &iou, &rec, &prec);
  printf("intensity 12000..27000 as 302 against the stream bed: IoU %.3f, recall %.3f, precision %.3f\n", iou, rec,
         prec);
  CHECK_MSG(prec >= 0.75, "precision %.3f", prec);
  double iou2, rec2, prec2;
  compare(t, &to, w, open_stream_bed, &iou2, &rec2, &prec2);
  printf("... against the stream bed outside the thickets: recall %.3f\n", rec2);
  CHECK_MSG(rec2 >= 0.9, "recall %.3f", rec2);
  /* written as water, the areas keep contours out as the lidar's water does */
  size_t in_int = geojson_contour_vertices_in(v, w, NULL);
  printf("intensity as 302: %zu contour vertices inside its areas\n", in_int);
  CHECK(in_int == 0);
  GDALClose(v);
  /* the control: without the filter, contours cross the same areas */
  v = run(dir, wet, "nointensity", 1, 0, &s);
  CHECK(v != NULL);
  if (!v) return check_summary();
  ih_mapmaker_summary_free(&s);
  size_t in_int0 = geojson_contour_vertices_in(v, w, NULL);
  printf("intensity off: %zu contour vertices where its 302 areas were\n", in_int0);
  CHECK(in_int0 > 0);
  OGR_G_DestroyGeometry(w);
  GDALClose(v);

  demo_fixture_close(&fx);
  return check_summary();
}
