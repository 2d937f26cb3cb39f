/* src/geo/wmm.c: the World Magnetic Model evaluator (see include/isohyp/wmm.h).
 *
 * Follows the equations of the WMM2025 technical report (NOAA NCEI / BGS, 2024):
 *   - geodetic (WGS84) latitude and height to geocentric spherical latitude phi' and
 *     radius r;
 *   - Gauss coefficients at time t: g(t) = g(t0) + (t - t0) dg, likewise h;
 *   - the field in geocentric spherical coordinates X', Y', Z' from the Schmidt
 *     semi-normalised associated Legendre functions, reference radius a = 6371.2 km,
 *     and its secular variation with dg, dh in place of g, h;
 *   - rotation by phi' - phi to the geodetic frame, then H, F, D, I and their rates,
 *     and the grid variation GV = D -/+ lon north of 55N / south of 55S.
 *
 * Written here because Debian packages no C implementation of WMM2025; written from the
 * report's equations, not from NOAA's geomagnetism library, from which two choices differ:
 *   - the Legendre functions are computed as P_n^m(sin phi) = cos^m(phi) S_n^m(sin phi)
 *     with S_n^m a polynomial carried by the usual three-term recursion in n together
 *     with its derivative. dP/dphi and P/cos(phi) then come out as polynomials times
 *     cos^(m-1)(phi), finite at the geographic poles with no special case (NOAA switches
 *     to a separate summation for Y' there);
 *   - the coefficient file is parsed strictly: a missing or repeated (n, m), a value
 *     that is not a number or a missing end line is an error naming the line.
 */
#include "base/ih_base.h"
#include "geo/wmm_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WGS84_A_KM 6378.137
#define WGS84_F (1.0 / 298.257223563)
#define WMM_REF_RADIUS_KM 6371.2
#define DEG IH_DEG_TO_RAD

struct ih_wmm_model {
  char name[64];
  char release[32];
  double epoch;
  int nmax;
  double g[IH_WMM_NCOEF], h[IH_WMM_NCOEF], dg[IH_WMM_NCOEF], dh[IH_WMM_NCOEF];
};

/* ---- the coefficient file ---- */

/* Split line into at most max whitespace-separated tokens (modifies line); returns count,
 * or max + 1 when there are more. */
static int split(char *line, char **tok, int max) {
  int n = 0;
  char *save = NULL;
  for (char *t = strtok_r(line, " \t\r\n", &save); t; t = strtok_r(NULL, " \t\r\n", &save)) {
    if (n == max) return max + 1;
    tok[n++] = t;
  }
  return n;
}

static int parse_num(const char *s, double *out) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end || errno || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

static int parse_int(const char *s, int *out) {
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (end == s || *end || errno || v < -1000 || v > 1000) return -1;
  *out = (int)v;
  return 0;
}

static int is_end_line(const char *line) {
  while (*line == ' ' || *line == '\t') line++;
  return !strncmp(line, "9999", 4);
}

static int is_blank(const char *line) {
  return line[strspn(line, " \t\r\n")] == '\0';
}

