/* tests/unit/test_carto_contours.c: index contours and slope lines (ih_carto_build) on
 * closed-form DEMs contoured by ih_contours_extract:
 *   - a plane spanning many levels (negative ones too) at interval 2.5, base 1: a line
 *     is 102 exactly when k = (level - 1) / 2.5 is a multiple of index_every (5, 4, and
 *     none for 0), every line comes out as one straight segment with its exact ends;
 *   - a broad round pit with three depression rings above the dot size: one slope line
 *     (innermost rule) on the inner ring, three with IH_SLOPE_ALL, none with NONE; each
 *     lies on the fitted curve and points downhill (the closed-form DEM is lower a
 *     short way along its angle) towards the centre;
 *   - a lopsided pit (two Gaussians): the slope line is at the point of the fitted curve
 *     nearest to the ring vertex closest to the lowest DEM pixel, and points downhill.
 */
#include <string.h>

#include "check.h"
#include "unit/carto_util.h"

static double plane(double x, double y, const void *ctx) {
  (void)ctx;
  return -20 + 0.6 * (x - 3000) + 0.05 * (y - 4000);
}

static void test_index(void) {
  ih_raster dem = make_grid(100, 40, 3000, 4040, 1.0, plane, NULL);
  keep_off_levels(&dem, 1, 2.5);
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = 2.5;
  co.base = 1;
  ih_contour_set cs;
  ih_error err = {0};
  CHECK(ih_contours_extract(&dem, &co, &cs, &err) == IH_OK);
  CHECK(cs.count > 20);
  const int everys[] = {5, 4, 0};
  for (int e = 0; e < 3; e++) {
    ih_carto_options o;
    ih_carto_options_default(&o);
    o.index_every = everys[e];
    ih_carto_set out;
    ih_carto_stats st;
    CHECK(ih_carto_build(&cs, &dem, NULL, &o, &out, &st, &err) == IH_OK);
    CHECK(out.count == cs.count);
    size_t nidx = 0;
    for (size_t i = 0; i < out.count; i++) {
      const ih_carto_feature *f = &out.features[i];
      const ih_polyline *l = &cs.lines[f->source];
      long k = lround((f->level - 1) / 2.5);
      int want = everys[e] && k % everys[e] == 0;
      nidx += want;
      CHECK_MSG(!strcmp(f->code, want ? "102" : "101"), "level %g (k %ld) every %d: %s", f->level, k, everys[e],
                f->code);
      CHECK(f->geom == IH_CARTO_LINE && f->level == l->level);
      CHECK_MSG(f->n == 2 && f->v[0].flags == 0, "plane line at %g: %zu vertices", f->level, f->n);
      CHECK(f->v[0].x == l->xy[0] && f->v[0].y == l->xy[1]);
      CHECK(f->v[f->n - 1].x == l->xy[2 * l->n - 2] && f->v[f->n - 1].y == l->xy[2 * l->n - 1]);
    }
    CHECK(st.index_contours == nidx && st.contours == out.count - nidx);
    if (everys[e] == 5) CHECK(nidx == 5); /* -11.5, 1, 13.5, 26, 38.5 */
    ih_carto_set_free(&out);
  }
  ih_contour_set_free(&cs);
  ih_raster_free(&dem);
}

typedef struct pit {
  double cx, cy, depth, s, cx2, cy2, depth2, s2;
} pit;

static double pit_field(double x, double y, const void *ctx) {
  const pit *p = ctx;
  double r1 = (x - p->cx) * (x - p->cx) + (y - p->cy) * (y - p->cy);
  double r2 = (x - p->cx2) * (x - p->cx2) + (y - p->cy2) * (y - p->cy2);
  return 102 - p->depth * exp(-r1 / (2 * p->s * p->s)) - p->depth2 * exp(-r2 / (2 * p->s2 * p->s2));
}

static size_t count_kind(const ih_carto_set *s, ih_carto_kind k) {
  size_t n = 0;
  for (size_t i = 0; i < s->count; i++) n += s->features[i].kind == k;
  return n;
}

/* Each slope line: on its contour's fitted curve, the DEM lower along its direction. */
static void check_ticks(const ih_carto_set *out, const pit *p) {
  for (size_t i = 0; i < out->count; i++) {
    const ih_carto_feature *f = &out->features[i];
    if (f->kind != IH_CARTO_SLOPE_LINE) continue;
    CHECK(f->geom == IH_CARTO_POINT && f->n == 1 && i > 0);
    const ih_carto_feature *c = &out->features[i - 1]; /* its contour precedes it */
    CHECK(c->source == f->source && c->geom == IH_CARTO_RING && c->level == f->level);
    size_t ns;
    double *s = spline_samples(c->v, c->n, 400, &ns);
    double d = poly_dist(s, ns, f->v[0].x, f->v[0].y);
    CHECK_MSG(d < 1e-3, "slope line %g from its curve", d);
    free(s);
    double x = f->v[0].x, y = f->v[0].y, ux = cos(f->angle), uy = sin(f->angle);
    for (double step = 0.5; step <= 2; step += 0.5)
      CHECK_MSG(pit_field(x + step * ux, y + step * uy, p) < pit_field(x, y, p),
                "slope line at %g %g angle %g: not downhill at %g", x, y, f->angle, step);
    CHECK(pit_field(x - ux, y - uy, p) > pit_field(x, y, p));
  }
}

