/* isohyp/buildings.h: buildings from lidar as ISOM 2017-2 521 areas (issue 13 item 5):
 * the returns classified 6 (building, ASPRS LAS 1.4 R15 table 17) counted into a grid of
 * `cell` metres over the DEM, closed (a 3 x 3 dilation then erosion fills the gaps
 * between scan lines), traced by GDALPolygonize, squared and simplified
 * (src/buildings/bld_square.c: the orientation of the minimum-area rectangle around the
 * outline, then every edge turned parallel or perpendicular to it) and kept when at least
 * min_area (ISOM 2017-2: 0.5 mm x 0.5 mm, 7.5 m x 7.5 m on the ground), or when it
 * reaches the edge of the survey (a DEM cell without data within two grid cells): a
 * building cut by the edge goes on beyond it, and the minimum is the whole building's. Areas inside a
 * building are part of it (ISOM 2017-2: "shall not be mapped"): outlines only, no holes.
 * Where none of the inputs has a class 6 return, the grid is the roofs instead
 * (src/buildings/bld_roofs.c): cells of single returns at least roof_height above the DEM
 * whose 3 x 3 window lies on a plane within roof_rms, with at least roof_single of the
 * returns that high single ones; tree crowns are rough and split pulses. Roofs have no
 * exemption at the edge: a flat patch there is as likely a crown's; and a roof outline
 * under 5 m wide and over 5 times as long as wide is dropped: a bridge, a wall or a
 * flat-topped hedge (the footbridge of pdal_autzen_trim.laz, 3.6 m x 69 m), not a house,
 * which is wider or shorter. The set says
 * which it used (source). Points are streamed in one pass; memory is two bytes a cell of
 * the grid and 44 for the roof detection's moments. */
#ifndef ISOHYP_BUILDINGS_H
#define ISOHYP_BUILDINGS_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ih_bld_source {
  IH_BLD_AUTO = 0,   /* options: class 6 where any input has it, else roofs; a set: none
                        looked for (an empty DEM) */
  IH_BLD_CLASS6 = 1, /* from the class 6 returns */
  IH_BLD_ROOFS = 2   /* from the roofs of single returns (no class 6 in the inputs, or asked) */
} ih_bld_source;

typedef struct ih_bld_options {
  double cell;      /* grid cell, m (default 1) */
  double min_area;  /* m², smaller outlines are dropped (default 56.25) */
  double simplify;  /* tolerance before squaring, m (default 1) */
  ih_bld_source source; /* where from (default IH_BLD_AUTO) */
  double roof_height; /* roofs without class 6: single returns this high above ground, m
                         (default 2) */
  double roof_rms;    /* ... on a plane within this RMS over 3 x 3 cells, m (default 0.15) */
  double roof_single; /* ... and at least this share of the returns that high (default 0.85) */
  int threads;      /* LAZ decoding */
} ih_bld_options;

void ih_bld_options_default(ih_bld_options *o);

typedef struct ih_bld_set {
  size_t count;
  size_t *n;     /* vertices of each outline (closed: last == first) */
  double *xy;    /* all outlines' x, y one after the other, CRS units */
  size_t class6; /* class 6 returns seen */
  ih_bld_source source;
  size_t roof_returns; /* IH_BLD_ROOFS: single returns on the roof cells */
} ih_bld_set;

/* Square one outline (xy: n vertices, closed or not, CRS units) into *out (malloc'ed,
 * closed): returns its vertex count, 0 when no outline is left (fewer than 3 vertices,
 * out of memory). Steps shorter than tol are taken out. Exposed for its test. */
size_t ih_bld_square(const double *xy, size_t n, double tol, double **out);

ih_status ih_bld_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_bld_options *o, ih_bld_set *out,
                     ih_error *err);
void ih_bld_set_free(ih_bld_set *s);

#ifdef __cplusplus
}
#endif
#endif
