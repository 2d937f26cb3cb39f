/* tests/unit/test_method_mosaic.c: ih_method_mosaic() (include/isohyp/method.h) on a
 * synthetic terrain (hills and a valley on a slope, no shared data):
 *  - the windows' cores tile the DEM, the order runs in rings of growing Manhattan
 *    distance from the window whose core holds the centre cell;
 *  - raw gives T, smooth gives ih_smooth_normals of the whole DEM, and on_tile gets
 *    their crops;
 *  - naive: the same bits with 1 and with 2 threads; every window's own A (on_tile)
 *    equals the mosaic over the whole window, so neighbours agree wherever they overlap;
 *    contours extracted per window from that window's OWN A (its core plus the first
 *    column / row of the next window) meet: every line end on an interior seam has
 *    exactly one partner of the same level from another window within 1 mm;
 *  - the caller's pins: weight-1 cells come back exactly, the windows still agree, the
 *    same bits with 1 and 2 threads;
 *  - a tile with weight 1 everywhere comes back as the frozen values (naive, smooth, raw);
 *  - cancelling from the progress callback or from on_tile gives IH_ERR_CANCELLED;
 *  - a failing tile's error names the tile. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/contour.h"
#include "isohyp/method.h"

#define NX 190
#define NY 150
#define RES 0.5

static void terrain(ih_raster *T) {
  memset(T, 0, sizeof *T);
  T->nx = NX;
  T->ny = NY;
  T->x0 = 500000;
  T->y0 = 6000000;
  T->dx = T->dy = RES;
  T->z = malloc(NX * NY * sizeof *T->z);
  for (size_t j = 0; j < NY; j++)
    for (size_t i = 0; i < NX; i++) {
      double x = i * RES, y = j * RES;
      double z = 100 + 0.08 * x + 0.05 * y;
      z += 6 * exp(-((x - 30) * (x - 30) + (y - 25) * (y - 25)) / (2 * 8.0 * 8.0));
      z += 4 * exp(-((x - 70) * (x - 70) + (y - 50) * (y - 50)) / (2 * 6.0 * 6.0));
      z -= 3 * exp(-(y - 0.4 * x - 20) * (y - 0.4 * x - 20) / (2 * 3.0 * 3.0));
      z += 0.3 * sin(x * 0.9) * cos(y * 0.7); /* small-scale roughness for the method */
      T->z[j * NX + i] = (float)z;
    }
}

typedef struct rec {
  ih_mosaic_tile t;
  float *A;
} rec;

typedef struct recs {
  rec r[64];
  size_t n;
  int cancel_at; /* on_tile returns 1 at this index; -1 never */
} recs;

static int on_tile(void *user, const ih_mosaic_tile *t) {
  recs *R = user;
  if (R->n < 64) {
    rec *r = &R->r[R->n++];
    r->t = *t;
    r->A = malloc(t->nx * t->ny * sizeof *r->A);
    memcpy(r->A, t->A, t->nx * t->ny * sizeof *r->A);
    r->t.A = r->A;
  }
  return R->cancel_at >= 0 && (int)t->index == R->cancel_at;
}

static void recs_free(recs *R) {
  for (size_t k = 0; k < R->n; k++) free(R->r[k].A);
  R->n = 0;
}

static int same_bits(const float *a, const float *b, size_t n) {
  return memcmp(a, b, n * sizeof *a) == 0;
}

static void setup(ih_method_options *o, ih_mosaic_options *mo, ih_method m) {
  ih_method_options_default(o);
  o->method = m;
  o->smooth.iterations = 2;
  o->smooth.filter = 7;
  o->naive.steps = 2;
  o->naive.radius = 4;
  o->score.interval = 1.0;
  ih_mosaic_options_default(mo);
  mo->tile = 64;
  mo->overlap = 8;
  mo->blend = 6;
  mo->threads = 1;
}

/* The structure of the windows: cores partition the DEM, rings grow, the first core
 * holds the centre cell, windows contain their cores. */
