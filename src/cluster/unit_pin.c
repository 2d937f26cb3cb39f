/* src/cluster/unit_pin.c: the cells a plan's unit takes from its finished neighbours
 * (include/isohyp/cluster.h, ih_unit_pin), so that naive and optimize, whose result
 * depends on a whole mosaic window, join across unit edges (issue 14, item 3; the
 * in-memory mosaic's freezing of the thesis §4.1.2, src/method/mosaic.c, one level up:
 * units instead of windows, waves instead of rings). Written here: it is isohyp's own
 * work-unit scheme.
 *
 * The rule. Let Z(X) be the cells within Chebyshev distance D of unit X's core (its core
 * dilated by D = core_whole + 2 cells) and, for a cell c, X(c) the unit of the earliest
 * wave with c in Z(X). X(c) is unique: two units of one wave are at least one unit apart
 * (wave = (i mod 2) + 2 (j mod 2)), and 2 D < unit is checked. A unit U pins every cell c
 * of its grid with X(c) an earlier-wave 8-neighbour of U to that neighbour's surface.tif
 * value, weight 1; beyond Z of its earlier neighbours the weight falls with the smooth
 * step 3u² − 2u³ over `blend` cells (u = 1 − (d − D) / blend, d the distance to the
 * nearest earlier neighbour's core) towards that neighbour's values. X(c) never pins c
 * (no earlier unit holds it in its Z), so every unit Y with c in Z(Y) has X(c)'s value
 * at c: either Y is X(c), or Y is later and copied it (the cores of X(c) and Y are within
 * 2 D < unit of each other: 8-neighbours). Hence, within D of a shared core edge both
 * units have the same surface: the marching-squares cells across the edge, and the
 * closed rings smaller than core_whole that the cut keeps whole by their centre's core
 * (ih_contours_cut_box; such a ring lies within core_whole of every core it meets), are
 * the same in both, and the cut pieces end at the same points.
 * A unit reads only units of earlier waves, which are finished before its wave starts,
 * and none of its own wave: the result does not depend on the order within a wave.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "base/ih_base.h"
#include "isohyp/cluster.h"
#include "isohyp/raster.h"

/* Chebyshev distance from (x, y) to the box b; 0 inside or on it. */
static double box_dist(const double b[4], double x, double y) {
  double dx = x < b[0] ? b[0] - x : x > b[2] ? x - b[2] : 0;
  double dy = y < b[1] ? b[1] - y : y > b[3] ? y - b[3] : 0;
  return dx > dy ? dx : dy;
}

ih_status ih_unit_pin(void *user, const ih_raster *dem, float *value, float *weight, ih_error *err) {
  const ih_unit_pin_ctx *ctx = user;
  const ih_plan *p = ctx->plan;
  const ih_plan_unit *u = &p->units[ctx->id];
  const double D = ctx->depth + 2 * dem->dx, B = ctx->blend_cells * dem->dx;
  if (!(2 * D < p->unit))
    return ih_fail(err, IH_ERR_ARG,
                   "unit %s: the frozen band (%g m each side of an edge) is too wide for units of %g m",
                   u->name, D, p->unit);
  const ih_plan_unit *E[8];
  ih_raster R[8];
  int n = 0;
  ih_status st = IH_OK;
  for (size_t k = 0; k < u->n_neighbours && n < 8; k++) {
    const ih_plan_unit *e = &p->units[u->neighbours[k]];
    if (e->wave >= u->wave) continue;
    char path[4200];
    snprintf(path, sizeof path, "%s/%s/surface.tif", ctx->plan_dir, e->dir);
    struct stat sb;
    if (stat(path, &sb)) {
      st = ih_fail(err, IH_ERR_IO,
                   "unit %s (wave %d) needs its neighbour %s (wave %d) done first: no %s", u->name,
                   u->wave, e->name, e->wave, path);
      break;
    }
    if ((st = ih_raster_read(path, 1, &R[n], err))) {
      ih_error_prefix(err, "unit %s, its neighbour's surface: ", u->name);
      break;
    }
    double fx = (R[n].x0 - dem->x0) / dem->dx, fy = (dem->y0 - R[n].y0) / dem->dy;
    if (fabs(R[n].dx - dem->dx) > 1e-9 * dem->dx || fabs(R[n].dy - dem->dy) > 1e-9 * dem->dy ||
        fabs(fx - round(fx)) > 1e-6 || fabs(fy - round(fy)) > 1e-6) {
      ih_raster_free(&R[n]);
      st = ih_fail(err, IH_ERR_ARG, "%s: not on unit %s's grid (cells of %g m from %.17g, %.17g)", path,
                   u->name, dem->dx, dem->x0, dem->y0);
      break;
    }
    E[n++] = e;
  }
  for (size_t iy = 0; !st && n && iy < dem->ny; iy++)
    for (size_t ix = 0; ix < dem->nx; ix++) {
      double x = dem->x0 + ((double)ix + 0.5) * dem->dx, y = dem->y0 - ((double)iy + 0.5) * dem->dy;
      int best = -1, near = -1;
      double dnear = INFINITY;
      for (int k = 0; k < n; k++) {
        double d = box_dist(E[k]->core, x, y);
        if (d <= D && (best < 0 || E[k]->wave < E[best]->wave)) best = k;
        if (d < dnear || (d == dnear && E[k]->wave < E[near]->wave)) dnear = d, near = k;
      }
      int k = best >= 0 ? best : near;
      double w = 1;
      if (best < 0) {
        double t = B > 0 ? 1 - (dnear - D) / B : 0;
        if (!(t > 0)) continue;
        w = t * t * (3 - 2 * t);
      }
      const ih_raster *r = &R[k];
      double cx = floor((x - r->x0) / r->dx), cy = floor((r->y0 - y) / r->dy);
      if (cx < 0 || cy < 0 || cx >= (double)r->nx || cy >= (double)r->ny) continue;
      float v = r->z[(size_t)cy * r->nx + (size_t)cx];
      if (isnan(v)) continue;
      value[iy * dem->nx + ix] = v;
      weight[iy * dem->nx + ix] = (float)w;
    }
  for (int k = 0; k < n; k++) ih_raster_free(&R[k]);
  return st;
}
