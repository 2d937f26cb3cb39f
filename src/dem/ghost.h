/* src/dem/ghost.h: ghost points at the corners of a work unit (thesis §3.1, §2.5.3.4):
 * four points, one at each corner of the tile including its overlap, each given the
 * inverse-distance-weighted (power 2) mean height of the four real points nearest to
 * that corner, so that Sibson's Z0 is defined over the whole unit. A corner that
 * coincides with a real point takes that point's height. */
#ifndef IH_DEM_GHOST_H
#define IH_DEM_GHOST_H

#include <stddef.h>

#include "dem/point_bins.h"

/* corners[k] for k = 0..3: (x0,y0), (x1,y0), (x1,y1), (x0,y1). Needs n >= 1. */
void ih__ghost_corners(const ih_bin_point *pts, size_t n, double x0, double y0, double x1, double y1,
                       ih_bin_point corners[4]);

#endif