static ih_status load_stream(FILE *f, const char *path, ih_wmm_model *m, ih_error *err) {
  char line[512];
  unsigned char seen[IH_WMM_NCOEF] = {0};
  int lineno = 0, have_header = 0, ended = 0;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    size_t len = strlen(line);
    if (len == sizeof line - 1 && line[len - 1] != '\n' && !feof(f))
      return ih_fail(err, IH_ERR_FORMAT, "%s:%d: line longer than %zu characters", path, lineno,
                     sizeof line - 2);
    if (is_blank(line)) continue;
    if (ended && !is_end_line(line))
      return ih_fail(err, IH_ERR_FORMAT, "%s:%d: text after the 9999 end line", path, lineno);
    if (is_end_line(line)) { /* NOAA's files end with two of them */
      if (!have_header)
        return ih_fail(err, IH_ERR_FORMAT, "%s:%d: end line before the header", path, lineno);
      ended = 1;
      continue;
    }
    char *tok[8];
    int nt = split(line, tok, 7);
    if (!have_header) {
      /* "2025.0  WMM-2025  11/13/2024" */
      if (nt < 2 || nt > 3 || parse_num(tok[0], &m->epoch) || m->epoch < 1900 || m->epoch > 2500)
        return ih_fail(err, IH_ERR_FORMAT,
                       "%s:%d: not a WMM coefficient file header (want \"EPOCH NAME DATE\")",
                       path, lineno);
      snprintf(m->name, sizeof m->name, "%s", tok[1]);
      snprintf(m->release, sizeof m->release, "%s", nt == 3 ? tok[2] : "");
      have_header = 1;
      continue;
    }
    int n, k;
    double v[4];
    if (nt != 6 || parse_int(tok[0], &n) || parse_int(tok[1], &k) || parse_num(tok[2], &v[0]) ||
        parse_num(tok[3], &v[1]) || parse_num(tok[4], &v[2]) || parse_num(tok[5], &v[3]))
      return ih_fail(err, IH_ERR_FORMAT, "%s:%d: want \"n m g h dg dh\" (six numbers)", path,
                     lineno);
    if (n < 1 || n > IH_WMM_MAX_DEGREE || k < 0 || k > n)
      return ih_fail(err, n > IH_WMM_MAX_DEGREE ? IH_ERR_UNSUPPORTED : IH_ERR_FORMAT,
                     "%s:%d: degree %d order %d is outside 0 <= m <= n <= %d", path, lineno, n, k,
                     IH_WMM_MAX_DEGREE);
    if (k == 0 && (v[1] != 0 || v[3] != 0))
      return ih_fail(err, IH_ERR_FORMAT, "%s:%d: h and dh must be 0 for order 0", path, lineno);
    int i = IH_WMM_INDEX(n, k);
    if (seen[i])
      return ih_fail(err, IH_ERR_FORMAT, "%s:%d: degree %d order %d given twice", path, lineno,
                     n, k);
    seen[i] = 1;
    m->g[i] = v[0];
    m->h[i] = v[1];
    m->dg[i] = v[2];
    m->dh[i] = v[3];
    if (n > m->nmax) m->nmax = n;
  }
  if (ferror(f)) return ih_fail(err, IH_ERR_IO, "%s: read failed: %s", path, strerror(errno));
  if (!have_header) return ih_fail(err, IH_ERR_FORMAT, "%s: empty coefficient file", path);
  if (!ended)
    return ih_fail(err, IH_ERR_FORMAT, "%s: no 9999 end line (truncated file?)", path);
  if (m->nmax < 1) return ih_fail(err, IH_ERR_FORMAT, "%s: no coefficients", path);
  for (int n = 1; n <= m->nmax; n++)
    for (int k = 0; k <= n; k++)
      if (!seen[IH_WMM_INDEX(n, k)])
        return ih_fail(err, IH_ERR_FORMAT, "%s: degree %d order %d is missing (degree %d model)",
                       path, n, k, m->nmax);
  return IH_OK;
}

ih_status ih_wmm_load(const char *path, ih_wmm_model **out, ih_error *err) {
  *out = NULL;
  FILE *f = fopen(path, "r");
  if (!f)
    return ih_fail(err, IH_ERR_IO, "%s: cannot open the WMM coefficient file: %s", path,
                   strerror(errno));
  ih_wmm_model *m = calloc(1, sizeof *m);
  if (!m) {
    fclose(f);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  }
  ih_status st = load_stream(f, path, m, err);
  fclose(f);
  if (st) {
    free(m);
    return st;
  }
  *out = m;
  return IH_OK;
}

void ih_wmm_free(ih_wmm_model *model) { free(model); }
const char *ih_wmm_name(const ih_wmm_model *model) { return model->name; }
double ih_wmm_epoch(const ih_wmm_model *model) { return model->epoch; }
int ih_wmm_degree(const ih_wmm_model *model) { return model->nmax; }

/* ---- geometry and Legendre functions ---- */

void ih__wmm_geocentric(double lat_rad, double height_km, double *phi_c, double *r_km) {
  const double e2 = WGS84_F * (2.0 - WGS84_F);
  double s = sin(lat_rad), c = cos(lat_rad);
  double rc = WGS84_A_KM / sqrt(1.0 - e2 * s * s); /* prime vertical radius of curvature */
  double p = (rc + height_km) * c, z = (rc * (1.0 - e2) + height_km) * s;
  *r_km = sqrt(p * p + z * z);
  *phi_c = atan2(z, p);
}

