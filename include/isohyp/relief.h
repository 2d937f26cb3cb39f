/* isohyp/relief.h: the rock and relief stage of the base map, from the DEM alone: cliffs
 * (ISOM 2017-2 201 impassable cliff, 202 cliff) as long oriented lines, boulders (204
 * boulder, 205 large boulder) as points, and the magnetic north lines (601) across the map.
 *
 * Cliffs (src/relief/cliffs.c). A cliff is where the ground drops by more than a height
 * threshold over a short distance, more than the slope of the ground around it explains.
 * At every DEM cell, along the downhill direction n of the local gradient:
 *   drop   = z(p - r n) - z(p + r n)            the fall over the short baseline 2r
 *   around = z(p - 3r n) - z(p + 3r n) - drop   the fall over the 4r of ground either side
 *   excess = drop - around / 2                  the fall the surrounding slope does not explain
 * r is cliff_reach (1.5 m: a 3 m baseline, which at 0.5 to 1 m cells spans the face of a
 * steep cliff and a cell either side). This is Karttapullautin's rule in another form:
 * KP marks a cliff where two ground points close together differ by more than cliff2
 * (1.15 m) or cliff3 (2.0 m), with the limits raised in steep terrain; here the limit on
 * the raw drop rises by exactly the fall of the surrounding slope over the same distance,
 * so a uniform slope of any steepness gives no cliff, and a step of height H on a slope
 * still reads as H. A cell is a cliff cell where excess >= cliff_small, the face is steep
 * (a gradient of at least 1, 45 degrees, or, on a coarse DEM that cannot show that, 80 %
 * of what its central differences over two cells make of a vertical step of cliff_small)
 * and its gradient magnitude is a local maximum along n (Canny's non-maximum suppression: one cell wide
 * lines at the steepest part of the face). Cliff cells are chained through their 8
 * neighbours into lines, chains whose ends lie within two cells with the same downhill
 * side are joined, and the lines are simplified (Douglas-Peucker, half a cell). A line
 * is 201 where the median excess of its cells is >= cliff_large, else 202; lines shorter
 * than cliff_min_length are dropped, and so are lines curled around a small bump (their
 * vertices span less than 0.45 of their length: more than about three quarters of a
 * circle, the flank of a knoll or a boulder, which the knoll and boulder symbols show).
 * Every line is drawn with the downhill side on its
 * right (Mapper's 201 and 202.2 put their tags on the right of the drawing direction: the
 * tag elements point to +y of the symbol, which is the right-hand side on Mapper's y-down
 * paper).
 *
 * Boulders (src/relief/boulders.c): small, steep, isolated bumps. At a cell that is the
 * highest within boulder_reach / 2 (1.5 m) around it, a plane is fitted (least squares) to
 * the DEM on a ring of radius boulder_reach (3.5 m, 24 samples): h, the cell's height above
 * that plane, must be >= boulder_min (1.0 m: ISOM 2017-2 204 "should be higher than 1 m");
 * the ground must have come back to the plane at 2 m (every sample of a ring of radius
 * 4/7 of boulder_reach, 2 m, less than half of h above it: the bump is at most about 4 m across, a boulder's
 * size, not a knoll's flank or the top of a cliff), and the outer ring must be smooth
 * about its plane (RMS residual under h / 4). h >= boulder_large (2.0 m: ISOM 205 "should
 * be more than 2 m high") makes a 205, else a 204. Bumps within boulder_clear (5 m) of a
 * knoll dot that the cartography stage made (the caller passes their points) are left to
 * the knoll: one landform, one symbol. ISOM 206 (gigantic boulder, an area) is not made.
 *
 * North lines (src/relief/north_lines.c): straight lines along magnetic north, spaced
 * north_spacing apart on the ground (ISOM 2017-2 601: 20 mm at 1:15000, 300 m on the
 * ground; 30 mm at 1:10000, the same 300 m), one through the map's reference point and
 * the others at multiples of the spacing east and west of it, clipped to the DEM's
 * extent.
 *
 * Units: the DEM's (ground units; options in metres are converted by the caller).
 * Ownership: ih_relief_set_free frees a set. Thread-safe (no global state).
 */
