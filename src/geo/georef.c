/* src/geo/georef.c: georeferencing of an orienteering map (see include/isohyp/georef.h).
 *
 * Follows the thesis, appendix A.2 and eq. (A.1), with the numbers computed the way
 * OpenOrienteering Mapper 0.9.5 computes them (src/core/georeferencing.cpp, read for the
 * method; no code taken):
 *   - the projected CRS is "+init=epsg:N" and transforms run from "+proj=latlong
 *     +datum=WGS84" to it through proj_create_crs_to_crs + proj_normalize_for_visualization
 *     (longitude/easting first), exactly the PROJ calls Mapper makes, so that the same
 *     libproj gives Mapper the same numbers when it opens the file;
 *   - convergence and grid scale factor: the four points +-500 m east and north of the
 *     reference point in "+proj=sterea +lat_0=LAT +lon_0=LON +ellps=WGS84 +units=m"
 *     (LAT, LON printed with %f, i.e. 6 decimals, as Mapper formats them) are taken to
 *     latitude/longitude and then to the projected CRS; with the differences d/dx (east)
 *     and d/dy (north) over the 1000 m baselines,
 *       convergence = atan2(dN/dx - dE/dy, dE/dx + dN/dy),
 *       grid scale  = sqrt(dE/dx dN/dy - dN/dx dE/dy);
 *   - rounding: declination and grivation to 0.01 degree and scale factors to 1e-6 as
 *     floor(v * 10^k + 0.5) / 10^k (Mapper's roundDeclination / roundScaleFactor), the
 *     geographic reference point to the 8 decimals the file keeps;
 *   - the transform: projected = ref + Rot(-grivation) diag(s, -s) paper_mm with
 *     s = combined * scale / 1000 (Mapper's updateTransformation); here inverted in
 *     closed form.
 * The elevation factor R / (R + h) is the thesis's; R is the Gaussian mean radius
 * sqrt(M N) of WGS84 at the reference latitude.
 */
#include "base/ih_base.h"
#include "isohyp/georef.h"

#include <math.h>
#include <stdio.h>

#include <proj.h>

#define DEG IH_DEG_TO_RAD

#define WGS84_A 6378137.0
#define WGS84_F (1.0 / 298.257223563)
/* Mapper's geographic CRS, written to the file and used for every transform. */
#define GEOGRAPHIC_SPEC "+proj=latlong +datum=WGS84"

static double round_to(double v, double factor) { return floor(v * factor + 0.5) / factor; }

double ih_georef_round_um(double v) { return floor(v + 0.5); }

/* geographic <-> spec, lon/lat and easting/northing order; NULL when PROJ refuses. */
static PJ *make_transform(PJ_CONTEXT *ctx, const char *spec) {
  PJ *p = proj_create_crs_to_crs(ctx, GEOGRAPHIC_SPEC, spec, NULL);
  if (!p) return NULL;
  PJ *n = proj_normalize_for_visualization(ctx, p);
  proj_destroy(p);
  return n;
}

static int trans(PJ *p, PJ_DIRECTION dir, double a, double b, double *oa, double *ob) {
  proj_errno_reset(p);
  PJ_COORD c = proj_trans(p, dir, proj_coord(a, b, 0, HUGE_VAL));
  if (proj_errno(p) != 0 || !isfinite(c.xy.x) || !isfinite(c.xy.y)) return 0;
  *oa = c.xy.x;
  *ob = c.xy.y;
  return 1;
}

/* Mapper's updateGridCompensation: convergence (degrees) and grid scale factor. */
static ih_status grid_compensation(PJ_CONTEXT *ctx, PJ *proj, double lat, double lon, int epsg,
                                   double *conv, double *grid, ih_error *err) {
  char spec[160];
  snprintf(spec, sizeof spec, "+proj=sterea +lat_0=%f +lon_0=%f +ellps=WGS84 +units=m", lat, lon);
  PJ *local = make_transform(ctx, spec);
  if (!local)
    return ih_fail(err, IH_ERR_CRS, "georeferencing: PROJ cannot set up the local projection '%s'",
                   spec);
  const double d = 1000.0;
  const double lx[4] = {d / 2, 0, -d / 2, 0}, ly[4] = {0, d / 2, 0, -d / 2}; /* E N W S */
  double px[4], py[4];
  for (int i = 0; i < 4; i++) {
    double lo, la;
    if (!trans(local, PJ_INV, lx[i], ly[i], &lo, &la) || !trans(proj, PJ_FWD, lo, la, &px[i], &py[i])) {
      proj_destroy(local);
      return ih_fail(err, IH_ERR_CRS,
                     "georeferencing: EPSG:%d cannot project the points 500 m around "
                     "%.8f N %.8f E (outside the CRS's area?)",
                     epsg, lat, lon);
    }
  }
  proj_destroy(local);
  double dn_dy = (py[1] - py[3]) / d, de_dy = (px[1] - px[3]) / d;
  double dn_dx = (py[0] - py[2]) / d, de_dx = (px[0] - px[2]) / d;
  double det = de_dx * dn_dy - dn_dx * de_dy;
  if (!(det >= 1e-11))
    return ih_fail(err, IH_ERR_CRS,
                   "georeferencing: EPSG:%d is degenerate at %.8f N %.8f E (determinant %g)", epsg,
                   lat, lon, det);
  *conv = atan2(dn_dx - de_dy, de_dx + dn_dy) / DEG;
  *grid = sqrt(det);
  return IH_OK;
}