static void check_layout(const recs *R) {
  static unsigned char owner[NX * NY];
  memset(owner, 0, sizeof owner);
  size_t prev_ring = 0, ci = 0, cj = 0;
  for (size_t k = 0; k < R->n; k++) {
    const ih_mosaic_tile *t = &R->r[k].t;
    CHECK(t->index == k && t->count == R->n);
    CHECK(t->core_col0 >= t->col0 && t->core_col0 + t->core_nx <= t->col0 + t->nx);
    CHECK(t->core_row0 >= t->row0 && t->core_row0 + t->core_ny <= t->row0 + t->ny);
    CHECK(t->nx <= 64 && t->ny <= 64 && t->nx >= 9 && t->ny >= 9);
    for (size_t y = t->core_row0; y < t->core_row0 + t->core_ny; y++)
      for (size_t x = t->core_col0; x < t->core_col0 + t->core_nx; x++) owner[y * NX + x]++;
    size_t i = t->col0 / 56, j = t->row0 / 56;
    CHECK(t->col0 == i * 56 && t->row0 == j * 56);
    if (k == 0) {
      ci = i;
      cj = j;
      CHECK(NX / 2 >= t->core_col0 && NX / 2 < t->core_col0 + t->core_nx);
      CHECK(NY / 2 >= t->core_row0 && NY / 2 < t->core_row0 + t->core_ny);
    }
    size_t ring = (i > ci ? i - ci : ci - i) + (j > cj ? j - cj : cj - j);
    CHECK(ring >= prev_ring);
    prev_ring = ring;
  }
  size_t once = 0;
  for (size_t c = 0; c < NX * NY; c++) once += owner[c] == 1;
  CHECK(once == NX * NY);
  /* 190 = 64 + 56 * 2.3: 4 windows across, 150: 3 down */
  CHECK(R->n == 12);
}

/* Each window's own A equals the mosaic over its whole window (whole = 1), or over its
 * core and the first row / column of every neighbouring core (whole = 0): the cells that
 * its crop shares with its neighbours' crops. */
static int windows_agree(const recs *R, const float *A, int whole) {
  int ok = 1;
  for (size_t k = 0; k < R->n; k++) {
    const ih_mosaic_tile *t = &R->r[k].t;
    size_t x0 = t->col0, x1 = t->col0 + t->nx, y0 = t->row0, y1 = t->row0 + t->ny;
    if (!whole) {
      x0 = t->core_col0 > 0 ? t->core_col0 - 1 : 0;
      y0 = t->core_row0 > 0 ? t->core_row0 - 1 : 0;
      x1 = t->core_col0 + t->core_nx + (t->core_col0 + t->core_nx < NX);
      y1 = t->core_row0 + t->core_ny + (t->core_row0 + t->core_ny < NY);
    }
    for (size_t y = y0; y < y1; y++)
      ok &= same_bits(t->A + (y - t->row0) * t->nx + (x0 - t->col0), A + y * NX + x0, x1 - x0);
  }
  return ok;
}

typedef struct end {
  double x, y, level;
  size_t tile;
  int seam;
} end;