#ifndef ISOHYP_RELIEF_H
#define ISOHYP_RELIEF_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_relief_options {
  int cliffs;              /* 1: find cliffs (default) */
  double cliff_small;      /* 1.15 m: Karttapullautin's cliff2, above ISOM 202's 1 m minimum */
  double cliff_large;      /* 2.0 m: Karttapullautin's cliff3, drawn as 201 impassable */
  double cliff_reach;      /* 1.5 m: half the short baseline */
  double cliff_min_length; /* 9 m: ISOM 2017-2 201/202 minimum length 0.6 mm, footprint 9 m */
  int boulders;            /* 1: find boulders (default) */
  double boulder_min;      /* 1.0 m: ISOM 2017-2 204 */
  double boulder_large;    /* 2.0 m: ISOM 2017-2 205 */
  double boulder_reach;    /* 3.5 m: the ring the ground plane is fitted on, clear of a
                              boulder 1-3 m across and of the DEM's smoothing of it */
  double boulder_clear;    /* 5 m: no boulder this close to a knoll dot (a 109 dot is
                              0.5 mm, 7.5 m across at 1:15000: they would touch) */
  int north_lines;         /* 1: draw 601 magnetic north lines (default) */
  double north_spacing;    /* 300 m: ISOM 2017-2 601 */
} ih_relief_options;

void ih_relief_options_default(ih_relief_options *o);

typedef struct ih_relief_line {
  const char *code; /* "201", "202" or "601", a static string */
  size_t n;         /* vertices, >= 2 */
  double *xy;       /* 2n coordinates, owned by the set; cliffs: downhill on the right */
  double height;    /* cliffs: the median excess drop of its cells; 0 otherwise */
} ih_relief_line;

typedef struct ih_relief_point {
  const char *code; /* "204" or "205" */
  double x, y;
  double height;    /* above the fitted ground plane */
} ih_relief_point;

typedef struct ih_relief_set {
  size_t count, capacity;
  ih_relief_line *lines;
  size_t npoints, pcapacity;
  ih_relief_point *points;
} ih_relief_set;

void ih_relief_set_free(ih_relief_set *s);

/* Cliff lines of the DEM, appended to out (which may hold lines already; zero it for a
 * new set). IH_ERR_ARG for options out of range (small and large > 0, reach and
 * min length >= 0), IH_ERR_NOMEM. A cliff_large below cliff_small makes every line 201. */
ih_status ih_relief_cliffs(const ih_raster *dem, const ih_relief_options *o, ih_relief_set *out,
                           ih_error *err);

/* As ih_relief_cliffs, for a plan's work unit: every line is cut at the box core (minx,
 * miny, maxx, maxy) before its simplification, by ih_contours_cut_box (isohyp/cluster.h),
 * so that a cliff crossing a core edge ends there at the same point in both units, for
 * the merge to join (src/cluster/merge_join.c); pieces keep the whole line's code, height
 * and downhill side. */
ih_status ih_relief_cliffs_core(const ih_raster *dem, const ih_relief_options *o, const double core[4],
                                ih_relief_set *out, ih_error *err);

/* Boulders of the DEM, appended to out->points. avoid: n_avoid points (x, y pairs) of
 * landforms already on the map (knoll dots), none within boulder_clear of them.
 * IH_ERR_ARG for options out of range (heights and reach > 0, clear >= 0), IH_ERR_NOMEM. */
ih_status ih_relief_boulders(const ih_raster *dem, const ih_relief_options *o,
                             const double *avoid, size_t n_avoid, ih_relief_set *out,
                             ih_error *err);

/* North lines across the DEM's extent: lines along the direction that is magnetic north,
 * grivation_deg clockwise of grid north, through (ref_x, ref_y) and every spacing east and
 * west of it, clipped to the extent of dem; appended to out as "601". */
ih_status ih_relief_north_lines(const ih_raster *dem, double ref_x, double ref_y,
                                double grivation_deg, double spacing, ih_relief_set *out,
                                ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
