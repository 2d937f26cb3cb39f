/* src/vector/vec_mask.c: the cells of a raster whose centres lie inside the vector areas of
 * one code (ih_vec_blank, include/isohyp/vector.h): the map run blanks the vector water
 * (301) so that no contour is drawn inside it, as it does for the lidar's water. A scanline
 * fill with the even-odd rule over all rings of a polygon (holes stay out), per row the
 * crossings of the rings' edges with the row's centre line, sorted: O(rows x edges +
 * cells) for each polygon, over its bounding box only. Written here: it is twenty lines,
 * and GDALRasterizeGeometries would need a dataset around the caller's buffer. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/vector.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

ih_status ih_vec_blank(const ih_vec_set *v, const char *code, ih_raster *r, size_t *cells, ih_error *err) {
  size_t blanked = 0;
  for (size_t k = 0; k < v->count; k++) {
    const ih_vec_feature *f = &v->items[k];
    if (!f->area || strcmp(f->code, code)) continue;
    size_t nv = 0;
    for (size_t q = 0; q < f->rings; q++) nv += f->ring_n[q];
    double *xs = malloc((nv + 1) * sizeof *xs);
    if (!xs) return ih_fail(err, IH_ERR_NOMEM, "vector data: out of memory");
    /* rows whose centre y lies within the polygon's box */
    double rlo = floor((r->y0 - f->box[3]) / r->dy - 0.5), rhi = ceil((r->y0 - f->box[1]) / r->dy - 0.5);
    if (rlo < 0) rlo = 0;
    if (rhi > (double)r->ny - 1) rhi = (double)r->ny - 1;
    for (double row = rlo; row <= rhi; row++) {
      double y = r->y0 - (row + 0.5) * r->dy;
      size_t nx = 0;
      const double *xy = f->xy;
      for (size_t q = 0; q < f->rings; q++) {
        size_t n = f->ring_n[q];
        for (size_t i = 0; i + 1 < n; i++) {
          double x1 = xy[2 * i], y1 = xy[2 * i + 1], x2 = xy[2 * i + 2], y2 = xy[2 * i + 3];
          if ((y1 > y) != (y2 > y)) xs[nx++] = x1 + (y - y1) * (x2 - x1) / (y2 - y1);
        }
        xy += 2 * n;
      }
      qsort(xs, nx, sizeof *xs, cmp_double);
      for (size_t i = 0; i + 1 < nx; i += 2) { /* cells with centres in [xs[i], xs[i+1]) */
        double c0 = ceil((xs[i] - r->x0) / r->dx - 0.5), c1 = ceil((xs[i + 1] - r->x0) / r->dx - 0.5) - 1;
        if (c0 < 0) c0 = 0;
        if (c1 > (double)r->nx - 1) c1 = (double)r->nx - 1;
        for (double c = c0; c <= c1; c++) {
          float *z = &r->z[(size_t)row * r->nx + (size_t)c];
          if (!isnan(*z)) blanked++;
          *z = NAN;
        }
      }
    }
    free(xs);
  }
  if (cells) *cells = blanked;
  return IH_OK;
}
