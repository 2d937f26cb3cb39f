/* src/water/wat_shallow.c: shallow water, ISOM 2017-2 302 (issue 13 item 3), inside the
 * water the class 9 returns show (include/isohyp/water.h).
 * What ISOM 2017-2 asks: 302 "shallow body of water" is water a runner can cross (a
 * shallow pond, a marshy pond, the shallow margin of a lake), 301 is uncrossable; the
 * smallest 302 area is 0.55 mm x 0.55 mm in full colour (8 m x 8 m at 1:15000).
 * What the lidar can show: near-infrared lidar does not see through water, so the depth
 * itself is not measured (only a green, bathymetric laser sees the bottom). What it does
 * see is what stands in shallow water: reeds, sedges, rushes and other emergent plants,
 * which grow where the water is less than about 1 to 2 m deep, and stones or mud showing
 * above the surface. Such a place returns echoes other than the water's (ground, low
 * vegetation or unclassified, up to a few metres above the surface), scattered among the
 * class 9 returns. Open deep water returns class 9 only, or nothing. So the rule:
 *   1. emergent returns: not class 9, not noise (7, 18), not building (6) or bridge deck
 *      (17), not withheld, in a water cell, from SHALLOW_BELOW under to SHALLOW_ABOVE
 *      above the water surface (the DEM there, made from the class 9 and ground returns:
 *      the water level). 2.5 m: common reed (Phragmites) reaches 2 to 3 m, sedges and
 *      rushes less; a shore tree's crown over the water lies mostly higher (its returns
 *      above 2.5 m do not count);
 *   2. counted only in the water's interior, more than SHALLOW_SHORE (1 m) from land: a
 *      shore cell holds the bank's own ground returns beside the water's, and the closing
 *      of the water grid (wat_run.c) adds such cells; counting them would draw a ring of
 *      302 along every shore; at least one cell, where the DEM's cells are coarser;
 *   3. a cell is shallow where, over a window of SHALLOW_WINDOW (2 m) either side, the
 *      emergent returns are at least `shallow_share` (default 0.25) of the emergent and
 *      class 9 returns together, with at least SHALLOW_MIN_RETURNS (10) returns in the
 *      window and at least 3 of them emergent: a stray echo (a bird, a boat, a
 *      misclassified wave crest) is not a reed bed. Default 0.25: a reed bed that about
 *      half the pulses hit gives an emergent share of about 0.5 (the demo's reed margin,
 *      src/demo/points.c: 0.46), and the window straddling its edge reaches half that
 *      where half the window is reed bed, so the edge is drawn where it is (the demo's
 *      302 IoU: 0.87 at 0.15, 0.89 at 0.2, 0.92 at 0.25); in open water the share is
 *      0 in nine windows of ten: over the interior of lasR_Topography.las's water
 *      (2594 windows; its 97 such returns in water cells are single ground and
 *      unclassified returns within 0.3 m of the surface) the 99th percentile is 0.027
 *      and the largest 0.30, in 2 windows, a patch under min_area; lasrs_32-1-472-150-76.laz has none
 *      (tests/water/test_water_shallow_lidar.sh). A sparser reed bed stays 301: quiet where
 *      the lidar is not sure;
 *   4. the shore band takes the state of the nearest interior cell (shallow if it is
 *      nearer a shallow interior cell than a deep one), and 302 areas under min_area are
 *      water again (301), not land.
 * Not judged: lakes without returns (wat_gaps.c): a reed bed at their edge has returns,
 * so it is no part of the hole; water from a vector file. Known false 302: a boat, a
 * jetty or floating vegetation classified as ground or unclassified. A lake with sparse
 * or no emergent vegetation that is shallow stays 301: the rule finds shallow water by
 * what grows in it, not by its depth.
 * Neither Karttapullautin (class 9, or heights under `waterelevation`, painted as one
 * blue) nor OmapMaker (water detection on its wish list) maps shallow water; written here,
 * a counting pass, two chamfer transforms (ih__chamfer, src/dem/gap_mask.c) and box sums
 * on the DEM's grid. Memory while it runs: about 24 bytes a DEM cell. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dem/gap_mask.h"
#include "isohyp/las.h"
#include "water/wat_internal.h"

#define SHALLOW_BELOW 0.5       /* m under the water surface (the DEM's noise) */
#define SHALLOW_ABOVE 2.5       /* m above it */
#define SHALLOW_SHORE 1.0       /* m, the shore band not counted */
#define SHALLOW_WINDOW 2.0      /* m either side */
#define SHALLOW_MIN_RETURNS 10