/* Contours per window from its own A, line ends on interior seams matched. */
static void check_seams(const recs *R, const ih_raster *T, double interval) {
  end *ends = NULL;
  size_t ne = 0, cap = 0;
  size_t nwx = 4, nwy = 3;
  for (size_t k = 0; k < R->n; k++) {
    const ih_mosaic_tile *t = &R->r[k].t;
    size_t i = t->col0 / 56, j = t->row0 / 56;
    int east = i + 1 < nwx, south = j + 1 < nwy;
    size_t cnx = t->core_nx + (size_t)east, cny = t->core_ny + (size_t)south;
    ih_raster c = *T;
    c.nx = cnx;
    c.ny = cny;
    c.x0 = T->x0 + t->core_col0 * RES;
    c.y0 = T->y0 - t->core_row0 * RES;
    c.z = malloc(cnx * cny * sizeof *c.z);
    for (size_t y = 0; y < cny; y++)
      memcpy(c.z + y * cnx, t->A + (t->core_row0 - t->row0 + y) * t->nx + (t->core_col0 - t->col0),
             cnx * sizeof *c.z);
    ih_contour_options co;
    ih_contour_options_default(&co);
    co.interval = interval;
    ih_contour_set set;
    ih_error err = {0};
    CHECK(ih_contours_extract(&c, &co, &set, &err) == IH_OK);
    for (size_t l = 0; l < set.count; l++) {
      const ih_polyline *pl = &set.lines[l];
      if (pl->closed) continue;
      for (int e = 0; e < 2; e++) {
        double x = pl->xy[e ? 2 * (pl->n - 1) : 0], y = pl->xy[e ? 2 * (pl->n - 1) + 1 : 1];
        double px = (x - T->x0) / RES - 0.5, py = (T->y0 - y) / RES - 0.5;
        int seam = (i > 0 && fabs(px - t->core_col0) < 1e-6) ||
                   (east && fabs(px - (t->core_col0 + t->core_nx)) < 1e-6) ||
                   (j > 0 && fabs(py - t->core_row0) < 1e-6) ||
                   (south && fabs(py - (t->core_row0 + t->core_ny)) < 1e-6);
        if (ne == cap) ends = realloc(ends, (cap = cap ? 2 * cap : 256) * sizeof *ends);
        ends[ne++] = (end){x, y, pl->level, k, seam};
      }
    }
    ih_contour_set_free(&set);
    free(c.z);
  }
  size_t seam_ends = 0, bad = 0;
  for (size_t a = 0; a < ne; a++) {
    if (!ends[a].seam) continue;
    seam_ends++;
    int partners = 0;
    for (size_t b = 0; b < ne; b++)
      if (ends[b].tile != ends[a].tile && ends[b].level == ends[a].level &&
          hypot(ends[b].x - ends[a].x, ends[b].y - ends[a].y) <= 1e-3)
        partners++;
    if (partners != 1 && bad++ < 5)
      fprintf(stderr, "seam end (%.4f, %.4f) level %g of tile %zu has %d partners\n", ends[a].x,
              ends[a].y, ends[a].level, ends[a].tile, partners);
  }
  CHECK_MSG(seam_ends >= 40, "only %zu line ends on seams", seam_ends);
  CHECK_MSG(bad == 0, "%zu of %zu seam ends without exactly one partner", bad, seam_ends);
  free(ends);
}

static int progress_cancel(void *user, uint64_t done, uint64_t total) {
  (void)total;
  int *calls = user;
  (*calls)++;
  return done >= 2;
}

