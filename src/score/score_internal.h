/* src/score/score_internal.h: what the score module's files share: the interpolation
 * sites (contour vertices + ghosts) on the integer frame, their triangulation and
 * gradients (sites.c), and the two evaluators of Sibson's Z1 on the grid (interp.c).
 *
 * The integer frame: pixel (i, j) of T (row j from the north) has its centre at
 * X = i * IH_SC_UNITS, Y = (ny - 1 - j) * IH_SC_UNITS (y grows north, so "right of the
 * direction of travel" means the same as in map coordinates). One unit is dx /
 * IH_SC_UNITS map units. */
#ifndef IH_SCORE_INTERNAL_H
#define IH_SCORE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "contour/contour_internal.h" /* ih_clip_segment */
#include "isohyp/contour.h"
#include "isohyp/raster.h"
#include "isohyp/score.h"
#include "isohyp/tin.h"

#define IH_SC_UNITS 500

typedef struct sc_sites {
  size_t n;        /* sites of the triangulation (after merging duplicates) */
  ih_tin *tin;
  size_t nx, ny;   /* the grid */
  double unit;     /* map units per integer unit */
  int32_t W, H;    /* the frame: [0, W] x [0, H] */
  int32_t *x, *y;  /* per site (tin numbering) */
  double *z;       /* value */
  double *gx, *gy; /* gradient in z per integer unit */
  /* triangles in a half-edge layout: triangle t has half-edges 3t..3t+2, tv[h] the site
   * it starts from (counter-clockwise), adj[h] the opposite half-edge or -1 on the hull,
   * and cx, cy, r2 the circumcircle (integer-frame doubles). */
  size_t ntri;
  int32_t *tv, *adj;
  double *cx, *cy, *r2;
  /* cells whose centre is a site: a bit per cell, and the (cell, site) pairs sorted by
   * cell (few: the ghosts and vertices that round onto a centre); see sc_site_at */
  uint8_t *site_bits;
  int64_t *site_cells; /* cell << 32 | site */
  size_t nsite_cells;
  /* sites on each side of the frame, sorted along it: 0 south (Y=0, by X), 1 north
   * (Y=H, by X), 2 west (X=0, by Y), 3 east (X=W, by Y) */
  int32_t *side[4];
  size_t nside[4];
} sc_sites;

/* The sites from n points (frame integers, inside [0, W] x [0, H] of an nx x ny grid;
 * the four corners must be among them so that the hull is the frame), values z and
 * gradients (gx, gy) in z per unit: triangulated, duplicates merged to the first. S is
 * zeroed first; on failure it is freed. */
ih_status ih__sc_sites_init(sc_sites *S, size_t nx, size_t ny, double unit, size_t n,
                            const int32_t *ix, const int32_t *iy, const double *z, const double *gx,
                            const double *gy, ih_error *err);

/* The site at the centre of cell c, or -1. */
static inline int32_t sc_site_at(const sc_sites *S, size_t c) {
  if (!(S->site_bits[c >> 3] >> (c & 7) & 1)) return -1;
  size_t lo = 0, hi = S->nsite_cells;
  while (lo < hi) {
    size_t mid = (lo + hi) / 2;
    size_t mc = (size_t)(S->site_cells[mid] >> 32);
    if (mc < c) lo = mid + 1;
    else hi = mid;
  }
  return (int32_t)(S->site_cells[lo] & 0xffffffff);
}

/* Build the sites of contour set C on T's grid (see score.h for the rules); min_slope in z
 * per map unit. S is zeroed first; free with ih__sc_sites_free. */
ih_status ih__sc_sites_build(const ih_raster *T, const ih_contour_set *C, double min_slope,
                             sc_sites *S, ih_error *err);
void ih__sc_sites_free(sc_sites *S);

/* Z1 from natural-neighbour data at q (integer frame): k sites with normalised weights w
 * and distances d (units). A d of 0 returns that site's value. */
double ih__sc_z1(const sc_sites *S, size_t k, const int32_t *site, const double *w, const double *d,
                 double qx, double qy);

/* Z1 at every cell of the grid into out (nx*ny). exact: ih_tin_natural_neighbors per cell.
 * mask (NULL: all cells) selects the cells to evaluate; the others are left alone.
 * *fallbacks (may be NULL) receives the number of cells the fast path handed to the exact
 * query. */
ih_status ih__sc_interp_grid(const sc_sites *S, int exact, const uint8_t *mask, double *out,
                             size_t *fallbacks, ih_error *err);

/* C(A): contours of A (T's grid; NULL: T itself) at o's levels, simplified by o->simplify. */
ih_status ih__sc_contours_of(const ih_raster *T, const float *A, const ih_score_options *o,
                             ih_contour_set *C, ih_error *err);

/* Validate T and the options; fill *min_slope. */
ih_status ih__sc_check(const ih_raster *T, const ih_score_options *o, double *min_slope,
                       ih_error *err);

#endif