typedef struct sh_pass {
  const ih_raster *dem;
  const uint8_t *g;
  double below, above; /* DEM units */
  uint16_t *em, *wr;   /* emergent and class 9 returns per cell */
  size_t emergent;
} sh_pass;

static void sh_point(void *user, const ih_point *p) {
  sh_pass *s = user;
  if (p->flags & 4u) return; /* withheld */
  int c = p->classification;
  if (c == 7 || c == 18 || c == 6 || c == 17) return;
  const ih_raster *d = s->dem;
  double fx = (p->x - d->x0) / d->dx, fy = (d->y0 - p->y) / d->dy;
  if (!(fx >= 0 && fy >= 0 && fx < (double)d->nx && fy < (double)d->ny)) return;
  size_t k = (size_t)fy * d->nx + (size_t)fx;
  if (s->g[k] != IH__WAT_WATER) return;
  if (c == 9) {
    if (s->wr[k] < 65535) s->wr[k]++;
    return;
  }
  if (ih_raster_missing(d, d->z[k])) return;
  double h = p->z - d->z[k];
  if (!(h >= -s->below && h <= s->above)) return; /* NaN DEM: not counted */
  if (s->em[k] < 65535) s->em[k]++;
  s->emergent++;
}

/* The box sum of a over [x0, x1] x [y0, y1] from its summed-area table S ((nx+1) x (ny+1)). */
static uint32_t box_sum(const uint32_t *S, size_t nx, size_t x0, size_t y0, size_t x1, size_t y1) {
  size_t w = nx + 1;
  return S[(y1 + 1) * w + x1 + 1] - S[y0 * w + x1 + 1] - S[(y1 + 1) * w + x0] + S[y0 * w + x0];
}

