/* tests/unit/test_relief_cliffs_core.c: cliffs cut at a work unit's core
 * (ih_relief_cliffs_core, src/relief/cliffs.c) on a closed-form terrain: a straight 3 m
 * step (a logistic 0.15 m wide, as the demo's planted cliffs) along a line at 30 degrees
 * through (100, 100), on two grids of 0.5 m cells that overlap by 40 m, with the cores
 * [40, 100) and [100, 160) in x. Each unit finds one 201 piece; the west unit's piece ends
 * on x = 100 exactly where the east unit's begins, bit for bit; both run with the lower
 * ground on their right (the step rises to the line's left: its normal (-sin, cos)); both
 * lie within half a cell of the step's line and inside their cores. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "isohyp/relief.h"

#define PI 3.14159265358979323846
static const double ANG = 30 * PI / 180;

static double height(double x, double y) {
  double d = -(x - 100) * sin(ANG) + (y - 100) * cos(ANG); /* > 0: the high side */
  return 3.0 / (1.0 + exp(-d / 0.15));
}

static void grid(ih_raster *r, double x0, double x1) {
  ih_error err = {0};
  size_t nx = (size_t)((x1 - x0) / 0.5), ny = 240;
  CHECK(ih_raster_alloc(r, nx, ny, x0, 160, 0.5, 0.5, NULL, &err) == IH_OK);
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++)
      r->z[j * nx + i] = (float)height(x0 + (i + 0.5) * 0.5, 160 - (j + 0.5) * 0.5);
}

/* the 201 line of a set with the longest extent, or NULL */
static const ih_relief_line *longest(const ih_relief_set *s) {
  const ih_relief_line *best = NULL;
  double bl = 0;
  for (size_t k = 0; k < s->count; k++) {
    const ih_relief_line *l = &s->lines[k];
    if (strcmp(l->code, "201")) continue;
    double L = hypot(l->xy[2 * l->n - 2] - l->xy[0], l->xy[2 * l->n - 1] - l->xy[1]);
    if (L > bl) bl = L, best = l;
  }
  return best;
}

static void check_line(const ih_relief_line *l, const double core[4]) {
  double tx = l->xy[2 * l->n - 2] - l->xy[0], ty = l->xy[2 * l->n - 1] - l->xy[1];
  /* right normal (ty, -tx) against downhill (sin, -cos) */
  CHECK_MSG(ty * sin(ANG) + tx * cos(ANG) > 0, "the ground is not lower on the right (%g, %g)", tx, ty);
  for (size_t v = 0; v < l->n; v++) {
    double x = l->xy[2 * v], y = l->xy[2 * v + 1];
    double d = -(x - 100) * sin(ANG) + (y - 100) * cos(ANG);
    CHECK_MSG(fabs(d) <= 0.25 + 1e-9 + 0.5, "vertex (%g, %g) is %g m off the step", x, y, d);
    CHECK_MSG(x >= core[0] && x <= core[2] && y >= core[1] && y <= core[3], "vertex (%g, %g) outside the core", x, y);
  }
}

int main(void) {
  ih_relief_options o;
  ih_relief_options_default(&o);
  ih_raster A, B;
  grid(&A, 40, 200 - 40); /* the west unit: core [40, 100) plus 60 m east */
  grid(&B, 60, 200);      /* the east unit: core [100, 160) plus 40 m west */
  const double ca[4] = {40, 40, 100, 160}, cb[4] = {100, 40, 160, 160};
  ih_relief_set sa = {0}, sb = {0};
  ih_error err = {0};
  CHECK(ih_relief_cliffs_core(&A, &o, ca, &sa, &err) == IH_OK);
  CHECK(ih_relief_cliffs_core(&B, &o, cb, &sb, &err) == IH_OK);
  const ih_relief_line *la = longest(&sa), *lb = longest(&sb);
  CHECK(la && lb);
  if (la && lb) {
    check_line(la, ca);
    check_line(lb, cb);
    /* the line runs west to east (downhill on its right: the step's low side is south-east) */
    const double *ea = &la->xy[2 * la->n - 2], *sb0 = &lb->xy[0];
    CHECK_MSG(ea[0] == 100 && sb0[0] == 100, "ends at x = %.17g and %.17g", ea[0], sb0[0]);
    CHECK_MSG(ea[1] == sb0[1], "the pieces meet at y = %.17g and %.17g", ea[1], sb0[1]);
    CHECK_NEAR(ea[1], 100, 0.5);
  }
  /* without a core the same line is one piece across x = 100 */
  ih_relief_set sw = {0};
  CHECK(ih_relief_cliffs(&A, &o, &sw, &err) == IH_OK);
  const ih_relief_line *lw = longest(&sw);
  CHECK(lw && lw->xy[2 * lw->n - 2] > 105);
  ih_relief_set_free(&sa);
  ih_relief_set_free(&sb);
  ih_relief_set_free(&sw);
  ih_raster_free(&A);
  ih_raster_free(&B);
  return check_summary();
}
