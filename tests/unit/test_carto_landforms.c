/* tests/unit/test_carto_landforms.c: small knolls, elongated knolls and depressions
 * (ih_carto_build) on synthetic DEMs in closed form, contoured by ih_contours_extract.
 * For a Gaussian bump z = 100 + A exp(-r^2 / (2 s^2)) the ring at level 100 + c is the
 * circle r^2 = 2 s^2 ln(A / c) (levels k + 0.5, so the flat ground is at no level), so which rings are dots, which are dropped and which
 * stay contours follows from the areas pi r^2; for an elliptic bump the rings are
 * ellipses with the bump's axes (aspect and direction known). Checked:
 *   - a round bump: one 109 at its centre (the inner loop, nested, dropped), on the
 *     DEM above its level; a pit: one 111; a bump elongated along 30 degrees: one 110
 *     with angle 30 degrees; a bump whose only loop is below the minimum area: nothing;
 *   - loops above the maximum area stay rings (101/102, closed, closing flag);
 *   - knoll or depression comes from the DEM, not the winding: with every line reversed
 *     the verdicts stay and the disagreements are counted;
 *   - several landforms at once, and the area limits as options.
 */
#include <string.h>

#include "check.h"
#include "unit/carto_util.h"

typedef struct bump {
  double cx, cy, amp, sa, sb, th; /* centre, amplitude (< 0: a pit), axes, direction */
} bump;

typedef struct terrain {
  int n;
  bump b[4];
} terrain;

static double field(double x, double y, const void *ctx) {
  const terrain *t = ctx;
  double z = 100;
  for (int k = 0; k < t->n; k++) {
    const bump *b = &t->b[k];
    double dx = x - b->cx, dy = y - b->cy;
    double u = dx * cos(b->th) + dy * sin(b->th), v = -dx * sin(b->th) + dy * cos(b->th);
    z += b->amp * exp(-(u * u) / (2 * b->sa * b->sa) - (v * v) / (2 * b->sb * b->sb));
  }
  return z;
}

typedef struct run {
  ih_raster dem;
  ih_contour_set cs;
  ih_carto_set out;
  ih_carto_stats st;
} run;

static void run_terrain(run *r, const terrain *t, const ih_carto_options *o, int reverse) {
  r->dem = make_grid(100, 100, 1000, 2100, 1.0, field, t);
  keep_off_levels(&r->dem, 0.5, 1);
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = 1;
  co.base = 0.5;
  ih_error err = {0};
  if (ih_contours_extract(&r->dem, &co, &r->cs, &err)) {
    fprintf(stderr, "%s\n", err.message);
    exit(1);
  }
  if (reverse)
    for (size_t i = 0; i < r->cs.count; i++) {
      ih_polyline *l = &r->cs.lines[i];
      for (size_t a = 0, b = l->n - 1; a < b; a++, b--) {
        double tx = l->xy[2 * a], ty = l->xy[2 * a + 1];
        l->xy[2 * a] = l->xy[2 * b], l->xy[2 * a + 1] = l->xy[2 * b + 1];
        l->xy[2 * b] = tx, l->xy[2 * b + 1] = ty;
      }
    }
  if (ih_carto_build(&r->cs, &r->dem, NULL, o, &r->out, &r->st, &err)) {
    fprintf(stderr, "%s\n", err.message);
    exit(1);
  }
}

static void free_run(run *r) {
  ih_carto_set_free(&r->out);
  ih_contour_set_free(&r->cs);
  ih_raster_free(&r->dem);
}

static size_t count_code(const ih_carto_set *s, const char *code) {
  size_t n = 0;
  for (size_t i = 0; i < s->count; i++) n += !strcmp(s->features[i].code, code);
  return n;
}

static const ih_carto_feature *first_code(const ih_carto_set *s, const char *code) {
  for (size_t i = 0; i < s->count; i++)
    if (!strcmp(s->features[i].code, code)) return &s->features[i];
  return NULL;
}

/* Every dot inside the loop it replaces, its kind matching the code. */
static void check_dots(const run *r) {
  for (size_t i = 0; i < r->out.count; i++) {
    const ih_carto_feature *f = &r->out.features[i];
    if (f->geom != IH_CARTO_POINT || f->kind == IH_CARTO_SLOPE_LINE) continue;
    CHECK(f->n == 1 && f->source < r->cs.count);
    const ih_polyline *l = &r->cs.lines[f->source];
    CHECK(l->closed && l->level == f->level);
    CHECK_MSG(ring_contains(l->xy, l->n, f->v[0].x, f->v[0].y), "dot %s at %g %g outside its loop", f->code,
              f->v[0].x, f->v[0].y);
    CHECK(!strcmp(f->code, ih_carto_code(f->kind)));
  }
}