ih_status ih__wat_shallow(const char *const *inputs, size_t n_inputs, const ih_raster *dem, double u2m,
                          const ih_wat_options *o, uint8_t *g, ih_wat_set *out, ih_error *err) {
  size_t nx = dem->nx, ny = dem->ny, n = nx * ny, wet = 0;
  for (size_t k = 0; k < n; k++) wet += g[k] == IH__WAT_WATER;
  if (!wet) return IH_OK;
  double cm = dem->dx * u2m; /* the cell, m */
  sh_pass s = {dem, g, SHALLOW_BELOW / u2m, SHALLOW_ABOVE / u2m, calloc(n, 2), calloc(n, 2), 0};
  float *d = malloc(n * sizeof *d), *d2 = malloc(n * sizeof *d2);
  uint32_t *SE = malloc((nx + 1) * (ny + 1) * sizeof *SE), *SW = malloc((nx + 1) * (ny + 1) * sizeof *SW);
  uint32_t *stack = NULL;
  ih_status st = IH_OK;
  if (!s.em || !s.wr || !d || !d2 || !SE || !SW) {
    st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the shallow water of %zu cells", n);
    goto out;
  }
  ih_las_open_options lo = {.threads = o->threads,
                            .skip = IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE |
                                    IH_SKIP_GPS_TIME | IH_SKIP_RGB | IH_SKIP_NIR | IH_SKIP_INTENSITY |
                                    IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET};
  ih_las_box_of_grid(&lo, dem->x0, dem->y0, dem->dx, nx, ny); /* only what the grid places */
  for (size_t f = 0; f < n_inputs && !st; f++)
    if ((st = ih_las_each_point(inputs[f], &lo, sh_point, &s, err))) ih_error_prefix(err, "water: ");
  if (st || !s.emergent) goto out;
  /* 2. the interior: farther than the shore band from any cell that is not water */
  for (size_t k = 0; k < n; k++) d[k] = g[k] == IH__WAT_WATER ? 1e30f : 0;
  ih__chamfer(d, nx, ny);
  const float shore = (float)fmax(SHALLOW_SHORE / cm, 1); /* at least the cells beside land */
  /* 3. box sums of the interior's counts */
  size_t w1 = nx + 1;
  memset(SE, 0, w1 * sizeof *SE);
  memset(SW, 0, w1 * sizeof *SW);
  for (size_t y = 0; y < ny; y++) {
    uint32_t re = 0, rw = 0;
    SE[(y + 1) * w1] = SW[(y + 1) * w1] = 0;
    for (size_t x = 0; x < nx; x++) {
      size_t k = y * nx + x;
      int in = d[k] > shore;
      re += in ? s.em[k] : 0;
      rw += in ? s.wr[k] : 0;
      SE[(y + 1) * w1 + x + 1] = SE[y * w1 + x + 1] + re;
      SW[(y + 1) * w1 + x + 1] = SW[y * w1 + x + 1] + rw;
    }
  }
  size_t h = (size_t)ceil(SHALLOW_WINDOW / cm);
  if (h < 1) h = 1;
  /* d2: 0 at the shallow interior cells; em reused as the deep interior mark */
  for (size_t y = 0; y < ny; y++)
    for (size_t x = 0; x < nx; x++) {
      size_t k = y * nx + x;
      d2[k] = 1e30f;
      s.em[k] = 0;
      if (!(d[k] > shore)) continue;
      size_t x0 = x > h ? x - h : 0, y0 = y > h ? y - h : 0;
      size_t x1 = x + h < nx ? x + h : nx - 1, y1 = y + h < ny ? y + h : ny - 1;
      uint32_t e = box_sum(SE, nx, x0, y0, x1, y1), wv = box_sum(SW, nx, x0, y0, x1, y1);
      if (e + wv >= SHALLOW_MIN_RETURNS && e >= 3 && (double)e >= o->shallow_share * (double)(e + wv)) d2[k] = 0;
      else s.em[k] = 1;
    }
  /* 4. the shore band: the nearer of the shallow and the deep interior */
  for (size_t k = 0; k < n; k++) d[k] = s.em[k] ? 0 : 1e30f; /* d now: to the deep interior */
  ih__chamfer(d2, nx, ny);
  ih__chamfer(d, nx, ny);
  for (size_t k = 0; k < n; k++)
    if (g[k] == IH__WAT_WATER && d2[k] < d[k]) g[k] = IH__WAT_SHALLOW;
  /* 302 areas under min_area are water again (4-connected, an explicit stack) */
  stack = malloc(n * sizeof *stack);
  if (!stack || n >= UINT32_MAX) {
    st = ih_fail(err, IH_ERR_NOMEM, "water: out of memory for the shallow areas of %zu cells", n);
    goto out;
  }
  double min_cells = o->min_area / (cm * cm);
  memset(s.wr, 0, n * sizeof *s.wr); /* reused: 1 once visited */
  for (size_t s0 = 0; s0 < n; s0++) {
    if (g[s0] != IH__WAT_SHALLOW || s.wr[s0]) continue;
    size_t top = 0, size = 0;
    stack[top++] = (uint32_t)s0;
    s.wr[s0] = 1;
    while (top) { /* the component's cells stay on the stack's used part: size counts them */
      size_t k = stack[size++], x = k % nx;
      size_t nb[4] = {x > 0 ? k - 1 : k, x + 1 < nx ? k + 1 : k, k >= nx ? k - nx : k, k + nx < n ? k + nx : k};
      for (int q = 0; q < 4; q++)
        if (g[nb[q]] == IH__WAT_SHALLOW && !s.wr[nb[q]]) s.wr[nb[q]] = 1, stack[top++] = (uint32_t)nb[q];
      if (size == top) break;
    }
    if ((double)size < min_cells)
      for (size_t q = 0; q < size; q++) g[stack[q]] = IH__WAT_WATER;
  }
  out->shallow_emergent = s.emergent;
out:
  free(s.em);
  free(s.wr);
  free(d);
  free(d2);
  free(SE);
  free(SW);
  free(stack);
  return st;
}
