/* src/water/wat_gaps.c: lakes without returns (issue 13 item 3, include/isohyp/water.h).
 * A calm or dark water surface often sends no pulse back: the lake is a hole in the point
 * cloud. So is a data gap (between flight lines, past the survey's edge, a dropout on a
 * slope). A hole is taken for a lake when
 *   1. it has no return at all, class 9 (water) aside: the cells of the DEM's grid with
 *      no return, opened (eroded, then grown back within the empty cells) by
 *      b = 2.5 / sqrt(density) of the survey's returns (2.5 mean spacings), so that the
 *      chance gaps between returns (a cell of 0.5 m at 10 points/m² holds none one time
 *      in 12) do not count: under Poisson sampling a disc of radius b is empty by chance
 *      with probability exp(-pi 2.5²) = 3e-9. Half that radius let a thinned national
 *      tile (ign_lidarhd_tile_thinned.laz) through with 85 small level "lakes". The
 *      density is measured per DEM tile (ih_wat_options.lake_block_cells; over the whole
 *      grid without), whose points and cells are the same in every run that holds the
 *      tile, so that a plan's work units size a hole's opening as the one-machine map
 *      does (issue 14, seams); a hole takes the radius of the tile of its first cell;
 *   2. it is enclosed by returns: no cell of it on the grid's border (the DEM's grid
 *      reaches past the survey, so a gap open to the survey's outside, or a gap between
 *      two strips that runs out of the data, touches the border);
 *   3. it is at least lake_min_area (default 250 m², about 16 m across), not only
 *      ISOM 2017-2's smallest water area (min_area, 64 m²): smaller holes with a level
 *      rim are more often a dark roof, a car or a dropout than a pond (the forest tiles
 *      lasR_bcts_1/2.laz hold one of 74 m²);
 *   4. its rim is level, as a water surface's shore is: for every cell within b of the
 *      hole that has a ground or water return, the lowest such return within b of that
 *      cell (on a shore, the water line's height; on a slope, still the slope's), and
 *      their 10th to 90th percentile within lake_level_spread (default 0.3 m). Measured:
 *      the demo's planted lake 0.08 m, lastools_lake.laz's lake 0.11 m; the six enclosed
 *      gaps of ign_lidarhd_tile_thinned.laz 1.1 to 3.5 m (a 30 m hole cut into the slope
 *      of lidaRtRee_chablais_steep.laz is not level either: tests/water/
 *      test_water_gaps.sh). At least
 *      12 rim cells must have such a return, else the hole is not judged.
 * In a plan's work unit (ih_wat_options.lake_unit) a hole is judged only when it and its
 * rim lie within the extent (core plus overlap) of every unit whose core it meets: then
 * each of those units sees the whole hole, on the same cells, and decides alike; a larger
 * hole is left unjudged in every unit (gaps_too_large), where the one-machine map may take
 * it for a lake.
 * The shore's intensity (issue 13: "weak intensity at the shore") only raises the
 * confidence: wet ground is darker in near-infrared, but a dry sandy shore is not, and
 * the demo's shore is not. The confidence (ih_wat_lake) is a stated heuristic.
 * Known false lakes: any level, enclosed area with no return at all and no class 9, such
 * as a large flat black roof or fresh asphalt the laser does not come back from.
 * Written here: no library finds lakes in point-cloud holes; the opening, the chamfer
 * distances (weights 1 and sqrt 2, as src/dem/gap_mask.c) and the labelling are a few
 * loops on the DEM's grid. Memory: at most 20 bytes a DEM cell while it runs
 * (WAT_LAKE_BYTES_PER_CELL in src/pipeline/map_run.c's estimate). */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dem/gap_mask.h"
#include "isohyp/las.h"
#include "water/wat_internal.h"

typedef struct gap_pass {
  size_t nx, ny;
  double x0, y0, cell;
  uint8_t *cnt;   /* returns per cell but water and noise, saturating at 255 */
  float *minz;    /* lowest ground (2) or water (9) return, +inf without */
  float *isum;    /* intensity of the single ground returns */
  uint16_t *icnt;
  size_t returns;
  uint32_t *hist; /* 65536 bins: the single ground returns' intensity */
} gap_pass;

