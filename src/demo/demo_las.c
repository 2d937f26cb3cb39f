/* src/demo/demo_las.c: the demo terrain's points straight into a LAS file
 * (ih_demo_generate feeding ih_las_writer_add; see isohyp/demo.h). */
#include <math.h>

#include "isohyp/demo.h"

static ih_status to_writer(void *user, const ih_point *pts, size_t n, ih_error *err) {
  return ih_las_writer_add(user, pts, n, err);
}

ih_status ih_demo_write_las(const ih_demo_terrain *t, const char *path,
                            const ih_demo_points_options *popts,
                            const ih_las_writer_options *wopts, uint64_t *written,
                            ih_error *err) {
  if (written) *written = 0;
  const ih_demo_terrain_options *to = ih_demo_terrain_get_options(t);
  ih_las_writer_options wo;
  if (wopts) {
    wo = *wopts;
  } else {
    ih_las_writer_options_default(&wo);
    wo.offset[0] = floor(to->x0 / 1000.0) * 1000.0;
    wo.offset[1] = floor(to->y0 / 1000.0) * 1000.0;
    wo.epsg = to->epsg;
    wo.vertical_epsg = to->vertical_epsg;
  }
  ih_las_writer *w;
  ih_status st = ih_las_writer_open(path, &wo, &w, err);
  if (st) return st;
  st = ih_demo_generate(t, popts, to_writer, w, err);
  if (st) {
    ih_las_writer_abort(w);
    return st;
  }
  uint64_t n = ih_las_writer_count(w);
  st = ih_las_writer_close(w, err);
  if (st == IH_OK && written) *written = n;
  return st;
}