void ih__wmm_legendre(int nmax, double phi, double *p, double *dp, double *pc) {
  double t = sin(phi), u = cos(phi);
  if (fabs(t) >= 1.0) u = 0.0; /* exactly at a pole */
  double s[IH_WMM_NCOEF], ds[IH_WMM_NCOEF];
  double smm = 1.0;          /* S_m^m: 1, 1, then times sqrt((2m-1)/(2m)) */
  double um = 1.0, um1 = 0.0; /* u^m and u^(m-1) (the latter used for m >= 1 only) */
  for (int m = 0; m <= nmax; m++) {
    if (m == 1) um1 = 1.0;
    if (m >= 2) {
      smm *= sqrt((2.0 * m - 1.0) / (2.0 * m));
      um1 *= u;
    }
    um = m == 0 ? 1.0 : um1 * u;
    for (int n = m; n <= nmax; n++) {
      int i = IH_WMM_INDEX(n, m);
      if (n == m) {
        s[i] = smm;
        ds[i] = 0.0;
      } else {
        int i1 = IH_WMM_INDEX(n - 1, m);
        double a = (2.0 * n - 1.0), den = sqrt((double)n * n - (double)m * m);
        double sn = a * t * s[i1], dsn = a * (s[i1] + t * ds[i1]);
        if (n >= m + 2) {
          int i2 = IH_WMM_INDEX(n - 2, m);
          double b = sqrt((double)(n - 1) * (n - 1) - (double)m * m);
          sn -= b * s[i2];
          dsn -= b * ds[i2];
        }
        s[i] = sn / den;
        ds[i] = dsn / den;
      }
      /* P = u^m S;  dP/dphi = u dP/dt = -m t u^(m-1) S + u^(m+1) S' */
      p[i] = um * s[i];
      dp[i] = um * u * ds[i] - (m >= 1 ? m * t * um1 * s[i] : 0.0);
      pc[i] = m >= 1 ? um1 * s[i] : 0.0;
    }
  }
}

/* ---- evaluation ---- */