static void gap_point(void *user, const ih_point *p) {
  gap_pass *g = user;
  if (p->flags & 4u) return; /* withheld */
  int c = p->classification;
  if (c == 7 || c == 18) return; /* noise */
  double fx = (p->x - g->x0) / g->cell, fy = (g->y0 - p->y) / g->cell;
  if (!(fx >= 0 && fy >= 0 && fx < (double)g->nx && fy < (double)g->ny)) return;
  size_t k = (size_t)fy * g->nx + (size_t)fx;
  if (c != 9) {
    if (g->cnt[k] < 255) g->cnt[k]++;
    g->returns++;
  }
  if ((c == 2 || c == 9) && p->z < g->minz[k]) g->minz[k] = (float)p->z;
  if (c == 2 && p->number_of_returns <= 1) {
    g->isum[k] += p->intensity;
    if (g->icnt[k] < 65535) g->icnt[k]++;
    g->hist[p->intensity]++;
  }
}

/* Two-pass chamfer distance (in cells) to the nearest cell with src[k] != 0
 * (ih__chamfer, src/dem/gap_mask.c). */
static void chamfer(const uint8_t *src, float *d, size_t nx, size_t ny) {
  for (size_t k = 0; k < nx * ny; k++) d[k] = src[k] ? 0 : 1e30f;
  ih__chamfer(d, nx, ny);
}

static int cmp_float(const void *a, const void *b) {
  float x = *(const float *)a, y = *(const float *)b;
  return (x > y) - (x < y);
}

static double hist_median(const uint32_t *h) {
  uint64_t n = 0, acc = 0;
  for (size_t k = 0; k < 65536; k++) n += h[k];
  if (!n) return 0;
  for (size_t k = 0; k < 65536; k++)
    if ((acc += h[k]) * 2 >= n) return (double)k;
  return 0;
}

