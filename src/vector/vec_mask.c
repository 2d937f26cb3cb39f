/* src/vector/vec_mask.c: the cells of a raster whose centres lie inside the vector areas of
 * one code (ih_vec_blank, include/isohyp/vector.h): the map run blanks the vector water
 * (301) so that no contour is drawn inside it, as it does for the lidar's water. A scanline
 * fill with the even-odd rule over all rings of a polygon (holes stay out), per row the
 * crossings of the rings' edges with the row's centre line, sorted: O(rows x edges +
 * cells) for each polygon, over its bounding box only (ih_rings_mark, also used for the
 * intensity filter's water areas, src/intensity/int_blank.c). Written here: it is twenty lines,
 * and GDALRasterizeGeometries would need a dataset around the caller's buffer. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/vector.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

ih_status ih_rings_mark(const size_t *ring_n, size_t rings, const double *xy, const ih_raster *r,
                        uint8_t *mask, ih_error *err) {
  size_t nv = 0;
  double box[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  const double *p = xy;
  for (size_t q = 0; q < rings; q++)
    for (size_t i = 0; i < ring_n[q]; i++, p += 2, nv++) {
      if (p[0] < box[0]) box[0] = p[0];
      if (p[1] < box[1]) box[1] = p[1];
      if (p[0] > box[2]) box[2] = p[0];
      if (p[1] > box[3]) box[3] = p[1];
    }
  if (!nv) return IH_OK;
  double *xs = malloc((nv + 1) * sizeof *xs);
  if (!xs) return ih_fail(err, IH_ERR_NOMEM, "out of memory for a polygon's %zu vertices", nv);
  /* rows whose centre y lies within the polygon's box */
  double rlo = floor((r->y0 - box[3]) / r->dy - 0.5), rhi = ceil((r->y0 - box[1]) / r->dy - 0.5);
  if (rlo < 0) rlo = 0;
  if (rhi > (double)r->ny - 1) rhi = (double)r->ny - 1;
  for (double row = rlo; row <= rhi; row++) {
    double y = r->y0 - (row + 0.5) * r->dy;
    size_t nx = 0;
    const double *rp = xy;
    for (size_t q = 0; q < rings; q++) {
      size_t n = ring_n[q];
      for (size_t i = 0; i + 1 < n; i++) {
        double x1 = rp[2 * i], y1 = rp[2 * i + 1], x2 = rp[2 * i + 2], y2 = rp[2 * i + 3];
        if ((y1 > y) != (y2 > y)) xs[nx++] = x1 + (y - y1) * (x2 - x1) / (y2 - y1);
      }
      rp += 2 * n;
    }
    qsort(xs, nx, sizeof *xs, cmp_double);
    for (size_t i = 0; i + 1 < nx; i += 2) { /* cells with centres in [xs[i], xs[i+1]) */
      double c0 = ceil((xs[i] - r->x0) / r->dx - 0.5), c1 = ceil((xs[i + 1] - r->x0) / r->dx - 0.5) - 1;
      if (c0 < 0) c0 = 0;
      if (c1 > (double)r->nx - 1) c1 = (double)r->nx - 1;
      for (double c = c0; c <= c1; c++) mask[(size_t)row * r->nx + (size_t)c] = 1;
    }
  }
  free(xs);
  return IH_OK;
}

ih_status ih_vec_blank(const ih_vec_set *v, const char *code, ih_raster *r, size_t *cells, ih_error *err) {
  size_t blanked = 0, n = r->nx * r->ny;
  uint8_t *mask = NULL;
  for (size_t k = 0; k < v->count; k++) {
    const ih_vec_feature *f = &v->items[k];
    if (!f->area || strcmp(f->code, code)) continue;
    if (!mask && !(mask = calloc(n ? n : 1, 1))) return ih_fail(err, IH_ERR_NOMEM, "vector data: out of memory");
    ih_status st = ih_rings_mark(f->ring_n, f->rings, f->xy, r, mask, err);
    if (st) {
      free(mask);
      ih_error_prefix(err, "vector data: ");
      return st;
    }
  }
  for (size_t k = 0; mask && k < n; k++)
    if (mask[k]) {
      if (!isnan(r->z[k])) blanked++;
      r->z[k] = NAN;
    }
  free(mask);
  if (cells) *cells = blanked;
  return IH_OK;
}
