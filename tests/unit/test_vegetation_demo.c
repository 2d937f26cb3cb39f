/* tests/unit/test_vegetation_demo.c: the vegetation layer against the demo's planted
 * truth (src/demo/plant_vegetation.c: nine blocks of 401, 402, 403, 405, 406, 407, 408,
 * 409, 410). The demo's points are mapped by the one pipeline entry (ih_mapmaker_run);
 * its GeoJSON (every object with its ISOM code) is rasterised by GDAL
 * (GDALRasterizeLayers, an implementation independent of the stage's own polygons) at
 * 1 m, and compared cell by cell with ih_demo_vegetation_truth at the cell centres.
 *   1. 400 m at 10 points/m²: IoU >= 0.8 for every planted class (the bar), and
 *      no class that was not planted covers more than 2 % of the map.
 *   2. The density correction: the same terrain at 4 and at 16 points/m² gives
 *      IoU >= 0.8 per class against the truth at both, and green (406 + 408 + 410)
 *      areas within 10 % of each other: a denser survey does not look greener.
 *   3. The .omap holds the areas with their symbols (every planted code is an object).
 *   4. The demo's ground returns alone (a file without non-ground returns): the map is
 *      made, without vegetation, and the summary says so.
 * Prints the IoU of each class. */
#define _DEFAULT_SOURCE
#include <gdal.h>
#include <gdal_alg.h>
#include <ogr_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "demo_fixture.h"
#include "isohyp/demo.h"
#include "isohyp/las_writer.h"
#include "isohyp/mapmaker.h"

static const int PLANTED[] = {401, 402, 403, 405, 406, 407, 408, 409, 410};
#define NPLANTED (sizeof PLANTED / sizeof *PLANTED)

typedef struct result {
  double iou[11];
  double conf[11][11]; /* cells of truth k found as m */
  double area_ha[11]; /* found, per class k = code - 400 */
  double stray;       /* share of the map in classes not planted */
  int ok;
} result;

static void run(double size, double density, result *res) {
  memset(res, 0, sizeof *res);
  demo_fixture fx;
  if (demo_fixture_open(&fx, "vegdemo", size)) {
    demo_fixture_close(&fx);
    return;
  }
  const ih_demo_terrain *t = fx.t;
  const ih_demo_terrain_options to = fx.to;
  ih_error err = {0};
  char las[512], omap[512], gj[512];
  demo_fixture_path(&fx, "demo.omap", omap, sizeof omap);
  demo_fixture_path(&fx, "demo.geojson", gj, sizeof gj);
  ih_demo_points_options po;
  ih_demo_points_options_default(&po);
  po.density = density;
  demo_fixture_las(&fx, "demo.las", &po, las, sizeof las);
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.out_omap = omap;
  mo.out_geojson = gj;
  ih_mapmaker_summary s;
  const char *in[] = {las};
  ih_status st = ih_mapmaker_run(in, 1, &mo, &s, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  ih_mapmaker_summary_free(&s);
  if (st) {
    demo_fixture_close(&fx);
    return;
  }
  /* rasterise the GeoJSON's areas by their code at 1 m */
  GDALAllRegister();
  GDALDatasetH v = GDALOpenEx(gj, GDAL_OF_VECTOR, NULL, NULL, NULL);
  CHECK(v != NULL);
  int n = (int)size;
  GDALDatasetH r = GDALCreate(GDALGetDriverByName("MEM"), "", n, n, 1, GDT_Int16, NULL);
  double gt[6] = {to.x0, 1, 0, to.y0 + size, 0, -1};
  GDALSetGeoTransform(r, gt);
  OGRLayerH layer = GDALDatasetGetLayer(v, 0);
  /* only the areas: the contours are lines, knolls points */
  OGR_L_SetAttributeFilter(layer, "code >= '401' AND code <= '410'");
  int band = 1;
  char *opts[] = {"ATTRIBUTE=code", NULL};
  CHECK(GDALRasterizeLayers(r, 1, &band, 1, &layer, NULL, NULL, NULL, opts, NULL, NULL) == CE_None);
  short *found = malloc((size_t)n * n * sizeof *found);
  CHECK(GDALRasterIO(GDALGetRasterBand(r, 1), GF_Read, 0, 0, n, n, found, n, n, GDT_Int16, 0, 0) == CE_None);
  GDALClose(r);
  GDALClose(v);
  double inter[11] = {0}, uni[11] = {0}, stray = 0, cells = 0;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      double x = to.x0 + i + 0.5, y = to.y0 + size - j - 0.5;
      int truth = ih_demo_vegetation_truth(t, x, y);
      int f = found[(size_t)j * n + i];
      if (!truth) continue; /* the lake */
      cells++;
      int a = truth - 400, b = f >= 401 && f <= 410 ? f - 400 : 0;
      if (b) res->area_ha[b] += 1e-4;
      res->conf[a][b]++;
      if (a == b) {
        inter[a]++;
        uni[a]++;
      } else {
        uni[a]++;
        if (b) uni[b]++;
      }
      int planted = 0;
      for (size_t k = 0; k < NPLANTED; k++) planted |= PLANTED[k] == f;
      if (b && !planted) stray++;
    }
  for (int k = 1; k <= 10; k++) res->iou[k] = uni[k] > 0 ? inter[k] / uni[k] : 0;
  res->stray = cells > 0 ? stray / cells : 1;
  res->ok = 1;
  free(found);
  /* the .omap: every planted code is written as an object */
  FILE *fp = fopen(omap, "rb");
  CHECK(fp != NULL);
  if (fp) {
    fseek(fp, 0, SEEK_END);
    long len = ftell(fp);
    rewind(fp);
    char *xml = malloc((size_t)len + 1);
    size_t got = fread(xml, 1, (size_t)len, fp);
    xml[got] = '\0';
    fclose(fp);
    /* the symbol ids of the built-in set (src/map/isom.c's table order) */
    static const struct { int code, id; } ids[] = {{401, 13}, {402, 19}, {403, 14}, {405, 15}, {406, 16},
                                                   {407, 21}, {408, 17}, {409, 22}, {410, 18}};
    for (size_t k = 0; k < sizeof ids / sizeof *ids; k++) {
      char pat[64];
      snprintf(pat, sizeof pat, "<object type=\"1\" symbol=\"%d\"", ids[k].id);
      CHECK_MSG(strstr(xml, pat) != NULL, "no %d area in the .omap", ids[k].code);
    }
    free(xml);
  }
  demo_fixture_close(&fx);
}

