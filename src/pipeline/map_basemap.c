/* src/pipeline/map_basemap.c: the base map of the thesis's figure 5.10 in the map file:
 * the thin, dense contours a mapper takes into the field beside the cartographic ones.
 * They are the raw isolines of the true DEM (the Sibson DEM, before any contour method
 * and without the water blanking of the map's contours: the helper shows the surface as
 * the lidar gave it), traced by the contour stage (src/contour, marching squares) and
 * simplified as the map's contours are (topology-preserving RDP), under the helper symbol
 * 101.2 (src/map/isom.c: Mapper's is_helper_symbol, never printed, and hidden until the
 * mapper shows it). tests/map/test_map_basemap.sh counts and measures them against
 * gdal_contour on the same DEM. */
#include "pipeline/map_layers.h"

#include <stdlib.h>

#include "isohyp/contour.h"

ih_status ih__map_basemap(const ih_raster *dem, double interval, double base, double simplify,
                          ih_map *map, size_t *count, ih_error *err) {
  *count = 0;
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = interval;
  co.base = base;
  ih_contour_set cs = {0};
  ih_status st = ih_contours_extract(dem, &co, &cs, err);
  if (st) return ih_error_prefix(err, "base map: ");
  ih_simplify_stats ss;
  if (simplify > 0 && (st = ih_contours_simplify(&cs, simplify, &ss, err))) {
    ih_contour_set_free(&cs);
    return ih_error_prefix(err, "base map: ");
  }
  ih_map_vertex *v = NULL;
  size_t cap = 0;
  for (size_t k = 0; k < cs.count && !st; k++) {
    const ih_polyline *l = &cs.lines[k];
    if (l->n > cap) {
      ih_map_vertex *nv = realloc(v, l->n * sizeof *nv);
      if (!nv) {
        st = ih_fail(err, IH_ERR_NOMEM, "base map: out of memory");
        break;
      }
      v = nv;
      cap = l->n;
    }
    for (size_t i = 0; i < l->n; i++) v[i] = (ih_map_vertex){l->xy[2 * i], l->xy[2 * i + 1], 0};
    st = l->closed ? ih_map_add_ring(map, "101.2", v, l->n, err) : ih_map_add_line(map, "101.2", v, l->n, err);
    if (!st) (*count)++;
  }
  free(v);
  ih_contour_set_free(&cs);
  return st;
}