ih_status ih__wat_gap_lakes(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                            double u2m, const ih_wat_options *o, uint8_t *g, ih_wat_set *out,
                            ih_error *err) {
  size_t nx = dem->nx, ny = dem->ny, n = nx * ny;
  double cell = dem->dx;
  gap_pass p = {nx, ny, dem->x0, dem->y0, cell, NULL, NULL, NULL, NULL, 0, NULL};
  p.cnt = calloc(n, 1);
  p.minz = malloc(n * sizeof *p.minz);
  p.isum = calloc(n, sizeof *p.isum);
  p.icnt = calloc(n, sizeof *p.icnt);
  p.hist = calloc(65536, sizeof *p.hist);
  float *d = malloc(n * sizeof *d);
  int32_t *lab = NULL;
  uint32_t *stack = NULL;
  float *rim = NULL, *rimi = NULL, *rb = NULL;
  ih_status st = IH_OK;
  if (!p.cnt || !p.minz || !p.isum || !p.icnt || !p.hist || !d) {
    st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the no-return areas of %zu cells", n);
    goto out;
  }
  for (size_t k = 0; k < n; k++) p.minz[k] = INFINITY;
  ih_las_open_options lo = {.threads = o->threads,
                            .skip = IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE |
                                    IH_SKIP_GPS_TIME | IH_SKIP_RGB | IH_SKIP_NIR |
                                    IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET};
  ih_las_box_of_grid(&lo, dem->x0, dem->y0, cell, nx, ny); /* only what the grid places */
  for (size_t f = 0; f < n_inputs && !st; f++)
    if ((st = ih_las_each_point(inputs[f], &lo, gap_point, &p, err))) ih_error_prefix(err, "water: ");
  if (st) goto out;
  /* the returns' density over the cells with data (DEM not missing) */
  size_t data_cells = 0;
  for (size_t k = 0; k < n; k++) data_cells += !ih_raster_missing(dem, dem->z[k]) || p.cnt[k];
  if (!p.returns || !data_cells) goto out;
  double area_units = (double)data_cells * cell * cell;
  double rho = (double)p.returns / area_units;       /* returns per square DEM unit */
  double b = 2.5 / sqrt(rho);                        /* DEM units */
  if (b < cell) b = cell;
  double r = b / cell;                               /* the opening's radius, cells */
  /* seams: the radius per block (the DEM's tiles), from the block's own returns and data
   * cells, so that a unit and the one-machine map size a hole's opening alike */
  size_t T = o->lake_block_cells > 0 ? (size_t)o->lake_block_cells : 0;
  size_t bnx = T ? (nx + T - 1) / T : 1, bny = T ? (ny + T - 1) / T : 1;
  rb = malloc(bnx * bny * sizeof *rb);
  if (!rb) {
    st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the no-return areas of %zu cells", n);
    goto out;
  }
  for (size_t q = 0; q < bnx * bny; q++) rb[q] = (float)r;
  if (T) {
    double *ret = calloc(2 * bnx * bny, sizeof *ret);
    if (!ret) {
      st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the no-return areas of %zu cells", n);
      goto out;
    }
    for (size_t k = 0; k < n; k++) {
      size_t q = (k / nx / T) * bnx + (k % nx) / T;
      ret[2 * q] += p.cnt[k]; /* saturates at 255 a cell: far above any survey's cell */
      ret[2 * q + 1] += !ih_raster_missing(dem, dem->z[k]) || p.cnt[k];
    }
    for (size_t q = 0; q < bnx * bny; q++)
      if (ret[2 * q] > 0 && ret[2 * q + 1] > 0) {
        double bq = 2.5 / sqrt(ret[2 * q] / (ret[2 * q + 1] * cell * cell));
        rb[q] = (float)((bq < cell ? cell : bq) / cell);
      }
    free(ret);
  }
#define R_AT(k) rb[((k) / nx / (T ? T : n)) * bnx + ((k) % nx) / (T ? T : n)]
  /* 1. the opening of the empty cells */
  uint8_t *full = (uint8_t *)g; /* borrowed as scratch: g is 0 here (the caller's grid) */
  for (size_t k = 0; k < n; k++) full[k] = p.cnt[k] != 0;
  chamfer(full, d, nx, ny);
  for (size_t k = 0; k < n; k++) full[k] = d[k] > R_AT(k); /* the cores */
  chamfer(full, d, nx, ny);                           /* distance to the cores */
  memset(g, 0, n);
  if (n >= UINT32_MAX) {
    st = ih_fail(err, IH_ERR_ARG, "water: %zu cells are too many for the no-return areas", n);
    goto out;
  }
  lab = malloc(n * sizeof *lab);
  if (lab)
    for (size_t k = 0; k < n; k++) lab[k] = !p.cnt[k] && d[k] <= R_AT(k) + 0.5f ? 0 : -1; /* 0: candidate */
  free(d);
  free(p.cnt);
  d = NULL;
  p.cnt = NULL;
  stack = malloc(n * sizeof *stack);
  if (!lab || !stack) {
    st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the no-return areas of %zu cells", n);
    goto out;
  }
  double min_cells = (o->lake_min_area > o->min_area ? o->lake_min_area : o->min_area) / (u2m * u2m) / (cell * cell);
  double gmed = hist_median(p.hist);
  int32_t next = 0;
  size_t cap = 0;
  for (size_t s0 = 0; s0 < n && !st; s0++) {
    if (lab[s0] != 0) continue;
    /* 4-connected component by an explicit stack */
    int32_t id = ++next;
    size_t top = 0, size = 0, first = s0;
    int border = 0;
    size_t bx0 = nx, bx1 = 0, by0 = ny, by1 = 0;
    lab[s0] = id;
    stack[top++] = (uint32_t)s0;
    while (top) {
      size_t k = stack[--top], x = k % nx, y = k / nx;
      size++;
      if (x < bx0) bx0 = x;
      if (x > bx1) bx1 = x;
      if (y < by0) by0 = y;
      if (y > by1) by1 = y;
      if (x == 0 || y == 0 || x + 1 == nx || y + 1 == ny) border = 1;
      if (x > 0 && lab[k - 1] == 0) lab[k - 1] = id, stack[top++] = (uint32_t)(k - 1);
      if (x + 1 < nx && lab[k + 1] == 0) lab[k + 1] = id, stack[top++] = (uint32_t)(k + 1);
      if (y > 0 && lab[k - nx] == 0) lab[k - nx] = id, stack[top++] = (uint32_t)(k - nx);
      if (y + 1 < ny && lab[k + nx] == 0) lab[k + nx] = id, stack[top++] = (uint32_t)(k + nx);
    }
    /* the radius of the block of its first cell in row order (the same cell in every
     * grid that holds the hole) */
    double rk = R_AT(first);
    int w = (int)ceil(rk);
    if (w < 1) w = 1;
    if (border || (double)size < min_cells || (double)size < 4 * rk * rk) continue;
    if (o->lake_unit > 0) { /* a work unit: judged only where every unit it meets sees it whole */
      double U = o->lake_unit, O = o->lake_overlap, m = (w + 1) * cell;
      double X0 = dem->x0 + (double)bx0 * cell - m, X1 = dem->x0 + (double)(bx1 + 1) * cell + m;
      double Y1 = dem->y0 - (double)by0 * cell + m, Y0 = dem->y0 - (double)(by1 + 1) * cell - m;
      double i0 = floor((X0 - o->lake_origin[0]) / U), i1 = floor((X1 - o->lake_origin[0]) / U);
      double j0 = floor((Y0 - o->lake_origin[1]) / U), j1 = floor((Y1 - o->lake_origin[1]) / U);
      if (X1 > o->lake_origin[0] + (i0 + 1) * U + O || X0 < o->lake_origin[0] + i1 * U - O ||
          Y1 > o->lake_origin[1] + (j0 + 1) * U + O || Y0 < o->lake_origin[1] + j1 * U - O) {
        out->gaps_too_large++;
        continue;
      }
    }
    /* 4. the rim: cells within w of the component with a ground or water return */
    size_t nr = 0, ni = 0;
    size_t X0 = bx0 > (size_t)w ? bx0 - (size_t)w : 0, X1 = bx1 + (size_t)w < nx ? bx1 + (size_t)w : nx - 1;
    size_t Y0 = by0 > (size_t)w ? by0 - (size_t)w : 0, Y1 = by1 + (size_t)w < ny ? by1 + (size_t)w : ny - 1;
    for (size_t y = Y0; y <= Y1 && !st; y++)
      for (size_t x = X0; x <= X1; x++) {
        size_t k = y * nx + x;
        if (lab[k] == id || !isfinite(p.minz[k])) continue;
        int near = 0;
        for (int dy = -w; dy <= w && !near; dy++)
          for (int dx = -w; dx <= w && !near; dx++) {
            long a = (long)x + dx, c = (long)y + dy;
            if (a >= 0 && c >= 0 && a < (long)nx && c < (long)ny && lab[(size_t)c * nx + (size_t)a] == id)
              near = 1;
          }
        if (!near) continue;
        if (nr + 1 > cap) {
          size_t nc = cap ? 2 * cap : 1024;
          float *a = realloc(rim, nc * sizeof *a), *bi = a ? realloc(rimi, nc * sizeof *bi) : NULL;
          if (a) rim = a;
          if (bi) rimi = bi;
          if (!a || !bi) {
            st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for a lake's rim");
            break;
          }
          cap = nc;
        }
        /* the lowest ground or water return within w of this rim cell: on a shore, the
         * water line's; on a slope, still the slope's height there */
        float lo = p.minz[k];
        for (int dy = -w; dy <= w; dy++)
          for (int dx = -w; dx <= w; dx++) {
            long a = (long)x + dx, c = (long)y + dy;
            if (a >= 0 && c >= 0 && a < (long)nx && c < (long)ny && p.minz[(size_t)c * nx + (size_t)a] < lo)
              lo = p.minz[(size_t)c * nx + (size_t)a];
          }
        rim[nr++] = lo;
        if (p.icnt[k]) rimi[ni++] = p.isum[k] / p.icnt[k];
      }
    if (st) break;
    if (nr < 12) continue;
    qsort(rim, nr, sizeof *rim, cmp_float);
    double spread = ((double)rim[(size_t)(0.9 * (double)(nr - 1))] - (double)rim[(size_t)(0.1 * (double)(nr - 1))]) * u2m;
    if (!(spread <= o->lake_level_spread)) {
      out->gaps_not_level++;
      continue;
    }
    double ri = 0;
    if (ni && gmed > 0) {
      qsort(rimi, ni, sizeof *rimi, cmp_float);
      ri = rimi[ni / 2] / gmed;
    }
    ih_wat_lake *nl = realloc(out->lake, (out->lakes + 1) * sizeof *nl);
    if (!nl) {
      st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the lakes");
      break;
    }
    out->lake = nl;
    ih_wat_lake *L = &out->lake[out->lakes++];
    L->x = dem->x0 + ((double)(first % nx) + 0.5) * cell;
    L->y = dem->y0 - ((double)(first / nx) + 0.5) * cell;
    L->area_m2 = (double)size * cell * cell * u2m * u2m;
    L->level = rim[nr / 2];
    L->rim_spread_m = spread;
    L->rim_intensity = ri;
    double level = o->lake_level_spread > 0 ? 1 - spread / o->lake_level_spread : 1;
    L->confidence = 0.5 + 0.3 * level + (ri > 0 && ri < 0.8 ? 0.2 : 0);
    for (size_t y = by0; y <= by1; y++)
      for (size_t x = bx0; x <= bx1; x++)
        if (lab[y * nx + x] == id) g[y * nx + x] = 1;
  }
#undef R_AT
out:
  free(rb);
  free(p.cnt);
  free(p.minz);
  free(p.isum);
  free(p.icnt);
  free(p.hist);
  free(d);
  free(lab);
  free(stack);
  free(rim);
  free(rimi);
  return st;
}
