/* bench/bench_smooth.c: time ih_smooth_normals (and ih_box_mean) on a DEM grid.
 * Usage: bench_smooth [-r RUNS] [-t THREADS] [-f FILTER] [-i ITER] [-m] [-w] RAW NX NY RES
 *        bench_smooth [...] --synthetic NX NY
 * RAW is little-endian float32, row-major, row 0 north (gdal_translate -of ENVI -ot Float32);
 * values below -1e30 are taken as nodata. Prints the median and minimum wall time of RUNS
 * runs and the RMS and largest change. bench/bench_smooth.sh cuts a tile of the shared DTM. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "isohyp/smooth.h"

int main(int argc, char **argv) {
  int runs = 11, a = 1;
  ih_smooth_options o;
  ih_smooth_options_default(&o);
  o.threads = 1;
  for (; a < argc && argv[a][0] == '-' && strcmp(argv[a], "--synthetic"); a++) {
    if (!strcmp(argv[a], "-r") && a + 1 < argc) runs = atoi(argv[++a]);
    else if (!strcmp(argv[a], "-t") && a + 1 < argc) o.threads = atoi(argv[++a]);
    else if (!strcmp(argv[a], "-f") && a + 1 < argc) o.filter = atoi(argv[++a]);
    else if (!strcmp(argv[a], "-i") && a + 1 < argc) o.iterations = atoi(argv[++a]);
    else if (!strcmp(argv[a], "-m")) o.midpoint = 1;
    else if (!strcmp(argv[a], "-w")) o.wbt_compat = 1;
    else {
      fprintf(stderr, "bench_smooth: unknown option %s\n", argv[a]);
      return 2;
    }
  }
  size_t nx, ny;
  double res = 1.0;
  float *z;
  if (a < argc && !strcmp(argv[a], "--synthetic") && a + 2 < argc) {
    nx = strtoul(argv[a + 1], NULL, 10);
    ny = strtoul(argv[a + 2], NULL, 10);
    z = malloc(nx * ny * sizeof *z);
    unsigned s = 1;
    for (size_t i = 0; i < nx * ny; i++) {
      s = s * 1103515245u + 12345u;
      z[i] = (float)(100 + 5 * sin(i % nx * 0.05) + 0.1 * (s >> 16) / 65536.0);
    }
  } else if (a + 3 < argc) {
    nx = strtoul(argv[a + 1], NULL, 10);
    ny = strtoul(argv[a + 2], NULL, 10);
    res = atof(argv[a + 3]);
    z = malloc(nx * ny * sizeof *z);
    FILE *f = fopen(argv[a], "rb");
    if (!f || fread(z, sizeof *z, nx * ny, f) != nx * ny) {
      fprintf(stderr, "bench_smooth: cannot read %zu x %zu floats from %s\n", nx, ny, argv[a]);
      return 1;
    }
    fclose(f);
    for (size_t i = 0; i < nx * ny; i++)
      if (z[i] < -1e30f) z[i] = NAN;
  } else {
    fprintf(stderr, "usage: bench_smooth [-r RUNS] [-t THREADS] [-f FILTER] [-i ITER] [-m] [-w] "
                    "RAW NX NY RES | --synthetic NX NY\n");
    return 2;
  }
  float *out = malloc(nx * ny * sizeof *out);
  double *t = malloc(runs * sizeof *t), *tw = malloc(runs * sizeof *tw), *tc = malloc(runs * sizeof *tc),
         *tb = malloc(runs * sizeof *tb);
  ih_error err = {0};
  ih_smooth_workspace *ws = ih_smooth_workspace_new();
  for (int k = 0; k < runs; k++) {
    double t0 = bench_wall_seconds();
    if (ih_smooth_normals(z, nx, ny, res, &o, out, &err)) { /* fresh scratch memory */
      fprintf(stderr, "bench_smooth: %s\n", err.message);
      return 1;
    }
    t[k] = bench_wall_seconds() - t0;
    t0 = bench_wall_seconds();
    double c0 = bench_process_cpu_seconds();
    ih_smooth_normals_ws(ws, z, nx, ny, res, &o, out, &err); /* reused workspace */
    tw[k] = bench_wall_seconds() - t0;
    tc[k] = bench_process_cpu_seconds() - c0;
    t0 = bench_wall_seconds();
    ih_box_mean(z, nx, ny, 10, out, o.threads, NULL); /* overwritten below */
    tb[k] = bench_wall_seconds() - t0;
  }
  ih_smooth_workspace_free(ws);
  ih_smooth_normals(z, nx, ny, res, &o, out, &err);
  double e = 0, mx = 0;
  size_t n = 0;
  for (size_t i = 0; i < nx * ny; i++)
    if (!isnan(z[i])) {
      double d = out[i] - z[i];
      e += d * d;
      mx = fmax(mx, fabs(d));
      n++;
    }
  qsort(t, runs, sizeof *t, bench_cmp_double);
  qsort(tb, runs, sizeof *tb, bench_cmp_double);
  qsort(tc, runs, sizeof *tc, bench_cmp_double);
  qsort(tw, runs, sizeof *tw, bench_cmp_double);
  printf("grid %zux%zu filter=%d theta=%g iterations=%d wbt=%d midpoint=%d threads=%d: \n"
         "  smooth, fresh memory: wall median %.2f ms min %.2f ms\n"
         "  smooth, workspace: wall median %.2f ms min %.2f ms, CPU median %.2f ms\n"
         "  box_mean r=10 median %.2f ms\n  RMS change %.4f m, max %.4f m\n",
         nx, ny, o.filter, o.threshold_deg, o.iterations, o.wbt_compat, o.midpoint, o.threads,
         t[runs / 2] * 1e3, t[0] * 1e3, tw[runs / 2] * 1e3, tw[0] * 1e3, tc[runs / 2] * 1e3,
         tb[runs / 2] * 1e3, sqrt(e / (n ? n : 1)), mx);
  free(z);
  free(out);
  free(t);
  free(tb);
  free(tc);
  free(tw);
  return 0;
}
