/* src/lidar/las_class_grid.c: the returns of one ASPRS class (LAS 1.4 R15 table 17) marked
 * in a 0/1 grid (ih_las_class_grid), streamed through ih_las_each_point, and the 3 x 3
 * dilation / erosion that closes such a grid (ih_grid_morph3).
 * Shared by the buildings (class 6, src/buildings) and water (class 9, src/water) stages.
 * The reader is restricted to the grid's box (ih_las_restrict), so only the points it can
 * hold are handed out. */
#include <stdlib.h>

#include "isohyp/las.h"

typedef struct class_grid {
  int cls;
  uint8_t *g;
  size_t nx, ny;
  double x0, y0, cell;
  size_t *seen;
} class_grid;

static void mark(void *user, const ih_point *p) {
  class_grid *c = user;
  if (p->classification != c->cls || (p->flags & 4u)) return;
  double fx = (p->x - c->x0) / c->cell, fy = (c->y0 - p->y) / c->cell;
  if (!(fx >= 0 && fy >= 0 && fx < (double)c->nx && fy < (double)c->ny)) return;
  c->g[(size_t)fy * c->nx + (size_t)fx] = 1;
  (*c->seen)++;
}

ih_status ih_las_class_grid(const char *path, int threads, int cls, uint8_t *g, size_t nx,
                            size_t ny, double x0, double y0, double cell, size_t *seen,
                            ih_error *err) {
  ih_las_open_options lo = {.threads = threads,
                            .skip = IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE |
                                    IH_SKIP_GPS_TIME | IH_SKIP_RGB | IH_SKIP_NIR |
                                    IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET | IH_SKIP_INTENSITY};
  /* only the points that mark can place (the grid, widened by a cell) */
  ih_las_box_of_grid(&lo, x0, y0, cell, nx, ny);
  class_grid c = {cls, g, nx, ny, x0, y0, cell, seen};
  return ih_las_each_point(path, &lo, mark, &c, err);
}

void ih_grid_morph3(const uint8_t *in, uint8_t *out, size_t nx, size_t ny, int dilate) {
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      int v = dilate ? 0 : 1;
      for (int dj = -1; dj <= 1; dj++)
        for (int di = -1; di <= 1; di++) {
          long a = (long)i + di, b = (long)j + dj;
          int x = a >= 0 && b >= 0 && a < (long)nx && b < (long)ny ? in[(size_t)b * nx + (size_t)a] != 0 : 0;
          if (dilate) v |= x;
          else v &= x;
        }
      out[j * nx + i] = (uint8_t)v;
    }
}
