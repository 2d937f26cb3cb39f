/* src/lidar/las_each_point.c: one streamed pass over a LAS/LAZ file's points
 * (ih_las_each_point): open, read raw records in blocks, decode each (ih_las_point_decode,
 * LAS 1.4 R15) and hand it to the caller, so that the stages that only count points into
 * grids (the density, vegetation, building and water stages) share one loop and never
 * hold the points. The loop is ih_las_stream's (src/lidar/las_cache.c), so that within a
 * map run every pass after the first streams the points from the run's point cache. */
#include "isohyp/las.h"
#include "isohyp/las_cache.h"

typedef struct each_point {
  ih_las_point_fn fn;
  void *user;
} each_point;

static ih_status each_block(void *user, const ih_point *pts, size_t n, ih_error *err) {
  (void)err;
  each_point *e = user;
  for (size_t i = 0; i < n; i++) e->fn(e->user, &pts[i]);
  return IH_OK;
}

/* through ih_las_stream (src/lidar/las_cache.c): a map run's point cache serves it */
ih_status ih_las_each_point(const char *path, const ih_las_open_options *opts,
                            ih_las_point_fn fn, void *user, ih_error *err) {
  each_point e = {fn, user};
  return ih_las_stream(path, opts, each_block, &e, err);
}

void ih_las_box_of_grid(ih_las_open_options *opts, double x0, double y0, double cell, size_t nx,
                        size_t ny) {
  opts->has_bbox = 1;
  opts->bbox[0] = x0 - cell;
  opts->bbox[1] = y0 - ((double)ny + 1) * cell;
  opts->bbox[2] = x0 + ((double)nx + 1) * cell;
  opts->bbox[3] = y0 + cell;
}