static void test_round_bump_and_pit(void) {
  ih_carto_options o;
  ih_carto_options_default(&o);
  for (int sign = 1; sign >= -1; sign -= 2) {
    for (int reverse = 0; reverse <= 1; reverse++) {
      /* s = 3.5, |A| = 3: rings at |c| = 0.5 (r^2 = 24.5 ln 6, 137.9 m^2), 1.5 (53.4) and
       * 2.5 (14.0) */
      terrain t = {1, {{1050.3, 2050.1, 3 * sign, 3.5, 3.5, 0}}};
      run r;
      run_terrain(&r, &t, &o, reverse);
      const char *code = sign > 0 ? "109" : "111";
      CHECK_MSG(r.out.count == 1 && count_code(&r.out, code) == 1, "sign %d reverse %d: %zu features", sign,
                reverse, r.out.count);
      CHECK(r.st.nested_dots_dropped == 2);
      CHECK(r.st.winding_disagreements == (reverse ? 3u : 0u));
      const ih_carto_feature *f = first_code(&r.out, code);
      if (f) {
        CHECK_NEAR(f->v[0].x, 1050.3, 0.1);
        CHECK_NEAR(f->v[0].y, 2050.1, 0.1);
        CHECK(f->level == 100 + 0.5 * sign);
        double z = field(f->v[0].x, f->v[0].y, &t);
        CHECK(sign > 0 ? z > f->level : z < f->level);
        CHECK(f->angle == 0);
      }
      check_dots(&r);
      free_run(&r);
    }
  }
}

static void test_elongated(void) {
  ih_carto_options o;
  ih_carto_options_default(&o);
  const double ths[] = {30, 120, 0};
  for (int k = 0; k < 3; k++) {
    /* a = 5, b = 2.2: the outer ring is an ellipse 9.46 x 4.16 (aspect 2.27, 124 m^2),
     * the inner ones 48 and 12.6 m^2 */
    double th = ths[k] * IH_PI / 180;
    terrain t = {1, {{1049.6, 2051.2, 3, 5, 2.2, th}}};
    run r;
    run_terrain(&r, &t, &o, 0);
    CHECK_MSG(r.out.count == 1 && count_code(&r.out, "110") == 1, "elongated at %g: %zu features", ths[k],
              r.out.count);
    const ih_carto_feature *f = first_code(&r.out, "110");
    if (f) {
      double d = fmod(fabs(f->angle - th), IH_PI);
      d = fmin(d, IH_PI - d);
      CHECK_MSG(d < 2 * IH_PI / 180, "elongated at %g deg: angle %g deg", ths[k], f->angle * 180 / IH_PI);
      CHECK(f->angle >= 0 && f->angle < IH_PI);
      CHECK_NEAR(f->v[0].x, 1049.6, 0.1);
      CHECK_NEAR(f->v[0].y, 2051.2, 0.1);
    }
    check_dots(&r);
    free_run(&r);
  }
  /* the same bump with a higher aspect threshold is a round knoll */
  o.elongated_aspect = 3;
  terrain t = {1, {{1049.6, 2051.2, 3, 5, 2.2, 0.5}}};
  run r;
  run_terrain(&r, &t, &o, 0);
  CHECK(r.out.count == 1 && count_code(&r.out, "109") == 1);
  free_run(&r);
}

