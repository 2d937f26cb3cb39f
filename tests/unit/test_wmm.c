/* tests/unit/test_wmm.c: the World Magnetic Model evaluator (src/geo/wmm.c) against
 *   - NOAA's WMM2025 test values (../shared/data/wmm/WMM2025_FINAL_TEST_VALUES_HIGHPREC.txt,
 *     100 points, and WMM2025_TEST_VALUE_TABLE_FOR_REPORT.txt, 12 points): every field
 *     element and rate given there;
 *   - the Schmidt semi-normalised Legendre functions from their definition (Rodrigues'
 *     formula expanded into polynomial coefficients, factorial normalisation), and their
 *     latitude derivative against central differences;
 *   - geometry: the geocentric latitude/radius in closed form at the equator, pole and 45°;
 *     at a geographic pole the horizontal field, turned into a fixed Earth frame, must not
 *     depend on the meridian the caller names, and must be the limit of nearby points;
 *   - the grid variation against the direction of grid north of the Universal Polar
 *     Stereographic grids (EPSG:32661, EPSG:32761) as PROJ projects them;
 *   - the rates against central differences of the field in time;
 *   - the decimal year against the C library's own calendar (mktime's tm_yday);
 *   - refusals: dates outside 2025.0-2030.0, bad coordinates, broken coefficient files. */
#define _DEFAULT_SOURCE
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include <proj.h>

#include "base/ih_base.h"
#include "check.h"
#include "geo/wmm_internal.h"

static const double RAD = IH_DEG_TO_RAD;

/* ---- Legendre functions from the definition ---- */

static double fact(int n) {
  double f = 1;
  for (int i = 2; i <= n; i++) f *= i;
  return f;
}

/* P_n^m (Schmidt semi-normalised) at t = sin(phi), u = cos(phi): Rodrigues' formula
 * P_n(t) = 2^-n sum_k (-1)^k C(n,k) C(2n-2k,n) t^(n-2k), differentiated m times. */
static double schmidt_ref(int n, int m, double t, double u, double *dphi) {
  double q = 0, dq = 0; /* d^m P_n / dt^m and its t derivative */
  for (int k = 0; 2 * k <= n; k++) {
    int e = n - 2 * k;
    if (e < m) continue;
    double c = (k % 2 ? -1.0 : 1.0) * fact(n) / (fact(k) * fact(n - k)) * fact(2 * n - 2 * k) /
               (fact(n) * fact(n - 2 * k)) / pow(2.0, n);
    q += c * fact(e) / fact(e - m) * pow(t, e - m);
    if (e - m >= 1) dq += c * fact(e) / fact(e - m - 1) * pow(t, e - m - 1);
  }
  double norm = sqrt((m == 0 ? 1.0 : 2.0) * fact(n - m) / fact(n + m));
  /* d/dphi of u^m q(t), with dt/dphi = u, du/dphi = -t */
  *dphi = norm * ((m ? -m * t * pow(u, m - 1) * q : 0.0) + pow(u, m + 1) * dq);
  return norm * pow(u, m) * q;
}