/* Gaussian mean radius of curvature sqrt(M N) of WGS84 at geodetic latitude lat (deg). */
static double gaussian_radius(double lat) {
  double e2 = WGS84_F * (2 - WGS84_F), s = sin(lat * DEG);
  double w2 = 1 - e2 * s * s;
  double n = WGS84_A / sqrt(w2), m = WGS84_A * (1 - e2) / (w2 * sqrt(w2));
  return sqrt(m * n);
}

ih_status ih_georef_compute(const ih_georef_params *p, ih_georef *out, ih_error *err) {
  if (!p || !out) return ih_fail(err, IH_ERR_ARG, "georeferencing: no parameters");
  if (p->scale == 0) return ih_fail(err, IH_ERR_ARG, "georeferencing: map scale is 0");
  if (p->epsg <= 0) return ih_fail(err, IH_ERR_ARG, "georeferencing: EPSG code %d", p->epsg);
  if (!isfinite(p->center_x) || !isfinite(p->center_y) || !isfinite(p->height_m))
    return ih_fail(err, IH_ERR_ARG, "georeferencing: reference point or height is not finite");
  if (!p->wmm && !isfinite(p->declination_deg))
    return ih_fail(err, IH_ERR_ARG, "georeferencing: declination is not finite");
  if (p->height_m < -10000 || p->height_m > 20000)
    return ih_fail(err, IH_ERR_ARG, "georeferencing: terrain height %g m is not plausible",
                   p->height_m);

  ih_georef g = {0};
  g.scale = p->scale;
  g.epsg = p->epsg;
  g.ref_x = p->center_x;
  g.ref_y = p->center_y;
  g.height_m = p->height_m;
  g.decimal_year = p->decimal_year;

  PJ_CONTEXT *ctx = proj_context_create();
  if (!ctx) return ih_fail(err, IH_ERR_NOMEM, "georeferencing: cannot create a PROJ context");
  proj_log_level(ctx, PJ_LOG_NONE);
  /* Mapper switches these on for its PROJ context: "+init=epsg:N" is then read with the
   * PROJ 4 semantics (the definition from proj.db, easting/northing order) */
  proj_context_use_proj4_init_rules(ctx, 1);
  char spec[64];
  snprintf(spec, sizeof spec, "+init=epsg:%d", p->epsg);
  PJ *proj = make_transform(ctx, spec);
  if (!proj) {
    proj_context_destroy(ctx);
    return ih_fail(err, IH_ERR_CRS, "georeferencing: PROJ does not know EPSG:%d ('%s')", p->epsg,
                   spec);
  }
  ih_status st = IH_OK;
  double lon, lat;
  if (!trans(proj, PJ_INV, g.ref_x, g.ref_y, &lon, &lat) || fabs(lat) > 90) {
    st = ih_fail(err, IH_ERR_CRS,
                 "georeferencing: EPSG:%d cannot take the reference point (%.3f, %.3f) to "
                 "latitude/longitude",
                 p->epsg, g.ref_x, g.ref_y);
    goto done;
  }
  g.ref_lat = round_to(lat, 1e8);
  g.ref_lon = round_to(lon, 1e8);
  st = grid_compensation(ctx, proj, g.ref_lat, g.ref_lon, p->epsg, &g.convergence,
                         &g.grid_scale_factor, err);
  if (st) goto done;

  if (p->wmm) {
    ih_wmm_field f;
    st = ih_wmm_eval(p->wmm, g.ref_lat, g.ref_lon, p->height_m / 1000.0, p->decimal_year, &f, err);
    if (st) {
      ih_error_prefix(err, "georeferencing: magnetic declination: ");
      goto done;
    }
    g.declination_raw = f.declination;
  } else {
    g.declination_raw = p->declination_deg;
  }
  /* As Mapper does it (georef_calc.py): grivation rounded first, and the declination
   * written is the one consistent with it, round(grivation + convergence). Rounding the
   * declination on its own can differ by 0.01 and Mapper then warns "Inconsistent
   * declination/grivation" and adjusts it. */
  g.grivation = round_to(g.declination_raw - g.convergence, 100);
  g.declination = round_to(g.grivation + g.convergence, 100);

  double r = gaussian_radius(g.ref_lat);
  double elevation = r / (r + p->height_m);
  g.auxiliary_scale_factor = round_to(elevation, 1e6);
  g.combined_scale_factor = round_to(elevation * g.grid_scale_factor, 1e6);
  *out = g;
done:
  proj_destroy(proj);
  proj_context_destroy(ctx);
  return st;
}

/* s: projected units per millimetre of paper. */
static double units_per_mm(const ih_georef *g) { return g->combined_scale_factor * g->scale / 1000.0; }

void ih_georef_to_paper(const ih_georef *g, double x, double y, double *px_um, double *py_um) {
  double de = x - g->ref_x, dn = y - g->ref_y;
  double c = cos(g->grivation * DEG), s = sin(g->grivation * DEG);
  double u = de * c - dn * s; /* along magnetic east */
  double v = de * s + dn * c; /* along magnetic north */
  double k = 1000.0 / units_per_mm(g);
  *px_um = u * k;
  *py_um = -v * k;
}

void ih_georef_to_ground(const ih_georef *g, double px_um, double py_um, double *x, double *y) {
  double k = units_per_mm(g) / 1000.0;
  double u = px_um * k, v = -py_um * k;
  double c = cos(g->grivation * DEG), s = sin(g->grivation * DEG);
  *x = g->ref_x + u * c + v * s;
  *y = g->ref_y - u * s + v * c;
}

double ih_georef_paper_rotation(const ih_georef *g, double angle_rad) {
  double r = angle_rad + g->grivation * DEG - IH_PI / 2;
  r = fmod(r, 2 * IH_PI);
  if (r <= -IH_PI) r += 2 * IH_PI;
  if (r > IH_PI) r -= 2 * IH_PI;
  return r;
}
