/* isohyp/water.h: water from lidar as ISOM 2017-2 301 areas (uncrossable body of water,
 * issue 13 item 3): the returns classified 9 (water, ASPRS LAS 1.4 R15 table 17) marked on
 * the DEM's own grid (src/lidar/las_class_grid.c), closed twice (3 x 3 dilations then
 * erosions: the gaps between the sparse returns off a water surface), areas and islands
 * smaller than min_area merged into their neighbour (ih_veg_sieve), and traced as
 * polygons with holes, simplified and rounded (ih_veg_polygonize). The grid is the DEM's
 * so that the cells under water (ih_wat_set.mask) are the ones the map run blanks before
 * the contours are traced: no contour is drawn inside water.
 * min_area default 64 m²: ISOM 2017-2's smallest water area, 0.55 mm x 0.55 mm at
 * 1:15000 (8 m x 8 m; the full-colour minimum of 302; 1:10000 maps are enlarged, so the
 * ground figure holds).
 * Lakes without returns (issue 13: "flat areas without returns where a lake is
 * plausible", src/water/wat_gaps.c): areas of the survey with no return at all (class 9
 * aside) that are enclosed by returns (not open to the edge of the data), of at least
 * lake_min_area (default 250 m²), whose rim of ground and water returns is level (the 10th to 90th percentile
 * of its lowest heights near the shore within lake_level_spread) are water too, with a confidence each
 * (ih_wat_lake). A gap that is not level (a data gap on a slope, between flight lines)
 * is left alone.
 * Shallow water (302, src/water/wat_shallow.c): inside the class 9 water, away from the
 * shore, where returns other than the water's (emergent reeds and sedges, stones, mud: up to
 * 2.5 m above the surface) make at least shallow_share (default 0.25) of the returns over a
 * window of 2 m either side; near-infrared lidar does not see the depth, so shallow water
 * is found by what stands in it. The file's header gives the rule and its reasons. */
#ifndef ISOHYP_WATER_H
#define ISOHYP_WATER_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"
#include "isohyp/vegetation.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_wat_options {
  double min_area; /* m², smaller water areas (and islands) are merged away (default 64) */
  double simplify; /* outline simplification tolerance, m (default 1) */
  int threads;     /* LAZ decoding */
  int lakes;       /* 1 (default): also lakes without returns (wat_gaps.c) */
  double lake_level_spread; /* m, the most a lake's rim heights may spread (10th to 90th
                               percentile; default 0.3) */
  double lake_min_area;     /* m², the least area of a lake without returns (default 250) */
  int shallow;              /* 1 (default): shallow water (302) inside the class 9 water */
  double shallow_share;     /* the least share of emergent returns (default 0.25) */
  /* Seams (set by the map run, not options): the returns' density that sizes the opening
   * is measured per block of lake_block_cells DEM cells a side from the grid's corner (the
   * DEM's tiles, whose cells are the same in every run that holds them), 0: over the whole
   * grid; and in a plan's work unit (lake_unit > 0: the plan's unit side, overlap and grid
   * origin, CRS units) a hole is judged only when it and its rim lie within the extent of
   * every unit whose core it meets, so that every such unit judges it alike. */
  int lake_block_cells;
  double lake_unit, lake_overlap, lake_origin[2];
} ih_wat_options;

/* One lake found where the survey has no returns (wat_gaps.c). */
typedef struct ih_wat_lake {
  double x, y;          /* a cell of it, CRS units */
  double area_m2;       /* its no-return area */
  double level;         /* the median height of its rim (the water level), DEM units */
  double rim_spread_m;  /* 10th to 90th percentile of the rim heights */
  double rim_intensity; /* median intensity of the rim's single ground returns over that
                           of the whole survey's (< 1: darker shore, wet ground); 0 when
                           the rim has none */
  double confidence;    /* 0..1: 0.5 for an enclosed level gap, up to 0.3 more the more
                           level it is, 0.2 more when the shore is dark (rim_intensity
                           < 0.8); a heuristic, not a calibrated probability */
} ih_wat_lake;

void ih_wat_options_default(ih_wat_options *o);

typedef struct ih_wat_set {
  ih_veg_polygons polygons; /* items of cls 1: 301 areas with their holes; cls 3: 302 */
  uint8_t *mask;            /* dem nx x ny: 1 under water or within `simplify` of it */
  size_t class9;            /* class 9 returns seen */
  double area_m2;           /* the water's area before simplification (302 included) */
  size_t shallow_areas;     /* 302 areas (wat_shallow.c) */
  double shallow_area_m2;   /* their area before simplification */
  size_t shallow_emergent;  /* emergent returns seen in the water */
  size_t lakes;             /* lakes without returns found (wat_gaps.c) */
  ih_wat_lake *lake;
  size_t gaps_not_level;    /* enclosed no-return areas left out as not level */
  size_t gaps_too_large;    /* a work unit's holes left unjudged: they reach past the extent
                               of a unit whose core they meet (ih_wat_options.lake_unit) */
} ih_wat_set;

ih_status ih_wat_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_wat_options *o, ih_wat_set *out,
                     ih_error *err);
void ih_wat_set_free(ih_wat_set *s);

#ifdef __cplusplus
}
#endif
#endif