int main(void) {
  ih_raster T;
  terrain(&T);
  size_t n = (size_t)NX * NY;
  float *A1 = malloc(n * sizeof *A1), *A2 = malloc(n * sizeof *A2);
  ih_method_options o;
  ih_mosaic_options mo;
  ih_error err = {0};
  static recs R;

  /* raw: A = T, on_tile gets crops of T */
  setup(&o, &mo, IH_METHOD_RAW);
  R.cancel_at = -1;
  mo.on_tile = on_tile;
  mo.on_tile_user = &R;
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_OK);
  CHECK(same_bits(A1, T.z, n));
  check_layout(&R);
  CHECK(windows_agree(&R, T.z, 1));
  recs_free(&R);

  /* smooth: the whole-DEM smoothing */
  setup(&o, &mo, IH_METHOD_SMOOTH);
  mo.threads = 2;
  mo.on_tile = on_tile;
  mo.on_tile_user = &R;
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_OK);
  ih_smooth_options so = o.smooth;
  so.threads = 1;
  CHECK(ih_smooth_normals(T.z, NX, NY, RES, &so, A2, &err) == IH_OK);
  CHECK(same_bits(A1, A2, n));
  CHECK(R.n == 12 && windows_agree(&R, A1, 1));
  recs_free(&R);

  /* naive: 1 thread vs 2, windows agree, seams. A starts poisoned: a read of a cell
   * no window has written yet would show as a huge value */
  for (size_t c = 0; c < n; c++) A1[c] = 1e30f;
  setup(&o, &mo, IH_METHOD_NAIVE);
  mo.on_tile = on_tile;
  mo.on_tile_user = &R;
  int rc = ih_method_mosaic(&T, &o, &mo, A1, &err);
  CHECK_MSG(rc == IH_OK, "%s", err.message);
  check_layout(&R);
  CHECK(windows_agree(&R, A1, 0));
  CHECK(!windows_agree(&R, A1, 1)); /* the blend: a window's values in a later core differ */
  int stepped = 0;
  for (size_t k = 0; k < R.n; k++)
    stepped += R.r[k].t.stats.steps == 2 && R.r[k].t.stats.evaluations == 3;
  CHECK(stepped == 12);
  /* the first (centre) window has nothing frozen: it is ih_method_tile on its window */
  {
    const ih_mosaic_tile *t0 = &R.r[0].t;
    ih_raster w = T;
    w.nx = t0->nx;
    w.ny = t0->ny;
    w.x0 = T.x0 + t0->col0 * RES;
    w.y0 = T.y0 - t0->row0 * RES;
    w.z = malloc(w.nx * w.ny * sizeof *w.z);
    float *out = malloc(w.nx * w.ny * sizeof *out);
    for (size_t y = 0; y < w.ny; y++)
      memcpy(w.z + y * w.nx, T.z + (t0->row0 + y) * NX + t0->col0, w.nx * sizeof *w.z);
    CHECK(ih_method_tile(&w, &o, NULL, NULL, out, NULL, &err) == IH_OK);
    CHECK(same_bits(out, t0->A, w.nx * w.ny));
    free(w.z);
    free(out);
  }
  check_seams(&R, &T, o.score.interval);
  /* the method did something: A differs from T and from the per-tile smoothing */
  double dmax = 0;
  for (size_t c = 0; c < n; c++) dmax = fmax(dmax, fabs(A1[c] - T.z[c]));
  /* the corrections are box means of T - I, of the order of the interval (1 m) */
  CHECK_MSG(dmax > 0.05 && dmax < 2, "max |A - T| = %g", dmax);
  recs_free(&R);
  mo.threads = 2;
  mo.on_tile = NULL;
  CHECK(ih_method_mosaic(&T, &o, &mo, A2, &err) == IH_OK);
  CHECK(same_bits(A1, A2, n));
  mo.threads = 3;
  mo.blend = 0;
  CHECK(ih_method_mosaic(&T, &o, &mo, A2, &err) == IH_OK);
  CHECK(!same_bits(A1, A2, n)); /* the blend matters */

  /* the caller's pins (ih_mosaic_options.pin, a plan's unit's frozen neighbours): weight 1
   * on the west 40 columns with values that are not the method's (T + 0.37), 0.5 on the
   * next 10: A is the pin exactly on the first, the windows still agree, and the result
   * is the same with 1 and 2 threads */
  {
    float *pin = malloc(n * sizeof *pin), *pw = malloc(n * sizeof *pw);
    for (size_t y = 0; y < NY; y++)
      for (size_t x = 0; x < NX; x++) {
        pin[y * NX + x] = x < 50 ? T.z[y * NX + x] + 0.37f : NAN;
        pw[y * NX + x] = x < 40 ? 1.0f : x < 50 ? 0.5f : 0.0f;
      }
    setup(&o, &mo, IH_METHOD_NAIVE);
    mo.pin = pin;
    mo.pin_weight = pw;
    mo.on_tile = on_tile;
    mo.on_tile_user = &R;
    CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_OK);
    size_t exact = 0, nearer = 0, total = 0;
    for (size_t y = 0; y < NY; y++)
      for (size_t x = 0; x < 50; x++) {
        size_t c = y * NX + x;
        if (x < 40) exact += A1[c] == pin[c];
        else total++, nearer += fabsf(A1[c] - pin[c]) < 0.37f;
      }
    CHECK_MSG(exact == 40 * NY, "%zu of %d pinned cells exact", exact, 40 * NY);
    CHECK_MSG(nearer > total / 2, "%zu of %zu blended cells nearer the pin than T", nearer, total);
    CHECK(windows_agree(&R, A1, 0));
    recs_free(&R);
    mo.on_tile = NULL;
    mo.threads = 2;
    CHECK(ih_method_mosaic(&T, &o, &mo, A2, &err) == IH_OK);
    CHECK(same_bits(A1, A2, n));
    mo.pin_weight = NULL; /* a pin without weights is none */
    CHECK(ih_method_mosaic(&T, &o, &mo, A2, &err) == IH_OK);
    CHECK(!same_bits(A1, A2, n));
    free(pin);
    free(pw);
  }

  /* missing data: a window entirely NaN is skipped, NaN stays NaN, seams still meet */
  ih_raster Th = T;
  Th.z = malloc(n * sizeof *Th.z);
  memcpy(Th.z, T.z, n * sizeof *Th.z);
  for (size_t y = 0; y < 64; y++)
    for (size_t x = 0; x < 64; x++) Th.z[y * NX + x] = NAN; /* window (0, 0) */
  setup(&o, &mo, IH_METHOD_NAIVE);
  mo.on_tile = on_tile;
  mo.on_tile_user = &R;
  CHECK(ih_method_mosaic(&Th, &o, &mo, A1, &err) == IH_OK);
  size_t nan_ok = 0;
  for (size_t c = 0; c < n; c++) nan_ok += isnan(A1[c]) == isnan(Th.z[c]);
  CHECK(nan_ok == n);
  CHECK(R.n == 12 && windows_agree(&R, A1, 0));
  recs_free(&R);
  free(Th.z);

  /* (c) a tile frozen everywhere returns the frozen values */
  {
    ih_raster t = T;
    t.nx = 48;
    t.ny = 40;
    t.z = malloc(48 * 40 * sizeof *t.z);
    float *fz = malloc(48 * 40 * sizeof *fz), *w = malloc(48 * 40 * sizeof *w),
          *out = malloc(48 * 40 * sizeof *out);
    for (size_t y = 0; y < 40; y++)
      for (size_t x = 0; x < 48; x++) {
        t.z[y * 48 + x] = T.z[y * NX + x];
        fz[y * 48 + x] = T.z[y * NX + x] + 0.7f * (float)sin(0.3 * x + 0.2 * y);
        w[y * 48 + x] = 1;
      }
    ih_method ms[] = {IH_METHOD_RAW, IH_METHOD_SMOOTH, IH_METHOD_NAIVE};
    for (int k = 0; k < 3; k++) {
      setup(&o, &mo, ms[k]);
      CHECK(ih_method_tile(&t, &o, fz, w, out, NULL, &err) == IH_OK);
      CHECK_MSG(same_bits(out, fz, 48 * 40), "method %s", ih_method_name(ms[k]));
    }
    free(t.z);
    free(fz);
    free(w);
    free(out);
  }

  /* (d) cancel from progress and from on_tile */
  int calls = 0;
  setup(&o, &mo, IH_METHOD_NAIVE);
  mo.progress = (ih_progress){progress_cancel, &calls};
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_ERR_CANCELLED);
  CHECK(calls == 2);
  setup(&o, &mo, IH_METHOD_SMOOTH);
  calls = 0;
  mo.progress = (ih_progress){progress_cancel, &calls};
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_ERR_CANCELLED);
  setup(&o, &mo, IH_METHOD_NAIVE);
  R.cancel_at = 0;
  mo.on_tile = on_tile;
  mo.on_tile_user = &R;
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_ERR_CANCELLED);
  CHECK(R.n == 1);
  recs_free(&R);
  R.cancel_at = -1;

  /* a failing tile is named: one-row DEMs cannot be scored */
  {
    ih_raster t = T;
    t.ny = 1;
    setup(&o, &mo, IH_METHOD_NAIVE);
    mo.tile = 16;
    mo.overlap = 2;
    ih_error e2 = {0};
    CHECK(ih_method_mosaic(&t, &o, &mo, A1, &e2) != IH_OK);
    CHECK_MSG(strstr(e2.message, "tile 1 of ") != NULL, "%s", e2.message);
  }
  /* bad options */
  setup(&o, &mo, IH_METHOD_NAIVE);
  mo.overlap = 32;
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_ERR_ARG);
  mo.overlap = 7;
  CHECK(ih_method_mosaic(&T, &o, &mo, A1, &err) == IH_ERR_ARG);

  free(A1);
  free(A2);
  free(T.z);
  return check_summary();
}