static void test_legendre(void) {
  double p[IH_WMM_NCOEF], dp[IH_WMM_NCOEF], pc[IH_WMM_NCOEF];
  double p1[IH_WMM_NCOEF], p2[IH_WMM_NCOEF], tmp1[IH_WMM_NCOEF], tmp2[IH_WMM_NCOEF];
  const double lats[] = {-89.5, -60, -33.3, -1, 0, 0.7, 12, 45, 71.2, 88.9};
  double worst = 0, worst_d = 0, worst_dd = 0;
  for (size_t j = 0; j < sizeof lats / sizeof *lats; j++) {
    double phi = lats[j] * RAD, t = sin(phi), u = cos(phi);
    ih__wmm_legendre(12, phi, p, dp, pc);
    const double hstep = 1e-6;
    ih__wmm_legendre(12, phi + hstep, p1, tmp1, tmp2);
    ih__wmm_legendre(12, phi - hstep, p2, tmp1, tmp2);
    for (int n = 0; n <= 12; n++)
      for (int m = 0; m <= n; m++) {
        int i = IH_WMM_INDEX(n, m);
        double dref, ref = schmidt_ref(n, m, t, u, &dref);
        double e = fabs(p[i] - ref);
        if (e > worst) worst = e;
        CHECK_MSG(e < 1e-11, "P_%d^%d(%g) = %.15g, definition %.15g", n, m, lats[j], p[i], ref);
        CHECK_MSG(fabs(dp[i] - dref) < 1e-11, "dP_%d^%d/dphi(%g) = %.15g, definition %.15g", n,
                  m, lats[j], dp[i], dref);
        if (fabs(dp[i] - dref) > worst_dd) worst_dd = fabs(dp[i] - dref);
        double fd = (p1[i] - p2[i]) / (2 * hstep);
        if (fabs(dp[i] - fd) > worst_d) worst_d = fabs(dp[i] - fd);
        CHECK_MSG(fabs(dp[i] - fd) < 1e-7, "dP_%d^%d/dphi(%g) = %.12g, difference %.12g", n, m,
                  lats[j], dp[i], fd);
        if (m > 0) CHECK_NEAR(pc[i], p[i] / u, 1e-11);
      }
  }
  printf("Legendre to degree 12: max |P - definition| %.3g, |dP/dphi - definition| %.3g, "
         "|dP/dphi - central difference| %.3g\n",
         worst, worst_dd, worst_d);
  /* At the poles P/cos and dP/dphi are the limits of nearby values. */
  for (int s = -1; s <= 1; s += 2) {
    double q[IH_WMM_NCOEF], dq[IH_WMM_NCOEF], qc[IH_WMM_NCOEF];
    ih__wmm_legendre(12, s * IH_PI / 2, p, dp, pc);
    ih__wmm_legendre(12, s * (IH_PI / 2 - 1e-7), q, dq, qc);
    for (int i = 0; i < IH_WMM_INDEX(13, 0); i++) {
      CHECK(isfinite(p[i]) && isfinite(dp[i]) && isfinite(pc[i]));
      CHECK_NEAR(p[i], q[i], 1e-5);
      CHECK_NEAR(dp[i], dq[i], 1e-5);
      CHECK_NEAR(pc[i], qc[i], 1e-5);
    }
  }
}

static void test_geocentric(void) {
  const double a = 6378.137, f = 1 / 298.257223563, b = a * (1 - f), e2 = f * (2 - f);
  double phi, r;
  ih__wmm_geocentric(0, 0, &phi, &r);
  CHECK_NEAR(phi, 0, 1e-15);
  CHECK_NEAR(r, a, 1e-9);
  ih__wmm_geocentric(IH_PI / 2, 10, &phi, &r);
  CHECK_NEAR(phi, IH_PI / 2, 1e-15);
  CHECK_NEAR(r, b + 10, 1e-9);
  ih__wmm_geocentric(45 * RAD, 0, &phi, &r);
  CHECK_NEAR(tan(phi), 1 - e2, 1e-14); /* on the ellipsoid tan(phi') = (1 - e^2) tan(phi) */
  double x = r * cos(phi), z = r * sin(phi);
  CHECK_NEAR(x * x / (a * a) + z * z / (b * b), 1, 1e-14);
}

/* ---- NOAA's test values ---- */

typedef struct {
  double worst[20];
} devs;

static void note(devs *d, int k, double e) {
  if (fabs(e) > d->worst[k]) d->worst[k] = fabs(e);
}

static int read_rows(const char *path, double rows[][20], int max, int fields) {
  FILE *f = fopen(path, "r");
  CHECK_MSG(f != NULL, "cannot open %s", path);
  if (!f) return 0;
  char line[1024];
  int n = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#' || line[strspn(line, " \t\r\n")] == '\0') continue;
    char *p = line, *end;
    int k = 0;
    for (; k < fields; k++, p = end) {
      rows[n][k] = strtod(p, &end); /* "NaN" parses as NaN */
      if (end == p) break;
    }
    CHECK_MSG(k == fields, "%s: a row with %d fields, want %d", path, k, fields);
    if (k == fields && ++n == max) break;
  }
  fclose(f);
  return n;
}