static double wrap180(double deg) {
  double d = fmod(deg, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

/* X', Y', Z' (geocentric) for coefficient arrays g, h. */
static void synth(const ih_wmm_model *m, const double *g, const double *h, const double *p,
                  const double *dp, const double *pc, const double *cml, const double *sml,
                  double ratio, double *xp, double *yp, double *zp) {
  double x = 0, y = 0, z = 0, ar = ratio * ratio; /* (a/r)^(n+2) starts at (a/r)^3 */
  for (int n = 1; n <= m->nmax; n++) {
    ar *= ratio;
    double sx = 0, sy = 0, sz = 0;
    for (int k = 0; k <= n; k++) {
      int i = IH_WMM_INDEX(n, k);
      double a = g[i] * cml[k] + h[i] * sml[k];
      double b = g[i] * sml[k] - h[i] * cml[k];
      sx += a * dp[i];
      sy += k * b * pc[i];
      sz += a * p[i];
    }
    x -= ar * sx;
    y += ar * sy;
    z -= (n + 1) * ar * sz;
  }
  *xp = x;
  *yp = y;
  *zp = z;
}

ih_status ih_wmm_eval(const ih_wmm_model *m, double lat_deg, double lon_deg, double height_km,
                      double decimal_year, ih_wmm_field *out, ih_error *err) {
  if (!isfinite(lat_deg) || lat_deg < -90.0 || lat_deg > 90.0)
    return ih_fail(err, IH_ERR_ARG, "latitude %g is outside -90..90 degrees", lat_deg);
  if (!isfinite(lon_deg) || lon_deg < -360.0 || lon_deg > 360.0)
    return ih_fail(err, IH_ERR_ARG, "longitude %g is outside -360..360 degrees", lon_deg);
  if (!isfinite(height_km) || height_km < IH_WMM_MIN_HEIGHT_KM || height_km > IH_WMM_MAX_HEIGHT_KM)
    return ih_fail(err, IH_ERR_ARG,
                   "height %g km above the ellipsoid is outside the %s range %g..%g km",
                   height_km, m->name, IH_WMM_MIN_HEIGHT_KM, IH_WMM_MAX_HEIGHT_KM);
  double end = m->epoch + IH_WMM_VALID_YEARS;
  if (!isfinite(decimal_year) || decimal_year < m->epoch || decimal_year > end)
    return ih_fail(err, IH_ERR_ARG, "date %.4f is outside the validity of %s (%.1f to %.1f)",
                   decimal_year, m->name, m->epoch, end);

  double dt = decimal_year - m->epoch;
  double g[IH_WMM_NCOEF], h[IH_WMM_NCOEF];
  for (int i = 0; i < IH_WMM_INDEX(m->nmax + 1, 0); i++) {
    g[i] = m->g[i] + dt * m->dg[i];
    h[i] = m->h[i] + dt * m->dh[i];
  }

  double lat = lat_deg * DEG, lon = lon_deg * DEG, phic, r;
  ih__wmm_geocentric(lat, height_km, &phic, &r);
  double p[IH_WMM_NCOEF], dp[IH_WMM_NCOEF], pc[IH_WMM_NCOEF];
  ih__wmm_legendre(m->nmax, phic, p, dp, pc);
  double cml[IH_WMM_MAX_DEGREE + 1], sml[IH_WMM_MAX_DEGREE + 1];
  for (int k = 0; k <= m->nmax; k++) {
    cml[k] = cos(k * lon);
    sml[k] = sin(k * lon);
  }
  double ratio = WMM_REF_RADIUS_KM / r;
  double xp, yp, zp, xd, yd, zd;
  synth(m, g, h, p, dp, pc, cml, sml, ratio, &xp, &yp, &zp);
  synth(m, m->dg, m->dh, p, dp, pc, cml, sml, ratio, &xd, &yd, &zd);

  double psi = phic - lat, cp = cos(psi), sp = sin(psi);
  ih_wmm_field o;
  o.x = xp * cp - zp * sp;
  o.y = yp;
  o.z = xp * sp + zp * cp;
  o.xdot = xd * cp - zd * sp;
  o.ydot = yd;
  o.zdot = xd * sp + zd * cp;

  o.h = hypot(o.x, o.y);
  o.f = hypot(o.h, o.z);
  o.declination = wrap180(atan2(o.y, o.x) / DEG);
  o.inclination = atan2(o.z, o.h) / DEG;
  if (lat_deg >= 55.0) o.grid_variation = wrap180(o.declination - lon_deg);
  else if (lat_deg <= -55.0) o.grid_variation = wrap180(o.declination + lon_deg);
  else o.grid_variation = NAN;
  if (o.h > 0) {
    o.hdot = (o.x * o.xdot + o.y * o.ydot) / o.h;
    o.ddot = (o.x * o.ydot - o.y * o.xdot) / (o.h * o.h) / DEG;
  } else {
    o.hdot = NAN;
    o.ddot = NAN;
  }
  o.fdot = (o.x * o.xdot + o.y * o.ydot + o.z * o.zdot) / o.f;
  o.idot = (o.h * o.zdot - o.z * o.hdot) / (o.f * o.f) / DEG;
  *out = o;
  return IH_OK;
}

/* ---- dates ---- */

static int is_leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

ih_status ih_decimal_year(int year, int month, int day, double *out, ih_error *err) {
  static const int mdays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (year < 1 || year > 9999 || month < 1 || month > 12)
    return ih_fail(err, IH_ERR_ARG, "%04d-%02d-%02d is not a date", year, month, day);
  int leap = is_leap(year), dim = mdays[month - 1] + (month == 2 ? leap : 0);
  if (day < 1 || day > dim)
    return ih_fail(err, IH_ERR_ARG, "%04d-%02d-%02d is not a date (month %d has %d days)", year,
                   month, day, month, dim);
  int doy = day;
  for (int i = 0; i < month - 1; i++) doy += mdays[i] + (i == 1 ? leap : 0);
  *out = year + (doy - 1) / (365.0 + leap);
  return IH_OK;
}

ih_status ih_parse_decimal_year(const char *text, double *out, ih_error *err) {
  if (!text) return ih_fail(err, IH_ERR_ARG, "no date given");
  size_t len = strlen(text);
  int calendar = len == 10 && text[4] == '-' && text[7] == '-';
  for (size_t i = 0; calendar && i < len; i++)
    if (i != 4 && i != 7 && (text[i] < '0' || text[i] > '9')) calendar = 0;
  if (calendar) {
    int y = atoi(text), mo = atoi(text + 5), d = atoi(text + 8);
    return ih_decimal_year(y, mo, d, out, err);
  }
  double v;
  if (parse_num(text, &v) || v < 1 || v >= 10000)
    return ih_fail(err, IH_ERR_ARG, "date '%s' is neither YYYY-MM-DD nor a decimal year", text);
  *out = v;
  return IH_OK;
}