static void test_sizes(void) {
  ih_carto_options o;
  ih_carto_options_default(&o);
  /* a small bump: s = 1.5, A = 0.9: one ring, r^2 = 4.5 ln 1.8, 8.3 m^2 < 10: dropped */
  terrain t1 = {1, {{1050.2, 2050.4, 0.9, 1.5, 1.5, 0}}};
  run r;
  run_terrain(&r, &t1, &o, 0);
  CHECK(r.cs.count == 1 && r.out.count == 0 && r.st.loops_dropped == 1);
  free_run(&r);
  /* a broad bump: s = 10, A = 3.8: rings 100.5 (1274 m^2, an index contour: 100 is a
   * multiple of 5 intervals from the base), 101.5 (584) and 102.5 (263) stay contours,
   * 103.5 (51.6 m^2) is a dot */
  terrain t2 = {1, {{1050.2, 2049.7, 3.8, 10, 10, 0}}};
  run_terrain(&r, &t2, &o, 0);
  CHECK(r.cs.count == 4);
  CHECK_MSG(r.out.count == 4 && count_code(&r.out, "101") == 2 && count_code(&r.out, "102") == 1 &&
                count_code(&r.out, "109") == 1,
            "broad bump: %zu features", r.out.count);
  for (size_t i = 0; i < r.out.count; i++) {
    const ih_carto_feature *f = &r.out.features[i];
    if (f->geom == IH_CARTO_POINT) continue;
    CHECK(f->geom == IH_CARTO_RING && f->v[0].x == f->v[f->n - 1].x && f->v[0].y == f->v[f->n - 1].y);
    CHECK(f->v[f->n - 1].flags & IH_CARTO_CLOSE_POINT);
    CHECK(f->kind == (f->level == 100.5 ? IH_CARTO_INDEX_CONTOUR : IH_CARTO_CONTOUR));
    CHECK(f->level == 100.5 || f->level == 101.5 || f->level == 102.5);
  }
  const ih_carto_feature *d = first_code(&r.out, "109");
  CHECK(d && d->level == 103.5);
  CHECK(r.st.slope_lines == 0); /* knoll rings get none */
  check_dots(&r);
  free_run(&r);
  /* maximum area 50: the round bump's loops of 137.9 and 53.4 m^2 stay contours and the
   * inner one (14.0 m^2) becomes the dot, not nested in another dot */
  o.knoll_max_area = 50;
  terrain t3 = {1, {{1050.3, 2050.1, 3, 3.5, 3.5, 0}}};
  run_terrain(&r, &t3, &o, 0);
  CHECK(r.out.count == 3 && count_code(&r.out, "109") == 1);
  CHECK(r.st.nested_dots_dropped == 0);
  d = first_code(&r.out, "109");
  CHECK(d && d->level == 102.5);
  free_run(&r);
  /* minimum area 20: the inner loop is dropped, the outer one is the dot (the middle
   * one nested in it) */
  ih_carto_options_default(&o);
  o.knoll_min_area = 20;
  run_terrain(&r, &t3, &o, 0);
  CHECK(r.out.count == 1 && r.st.loops_dropped == 1 && r.st.nested_dots_dropped == 1);
  d = first_code(&r.out, "109");
  CHECK(d && d->level == 100.5);
  free_run(&r);
}

static void test_several(void) {
  ih_carto_options o;
  ih_carto_options_default(&o);
  terrain t = {4,
               {{1025.4, 2075.3, 3, 3.5, 3.5, 0},
                {1075.1, 2072.8, 2.5, 3, 3, 0},
                {1028.6, 2027.2, -3, 3.5, 3.5, 0},
                {1072.2, 2030.3, 3, 5, 2.2, -0.7}}};
  run r;
  run_terrain(&r, &t, &o, 0);
  CHECK(count_code(&r.out, "109") == 2);
  CHECK(count_code(&r.out, "111") == 1);
  CHECK(count_code(&r.out, "110") == 1);
  CHECK(r.out.count == 4);
  CHECK(r.st.knolls == 2 && r.st.depressions == 1 && r.st.elongated_knolls == 1);
  CHECK(r.st.winding_disagreements == 0);
  check_dots(&r);
  /* each dot near a bump centre of the right sign */
  for (size_t i = 0; i < r.out.count; i++) {
    const ih_carto_feature *f = &r.out.features[i];
    int near = 0;
    for (int k = 0; k < t.n; k++)
      if (hypot(f->v[0].x - t.b[k].cx, f->v[0].y - t.b[k].cy) < 0.2 &&
          (t.b[k].amp < 0) == (f->kind == IH_CARTO_DEPRESSION))
        near = 1;
    CHECK_MSG(near, "dot %s at %g %g", f->code, f->v[0].x, f->v[0].y);
  }
  free_run(&r);
}

static void test_bad_options(void) {
  terrain t = {1, {{1050.3, 2050.1, 3, 4, 4, 0}}};
  ih_raster dem = make_grid(20, 20, 0, 20, 1, field, &t);
  ih_contour_set cs = {0};
  ih_carto_set out;
  ih_carto_options o;
  ih_error err = {0};
  ih_carto_options_default(&o);
  o.knoll_min_area = 200;
  CHECK(ih_carto_build(&cs, &dem, NULL, &o, &out, NULL, &err) == IH_ERR_ARG);
  ih_carto_options_default(&o);
  o.elongated_aspect = 0.5;
  CHECK(ih_carto_build(&cs, &dem, NULL, &o, &out, NULL, &err) == IH_ERR_ARG);
  CHECK(ih_carto_build(&cs, NULL, NULL, NULL, &out, NULL, &err) == IH_ERR_ARG);
  CHECK(ih_carto_build(&cs, &dem, NULL, NULL, &out, NULL, &err) == IH_OK && out.count == 0);
  ih_carto_set_free(&out);
  ih_raster_free(&dem);
}

int main(void) {
  test_round_bump_and_pit();
  test_elongated();
  test_sizes();
  test_several();
  test_bad_options();
  return check_summary();
}
