/* src/carto/carto_internal.h: what the files of the cartography stage share: the
 * reusable Bezier-fitting workspace (bezier.c), ring geometry (geom.c) and the
 * interior-pixel scan (geom.c). Not part of the public API. */
#ifndef IH_CARTO_INTERNAL_H
#define IH_CARTO_INTERNAL_H

#include <math.h>
#include <stddef.h>

#include "base/ih_base.h"
#include "isohyp/carto.h"
#include "isohyp/raster.h"

/* ---- bezier.c ---- */

typedef struct ih_bz_pt {
  double x, y;
} ih_bz_pt;

/* A growable vertex list. */
typedef struct ih_vbuf {
  ih_carto_vertex *v;
  size_t n, cap;
} ih_vbuf;

typedef struct ih_bz_stats {
  size_t curves, straights, corners;
} ih_bz_stats;

/* Scratch memory for fitting, reused from line to line (one per thread). */
typedef struct ih_bz_ws {
  size_t cap;
  ih_bz_pt *q;     /* local coordinates of the distinct vertices */
  size_t *orig;    /* q index -> input vertex index */
  ih_bz_pt *r;     /* the unrolled (and rotated) line fitted */
  size_t *rorig;   /* r index -> input vertex index */
  double *s;       /* cumulative arclength along r */
  double *u, *um;  /* curve parameters of the vertices and of the segment midpoints */
  double *turn;    /* turning angle at each vertex of q */
  size_t *brk;     /* breakpoints (corners) */
  size_t stack_cap;
  struct ih_bz_task *stack;
} ih_bz_ws;

void ih__bz_ws_free(ih_bz_ws *ws);

/* Append the fitted spline of one polyline to *out (which it may grow); returns 0 or -1
 * when out of memory. See ih_carto_fit_bezier for the contract. */
int ih__bz_fit(const double *xy, size_t n, int closed, double tol, double corner_angle,
               ih_bz_ws *ws, ih_vbuf *out, ih_bz_stats *st);

/* ---- geom.c ---- */

/* Twice the signed area of the ring xy (n vertices, last == first), anticlockwise
 * positive, computed relative to xy[0] for precision. */
double ih__ring_area2(const double *xy, size_t n);

/* Centroid of the ring (area2 != 0). */
void ih__ring_centroid(const double *xy, size_t n, double *cx, double *cy);

/* 1 when (x, y) is inside the ring (even-odd rule; on the boundary either way). */
int ih__ring_contains(const double *xy, size_t n, double x, double y);

/* A point inside the ring near (cx, cy): (cx, cy) itself when inside, else the middle
 * of the interior span of the horizontal line y = cy nearest to cx (or, should that
 * line miss, the midpoint of the first edge nudged inwards). */
void ih__ring_inside_point(const double *xy, size_t n, double cx, double cy, double *px,
                           double *py);

/* Bilinear DEM value at (x, y) from the 4 surrounding pixel centres; NaN outside the
 * hull of the pixel centres or when one of the 4 is missing. */
double ih__dem_sample(const ih_raster *dem, double x, double y);

/* Calls fn(ctx, i, j) for every pixel (column i, row j) of dem whose centre is inside
 * the ring. Returns 0 or -1 when out of memory. */
typedef void (*ih_pixel_fn)(void *ctx, size_t i, size_t j);
int ih__ring_pixels(const ih_raster *dem, const double *xy, size_t n, ih_pixel_fn fn, void *ctx);

#endif