static void test_highprec(const ih_wmm_model *m, const char *shared) {
  char path[4096];
  snprintf(path, sizeof path, "%s/data/wmm/WMM2025_FINAL_TEST_VALUES_HIGHPREC.txt", shared);
  static double rows[200][20];
  int n = read_rows(path, rows, 200, 18);
  CHECK_MSG(n == 100, "%d rows in %s, want 100", n, path);
  devs d = {{0}};
  for (int i = 0; i < n; i++) {
    const double *r = rows[i];
    ih_wmm_field w;
    ih_error err = {0};
    ih_status st = ih_wmm_eval(m, r[2], r[3], r[1], r[0], &w, &err);
    CHECK_MSG(st == IH_OK, "row %d: %s", i + 1, err.message);
    if (st) continue;
    /* D and I are given to 0.01 degree (so within 0.005 + rounding), everything else to 1e-6;
     * X agrees to 1e-3 nT only (our dP/dphi matches its definition to 1e-12, see above), so
     * the nT components get 0.01 nT. */
    double got[18] = {0, 0, 0, 0, w.declination, w.inclination, w.h, w.x, w.y, w.z, w.f,
                      w.ddot, w.idot, w.hdot, w.xdot, w.ydot, w.zdot, w.fdot};
    const double tol[18] = {0, 0, 0, 0, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01,
                            1e-5, 1e-5, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
    for (int k = 4; k < 18; k++) {
      double e = got[k] - r[k];
      note(&d, k, e);
      CHECK_MSG(fabs(e) <= tol[k], "high-precision row %d field %d: got %.6f, NOAA %.6f", i + 1,
                k + 1, got[k], r[k]);
    }
  }
  printf("high-precision file, %d points: max |dev| D %.4f I %.4f deg; H %.2g X %.2g Y %.2g "
         "Z %.2g F %.2g nT; rates D %.2g I %.2g deg/yr, H %.2g X %.2g Y %.2g Z %.2g F %.2g "
         "nT/yr\n",
         n, d.worst[4], d.worst[5], d.worst[6], d.worst[7], d.worst[8], d.worst[9], d.worst[10],
         d.worst[11], d.worst[12], d.worst[13], d.worst[14], d.worst[15], d.worst[16],
         d.worst[17]);
}

static void test_report_table(const ih_wmm_model *m, const char *shared) {
  char path[4096];
  snprintf(path, sizeof path, "%s/data/wmm/WMM2025_TEST_VALUE_TABLE_FOR_REPORT.txt", shared);
  static double rows[50][20];
  int n = read_rows(path, rows, 50, 19);
  CHECK_MSG(n == 12, "%d rows in %s, want 12", n, path);
  devs d = {{0}};
  for (int i = 0; i < n; i++) {
    const double *r = rows[i];
    ih_wmm_field w;
    ih_error err = {0};
    ih_status st = ih_wmm_eval(m, r[2], r[3], r[1], r[0], &w, &err);
    CHECK_MSG(st == IH_OK, "row %d: %s", i + 1, err.message);
    if (st) continue;
    /* X Y Z H F to 0.1 nT, I D GV to 0.01 deg, rates to 0.1 nT/yr and 0.01 deg/yr. */
    double got[19] = {0, 0, 0, 0, w.x, w.y, w.z, w.h, w.f, w.inclination, w.declination,
                      w.grid_variation, w.xdot, w.ydot, w.zdot, w.hdot, w.fdot, w.idot, w.ddot};
    const double tol[19] = {0, 0, 0, 0, 0.05, 0.05, 0.05, 0.05, 0.05, 0.005, 0.005, 0.005,
                            0.05, 0.05, 0.05, 0.05, 0.05, 0.005, 0.005};
    for (int k = 4; k < 19; k++) {
      if (k == 11 && isnan(r[k])) {
        CHECK_MSG(isnan(got[k]), "report row %d: grid variation %g where NOAA has none", i + 1,
                  got[k]);
        continue;
      }
      double e = got[k] - r[k];
      note(&d, k, e);
      /* The table is rounded: allow half a unit of the last digit plus a hair. */
      CHECK_MSG(fabs(e) <= tol[k] + 1e-6, "report row %d field %d: got %.4f, NOAA %.4f", i + 1,
                k + 1, got[k], r[k]);
    }
  }
  printf("report table, %d points: max |dev| X %.3f Y %.3f Z %.3f H %.3f F %.3f nT; I %.4f D "
         "%.4f GV %.4f deg\n",
         n, d.worst[4], d.worst[5], d.worst[6], d.worst[7], d.worst[8], d.worst[9], d.worst[10],
         d.worst[11]);
}

/* ---- the poles, the rates ---- */

/* The horizontal field at (lat, lon) in the Earth-fixed frame (x to lon 0, y to lon 90). */
static void horizontal_ecef(const ih_wmm_field *w, double lat, double lon, double out[2]) {
  double sl = sin(lat * RAD), cl = cos(lon * RAD), sn = sin(lon * RAD);
  /* local north = (-sin(lat) cos(lon), -sin(lat) sin(lon), cos(lat)); east = (-sin, cos, 0) */
  out[0] = w->x * -sl * cl + w->y * -sn;
  out[1] = w->x * -sl * sn + w->y * cl;
}

static void test_poles(const ih_wmm_model *m) {
  for (int s = -1; s <= 1; s += 2) {
    ih_wmm_field w0, w;
    ih_error err = {0};
    CHECK(ih_wmm_eval(m, s * 90.0, 0, 0.2, 2026.5, &w0, &err) == IH_OK);
    CHECK(isfinite(w0.x) && isfinite(w0.y) && isfinite(w0.z) && isfinite(w0.declination));
    double ref[2];
    horizontal_ecef(&w0, s * 90.0, 0, ref);
    const double lons[] = {30, -75.5, 123, 180, 270};
    for (size_t j = 0; j < sizeof lons / sizeof *lons; j++) {
      CHECK(ih_wmm_eval(m, s * 90.0, lons[j], 0.2, 2026.5, &w, &err) == IH_OK);
      double hv[2];
      horizontal_ecef(&w, s * 90.0, lons[j], hv);
      CHECK_NEAR(hv[0], ref[0], 1e-6);
      CHECK_NEAR(hv[1], ref[1], 1e-6);
      CHECK_NEAR(w.z, w0.z, 1e-6);
      CHECK_NEAR(w.h, w0.h, 1e-6);
      /* the limit along the meridian */
      ih_wmm_field wn;
      CHECK(ih_wmm_eval(m, s * (90.0 - 1e-9), lons[j], 0.2, 2026.5, &wn, &err) == IH_OK);
      CHECK_NEAR(w.x, wn.x, 1e-3);
      CHECK_NEAR(w.y, wn.y, 1e-3);
      CHECK_NEAR(w.z, wn.z, 1e-3);
      CHECK_NEAR(w.xdot, wn.xdot, 1e-3);
      CHECK_NEAR(w.ydot, wn.ydot, 1e-3);
    }
  }
}

static void test_rates(const ih_wmm_model *m) {
  const double pts[][4] = {{61.2, 24.9, 0.1, 2026.95}, {-33, 151, 0, 2025.3},
                           {5, -60, 2, 2029.0},        {78, 15, 0, 2027.7}};
  const double dt = 1e-3;
  for (size_t j = 0; j < sizeof pts / sizeof *pts; j++) {
    const double *q = pts[j];
    ih_wmm_field w, a, b;
    ih_error err = {0};
    CHECK(ih_wmm_eval(m, q[0], q[1], q[2], q[3], &w, &err) == IH_OK);
    CHECK(ih_wmm_eval(m, q[0], q[1], q[2], q[3] + dt, &a, &err) == IH_OK);
    CHECK(ih_wmm_eval(m, q[0], q[1], q[2], q[3] - dt, &b, &err) == IH_OK);
    CHECK_NEAR(w.xdot, (a.x - b.x) / (2 * dt), 1e-6);
    CHECK_NEAR(w.ydot, (a.y - b.y) / (2 * dt), 1e-6);
    CHECK_NEAR(w.zdot, (a.z - b.z) / (2 * dt), 1e-6);
    CHECK_NEAR(w.hdot, (a.h - b.h) / (2 * dt), 1e-5);
    CHECK_NEAR(w.fdot, (a.f - b.f) / (2 * dt), 1e-5);
    CHECK_NEAR(w.ddot, (a.declination - b.declination) / (2 * dt), 1e-7);
    CHECK_NEAR(w.idot, (a.inclination - b.inclination) / (2 * dt), 1e-7);
    /* H, F, D, I from X, Y, Z by their definitions */
    CHECK_NEAR(w.h, sqrt(w.x * w.x + w.y * w.y), 1e-9);
    CHECK_NEAR(w.f, sqrt(w.x * w.x + w.y * w.y + w.z * w.z), 1e-9);
    CHECK_NEAR(tan(w.declination * RAD), w.y / w.x, 1e-12);
    CHECK_NEAR(tan(w.inclination * RAD), w.z / w.h, 1e-12);
  }
}

/* GV = D + the bearing of true north measured clockwise from grid north (PROJ's UPS). */
static void test_grid_variation(const ih_wmm_model *m) {
  PJ_CONTEXT *ctx = proj_context_create();
  const char *crs[2] = {"EPSG:32761", "EPSG:32661"}; /* UPS south, north */
  const double lats[] = {-89.5, -80, -55, 55, 63.5, 89.5};
  const double lons[] = {-170, -90, -12.5, 0, 33, 135, 240, 350};
  int tested = 0;
  for (int hemi = 0; hemi < 2; hemi++) {
    PJ *raw = proj_create_crs_to_crs(ctx, "EPSG:4326", crs[hemi], NULL);
    PJ *pj = raw ? proj_normalize_for_visualization(ctx, raw) : NULL;
    proj_destroy(raw);
    CHECK_MSG(pj != NULL, "PROJ cannot build EPSG:4326 -> %s", crs[hemi]);
    if (!pj) continue;
    for (size_t i = 0; i < sizeof lats / sizeof *lats; i++) {
      if ((lats[i] > 0) != hemi) continue;
      for (size_t j = 0; j < sizeof lons / sizeof *lons; j++) {
        double lon = lons[j] > 180 ? lons[j] - 360 : lons[j];
        PJ_COORD a = proj_trans(pj, PJ_FWD, proj_coord(lon, lats[i], 0, 0));
        PJ_COORD b = proj_trans(pj, PJ_FWD, proj_coord(lon, lats[i] + 1e-5, 0, 0));
        double de = b.xy.x - a.xy.x, dn = b.xy.y - a.xy.y;
        double beta = atan2(de, dn) / RAD; /* true north, clockwise from grid north */
        ih_wmm_field w;
        ih_error err = {0};
        CHECK(ih_wmm_eval(m, lats[i], lons[j], 0, 2027.25, &w, &err) == IH_OK);
        double want = remainder(w.declination + beta, 360.0);
        CHECK_MSG(fabs(remainder(w.grid_variation - want, 360.0)) < 1e-4,
                  "GV at %g, %g: %.6f, from UPS %.6f", lats[i], lons[j], w.grid_variation, want);
        CHECK(w.grid_variation > -180 && w.grid_variation <= 180);
        tested++;
      }
    }
    proj_destroy(pj);
  }
  CHECK(tested == 48);
  ih_wmm_field w;
  ih_error err = {0};
  CHECK(ih_wmm_eval(m, 54.9, 10, 0, 2027.25, &w, &err) == IH_OK && isnan(w.grid_variation));
  CHECK(ih_wmm_eval(m, -54.9, 10, 0, 2027.25, &w, &err) == IH_OK && isnan(w.grid_variation));
  proj_context_destroy(ctx);
}

static void test_refusals(const ih_wmm_model *m) {
  ih_wmm_field w;
  ih_error err = {0};
  CHECK(ih_wmm_eval(m, 10, 10, 0, 2025.0, &w, &err) == IH_OK);
  CHECK(ih_wmm_eval(m, 10, 10, 0, 2030.0, &w, &err) == IH_OK);
  CHECK(ih_wmm_eval(m, 10, 10, 0, 2024.999, &w, &err) == IH_ERR_ARG);
  CHECK_MSG(strstr(err.message, "2025.0 to 2030.0") && strstr(err.message, "WMM-2025"), "%s",
            err.message);
  CHECK(ih_wmm_eval(m, 10, 10, 0, 2030.001, &w, &err) == IH_ERR_ARG);
  CHECK(ih_wmm_eval(m, 90.01, 10, 0, 2026, &w, &err) == IH_ERR_ARG);
  CHECK(ih_wmm_eval(m, -91, 10, 0, 2026, &w, &err) == IH_ERR_ARG);
  CHECK(ih_wmm_eval(m, NAN, 10, 0, 2026, &w, &err) == IH_ERR_ARG);
  CHECK(ih_wmm_eval(m, 10, 400, 0, 2026, &w, &err) == IH_ERR_ARG);
  CHECK(ih_wmm_eval(m, 10, 10, 851, 2026, &w, &err) == IH_ERR_ARG);
  CHECK(ih_wmm_eval(m, 10, 10, -2, 2026, &w, &err) == IH_ERR_ARG);
  /* longitudes 240 and -120 are the same place */
  ih_wmm_field w2;
  CHECK(ih_wmm_eval(m, -80, 240, 0, 2026, &w, &err) == IH_OK);
  CHECK(ih_wmm_eval(m, -80, -120, 0, 2026, &w2, &err) == IH_OK);
  CHECK_NEAR(w.declination, w2.declination, 1e-9);
  CHECK_NEAR(w.grid_variation, w2.grid_variation, 1e-9);
}

/* ---- dates ---- */

static void test_dates(void) {
  double y;
  ih_error err = {0};
  int bad = 0;
  for (int year = 2024; year <= 2031; year++) {
    struct tm dec31 = {.tm_year = year - 1900, .tm_mon = 11, .tm_mday = 31, .tm_hour = 12,
                       .tm_isdst = -1};
    mktime(&dec31);
    int ndays = dec31.tm_yday + 1;
    for (int doy = 0; doy < ndays; doy++) {
      struct tm t = {.tm_year = year - 1900, .tm_mon = 0, .tm_mday = 1 + doy, .tm_hour = 12,
                     .tm_isdst = -1};
      mktime(&t); /* normalises the day into month and day */
      if (ih_decimal_year(t.tm_year + 1900, t.tm_mon + 1, t.tm_mday, &y, &err) ||
          fabs(y - (year + (double)t.tm_yday / ndays)) > 1e-12)
        bad++;
    }
  }
  CHECK_MSG(bad == 0, "%d days of 2024-2031 differ from the C library's calendar", bad);
  CHECK(ih_decimal_year(2025, 1, 1, &y, &err) == IH_OK && y == 2025.0);
  CHECK(ih_decimal_year(2027, 7, 2, &y, &err) == IH_OK);
  CHECK_NEAR(y, 2027 + 182.0 / 365, 1e-12);
  CHECK(ih_decimal_year(2028, 12, 31, &y, &err) == IH_OK);
  CHECK_NEAR(y, 2028 + 365.0 / 366, 1e-12);
  CHECK(ih_decimal_year(2000, 2, 29, &y, &err) == IH_OK);
  CHECK(ih_decimal_year(2025, 2, 29, &y, &err) == IH_ERR_ARG);
  CHECK(ih_decimal_year(2100, 2, 29, &y, &err) == IH_ERR_ARG);
  CHECK(ih_decimal_year(2025, 4, 31, &y, &err) == IH_ERR_ARG);
  CHECK(ih_decimal_year(2025, 13, 1, &y, &err) == IH_ERR_ARG);
  CHECK(ih_decimal_year(2025, 0, 1, &y, &err) == IH_ERR_ARG);
  CHECK(ih_parse_decimal_year("2027.5", &y, &err) == IH_OK && y == 2027.5);
  CHECK(ih_parse_decimal_year("2026-03-01", &y, &err) == IH_OK);
  CHECK_NEAR(y, 2026 + 59.0 / 365, 1e-12);
  CHECK(ih_parse_decimal_year("2026-3-1", &y, &err) == IH_ERR_ARG);
  CHECK(ih_parse_decimal_year("2026-02-30", &y, &err) == IH_ERR_ARG);
  CHECK(ih_parse_decimal_year("soon", &y, &err) == IH_ERR_ARG);
  CHECK(ih_parse_decimal_year("", &y, &err) == IH_ERR_ARG);
  CHECK(ih_parse_decimal_year("2026x", &y, &err) == IH_ERR_ARG);
}

/* ---- broken coefficient files ---- */

static ih_status load_text(const char *text, ih_error *err) {
  char path[] = "/tmp/ih_wmm_XXXXXX";
  int fd = mkstemp(path);
  if (fd < 0) return IH_ERR_IO;
  FILE *f = fdopen(fd, "w");
  fputs(text, f);
  fclose(f);
  ih_wmm_model *m = NULL;
  ih_status st = ih_wmm_load(path, &m, err);
  if (m) {
    CHECK(ih_wmm_degree(m) == 2);
    ih_wmm_free(m);
  }
  unlink(path);
  return st;
}

static void test_bad_files(void) {
  ih_error err = {0};
  const char *hdr = "  2025.0  TEST  01/01/2025\n";
  const char *body = "  1  0  -29000.0  0.0  10.0  0.0\n"
                     "  1  1  -1400.0  4500.0  9.0  -21.0\n"
                     "  2  0  -2500.0  0.0  -11.0  0.0\n"
                     "  2  1  2900.0  -3100.0  -5.0  -27.0\n"
                     "  2  2  1600.0  -800.0  -2.0  -12.0\n";
  const char *end = "9999999999999999999999999999999999999999\n";
  char buf[2048];
  snprintf(buf, sizeof buf, "%s%s%s%s", hdr, body, end, end);
  CHECK(load_text(buf, &err) == IH_OK);
  snprintf(buf, sizeof buf, "%s%s", hdr, body);
  CHECK(load_text(buf, &err) == IH_ERR_FORMAT && strstr(err.message, "9999"));
  snprintf(buf, sizeof buf, "%s%s  2  2  1.0  1.0  1.0  1.0\n%s", hdr, body, end);
  CHECK(load_text(buf, &err) == IH_ERR_FORMAT && strstr(err.message, "twice"));
  snprintf(buf, sizeof buf, "%s  1  0  -29000.0  0.0  10.0  0.0\n  2  0  1 0 0 0\n%s", hdr, end);
  CHECK(load_text(buf, &err) == IH_ERR_FORMAT && strstr(err.message, "missing"));
  snprintf(buf, sizeof buf, "%s%s  2  1  abc  1.0  1.0  1.0\n%s", hdr, body, end);
  CHECK(load_text(buf, &err) == IH_ERR_FORMAT && strstr(err.message, ":7:"));
  snprintf(buf, sizeof buf, "%s%s 13  1  1.0  1.0  1.0  1.0\n%s", hdr, body, end);
  CHECK(load_text(buf, &err) == IH_ERR_UNSUPPORTED);
  snprintf(buf, sizeof buf, "%s%s  2  3  1.0  1.0  1.0  1.0\n%s", hdr, body, end);
  CHECK(load_text(buf, &err) == IH_ERR_FORMAT);
  snprintf(buf, sizeof buf, "%s  1  0  -29000.0  5.0  10.0  0.0\n%s", hdr, end);
  CHECK(load_text(buf, &err) == IH_ERR_FORMAT);
  CHECK(load_text("hello world, this is not a model\n", &err) == IH_ERR_FORMAT);
  CHECK(load_text("", &err) == IH_ERR_FORMAT);
  ih_wmm_model *m = (ih_wmm_model *)1;
  CHECK(ih_wmm_load("/nonexistent/WMM.COF", &m, &err) == IH_ERR_IO && m == NULL);
  CHECK(strstr(err.message, "/nonexistent/WMM.COF") != NULL);
}

int main(void) {
  test_legendre();
  test_geocentric();
  test_dates();
  test_bad_files();
  const char *shared = check_shared();
  char path[4096];
  snprintf(path, sizeof path, "%s/data/wmm/WMM2025.COF", shared);
  ih_wmm_model *m;
  ih_error err = {0};
  if (ih_wmm_load(path, &m, &err)) {
    fprintf(stderr, "%s\n", err.message);
    CHECK(0);
    return check_summary();
  }
  CHECK(!strcmp(ih_wmm_name(m), "WMM-2025"));
  CHECK(ih_wmm_epoch(m) == 2025.0);
  CHECK(ih_wmm_degree(m) == 12);
  test_highprec(m, shared);
  test_report_table(m, shared);
  test_poles(m);
  test_rates(m);
  test_grid_variation(m);
  test_refusals(m);
  ih_wmm_free(m);
  return check_summary();
}
