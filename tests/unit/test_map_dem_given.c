/* tests/unit/test_map_dem_given.c: the map run on a DEM its caller already made
 * (ih_mapmaker_options.dem_given, include/isohyp/mapmaker.h; the web app's layer preview,
 * src/server/preview_layers.c) and the cells it blanks (out_blank), on the synthetic
 * terrain of `isohyp demo` (its planted lake, buildings, cliffs, vegetation).
 *   1. A first run builds its DEM from the points and writes it (out_dem, GeoTIFF); a
 *      second run is given that GeoTIFF, read back by GDAL, as its DEM: every object of
 *      its GeoJSON (code and geometry as WKT, through OGR) is one of the first run's and
 *      the other way round, but the magnetic north lines (601), which are placed from the
 *      centre of the DEM builder's whole tiles, which a given DEM does not have.
 *   2. out_blank, on the DEM's grid: NaN only at cells whose centre lies within
 *      2 x simplify + 2 cells of a 301 area of the GeoJSON (GEOS through OGR; the water
 *      mask, water.h, is the water's cells grown by simplify and a cell, and the traced
 *      outline is simplified within `simplify` of them), and at every cell whose centre
 *      lies inside one; 0 elsewhere.
 *   3. A given DEM without its summary is refused (IH_ERR_ARG) before any work. */
#define _DEFAULT_SOURCE
#include <cpl_conv.h>
#include <gdal.h>
#include <math.h>
#include <ogr_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "demo_fixture.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"

typedef struct objs {
  char **s;
  size_t n;
} objs;

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* "code|WKT" of every feature of the GeoJSON but the 601 lines, sorted; the 301 areas'
 * union into *water (caller destroys). */
static objs read_objects(const char *path, OGRGeometryH *water) {
  objs o = {0};
  GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
  CHECK_MSG(ds != NULL, "%s", path);
  if (!ds) return o;
  OGRLayerH layer = GDALDatasetGetLayer(ds, 0);
  int fc = OGR_FD_GetFieldIndex(OGR_L_GetLayerDefn(layer), "code");
  if (water) *water = OGR_G_CreateGeometry(wkbMultiPolygon);
  OGRFeatureH f;
  OGR_L_ResetReading(layer);
  while ((f = OGR_L_GetNextFeature(layer))) {
    const char *code = OGR_F_GetFieldAsString(f, fc);
    OGRGeometryH g = OGR_F_GetGeometryRef(f);
    if (strcmp(code, "601") && g) {
      char *wkt = NULL;
      OGR_G_ExportToWkt(g, &wkt);
      size_t len = strlen(code) + strlen(wkt) + 2;
      char *s = malloc(len);
      snprintf(s, len, "%s|%s", code, wkt);
      CPLFree(wkt);
      o.s = realloc(o.s, (o.n + 1) * sizeof *o.s);
      o.s[o.n++] = s;
      if (water && !strcmp(code, "301")) {
        OGRGeometryH u = OGR_G_Union(*water, g);
        OGR_G_DestroyGeometry(*water);
        *water = u;
      }
    }
    OGR_F_Destroy(f);
  }
  GDALClose(ds);
  qsort(o.s, o.n, sizeof *o.s, cmp_str);
  return o;
}

static void objs_free(objs *o) {
  for (size_t k = 0; k < o->n; k++) free(o->s[k]);
  free(o->s);
}

