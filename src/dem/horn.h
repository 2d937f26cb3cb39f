/* src/dem/horn.h: Horn's (1981) 3 x 3 gradient of a raster cell, the one estimate behind
 * the hillshade (hillshade.c) and the slope (slope.c), as gdaldem uses it: with the
 * neighbours a b c / d e f / g h k (north row first),
 *   p = dz/dx = ((c + 2f + k) − (a + 2d + g)) / (8 dx),
 *   q = dz/dy = ((a + 2b + c) − (g + 2h + k)) / (8 dy)   (y to the north).
 * Private to src/dem. */
#ifndef IH_DEM_HORN_H
#define IH_DEM_HORN_H

#include <stddef.h>

#include "isohyp/raster.h"

/* Cell i of row j (rows n, m, s: j − 1, j, j + 1; 1 <= i < nx − 1) into *p, *q. Returns 0
 * when any of the nine cells is missing (nothing written), 1 otherwise. */
static inline int ih__horn_gradient(const ih_raster *r, const float *n, const float *m, const float *s,
                                    size_t i, double inv8dx, double inv8dy, double *p, double *q) {
  float a = n[i - 1], b = n[i], c = n[i + 1], d = m[i - 1], e = m[i], f = m[i + 1], g = s[i - 1],
        h = s[i], k = s[i + 1];
  if (ih_raster_missing(r, a) || ih_raster_missing(r, b) || ih_raster_missing(r, c) ||
      ih_raster_missing(r, d) || ih_raster_missing(r, e) || ih_raster_missing(r, f) ||
      ih_raster_missing(r, g) || ih_raster_missing(r, h) || ih_raster_missing(r, k))
    return 0;
  *p = (((double)c + 2.0 * f + k) - ((double)a + 2.0 * d + g)) * inv8dx;
  *q = (((double)a + 2.0 * b + c) - ((double)g + 2.0 * h + k)) * inv8dy;
  return 1;
}

#endif
