/* src/intensity/int_run.c: the lidar-intensity filter (ih_int_run, include/isohyp/
 * intensity.h; thesis figure 5.10): single ground returns counted per cell in one pass
 * (ih_las_each_point), the cells where most are in range closed, sieved and traced by
 * the vegetation stage's own steps (ih_veg_sieve, ih_veg_polygonize: GDALPolygonize,
 * GEOS simplification), with the other cells as a second class so that holes are holes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/intensity.h"
#include "isohyp/las.h"

enum { PICKED = 1, OTHER = 2 };

void ih_int_options_default(ih_int_options *o) {
  memset(o, 0, sizeof *o);
  o->lo = 0;
  o->hi = 6000; /* the darkest tenth of a 16-bit scale (src/pipeline/options.c) */
  o->cell = 2;
  o->min_area = 64;
  o->simplify = 1;
}

typedef struct int_pass {
  size_t nx, ny;
  double x0, y0, cell, lo, hi;
  uint32_t *n, *in;
  size_t singles, picked;
} int_pass;

static void count(void *user, const ih_point *p) {
  int_pass *c = user;
  if (p->classification != 2 || (p->flags & 4u) || p->number_of_returns > 1) return;
  double fx = (p->x - c->x0) / c->cell, fy = (c->y0 - p->y) / c->cell;
  if (!(fx >= 0 && fy >= 0 && fx < (double)c->nx && fy < (double)c->ny)) return;
  size_t k = (size_t)fy * c->nx + (size_t)fx;
  c->n[k]++;
  c->singles++;
  if (p->intensity >= c->lo && p->intensity <= c->hi) {
    c->in[k]++;
    c->picked++;
  }
}

ih_status ih_int_run(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                     double unit_to_metre, const ih_int_options *o, ih_veg_polygons *out,
                     size_t *singles, size_t *picked, ih_error *err) {
  memset(out, 0, sizeof *out);
  *singles = *picked = 0;
  if (!(o->lo >= 0 && o->hi >= o->lo))
    return ih_fail(err, IH_ERR_ARG, "intensity filter: the range %g..%g is empty", o->lo, o->hi);
  if (!(o->cell > 0) || !(o->min_area >= 0))
    return ih_fail(err, IH_ERR_ARG, "intensity filter: cell %g m and min-area %g m² must be > 0 and >= 0",
                   o->cell, o->min_area);
  double u2m = unit_to_metre > 0 ? unit_to_metre : 1;
  double cell = o->cell / u2m;
  size_t nx = (size_t)ceil((double)dem->nx * dem->dx / cell), ny = (size_t)ceil((double)dem->ny * dem->dy / cell);
  size_t n = nx * ny;
  if (!n) return IH_OK;
  int_pass c = {nx, ny, dem->x0, dem->y0, cell, o->lo, o->hi, calloc(n, 4), calloc(n, 4), 0, 0};
  uint8_t *g = calloc(n, 1), *t = malloc(n);
  ih_status st = IH_OK;
  if (!c.n || !c.in || !g || !t) st = ih_fail(err, IH_ERR_NOMEM, "intensity filter: out of memory for %zu cells", n);
  ih_las_open_options lo = {.threads = o->threads,
                            .skip = IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE |
                                    IH_SKIP_GPS_TIME | IH_SKIP_RGB | IH_SKIP_NIR |
                                    IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET};
  ih_las_box_of_grid(&lo, dem->x0, dem->y0, cell, nx, ny); /* only what the grid places */
  for (size_t f = 0; f < n_inputs && !st; f++)
    if ((st = ih_las_each_point(inputs[f], &lo, count, &c, err))) ih_error_prefix(err, "intensity filter: ");
  *singles = c.singles;
  *picked = c.picked;
  size_t sel = 0;
  if (!st) {
    for (size_t j = 0; j < ny; j++) /* a cell without single ground returns: its 3 x 3 window */
      for (size_t i = 0; i < nx; i++) {
        size_t k = j * nx + i;
        uint64_t sn = c.n[k], si = c.in[k];
        if (!sn)
          for (long dj = -1; dj <= 1; dj++)
            for (long di = -1; di <= 1; di++) {
              long a = (long)i + di, b = (long)j + dj;
              if (a < 0 || b < 0 || a >= (long)nx || b >= (long)ny) continue;
              sn += c.n[(size_t)b * nx + (size_t)a];
              si += c.in[(size_t)b * nx + (size_t)a];
            }
        g[k] = sn && 2 * si >= sn;
      }
    ih_grid_morph3(g, t, nx, ny, 1);
    ih_grid_morph3(t, g, nx, ny, 0);
    for (size_t j = 0; j < ny; j++) /* the DEM's cell under each cell's centre: no data stays none */
      for (size_t i = 0; i < nx; i++) {
        size_t di = (size_t)(((double)i + 0.5) * cell / dem->dx), dj = (size_t)(((double)j + 0.5) * cell / dem->dy);
        int data = di < dem->nx && dj < dem->ny && !ih_raster_missing(dem, dem->z[dj * dem->nx + di]);
        size_t k = j * nx + i;
        g[k] = g[k] ? PICKED : data ? OTHER : 0;
      }
    double min_cells[IH_VEG_CLASSES] = {0};
    min_cells[PICKED] = min_cells[OTHER] = o->min_area / (o->cell * o->cell);
    if ((st = ih_veg_sieve(g, nx, ny, min_cells, err))) ih_error_prefix(err, "intensity filter: ");
    for (size_t k = 0; k < n && !st; k++) sel += g[k] == PICKED;
  }
  if (!st && sel) {
    ih_veg_rasters geo = {.nx = nx, .ny = ny, .x0 = dem->x0, .y0 = dem->y0, .cell = cell};
    ih_veg_options vo;
    ih_veg_options_default(&vo);
    vo.simplify = o->simplify;
    ih_veg_polygons all;
    if ((st = ih_veg_polygonize(g, &geo, u2m, &vo, &all, err))) ih_error_prefix(err, "intensity filter: ");
    else {
      size_t w = 0;
      for (size_t k = 0; k < all.count; k++) {
        if (all.items[k].cls == PICKED) all.items[w++] = all.items[k];
        else {
          free(all.items[k].ring_n);
          free(all.items[k].xy);
        }
      }
      all.count = w;
      memset(all.area_m2, 0, sizeof all.area_m2);
      all.area_m2[PICKED] = (double)sel * o->cell * o->cell;
      *out = all;
    }
  }
  free(c.n);
  free(c.in);
  free(g);
  free(t);
  return st;
}
