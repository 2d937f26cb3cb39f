/* src/water/wat_run.c: the water stage (ih_wat_run, include/isohyp/water.h): class 9
 * returns on the DEM's grid, closed, sieved to ISOM 2017-2's minimum area and traced as
 * polygons with holes by the vegetation stage's own steps (ih_veg_sieve, ih_veg_polygonize:
 * GDALPolygonize, GEOS simplification, Chaikin), with land as a second class so that
 * islands are holes. The lakes without returns (wat_gaps.c) are marked first, on the same
 * grid, and go through the same steps, and so does the shallow water (302, wat_shallow.c)
 * found inside the class 9 water, as a third class. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/las.h"
#include "isohyp/water.h"
#include "water/wat_internal.h"

enum { WATER = IH__WAT_WATER, LAND = IH__WAT_LAND, SHALLOW = IH__WAT_SHALLOW };

void ih_wat_options_default(ih_wat_options *o) {
  memset(o, 0, sizeof *o);
  o->min_area = 64;
  o->simplify = 1;
  o->lakes = 1;
  o->lake_level_spread = 0.3;
  o->lake_min_area = 250;
  o->shallow = 1;
  o->shallow_share = 0.25;
}

void ih_wat_set_free(ih_wat_set *s) {
  if (!s) return;
  ih_veg_polygons_free(&s->polygons);
  free(s->mask);
  free(s->lake);
  memset(s, 0, sizeof *s);
}

ih_status ih_wat_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_wat_options *o, ih_wat_set *out,
                     ih_error *err) {
  memset(out, 0, sizeof *out);
  if (!(o->min_area >= 0)) return ih_fail(err, IH_ERR_ARG, "water: min-area %g m² must be >= 0", o->min_area);
  double u2m = unit_to_metre > 0 ? unit_to_metre : 1;
  size_t nx = dem->nx, ny = dem->ny, n = nx * ny;
  double cell = dem->dx;
  if (!n) return IH_OK;
  uint8_t *g = calloc(n, 1), *t = malloc(n);
  if (!g || !t) {
    free(g);
    free(t);
    return ih_fail(err, IH_ERR_NOMEM, "water: out of memory for %zu cells", n);
  }
  ih_status st = IH_OK;
  if (o->lakes && (st = ih__wat_gap_lakes(inputs, n_inputs, dem, u2m, o, g, out, err))) {
    free(g);
    free(t);
    ih_wat_set_free(out);
    return st;
  }
  for (size_t f = 0; f < n_inputs && !st; f++)
    if ((st = ih_las_class_grid(inputs[f], o->threads, 9, g, nx, ny, dem->x0, dem->y0, cell,
                                &out->class9, err)))
      ih_error_prefix(err, "water: ");
  if (st || (!out->class9 && !out->lakes)) {
    free(g);
    free(t);
    if (st) ih_wat_set_free(out);
    return st;
  }
  for (int k = 0; k < 2; k++) ih_grid_morph3(g, t, nx, ny, 1), memcpy(g, t, n);
  for (int k = 0; k < 2; k++) ih_grid_morph3(g, t, nx, ny, 0), memcpy(g, t, n);
  for (size_t k = 0; k < n; k++) /* no data: neither water nor land */
    g[k] = ih_raster_missing(dem, dem->z[k]) ? (g[k] ? WATER : 0) : (g[k] ? WATER : LAND);
  if (o->shallow && out->class9 && (st = ih__wat_shallow(inputs, n_inputs, dem, u2m, o, g, out, err))) {
    free(g);
    free(t);
    ih_wat_set_free(out);
    return st;
  }
  double cells = o->min_area / (u2m * u2m) / (cell * cell);
  double min_cells[IH_VEG_CLASSES] = {0};
  min_cells[WATER] = min_cells[LAND] = min_cells[SHALLOW] = cells;
  if ((st = ih_veg_sieve(g, nx, ny, min_cells, err))) ih_error_prefix(err, "water: ");
  size_t wet = 0, shallow = 0;
  for (size_t k = 0; k < n && !st; k++) wet += g[k] == WATER || g[k] == SHALLOW, shallow += g[k] == SHALLOW;
  out->area_m2 = (double)wet * cell * cell * u2m * u2m;
  out->shallow_area_m2 = (double)shallow * cell * cell * u2m * u2m;
  if (!st && wet) {
    ih_veg_rasters geo = {.nx = nx, .ny = ny, .x0 = dem->x0, .y0 = dem->y0, .cell = cell};
    ih_veg_options vo;
    ih_veg_options_default(&vo);
    vo.simplify = o->simplify;
    ih_veg_polygons all;
    if ((st = ih_veg_polygonize(g, &geo, u2m, &vo, &all, err))) ih_error_prefix(err, "water: ");
    else { /* keep the water; the land polygons are dropped */
      size_t w = 0;
      for (size_t k = 0; k < all.count; k++) {
        if (all.items[k].cls == WATER || all.items[k].cls == SHALLOW) {
          out->shallow_areas += all.items[k].cls == SHALLOW;
          all.items[w++] = all.items[k];
        }
        else {
          free(all.items[k].ring_n);
          free(all.items[k].xy);
        }
      }
      all.count = w;
      memset(all.area_m2, 0, sizeof all.area_m2);
      all.area_m2[WATER] = out->area_m2 - out->shallow_area_m2;
      all.area_m2[SHALLOW] = out->shallow_area_m2;
      out->polygons = all;
    }
  }
  if (!st && wet) { /* the mask: water grown by the simplification tolerance and a cell */
    for (size_t k = 0; k < n; k++) g[k] = g[k] == WATER || g[k] == SHALLOW;
    int grow = (int)ceil(o->simplify / u2m / cell) + 1;
    for (int k = 0; k < grow; k++) ih_grid_morph3(g, t, nx, ny, 1), memcpy(g, t, n);
    out->mask = g;
    g = NULL;
  }
  free(g);
  free(t);
  if (st) ih_wat_set_free(out);
  return st;
}
