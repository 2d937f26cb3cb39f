/* src/lidar/las_each_point.c: one streamed pass over a LAS/LAZ file's points
 * (ih_las_each_point): open, read raw records in blocks, decode each (ih_las_point_decode,
 * LAS 1.4 R15) and hand it to the caller, so that the stages that only count points into
 * grids (the density, vegetation, building and water stages) share one loop and never
 * hold the points. */
#include <stdlib.h>

#include "isohyp/las.h"

#define EACH_POINT_BLOCK 65536

ih_status ih_las_each_point(const char *path, const ih_las_open_options *opts,
                            ih_las_point_fn fn, void *user, ih_error *err) {
  ih_las_reader *rd;
  ih_status st = ih_las_open(path, opts, &rd, err);
  if (st) return st;
  const ih_las_header *h = ih_las_get_header(rd);
  size_t rl = h->record_length;
  uint8_t *buf = malloc((size_t)EACH_POINT_BLOCK * rl);
  if (!buf) {
    ih_las_close(rd);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  }
  for (;;) {
    size_t got = 0;
    if ((st = ih_las_read_records(rd, buf, EACH_POINT_BLOCK, &got, err)) || !got) break;
    for (size_t i = 0; i < got; i++) {
      ih_point p;
      ih_las_point_decode(h, buf + i * rl, &p);
      fn(user, &p);
    }
  }
  free(buf);
  ih_las_close(rd);
  return st;
}

void ih_las_box_of_grid(ih_las_open_options *opts, double x0, double y0, double cell, size_t nx,
                        size_t ny) {
  opts->has_bbox = 1;
  opts->bbox[0] = x0 - cell;
  opts->bbox[1] = y0 - ((double)ny + 1) * cell;
  opts->bbox[2] = x0 + ((double)nx + 1) * cell;
  opts->bbox[3] = y0 + cell;
}
