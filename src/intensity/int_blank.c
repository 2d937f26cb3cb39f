/* src/intensity/int_blank.c: no contours inside the intensity filter's areas when they are
 * written as water (301 or 302; ih_int_blank, include/isohyp/intensity.h), as the map run
 * does for the lidar's own water (src/water/wat_run.c's mask): the cells of the contour
 * method's surface whose centres lie inside the areas (ih_rings_mark, the scanline fill
 * of src/vector/vec_mask.c), grown by `grow` cells (3 x 3 dilations, ih_grid_morph3) so
 * that a contour traced between two cell centres outside an area's simplified, rounded
 * outline does not reach into it, are set to NaN. */
#include <math.h>
#include <stdlib.h>

#include "isohyp/intensity.h"
#include "isohyp/las.h"
#include "isohyp/vector.h"

ih_status ih_int_blank(const ih_veg_polygons *ip, int grow, ih_raster *r, size_t *cells, ih_error *err) {
  size_t n = r->nx * r->ny, blanked = 0;
  if (cells) *cells = 0;
  if (!ip->count || !n) return IH_OK;
  uint8_t *m = calloc(n, 1), *t = malloc(n);
  if (!m || !t) {
    free(m);
    free(t);
    return ih_fail(err, IH_ERR_NOMEM, "intensity filter: out of memory for a mask of %zu cells", n);
  }
  ih_status st = IH_OK;
  for (size_t k = 0; k < ip->count && !st; k++)
    st = ih_rings_mark(ip->items[k].ring_n, ip->items[k].rings, ip->items[k].xy, r, m, err);
  for (int k = 0; k < grow && !st; k++) {
    ih_grid_morph3(m, t, r->nx, r->ny, 1);
    uint8_t *s = m;
    m = t;
    t = s;
  }
  for (size_t k = 0; k < n && !st; k++)
    if (m[k]) {
      blanked += !isnan(r->z[k]);
      r->z[k] = NAN;
    }
  free(m);
  free(t);
  if (st) ih_error_prefix(err, "intensity filter: ");
  else if (cells) *cells = blanked;
  return st;
}
