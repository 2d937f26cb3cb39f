/* src/dem/density.c: the ground-point density of lidar inputs over the area they cover,
 * and the DEM cell size chosen from it when the user sets none (include/isohyp/dem.h,
 * ih_dem_density_measure, ih_dem_res_for_density; issue 16, item 4).
 *
 * Density over the covered area, not the bounding box: a file such as lasR_bcts_1 holds
 * its points in 30-45 % of its rectangle, a tile with two strips of data even less, and
 * the bounding box would call a dense survey sparse. The points of the chosen classes are
 * counted in blocks of 1 m (coarser when the inputs' box would need more than 2^24 blocks),
 * and the counts are merged into blocks of 2, 4, ... 64 m. At each block size b the
 * covered area is the number of blocks holding a point times b², and the density the
 * points over it. Too fine a block calls the space between two points "uncovered" (for
 * points spread at random with density ρ, a block holds none with probability e^(-ρb²));
 * too coarse a block counts the rim around the data as covered. The measure takes the
 * finest block whose occupied blocks hold on average at least 4 points: then under 2 % of
 * the blocks inside the data are empty by chance (λ/(1 − e^−λ) = 4 at λ ≈ 3.92), and the
 * rim is about two point spacings wide. Real gaps (a lake, the space between two strips,
 * the unscanned part of a rectangle) are far larger than that and stay uncovered.
 *
 * The cell size. The thesis (§3.1) grids at 0.5 m as half of 1 m, the smallest feature an
 * orienteering map shows, by the Nyquist-Shannon sampling theorem. The same argument
 * applied to the data: ground points at spacing s = 1/√ρ cannot resolve a feature smaller
 * than about s, so the cell need not be finer than s/2:
 *
 *     res = clamp(0.5 / √ρ, 0.5 m, 4 m), rounded to a multiple of 0.25 m,
 *
 * which gives the thesis's 0.5 m for every survey of 1 point/m² or more (modern ones, and
 * the old national surveys at their densest), 0.75 m at 0.5/m², 1.5 m at 0.1/m² and 3 m at
 * 0.03/m². Finer cells on sparse data add no information: Sibson's Z0 between points
 * metres apart is interpolation across large triangles, and the contours of a fine grid
 * of it follow the triangles' creases, which the score charges as energy. The upper clamp
 * keeps the cells within the gap mask's reach (a cell is kept when a point lies within
 * 10 m; dem.h) and the mapped detail within what a 1:15000 map can still show. The
 * gap mask follows the density too: a cell is missing when no point lies within max_gap
 * (10 m by default), which a survey sparser than about 0.04 points/m² would meet between
 * its own points (at 0.006/m², 15 % of the cells); with res auto, max_gap (and the margin
 * that must hold it) become max(10 m, 2/√ρ), twice the point spacing, beyond which a
 * randomly spread survey leaves a cell uncovered with probability e^(-4π) ≈ 3·10⁻⁶. A
 * real gap, many spacings wide (a lake, the kilometre between two strips), stays empty.
 * The smoothing needs no rule of its own: the normal-field smoothing, the naive correction's
 * radius and the optimiser's radii are all counted in cells, so a coarser cell widens them
 * on the ground in proportion to the point spacing. tests/dem/test_density.sh measures the
 * rule on shared files thinned to 2, 0.5, 0.1 and 0.03 points/m². */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/dem.h"
#include "isohyp/las.h"
#include "isohyp/las_cache.h"

#define DENSITY_MAX_BLOCKS ((size_t)1 << 24)
#define DENSITY_LEVELS 7 /* 1, 2, ... 64 m */
#define DENSITY_MIN_MEAN 4.0

double ih_dem_gap_for_density(double density) {
  if (!(density > 0) || !isfinite(density)) return 10.0;
  double g = 2.0 / sqrt(density);
  return g > 10.0 ? g : 10.0;
}

double ih_dem_res_for_density(double density) {
  if (!(density > 0) || !isfinite(density)) return IH_DEM_RES_MAX_AUTO;
  double r = 0.5 / sqrt(density);
  r = round(r / 0.25) * 0.25;
  if (r < IH_DEM_RES_MIN_AUTO) r = IH_DEM_RES_MIN_AUTO;
  if (r > IH_DEM_RES_MAX_AUTO) r = IH_DEM_RES_MAX_AUTO;
  return r;
}

typedef struct density_pass {
  const uint8_t *classes;
  uint32_t *cnt;
  size_t W, H;
  double bx0, by0, b0;
  uint64_t *points;
} density_pass;

