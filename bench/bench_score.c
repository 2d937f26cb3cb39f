/* bench/bench_score.c: time of the contour-quality score S_λ (isohyp/score.h) per
 * 256 x 256 tile: the exact evaluation (ih_tin_natural_neighbors at every cell), the fast
 * one (row sweep) with its stages, and the incremental re-score after a local change of A
 * (a ±0.5 m bump in a 17 x 17 window), as medians over tiles of a DEM resampled to
 * 0.5 m (GDAL bilinear). Not a test; quick runs only (the machine is shared).
 *
 * Usage: bench_score [--dem F] [--res 0.5] [--tiles N] [--intervals 5,2.5] [--reps R]
 *                    [--sweep]
 * Default DEM: ../shared/data/dem/alsroads_j5gr_dtm_north.tif next to the source tree.
 * --sweep prints the mean mse of the raw isolines over the tiles for a range of
 * min_slope values per interval (the table behind IH_SCORE_FLAT_SPACING). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gdal.h>
#include <gdal_utils.h>

#include "bench_util.h"
#include "isohyp/contour.h"
#include "isohyp/raster.h"
#include "isohyp/score.h"

static double median(double *v, size_t n) {
  qsort(v, n, sizeof *v, bench_cmp_double);
  return n ? (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2])) : NAN;
}

/* The DEM resampled to res, in memory. */
static int load(const char *path, double res, ih_raster *out) {
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
  if (!ds) return -1;
  char r[32];
  snprintf(r, sizeof r, "%.17g", res);
  char *argv[] = {"-tr", r, r, "-r", "bilinear", "-of", "GTiff", NULL};
  GDALTranslateOptions *o = GDALTranslateOptionsNew(argv, NULL);
  GDALDatasetH t = GDALTranslate("/vsimem/bench_score.tif", ds, o, NULL);
  GDALTranslateOptionsFree(o);
  GDALClose(ds);
  if (!t) return -1;
  GDALClose(t);
  ih_error err;
  int rc = ih_raster_read("/vsimem/bench_score.tif", 1, out, &err) != IH_OK;
  VSIUnlink("/vsimem/bench_score.tif");
  return rc;
}

/* Tile k of the DEM (256 x 256, row-major over the DEM), NULL-free: 0 when it has no
 * missing cell. */
static int tile(const ih_raster *R, size_t ti, size_t tj, ih_raster *T) {
  ih_error err;
  if (ih_raster_alloc(T, 256, 256, R->x0 + (double)ti * 256 * R->dx, R->y0 - (double)tj * 256 * R->dy,
                      R->dx, R->dy, NULL, &err))
    return -1;
  for (size_t j = 0; j < 256; j++)
    for (size_t i = 0; i < 256; i++) {
      float v = R->z[(tj * 256 + j) * R->nx + ti * 256 + i];
      if (ih_raster_missing(R, v)) {
        ih_raster_free(T);
        return -1;
      }
      T->z[j * 256 + i] = v;
    }
  return 0;
}

static uint64_t rng = 0x853c49e6748fea9bULL;
static double urand(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}

