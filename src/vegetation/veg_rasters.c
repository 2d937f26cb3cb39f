/* src/vegetation/veg_rasters.c: every return's height above the DEM, counted into the
 * vegetation rasters (include/isohyp/vegetation.h, step 1).
 *
 * The files are streamed point by point (ih_las_each_point, src/lidar/las_each_point.c),
 * so the points are never held;
 * memory is the rasters (a fixed number of counters a cell) beside the DEM. The height
 * above ground is the point's z minus the DEM interpolated bilinearly between the four
 * cell centres around it (nearest defined centre where one of them is missing;
 * ih_raster_bilinear, src/dem/raster_sample.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/las.h"
#include "isohyp/vegetation.h"


void ih_veg_rasters_free(ih_veg_rasters *r) {
  if (!r) return;
  uint32_t **c[] = {&r->n_all,   &r->n_ground,       &r->n_under,         &r->n_low,
                    &r->n_tall_low, &r->n_below,     &r->n_first,         &r->n_first_canopy,
                    &r->n_first_of_many, &r->n_single, &r->n_water};
  for (size_t k = 0; k < sizeof c / sizeof *c; k++) free(*c[k]);
  free(r->canopy);
  memset(r, 0, sizeof *r);
}

static ih_status alloc_rasters(ih_veg_rasters *r, ih_error *err) {
  size_t n = r->nx * r->ny;
  uint32_t **c[] = {&r->n_all,   &r->n_ground,       &r->n_under,         &r->n_low,
                    &r->n_tall_low, &r->n_below,     &r->n_first,         &r->n_first_canopy,
                    &r->n_first_of_many, &r->n_single, &r->n_water};
  for (size_t k = 0; k < sizeof c / sizeof *c; k++)
    if (!(*c[k] = calloc(n, sizeof(uint32_t)))) return ih_fail(err, IH_ERR_NOMEM, "vegetation: out of memory for %zu cells", n);
  if (!(r->canopy = malloc(n * sizeof(float))))
    return ih_fail(err, IH_ERR_NOMEM, "vegetation: out of memory for %zu cells", n);
  for (size_t k = 0; k < n; k++) r->canopy[k] = NAN;
  return IH_OK;
}

/* One return counted into the rasters (read_file's ih_las_each_point callback). */
typedef struct veg_pass {
  const ih_raster *dem;
  ih_veg_rasters *r;
  double u2m, g, ul, uh, ll, lh, cm, inv; /* band limits in the DEM's units; 1 / cell */
} veg_pass;

static void count_point(void *user, const ih_point *p) {
  veg_pass *v = user;
  const double g = v->g, ul = v->ul, uh = v->uh, ll = v->ll, lh = v->lh, cm = v->cm,
               inv = v->inv, u2m = v->u2m;
  const ih_raster *dem = v->dem;
  ih_veg_rasters *r = v->r;
  int c = p->classification;
  if (c == 7 || c == 18 || c == 6 || (p->flags & 4u)) return; /* noise, buildings, withheld */
  double fx = (p->x - r->x0) * inv, fy = (r->y0 - p->y) * inv;
  if (!(fx >= 0 && fy >= 0 && fx < (double)r->nx && fy < (double)r->ny)) return;
  size_t k = (size_t)fy * r->nx + (size_t)fx;
  if (c == 9) {
    r->n_water[k]++;
    return;
  }
  double zg = ih_raster_bilinear(dem, p->x, p->y);
  if (isnan(zg)) return;
  double hag = p->z - zg;
  r->n_all[k]++;
  r->points++;
  if (c != 2) r->non_ground++;
  if (hag < g) r->n_ground[k]++;
  else r->above_ground++;
  if (hag >= ul && hag < uh) r->n_under[k]++;
  if (hag >= ll && hag < lh) r->n_low[k]++;
  if (hag >= uh && hag < lh) r->n_tall_low[k]++;
  if (hag < lh) r->n_below[k]++;
  int first = p->return_number <= 1;
  if (first) {
    r->n_first[k]++;
    if (hag >= cm) r->n_first_canopy[k]++;
    if (p->number_of_returns > 1) r->n_first_of_many[k]++;
    else r->n_single[k]++;
  }
  float hm = (float)(hag * u2m);
  if (isnan(r->canopy[k]) || hm > r->canopy[k]) r->canopy[k] = hm > 0 ? hm : 0;
}

static ih_status read_file(const char *path, const ih_raster *dem, double u2m,
                           const ih_veg_options *o, ih_veg_rasters *r, ih_error *err) {
  ih_las_open_options lo = {.threads = o->threads,
                            .skip = IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE |
                                    IH_SKIP_GPS_TIME | IH_SKIP_RGB | IH_SKIP_NIR |
                                    IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET | IH_SKIP_INTENSITY};
  veg_pass v = {.dem = dem, .r = r, .u2m = u2m, .g = o->ground_max / u2m,
                .ul = o->under_lo / u2m, .uh = o->under_hi / u2m, .ll = o->low_lo / u2m,
                .lh = o->low_hi / u2m, .cm = o->canopy_min / u2m, .inv = 1.0 / r->cell};
  /* only the points that count_point can place (its raster, widened by a cell) */
  ih_las_box_of_grid(&lo, r->x0, r->y0, r->cell, r->nx, r->ny);
  ih_status st = ih_las_each_point(path, &lo, count_point, &v, err);
  return st ? ih_error_prefix(err, "vegetation: ") : IH_OK;
}

ih_status ih_veg_rasters_build(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                               double unit_to_metre, const ih_veg_options *o,
                               ih_veg_rasters *out, ih_error *err) {
  memset(out, 0, sizeof *out);
  ih_status st = ih_veg_options_check(o, err);
  if (st) return st;
  double u2m = unit_to_metre > 0 ? unit_to_metre : 1;
  out->cell = o->cell / u2m;
  out->x0 = dem->x0;
  out->y0 = dem->y0;
  out->nx = (size_t)ceil(dem->nx * dem->dx / out->cell - 1e-9);
  out->ny = (size_t)ceil(dem->ny * dem->dy / out->cell - 1e-9);
  if (!out->nx || !out->ny) return ih_fail(err, IH_ERR_ARG, "vegetation: empty DEM");
  if ((st = alloc_rasters(out, err))) {
    ih_veg_rasters_free(out);
    return st;
  }
  for (size_t f = 0; f < n_inputs && !st; f++) st = read_file(inputs[f], dem, u2m, o, out, err);
  if (st) ih_veg_rasters_free(out);
  return st;
}