int main(void) {
  demo_fixture fx;
  if (demo_fixture_open(&fx, "demgiven", 250)) return check_summary();
  const char *dir = fx.dir;
  ih_error err = {0};
  char las[600], omap1[600], omap2[600], gj1[600], gj2[600], tif[600];
  snprintf(omap1, sizeof omap1, "%s/built.omap", dir);
  snprintf(omap2, sizeof omap2, "%s/given.omap", dir);
  snprintf(gj1, sizeof gj1, "%s/built.geojson", dir);
  snprintf(gj2, sizeof gj2, "%s/given.geojson", dir);
  snprintf(tif, sizeof tif, "%s/built.tif", dir);
  demo_fixture_las(&fx, "demo.las", NULL, las, sizeof las);
  GDALAllRegister();
  const char *in[] = {las};

  /* 1. built, then given */
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  mo.templates = 0;
  mo.out_omap = omap1;
  mo.out_geojson = gj1;
  mo.out_dem = tif;
  ih_raster blank = {0};
  mo.out_blank = &blank;
  ih_mapmaker_summary s1;
  CHECK_MSG(ih_mapmaker_run(in, 1, &mo, &s1, &err) == IH_OK, "%s", err.message);
  CHECK_MSG(s1.water_areas >= 1 && s1.cliffs >= 1 && s1.veg_polygons >= 3, "water %zu, cliffs %zu, vegetation %zu",
            s1.water_areas, s1.cliffs, s1.veg_polygons);
  ih_raster dem = {0};
  CHECK_MSG(ih_raster_read(tif, 1, &dem, &err) == IH_OK, "%s", err.message);
  ih_dem_summary g;
  memset(&g, 0, sizeof g);
  g.unit_to_metre = s1.dem.unit_to_metre;
  snprintf(g.unit_name, sizeof g.unit_name, "%s", s1.dem.unit_name);
  g.crs_wkt = s1.dem.crs_wkt;
  ih_mapmaker_options mg = mo;
  mg.out_omap = omap2;
  mg.out_geojson = gj2;
  mg.out_dem = NULL;
  mg.out_blank = NULL;
  mg.dem_given = &dem;
  mg.dem_given_summary = &g;
  ih_mapmaker_summary s2;
  CHECK_MSG(ih_mapmaker_run(in, 1, &mg, &s2, &err) == IH_OK, "%s", err.message);
  CHECK_MSG(s2.dem.points_read == 0, "no points gridded: %llu", (unsigned long long)s2.dem.points_read);
  OGRGeometryH water = NULL;
  objs a = read_objects(gj1, &water), b = read_objects(gj2, NULL);
  size_t same = 0;
  for (size_t i = 0, j = 0; i < a.n && j < b.n;) {
    int c = strcmp(a.s[i], b.s[j]);
    if (!c) same++, i++, j++;
    else if (c < 0) i++;
    else j++;
  }
  printf("objects: %zu built, %zu given, %zu the same\n", a.n, b.n, same);
  CHECK_MSG(a.n > 20 && same == a.n && same == b.n, "%zu / %zu / %zu", a.n, b.n, same);

  /* 2. the blanked cells against the 301 areas */
  CHECK(blank.z != NULL && blank.nx == dem.nx && blank.ny == dem.ny && fabs(blank.x0 - dem.x0) < 1e-9 &&
        fabs(blank.y0 - dem.y0) < 1e-9);
  size_t nan_cells = 0, nan_far = 0, inside = 0, inside_nan = 0, bad_value = 0;
  const double reach = 2 * mo.wat.simplify / s1.dem.unit_to_metre + 2 * dem.dx;
  OGRGeometryH near = water ? OGR_G_Buffer(water, reach, 8) : NULL;
  OGRGeometryH pt = OGR_G_CreateGeometry(wkbPoint);
  for (size_t r = 0; blank.z && near && r < blank.ny; r++)
    for (size_t c = 0; c < blank.nx; c++) {
      float v = blank.z[r * blank.nx + c];
      OGR_G_SetPoint_2D(pt, 0, blank.x0 + (c + 0.5) * blank.dx, blank.y0 - (r + 0.5) * blank.dy);
      if (isnan(v)) {
        nan_cells++;
        nan_far += !OGR_G_Contains(near, pt);
      } else if (v != 0) {
        bad_value++;
      }
      if (OGR_G_Contains(water, pt)) inside++, inside_nan += isnan(v) != 0;
    }
  printf("blanked cells: %zu, %zu beyond %g of the water; cells in the water: %zu, blanked %zu\n",
         nan_cells, nan_far, reach, inside, inside_nan);
  CHECK(nan_cells > 0 && nan_far == 0 && bad_value == 0);
  CHECK(inside > 100 && inside_nan == inside);
  OGR_G_DestroyGeometry(pt);
  if (near) OGR_G_DestroyGeometry(near);
  if (water) OGR_G_DestroyGeometry(water);

  /* 3. without its summary */
  mg.dem_given_summary = NULL;
  ih_mapmaker_summary s3;
  CHECK(ih_mapmaker_run(in, 1, &mg, &s3, &err) == IH_ERR_ARG);
  printf("without a summary: %s\n", err.message);
  ih_mapmaker_summary_free(&s3);

  objs_free(&a);
  objs_free(&b);
  ih_raster_free(&dem);
  ih_raster_free(&blank);
  ih_mapmaker_summary_free(&s1);
  ih_mapmaker_summary_free(&s2);
  CHECK(demo_fixture_close(&fx) == 0);
  return check_summary();
}
