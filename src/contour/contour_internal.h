/* src/contour/contour_internal.h: what the contour module's files share inside the library:
 * the GeoJSON writer (contour_geojson.c) for contour_ogr.c, the .omap reader
 * (contour_read.c) for its fuzz target, and the segment clip that contour_read.c and the
 * score's sites.c use. */
#ifndef IH_CONTOUR_INTERNAL_H
#define IH_CONTOUR_INTERNAL_H

#include "isohyp/contour.h"

/* Write the set as GeoJSON to `file` (the temporary name; `path` is the final name, for
 * messages). contour_geojson.c. */
ih_status ih__contours_write_geojson_file(const ih_contour_set *set, const char *file,
                                          const char *path, const char *crs_wkt, ih_error *err);

/* ih_contours_read on the bytes data[0..size) of an OpenOrienteering Mapper file (.omap
 * or .xmap XML) named `name` (for messages), for the fuzz target fuzz/fuzz_omap.c. */
ih_status ih__omap_contours_parse(const char *data, size_t size, const char *name,
                                  const ih_raster *dem, double interval, double base,
                                  ih_contour_set *out, ih_contour_read_stats *stats,
                                  ih_error *err);

/* ih_contours_simplify without dropping the lines under epsilon (simplify.c): the
 * incremental scorer keeps every raw line next to its simplified one and leaves the
 * small ones out of its view with ih__polyline_below_tolerance, the same rule. */
ih_status ih__contours_rdp(ih_contour_set *set, double epsilon, ih_simplify_stats *stats,
                           ih_error *err);
/* 1 when the line's extent (the diagonal of its bounding box) is under epsilon > 0: a
 * speck, not a contour (simplify.c; always 0 for epsilon <= 0). */
int ih__polyline_below_tolerance(const ih_polyline *line, double epsilon);

/* Liang–Barsky: the part [*t0, *t1] of the segment (x0, y0) + t·(dx, dy), t in [0, 1],
 * inside xmin <= x <= xmax, ymin <= y <= ymax. Returns 0 when no part is inside. */
static inline int ih_clip_segment(double x0, double y0, double dx, double dy, double xmin,
                                  double xmax, double ymin, double ymax, double *t0,
                                  double *t1) {
  double p[4] = {-dx, dx, -dy, dy};
  double q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
  double a = 0, b = 1;
  for (int e = 0; e < 4; e++) {
    if (p[e] == 0) {
      if (q[e] < 0) return 0;
    } else {
      double r = q[e] / p[e];
      if (p[e] < 0) {
        if (r > b) return 0;
        if (r > a) a = r;
      } else {
        if (r < a) return 0;
        if (r < b) b = r;
      }
    }
  }
  *t0 = a;
  *t1 = b;
  return 1;
}

#endif
