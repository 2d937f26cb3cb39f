/* isohyp/intensity.h: the lidar-intensity filter of the thesis's figure 5.10 (issue 13
 * item 4): the ground returns whose intensity lies in [lo, hi] mapped to an area symbol
 * the user picks (src/intensity/int_run.c). The thesis maps it to a water symbol;
 * OmapMaker's code defaults to bare rock 214, which isohyp's ISOM 2017-2 symbol set does
 * not have, so the map run offers the area symbols it has (301, 302, 401, 403), default
 * 301 as the thesis, and the filter is off unless asked for (--intensity): intensity
 * is in the sensor's own units and no range fits every survey.
 * Rule: only single ground returns (class 2, return 1 of 1) count. A return of a pulse
 * that was split by vegetation carries only its share of the energy, so its intensity
 * says little about the ground's reflectance; a single return carries all of it. A cell
 * (of `cell` metres) is picked where at least half of its single ground returns lie in
 * the range (a cell with none, under a crown: half of those of its 3 x 3 window); the
 * picked cells are closed once (3 x 3 dilation, erosion) to bridge the
 * cells without such returns, areas and holes under min_area are merged away
 * (ih_veg_sieve), and the rest traced as polygons with holes (ih_veg_polygonize). */
#ifndef ISOHYP_INTENSITY_H
#define ISOHYP_INTENSITY_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"
#include "isohyp/vegetation.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_int_options {
  double lo, hi;    /* the intensity range, the file's own units (0..65535) */
  double cell;      /* m (default 2, the vegetation's cell) */
  double min_area;  /* m², smaller picked areas and holes are merged away (default 64) */
  double simplify;  /* m (default 1) */
  int threads;
} ih_int_options;

void ih_int_options_default(ih_int_options *o);

/* The picked areas as polygons (every item's cls is 1); *singles: the single ground
 * returns seen, *picked: those in range. */
ih_status ih_int_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_int_options *o, ih_veg_polygons *out,
                     size_t *singles, size_t *picked, ih_error *err);

/* No contours in the filter's areas where they are water (301, 302): every cell of r whose
 * centre lies inside one of ip's polygons, grown by `grow` cells, is set to NaN (the map
 * run's surface; src/intensity/int_blank.c); *cells (may be NULL): how many were not NaN. */
ih_status ih_int_blank(const ih_veg_polygons *ip, int grow, ih_raster *r, size_t *cells, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