static ih_status count_block(void *user, const ih_point *pts, size_t n, ih_error *err) {
  (void)err;
  density_pass *d = user;
  for (size_t i = 0; i < n; i++) {
    const ih_point *p = &pts[i];
    if (!d->classes[p->classification] || !isfinite(p->x) || !isfinite(p->y)) continue;
    double fx = floor((p->x - d->bx0) / d->b0), fy = floor((p->y - d->by0) / d->b0);
    if (fx < 0 || fy < 0 || fx >= (double)d->W || fy >= (double)d->H) continue; /* outside the header box */
    size_t c = (size_t)fy * d->W + (size_t)fx;
    if (d->cnt[c] < UINT32_MAX) d->cnt[c]++;
    (*d->points)++;
  }
  return IH_OK;
}

ih_status ih_dem_density_measure(const char *const *inputs, size_t n_inputs,
                                 const uint8_t classes[256], double unit_to_metre,
                                 int threads, ih_dem_density *d, ih_error *err) {
  memset(d, 0, sizeof *d);
  if (!n_inputs) return ih_fail(err, IH_ERR_ARG, "no input files");
  const double u2m = unit_to_metre > 0 ? unit_to_metre : 1.0;
  ih_las_open_options lo = {.threads = threads,
                            .skip = IH_SKIP_INTENSITY | IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA |
                                    IH_SKIP_POINT_SOURCE | IH_SKIP_GPS_TIME | IH_SKIP_RGB |
                                    IH_SKIP_NIR | IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET};
  /* the union of the headers' boxes, in CRS units */
  double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
  ih_status st = IH_OK;
  for (size_t k = 0; k < n_inputs && !st; k++) {
    ih_las_reader *r;
    if ((st = ih_las_open(inputs[k], &lo, &r, err))) break;
    const ih_las_header *h = ih_las_get_header(r);
    if (h->point_count) {
      bx0 = fmin(bx0, h->min[0]), by0 = fmin(by0, h->min[1]);
      bx1 = fmax(bx1, h->max[0]), by1 = fmax(by1, h->max[1]);
    }
    ih_las_close(r);
  }
  if (st) return st;
  if (!(bx1 >= bx0) || !(by1 >= by0)) return IH_OK; /* no points at all */
  d->box_m2 = (bx1 - bx0) * (by1 - by0) * u2m * u2m;
  /* base blocks of 1 m, doubled until they fit */
  double b0 = 1.0 / u2m;
  size_t W, H;
  for (;;) {
    W = (size_t)floor((bx1 - bx0) / b0) + 1, H = (size_t)floor((by1 - by0) / b0) + 1;
    if ((double)W * (double)H <= (double)DENSITY_MAX_BLOCKS) break;
    b0 *= 2;
  }
  uint32_t *cnt = calloc(W * H, sizeof *cnt);
  if (!cnt) return ih_fail(err, IH_ERR_NOMEM, "density: out of memory for %zu x %zu blocks", W, H);
  /* through ih_las_stream: a map run's first pass, which its point cache keeps */
  density_pass dp = {classes, cnt, W, H, bx0, by0, b0, &d->points};
  for (size_t k = 0; k < n_inputs && !st; k++) st = ih_las_stream(inputs[k], &lo, count_block, &dp, err);
  if (st || !d->points) {
    free(cnt);
    return st;
  }
  /* merge 2 x 2 blocks level by level, in place: level L's block (x, y) at cnt[y·W + x] */
  size_t w = W, hgt = H;
  double b = b0;
  for (int level = 0; level < DENSITY_LEVELS; level++) {
    size_t occupied = 0;
    for (size_t y = 0; y < hgt; y++)
      for (size_t x = 0; x < w; x++) occupied += cnt[y * W + x] != 0;
    double mean = (double)d->points / (double)occupied;
    d->block_m = b * u2m;
    d->covered_m2 = (double)occupied * b * b * u2m * u2m;
    if (d->covered_m2 > d->box_m2 && d->box_m2 > 0) d->covered_m2 = d->box_m2;
    d->density = d->covered_m2 > 0 ? (double)d->points / d->covered_m2 : 0;
    if (mean >= DENSITY_MIN_MEAN || level + 1 == DENSITY_LEVELS || (w == 1 && hgt == 1)) break;
    size_t w2 = (w + 1) / 2, h2 = (hgt + 1) / 2;
    for (size_t y = 0; y < h2; y++)
      for (size_t x = 0; x < w2; x++) {
        uint64_t s = 0;
        for (size_t yy = 2 * y; yy < 2 * y + 2 && yy < hgt; yy++)
          for (size_t xx = 2 * x; xx < 2 * x + 2 && xx < w; xx++) s += cnt[yy * W + xx];
        cnt[y * W + x] = s > UINT32_MAX ? UINT32_MAX : (uint32_t)s;
      }
    w = w2, hgt = h2, b *= 2;
  }
  free(cnt);
  return IH_OK;
}