int main(int argc, char **argv) {
  const char *dem = NULL;
  double res = 0.5, ivs[8] = {5, 2.5};
  int niv = 2, ntiles = 6, reps = 5, sweep = 0;
  for (int a = 1; a < argc; a++) {
    if (!strcmp(argv[a], "--dem") && a + 1 < argc) dem = argv[++a];
    else if (!strcmp(argv[a], "--res") && a + 1 < argc) res = atof(argv[++a]);
    else if (!strcmp(argv[a], "--tiles") && a + 1 < argc) ntiles = atoi(argv[++a]);
    else if (!strcmp(argv[a], "--reps") && a + 1 < argc) reps = atoi(argv[++a]);
    else if (!strcmp(argv[a], "--sweep")) sweep = 1;
    else if (!strcmp(argv[a], "--intervals") && a + 1 < argc) {
      niv = 0;
      for (char *s = strtok(argv[++a], ","); s && niv < 8; s = strtok(NULL, ",")) ivs[niv++] = atof(s);
    } else {
      fprintf(stderr, "usage: bench_score [--dem F] [--res 0.5] [--tiles N] [--intervals 5,2.5] "
                      "[--reps R] [--sweep]\n");
      return 2;
    }
  }
  char def[4096];
  if (!dem) {
    snprintf(def, sizeof def, "%s/../shared/data/dem/alsroads_j5gr_dtm_north.tif", IH_SOURCE_DIR);
    dem = def;
  }
  ih_raster R;
  if (load(dem, res, &R)) {
    fprintf(stderr, "bench_score: cannot read %s\n", dem);
    return 1;
  }
  size_t tx = R.nx / 256, ty = R.ny / 256;
  ih_raster *tiles = calloc(tx * ty, sizeof *tiles);
  size_t nt = 0;
  /* spread the tiles over the DEM */
  for (size_t k = 0; k < tx * ty && (int)nt < ntiles; k += (tx * ty + ntiles - 1) / ntiles)
    if (tile(&R, k % tx, k / tx, &tiles[nt]) == 0) nt++;
  printf("bench_score: %s at %g, %zu tiles of 256 x 256 (wall ms; cpu ms of this thread in "
         "brackets; the machine was shared, not quiet)\n",
         dem, res, nt);
  ih_error err;
  if (sweep) {
    double ss[] = {0, 0.005, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3};
    size_t ns = sizeof ss / sizeof *ss;
    for (int v = 0; v < niv; v++) {
      printf("interval %g: mean mse of the raw isolines by min_slope (default %g):\n", ivs[v],
             ivs[v] / IH_SCORE_FLAT_SPACING);
      for (size_t k = 0; k < ns; k++) {
        double acc = 0;
        for (size_t t = 0; t < nt; t++) {
          ih_score_options o;
          ih_score_options_default(&o);
          o.interval = ivs[v];
          o.min_slope = ss[k];
          ih_score s;
          if (ih_score_dem(&tiles[t], NULL, &o, &s, NULL, &err)) return 1;
          acc += s.mse;
        }
        printf("  s = %-6g mse %.5f\n", ss[k], acc / (double)nt);
      }
    }
    return 0;
  }
  for (int v = 0; v < niv; v++) {
    double *ex = calloc(nt, sizeof *ex), *fa = calloc(nt, sizeof *fa), *fc = calloc(nt, sizeof *fc);
    double *st[4], *re = calloc(nt * 20, sizeof *re), *rc = calloc(nt * 20, sizeof *rc);
    for (int k = 0; k < 4; k++) st[k] = calloc(nt, sizeof **st);
    size_t nre = 0, verts = 0, nlocal = 0;
    double maxrel = 0;
    for (size_t t = 0; t < nt; t++) {
      ih_raster *T = &tiles[t];
      ih_score_options o;
      ih_score_options_default(&o);
      o.interval = ivs[v];
      ih_score se, sf;
      o.exact = 1;
      double a = bench_wall_seconds();
      if (ih_score_dem(T, NULL, &o, &se, NULL, &err)) return 1;
      ex[t] = bench_wall_seconds() - a;
      o.exact = 0;
      double *w = malloc((size_t)reps * sizeof *w), *c = malloc((size_t)reps * sizeof *c);
      for (int r = 0; r < reps; r++) {
        double b = bench_wall_seconds(), cb = bench_thread_cpu_seconds();
        if (ih_score_dem(T, NULL, &o, &sf, NULL, &err)) return 1;
        w[r] = bench_wall_seconds() - b;
        c[r] = bench_thread_cpu_seconds() - cb;
      }
      fa[t] = median(w, (size_t)reps);
      fc[t] = median(c, (size_t)reps);
      free(w), free(c);
      double rel = fabs(sf.S - se.S) / se.S;
      if (rel > maxrel) maxrel = rel;
      verts += sf.sites;
      /* stages: extract, simplify, interpolate (sites + sweep) */
      ih_contour_options co;
      ih_contour_options_default(&co);
      co.interval = ivs[v];
      ih_contour_set C;
      double s0 = bench_wall_seconds();
      ih_contours_extract(T, &co, &C, &err);
      double s1 = bench_wall_seconds();
      ih_contours_simplify(&C, 0.1, NULL, &err);
      double s2 = bench_wall_seconds();
      float *I = malloc(256 * 256 * sizeof *I);
      ih_score_interpolate(T, &C, &o, I, &err);
      double s3 = bench_wall_seconds();
      st[0][t] = s1 - s0, st[1][t] = s2 - s1, st[2][t] = s3 - s2;
      free(I);
      ih_contour_set_free(&C);
      /* re-scores */
      ih_scorer *sc;
      if (ih_scorer_new(T, &o, &sc, &err)) return 1;
      float *A = malloc(256 * 256 * sizeof *A);
      memcpy(A, T->z, 256 * 256 * sizeof *A);
      ih_score s;
      ih_scorer_score(sc, A, &s, &err);
      for (int k = 0; k < 20; k++) {
        size_t ci = 9 + (size_t)(urand() * 238), cj = 9 + (size_t)(urand() * 238);
        double amp = urand() < 0.5 ? -0.5 : 0.5;
        for (size_t j = cj - 8; j <= cj + 8; j++)
          for (size_t i = ci - 8; i <= ci + 8; i++) {
            double r2 = ((double)i - ci) * ((double)i - ci) + ((double)j - cj) * ((double)j - cj);
            A[j * 256 + i] += (float)(amp * exp(-r2 / 16));
          }
        double b = bench_wall_seconds(), cb = bench_thread_cpu_seconds();
        if (ih_scorer_rescore(sc, A, ci - 8, cj - 8, 17, 17, &s, &err)) return 1;
        re[nre] = bench_wall_seconds() - b;
        rc[nre++] = bench_thread_cpu_seconds() - cb;
        nlocal += ih_scorer_last_local(sc);
      }
      free(A);
      ih_scorer_free(sc);
    }
    double mex = median(ex, nt), mfa = median(fa, nt), mfc = median(fc, nt);
    double m0 = median(st[0], nt), m1 = median(st[1], nt), m2 = median(st[2], nt);
    double mre = median(re, nre), mrc = median(rc, nre);
    printf("interval %g m: %.0f sites/tile; exact %.1f ms, fast %.2f ms [%.2f] (extract %.2f, "
           "simplify %.2f, interpolate %.2f), re-score %.2f ms [%.2f] (%zu of %zu local); max "
           "|S_fast/S_exact - 1| %.2g\n",
           ivs[v], (double)verts / (double)nt, 1e3 * mex, 1e3 * mfa, 1e3 * mfc, 1e3 * m0, 1e3 * m1,
           1e3 * m2, 1e3 * mre, 1e3 * mrc, nlocal, nre, maxrel);
    free(ex), free(fa), free(fc), free(re), free(rc);
    for (int k = 0; k < 4; k++) free(st[k]);
  }
  return 0;
}