static void test_round_pit(void) {
  /* depth 14, s = 15 under flat ground at 102: rings at 100 (r^2 = 450 ln 7, 2751 m^2),
   * 95 (450 ln 2, 980 m^2) and 90 (450 ln(14/12), 218 m^2), all above the dot size */
  pit p = {3050.2, 4049.7, 14, 15, 0, 0, 0, 1};
  ih_raster dem = make_grid(100, 100, 3000, 4100, 1.0, pit_field, &p);
  keep_off_levels(&dem, 0, 5);
  ih_contour_options co;
  ih_contour_options_default(&co);
  ih_contour_set cs;
  ih_error err = {0};
  CHECK(ih_contours_extract(&dem, &co, &cs, &err) == IH_OK);
  CHECK(cs.count == 3);
  const ih_slope_rule rules[] = {IH_SLOPE_INNERMOST, IH_SLOPE_ALL, IH_SLOPE_NONE};
  const size_t want[] = {1, 3, 0};
  for (int r = 0; r < 3; r++) {
    ih_carto_options o;
    ih_carto_options_default(&o);
    o.slope_lines = rules[r];
    ih_carto_set out;
    ih_carto_stats st;
    CHECK(ih_carto_build(&cs, &dem, NULL, &o, &out, &st, &err) == IH_OK);
    CHECK_MSG(count_kind(&out, IH_CARTO_SLOPE_LINE) == want[r] && st.slope_lines == want[r], "rule %d: %zu",
              r, st.slope_lines);
    CHECK(st.winding_disagreements == 0);
    check_ticks(&out, &p);
    for (size_t i = 0; i < out.count; i++) {
      const ih_carto_feature *f = &out.features[i];
      if (f->kind != IH_CARTO_SLOPE_LINE) continue;
      if (rules[r] == IH_SLOPE_INNERMOST) CHECK(f->level == 90);
      /* towards the centre */
      double a = atan2(p.cy - f->v[0].y, p.cx - f->v[0].x), d = fabs(remainder(f->angle - a, 2 * IH_PI));
      CHECK_MSG(d < 5 * IH_PI / 180, "slope line %g deg off the centre", d * 180 / IH_PI);
    }
    ih_carto_set_free(&out);
  }
  ih_contour_set_free(&cs);
  ih_raster_free(&dem);
}

static void test_lopsided_pit(void) {
  pit p = {3045.3, 4052.1, 8, 16, 3058.7, 4044.2, 6, 4};
  ih_raster dem = make_grid(100, 100, 3000, 4100, 1.0, pit_field, &p);
  keep_off_levels(&dem, 0, 5);
  ih_contour_options co;
  ih_contour_options_default(&co);
  ih_contour_set cs;
  ih_error err = {0};
  CHECK(ih_contours_extract(&dem, &co, &cs, &err) == IH_OK);
  ih_carto_set out;
  ih_carto_stats st;
  CHECK(ih_carto_build(&cs, &dem, NULL, NULL, &out, &st, &err) == IH_OK);
  CHECK(st.slope_lines == 1);
  check_ticks(&out, &p);
  /* the lowest pixel of the DEM (the pit's bottom) */
  size_t qmin = 0;
  for (size_t q = 1; q < dem.nx * dem.ny; q++)
    if (dem.z[q] < dem.z[qmin]) qmin = q;
  double gx = dem.x0 + (qmin % dem.nx + 0.5), gy = dem.y0 - (qmin / dem.nx + 0.5);
  for (size_t i = 0; i < out.count; i++) {
    const ih_carto_feature *f = &out.features[i];
    if (f->kind != IH_CARTO_SLOPE_LINE) continue;
    const ih_polyline *l = &cs.lines[f->source];
    CHECK(ring_contains(l->xy, l->n, gx, gy));
    double bd = INFINITY, vx = 0, vy = 0;
    for (size_t k = 0; k + 1 < l->n; k++) {
      double d = hypot(l->xy[2 * k] - gx, l->xy[2 * k + 1] - gy);
      if (d < bd) bd = d, vx = l->xy[2 * k], vy = l->xy[2 * k + 1];
    }
    const ih_carto_feature *c = &out.features[i - 1];
    size_t ns;
    double *s = spline_samples(c->v, c->n, 400, &ns);
    double dv = poly_dist(s, ns, vx, vy), dt = hypot(f->v[0].x - vx, f->v[0].y - vy);
    free(s);
    CHECK_MSG(dt <= dv + 1e-3 && dt <= 1.0, "slope line %g from the vertex nearest the bottom (curve %g)", dt, dv);
  }
  ih_carto_set_free(&out);
  ih_contour_set_free(&cs);
  ih_raster_free(&dem);
}

int main(void) {
  test_index();
  test_round_pit();
  test_lopsided_pit();
  return check_summary();
}
