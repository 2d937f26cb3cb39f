/* tests/unit/test_georef.c: georeferencing (src/geo/georef.c) against
 *   - closed forms: ground -> paper -> ground round trip; the direction of the rotation
 *     (a point due magnetic north of the reference point lands straight above it on the
 *     paper, grid north lands left of it when the grivation is positive); the paper scale
 *     (150 m = 10 mm at 1:15000; 492.13 US ft likewise through a combined factor of
 *     3.28083); Mapper's half-up rounding; point-symbol rotations against the direction
 *     the transform itself gives to a short segment;
 *   - Mapper's own computation, replicated by ../shared/tools/mapper/georef_calc.py (GDAL/OSR
 *     on the same PROJ): projected reference point, convergence, grid scale factor,
 *     grivation and combined scale factor for five CRSs (SWEREF99 TM, ETRS89 / UTM 32N,
 *     Pennsylvania North in US feet, UTM 33N far from its central meridian, and UTM 55S in
 *     the southern hemisphere); skipped (not failed) without Debian's python3-gdal unless
 *     CI=true;
 *   - the WMM: the declination equals ih_wmm_eval at the reference point, rounded;
 *   - refusals: unknown EPSG code, a point outside the CRS, a zero scale. */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "check.h"
#include "isohyp/georef.h"


/* A hand-made georeferencing: no PROJ, only the transform. */
static ih_georef synthetic(double grivation, double combined, unsigned scale) {
  ih_georef g = {0};
  g.scale = scale;
  g.ref_x = 500000;
  g.ref_y = 6000000;
  g.grivation = grivation;
  g.combined_scale_factor = combined;
  g.auxiliary_scale_factor = 1;
  return g;
}

static void test_transform(void) {
  /* round trip at several grivations and factors */
  const double griv[] = {0, 3.52, -12.25, 179.99};
  for (int k = 0; k < 4; k++) {
    ih_georef g = synthetic(griv[k], 0.999731, 15000);
    for (int i = -3; i <= 3; i++) {
      double x = g.ref_x + 123.4 * i, y = g.ref_y - 77.7 * i * i, px, py, bx, by;
      ih_georef_to_paper(&g, x, y, &px, &py);
      ih_georef_to_ground(&g, px, py, &bx, &by);
      CHECK_NEAR(bx, x, 1e-8);
      CHECK_NEAR(by, y, 1e-8);
    }
  }
  /* scale: 150 m east at 1:15000 with factor 1 is 10 mm = 10000 um to the right */
  ih_georef g = synthetic(0, 1, 15000);
  double px, py;
  ih_georef_to_paper(&g, g.ref_x + 150, g.ref_y, &px, &py);
  CHECK_NEAR(px, 10000, 1e-6);
  CHECK_NEAR(py, 0, 1e-6);
  /* north is up: y negative on paper */
  ih_georef_to_paper(&g, g.ref_x, g.ref_y + 150, &px, &py);
  CHECK_NEAR(px, 0, 1e-6);
  CHECK_NEAR(py, -10000, 1e-6);
  /* 1:10000: 100 m = 10 mm */
  g = synthetic(0, 1, 10000);
  ih_georef_to_paper(&g, g.ref_x + 100, g.ref_y, &px, &py);
  CHECK_NEAR(px, 10000, 1e-6);
  /* US survey feet: the combined factor carries the unit (1 m = 3.280833 ftUS) */
  g = synthetic(0, 3.280833, 15000);
  ih_georef_to_paper(&g, g.ref_x + 150 * 3.280833, g.ref_y, &px, &py);
  CHECK_NEAR(px, 10000, 1e-6);
  /* the combined factor divides: projected distances are longer than paper * scale by it */
  g = synthetic(0, 1.0004, 15000);
  ih_georef_to_paper(&g, g.ref_x + 150 * 1.0004, g.ref_y, &px, &py);
  CHECK_NEAR(px, 10000, 1e-6);

  /* rotation direction: grivation +10 degrees = magnetic north 10 degrees east (clockwise)
   * of grid north */
  const double gv = 10;
  g = synthetic(gv, 1, 15000);
  double s = sin(gv * IH_PI / 180), c = cos(gv * IH_PI / 180);
  ih_georef_to_paper(&g, g.ref_x + 150 * s, g.ref_y + 150 * c, &px, &py);
  CHECK_NEAR(px, 0, 1e-6); /* straight up on the paper */
  CHECK_NEAR(py, -10000, 1e-6);
  ih_georef_to_paper(&g, g.ref_x, g.ref_y + 150, &px, &py); /* grid north */
  CHECK_NEAR(px, -10000 * s, 1e-6);                          /* left of magnetic north */
  CHECK_NEAR(py, -10000 * c, 1e-6);
  ih_georef_to_paper(&g, g.ref_x + 150 * c, g.ref_y - 150 * s, &px, &py); /* magnetic east */
  CHECK_NEAR(px, 10000, 1e-6);
  CHECK_NEAR(py, 0, 1e-6);

  /* point rotations: the paper direction of the symbol's axis (up at rotation 0, turned
   * counter-clockwise by the rotation) must be the direction the transform gives to a
   * short ground segment in direction angle */
  const double gvs[] = {0, 4.2, -7.5};
  for (int k = 0; k < 3; k++) {
    g = synthetic(gvs[k], 1.00002, 15000);
    for (int i = 0; i < 12; i++) {
      double a = -IH_PI + i * (2 * IH_PI / 12) + 0.1;
      double x0, y0, x1, y1;
      ih_georef_to_paper(&g, g.ref_x, g.ref_y, &x0, &y0);
      ih_georef_to_paper(&g, g.ref_x + cos(a), g.ref_y + sin(a), &x1, &y1);
      double paper_angle = atan2(-(y1 - y0), x1 - x0); /* counter-clockwise, y up */
      double r = ih_georef_paper_rotation(&g, a);
      CHECK(r > -IH_PI - 1e-12 && r <= IH_PI + 1e-12);
      double d = remainder(paper_angle - (r + IH_PI / 2), 2 * IH_PI);
      CHECK_NEAR(d, 0, 1e-9);
    }
  }
  /* grid-north axis with zero grivation: no rotation */
  g = synthetic(0, 1, 15000);
  CHECK_NEAR(ih_georef_paper_rotation(&g, IH_PI / 2), 0, 1e-15);

  /* Mapper's rounding of MapCoord: half up, also for negative values */
  CHECK(ih_georef_round_um(2.5) == 3);
  CHECK(ih_georef_round_um(-2.5) == -2);
  CHECK(ih_georef_round_um(-2.51) == -3);
  CHECK(ih_georef_round_um(66.666) == 67);
}

