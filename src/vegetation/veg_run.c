/* src/vegetation/veg_run.c: the vegetation stage in one call (ih_veg_run,
 * include/isohyp/vegetation.h): rasters, classes, polygons; a file with no returns above
 * the ground gives no polygons and a note, not an error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/vegetation.h"

ih_status ih_veg_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_veg_options *o, ih_veg_polygons *out,
                     char *note, size_t note_size, ih_error *err) {
  return ih_veg_run_keep(inputs, n_inputs, dem, unit_to_metre, o, out, note, note_size, NULL, err);
}

ih_status ih_veg_run_keep(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                          double unit_to_metre, const ih_veg_options *o, ih_veg_polygons *out,
                          char *note, size_t note_size, ih_veg_rasters *keep, ih_error *err) {
  memset(out, 0, sizeof *out);
  if (keep) memset(keep, 0, sizeof *keep);
  if (note && note_size) note[0] = '\0';
  ih_veg_rasters r;
  ih_status st = ih_veg_rasters_build(inputs, n_inputs, dem, unit_to_metre, o, &r, err);
  if (st) return st;
  if (r.above_ground == 0 || r.non_ground == 0) {
    if (note && note_size)
      snprintf(note, note_size, "%s%s: no returns above the ground%s: the map has no vegetation",
               inputs[0], n_inputs > 1 ? " and the others" : "",
               r.non_ground == 0 ? " (only ground, class 2)" : "");
    ih_veg_rasters_free(&r);
    return IH_OK;
  }
  uint8_t *cls = malloc(r.nx * r.ny);
  if (!cls) {
    ih_veg_rasters_free(&r);
    return ih_fail(err, IH_ERR_NOMEM, "vegetation: out of memory");
  }
  st = ih_veg_classify(&r, unit_to_metre, o, cls, err);
  if (!st) st = ih_veg_polygonize(cls, &r, unit_to_metre, o, out, err);
  free(cls);
  if (!st && keep)
    *keep = r;
  else
    ih_veg_rasters_free(&r);
  return st;
}
