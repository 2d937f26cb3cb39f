/* tests/unit/contour_util.h: what the contour tests share besides test_util.h (whose
 * make_grid samples the synthetic DEMs): a few geometric helpers. Header-only (static functions). */
#ifndef IH_TESTS_CONTOUR_UTIL_H
#define IH_TESTS_CONTOUR_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "isohyp/contour.h"
#include "isohyp/raster.h"
#include "unit/test_util.h"

/* Keep float values at least 1e-5 away from every level they are not exactly at
 * (gdal_contour moves values within 1e-6 of a level; isohyp only exact ones). */
static inline void keep_off_levels(ih_raster *r, double base, double iv) {
  for (size_t q = 0; q < r->nx * r->ny; q++) {
    float v = r->z[q];
    if (isnan(v)) continue;
    double k = floor((v - base) / iv + 0.5), L = base + k * iv;
    if (v != L && fabs(v - L) < 1e-5) r->z[q] = (float)(L + (v > L ? 2e-5 : -2e-5));
  }
}

/* A deterministic pseudo-random number in [0, 1). */
static inline double urand(uint64_t *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

/* Twice the signed area of a closed line (positive: anticlockwise, x east / y north). */
static inline double ring_area2(const ih_polyline *l) {
  double a = 0;
  for (size_t k = 0; k + 1 < l->n; k++)
    a += l->xy[2 * k] * l->xy[2 * k + 3] - l->xy[2 * k + 2] * l->xy[2 * k + 1];
  return a;
}

static inline double seg_dist(double px, double py, double ax, double ay, double bx, double by) {
  double vx = bx - ax, vy = by - ay, wx = px - ax, wy = py - ay;
  double vv = vx * vx + vy * vy, t = vv > 0 ? (wx * vx + wy * vy) / vv : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  return hypot(wx - t * vx, wy - t * vy);
}

/* The deep copy of a set (the simplifier works in place). */
static inline ih_contour_set copy_set(const ih_contour_set *s) {
  ih_contour_set c = *s;
  size_t nv = ih_contour_set_vertices(s);
  c.lines = malloc((s->count ? s->count : 1) * sizeof *c.lines);
  c.pool_ = malloc((nv ? nv : 1) * 2 * sizeof(double));
  if (!c.lines || !c.pool_) exit(1);
  double *d = c.pool_;
  for (size_t i = 0; i < s->count; i++) {
    c.lines[i] = s->lines[i];
    c.lines[i].xy = d;
    for (size_t k = 0; k < 2 * s->lines[i].n; k++) d[k] = s->lines[i].xy[k];
    d += 2 * s->lines[i].n;
  }
  return c;
}

#endif