static void report(const char *what, const result *r) {
  printf("%s:", what);
  for (size_t k = 0; k < NPLANTED; k++) printf(" %d %.3f", PLANTED[k], r->iou[PLANTED[k] - 400]);
  printf("; not planted %.2f %%\n", 100 * r->stray);
  for (size_t k = 0; k < NPLANTED; k++) { /* where each class went wrong, its largest miss */
    int a = PLANTED[k] - 400, worst = -1;
    double tot = 0;
    for (int m = 0; m <= 10; m++) {
      tot += r->conf[a][m];
      if (m != a && (worst < 0 || r->conf[a][m] > r->conf[a][worst])) worst = m;
    }
    if (tot > 0 && worst >= 0)
      printf("  %d: %.1f %% found as %d\n", PLANTED[k], 100 * r->conf[a][worst] / tot, worst ? 400 + worst : 0);
  }
}

static ih_status ground_only(void *user, const ih_point *pts, size_t n, ih_error *err) {
  ih_point *keep = malloc(n * sizeof *keep);
  size_t m = 0;
  for (size_t k = 0; k < n; k++)
    if (pts[k].classification == 2) keep[m++] = pts[k];
  ih_status st = m ? ih_las_writer_add(user, keep, m, err) : IH_OK;
  free(keep);
  return st;
}

static void test_ground_only(void) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "vegground", 150)) {
    demo_fixture_close(&fx);
    return;
  }
  const ih_demo_terrain *t = fx.t;
  const ih_demo_terrain_options to = fx.to;
  ih_error err = {0};
  char las[512], omap[512];
  demo_fixture_path(&fx, "ground.las", las, sizeof las);
  demo_fixture_path(&fx, "ground.omap", omap, sizeof omap);
  ih_las_writer_options wo;
  ih_las_writer_options_default(&wo);
  wo.offset[0] = 500000;
  wo.offset[1] = 6400000;
  wo.epsg = to.epsg;
  ih_las_writer *w = NULL;
  CHECK(ih_las_writer_open(las, &wo, &w, &err) == IH_OK);
  CHECK(ih_demo_generate(t, NULL, ground_only, w, &err) == IH_OK);
  CHECK(ih_las_writer_close(w, &err) == IH_OK);
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.out_omap = omap;
  ih_mapmaker_summary s;
  const char *in[] = {las};
  ih_status st = ih_mapmaker_run(in, 1, &mo, &s, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  CHECK(s.veg_polygons == 0);
  CHECK_MSG(strstr(s.veg_note, "no returns above the ground") != NULL, "note: '%s'", s.veg_note);
  CHECK(s.contours > 0);
  printf("ground only: %s\n", s.veg_note);
  ih_mapmaker_summary_free(&s);
  demo_fixture_close(&fx);
}

int main(void) {
  result a, lo, hi;
  run(400, 10, &a);
  CHECK(a.ok);
  report("400 m, 10 pts/m2, IoU", &a);
  for (size_t k = 0; k < NPLANTED; k++)
    CHECK_MSG(a.iou[PLANTED[k] - 400] >= 0.8, "%d: IoU %.3f", PLANTED[k], a.iou[PLANTED[k] - 400]);
  CHECK_MSG(a.stray <= 0.02, "%.3f of the map in classes not planted", a.stray);

  run(400, 4, &lo);
  run(400, 16, &hi);
  CHECK(lo.ok && hi.ok);
  report("400 m, 4 pts/m2, IoU", &lo);
  report("400 m, 16 pts/m2, IoU", &hi);
  for (size_t k = 0; k < NPLANTED; k++) {
    int c = PLANTED[k] - 400;
    CHECK_MSG(lo.iou[c] >= 0.8, "%d at 4 pts/m2: IoU %.3f", PLANTED[k], lo.iou[c]);
    CHECK_MSG(hi.iou[c] >= 0.8, "%d at 16 pts/m2: IoU %.3f", PLANTED[k], hi.iou[c]);
  }
  double g_lo = lo.area_ha[6] + lo.area_ha[8] + lo.area_ha[10];
  double g_hi = hi.area_ha[6] + hi.area_ha[8] + hi.area_ha[10];
  printf("green area: %.3f ha at 4 pts/m2, %.3f ha at 16 pts/m2\n", g_lo, g_hi);
  CHECK_MSG(g_hi <= 1.1 * g_lo && g_lo <= 1.1 * g_hi, "green %.3f ha vs %.3f ha", g_lo, g_hi);
  test_ground_only();
  return check_summary();
}