/* ---- against georef_calc.py ---- */

typedef struct oracle {
  double ref_x, ref_y, conv, grid, griv, decl, comb, aux;
} oracle;

/* Run the oracle; 0 when it is not available. */
static int run_oracle(const char *shared, int epsg, double lat, double lon, double decl, double aux,
                      oracle *o) {
  char cmd[1024];
  snprintf(cmd, sizeof cmd, "/usr/bin/python3 %s/tools/mapper/georef_calc.py %d %.8f %.8f %.12f %.12f 2>&1",
           shared, epsg, lat, lon, decl, aux);
  FILE *p = popen(cmd, "r");
  if (!p) return 0;
  char line[512];
  int got = 0;
  while (fgets(line, sizeof line, p)) {
    got += sscanf(line, "projected_ref_point x=%lf y=%lf", &o->ref_x, &o->ref_y) == 2;
    got += sscanf(line, "convergence=%lf grid_scale_factor(internal)=%lf", &o->conv, &o->grid) == 2;
    got += sscanf(line, "grivation=%lf declination(consistent)=%lf combined(attr grid_scale_factor)=%lf auxiliary=%lf",
                  &o->griv, &o->decl, &o->comb, &o->aux) == 4;
    if (strstr(line, "No module named")) fprintf(stderr, "oracle: %s", line);
  }
  int rc = pclose(p);
  return got == 3 && rc == 0;
}

static void test_against_mapper(const char *shared, const ih_wmm_model *wmm) {
  struct {
    int epsg;
    double x, y, h;
    const char *what;
  } cases[] = {
      {3006, 674000, 6580000, 35, "SWEREF99 TM, Stockholm"},
      {25832, 696713.26, 5347482.34, 500, "ETRS89 / UTM 32N, Munich"},
      {2271, 2420000, 265000, 600, "NAD83 / Pennsylvania North (ftUS)"},
      {32633, 300000, 6700000, 1200, "UTM 33N, 4.5 degrees west of its meridian"},
      {32755, 330000, 5930000, 800, "UTM 55S, Victoria"},
  };
  int have_oracle = -1;
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    ih_georef_params p = {.scale = 15000, .epsg = cases[i].epsg, .center_x = cases[i].x,
                          .center_y = cases[i].y, .height_m = cases[i].h, .decimal_year = 2026.5,
                          .wmm = wmm};
    ih_georef g;
    ih_error err = {0};
    ih_status st = ih_georef_compute(&p, &g, &err);
    CHECK_MSG(st == IH_OK, "%s: %s", cases[i].what, err.message);
    if (st) continue;
    /* declination = WMM at the reference point, rounded to 0.01 */
    ih_wmm_field f;
    CHECK(ih_wmm_eval(wmm, g.ref_lat, g.ref_lon, cases[i].h / 1000, 2026.5, &f, NULL) == IH_OK);
    CHECK_NEAR(g.declination_raw, f.declination, 1e-12);
    CHECK_NEAR(g.declination, floor(f.declination * 100 + 0.5) / 100, 1e-12);
    /* rounding as stored */
    CHECK_NEAR(g.ref_lat * 1e8, floor(g.ref_lat * 1e8 + 0.5), 1e-4);
    CHECK_NEAR(g.grivation * 100, floor(g.grivation * 100 + 0.5), 1e-9);
    /* elevation factor against the spherical closed form (R = 6371 km; the Gaussian
     * radius differs by < 0.5 %, i.e. < 1e-6 in the factor up to 1200 m) */
    CHECK_NEAR(g.auxiliary_scale_factor, 6371000.0 / (6371000.0 + cases[i].h), 1.5e-6);

    oracle o;
    if (!run_oracle(shared, cases[i].epsg, g.ref_lat, g.ref_lon, g.declination_raw,
                    g.auxiliary_scale_factor, &o)) {
      have_oracle = 0;
      continue;
    }
    have_oracle = 1;
    printf("EPSG:%d %s: convergence %.9f (oracle %.9f), grid %.9f (%.9f), grivation %.2f (%.2f)\n",
           cases[i].epsg, cases[i].what, g.convergence, o.conv, g.grid_scale_factor, o.grid,
           g.grivation, o.griv);
    /* the oracle goes back from the rounded lat/lon: the reference point within 1 mm */
    CHECK_NEAR(o.ref_x, cases[i].x, 2e-3);
    CHECK_NEAR(o.ref_y, cases[i].y, 2e-3);
    CHECK_NEAR(g.convergence, o.conv, 1e-7);
    CHECK_NEAR(g.grid_scale_factor, o.grid, 1e-9);
    CHECK_NEAR(g.grivation, o.griv, 1e-9);
    CHECK_NEAR(g.auxiliary_scale_factor, o.aux, 1e-12);
    /* the oracle multiplied the rounded elevation factor (ours the unrounded one): they
     * agree to half a unit of its rounding times the grid factor, plus the final rounding */
    CHECK_NEAR(g.combined_scale_factor, o.comb, 0.5e-6 * g.grid_scale_factor + 1e-6);
  }
  if (have_oracle == 0) {
    const char *ci = getenv("CI");
    if (ci && !strcmp(ci, "true")) {
      fprintf(stderr, "FATAL: georef_calc.py (python3-gdal) is not available and CI=true\n");
      check_failed_++;
    } else {
      fprintf(stderr, "NOTE: georef_calc.py (needs Debian python3-gdal) not available: Mapper comparison skipped\n");
    }
  }

  /* the feet CRS: the grid factor carries the unit 1200/3937 m per US foot */
  ih_georef_params p = {.scale = 15000, .epsg = 2271, .center_x = 2420000, .center_y = 265000,
                        .height_m = 0, .decimal_year = 2026.5, .wmm = wmm};
  ih_georef g;
  CHECK(ih_georef_compute(&p, &g, NULL) == IH_OK);
  CHECK_NEAR(g.grid_scale_factor, 3937.0 / 1200.0, 3937.0 / 1200.0 * 1e-3);
  CHECK_NEAR(g.auxiliary_scale_factor, 1.0, 0);
}

static void test_refusals(const ih_wmm_model *wmm) {
  ih_error err = {0};
  ih_georef g;
  ih_georef_params p = {.scale = 15000, .epsg = 999999, .center_x = 1, .center_y = 1,
                        .decimal_year = 2026, .wmm = wmm};
  CHECK(ih_georef_compute(&p, &g, &err) == IH_ERR_CRS);
  CHECK(strstr(err.message, "999999") != NULL);
  p.epsg = 3006;
  p.scale = 0;
  CHECK(ih_georef_compute(&p, &g, &err) == IH_ERR_ARG);
  p.scale = 15000;
  p.center_x = 1e12; /* far outside */
  p.center_y = 6580000;
  CHECK(ih_georef_compute(&p, &g, &err) == IH_ERR_CRS);
  p.center_x = 674000;
  p.decimal_year = 2040; /* outside the model */
  CHECK(ih_georef_compute(&p, &g, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "declination") != NULL);
  /* without a model: the caller's declination */
  p.wmm = NULL;
  p.declination_deg = 5.555;
  CHECK(ih_georef_compute(&p, &g, &err) == IH_OK);
  CHECK_NEAR(g.grivation, floor((5.555 - g.convergence) * 100 + 0.5) / 100, 1e-12);
  /* the declination written is the one Mapper finds consistent with the grivation
   * (georef_calc.py's "declination(consistent)"), within 0.01 of the given one */
  CHECK_NEAR(g.declination, floor((g.grivation + g.convergence) * 100 + 0.5) / 100, 1e-12);
  CHECK(fabs(g.declination - 5.555) <= 0.0101);
}

int main(void) {
  test_transform();
  const char *shared = check_shared();
  char path[1024];
  snprintf(path, sizeof path, "%s/data/wmm/WMM2025.COF", shared);
  ih_wmm_model *wmm = NULL;
  ih_error err = {0};
  CHECK_MSG(ih_wmm_load(path, &wmm, &err) == IH_OK, "%s", err.message);
  if (wmm) {
    test_against_mapper(shared, wmm);
    test_refusals(wmm);
  }
  ih_wmm_free(wmm);
  return check_summary();
}
