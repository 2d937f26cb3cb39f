/* bench/bench_tin.c: the triangulation and Z0 gridding (src/tin/) against CGAL and
 * gdal_grid, side by side in one run; medians of REPS runs, printed as ratios.
 *
 *   bench_tin [N [M [NX [REPS]]]]     defaults 1000000 100000 256 5
 *
 * 1. Delaunay build of N random integer points in [0, 2^20)^2: ih_tin_build against
 *    CGAL's Delaunay_triangulation_2<Epick>::insert(range) (bench_tin_cgal, built when
 *    CGAL is found; same generator and seed).
 * 2. Z0 on an NX x NX grid over M such points: ih_tin_grid_z0 against CGAL's
 *    natural_neighbor_coordinates_2 + sum w z per cell, in cells per second (one core).
 * 3. gdal_grid -a linear (Delaunay-linear, not natural neighbours) on the same M points
 *    and grid, timed as a whole process (start-up and CSV parsing included), if
 *    gdal_grid is on the PATH.
 * The isohyp and CGAL runs alternate, and the ratio is the median of the per-pair ratios,
 * so that both sides see the same load. Timings on a shared machine are indicative only. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_util.h"
#include "isohyp/tin.h"

static uint64_t g_state;
static uint64_t rnd(void) {
  uint64_t z = (g_state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/* Must match bench_tin_cgal.cpp. */
static void make_points(size_t n, uint64_t seed, int32_t *x, int32_t *y, double *z) {
  g_state = seed;
  for (size_t i = 0; i < n; i++) {
    x[i] = (int32_t)(rnd() % (1u << 20));
    y[i] = (int32_t)(rnd() % (1u << 20));
    z[i] = 100.0 + 1e-4 * x[i] - 2e-4 * y[i];
  }
}

static double median(const double *v, int n) {
  double s[100];
  memcpy(s, v, (size_t)n * sizeof *s);
  qsort(s, (size_t)n, sizeof *s, bench_cmp_double);
  return s[n / 2];
}

/* One CGAL run (bench_tin_cgal with REPS 1) in `mode`; the value of the line `key`. */
static double run_cgal(size_t n, size_t m, int nx, const char *mode, const char *key) {
  double v = NAN;
#ifdef IH_BENCH_CGAL
  char cmd[4096], line[256], fmt[64];
  snprintf(cmd, sizeof cmd, "'%s' %zu %zu %d 1 %s", IH_BENCH_CGAL, n, m, nx, mode);
  snprintf(fmt, sizeof fmt, "%s %%lf", key);
  FILE *p = popen(cmd, "r");
  while (p && fgets(line, sizeof line, p)) sscanf(line, fmt, &v);
  if (p) pclose(p);
#else
  (void)n, (void)m, (void)nx, (void)mode, (void)key;
#endif
  return v;
}

int main(int argc, char **argv) {
  size_t n = argc > 1 ? strtoul(argv[1], 0, 10) : 1000000;
  size_t m = argc > 2 ? strtoul(argv[2], 0, 10) : 100000;
  int nx = argc > 3 ? atoi(argv[3]) : 256, reps = argc > 4 ? atoi(argv[4]) : 5;
  if (n < 3 || m < 3 || nx < 1 || reps < 1 || reps > 100) {
    fprintf(stderr, "usage: bench_tin [N [M [NX [REPS]]]]\n");
    return 2;
  }
  size_t big = n > m ? n : m;
  int32_t *x = malloc(big * sizeof *x), *y = malloc(big * sizeof *y);
  double *z = malloc(big * sizeof *z), tb[100], tg[100];
  float *grid = malloc((size_t)nx * nx * sizeof *grid);
  ih_error err;
  ih_tin *T;
  printf(
      "bench_tin: N=%zu build points, M=%zu grid points, %dx%d grid, median of %d\n"
      "(a shared machine, not quiet: indicative only)\n\n",
      n, m, nx, nx, reps);

  /* Runs alternate (isohyp, CGAL, isohyp, ...) so that both see the same load; the
   * ratio column is the median of the per-pair ratios. */
  double cb[100], cg[100], rb[100], rg[100], cgal_check = NAN;
  int have_cgal = 0;
#ifdef IH_BENCH_CGAL
  have_cgal = 1;
#endif
  make_points(n, 1, x, y, z);
  size_t mem = 0, sites = 0;
  for (int r = 0; r < reps; r++) {
    double t0 = bench_wall_seconds();
    if (ih_tin_build(n, x, y, z, NULL, &T, &err)) {
      fprintf(stderr, "bench_tin: %s\n", err.message);
      return 1;
    }
    tb[r] = bench_wall_seconds() - t0;
    mem = ih_tin_memory(T);
    sites = ih_tin_site_count(T);
    ih_tin_free(T);
    cb[r] = have_cgal ? run_cgal(n, m, nx, "build", "cgal_build_s") : NAN;
    rb[r] = cb[r] / tb[r];
  }

  make_points(m, 2, x, y, z);
  if (ih_tin_build(m, x, y, z, NULL, &T, &err)) {
    fprintf(stderr, "bench_tin: %s\n", err.message);
    return 1;
  }
  double lo = 0.05 * (1 << 20), d = 0.9 * (1 << 20) / nx, check = 0;
  for (int r = 0; r < reps; r++) {
    size_t out;
    double t0 = bench_wall_seconds();
    if (ih_tin_grid_z0(T, lo + 0.5 * d, lo + 0.5 * d, d, d, (size_t)nx, (size_t)nx, grid, &out,
                       &err)) {
      fprintf(stderr, "bench_tin: %s\n", err.message);
      return 1;
    }
    tg[r] = bench_wall_seconds() - t0;
    check = 0;
    for (int i = 0; i < nx * nx; i++) check += grid[i];
    cg[r] = have_cgal ? run_cgal(n, m, nx, "grid", "cgal_nn_cells_per_s") : NAN;
    if (r == 0 && have_cgal) cgal_check = run_cgal(n, m, nx, "grid", "cgal_check");
    rg[r] = ((double)nx * nx / tg[r]) / cg[r];
  }
  ih_tin_free(T);
  double iso_build = median(tb, reps), iso_rate = (double)nx * nx / median(tg, reps);
  double cgal_build = median(cb, reps), cgal_rate = median(cg, reps);

  printf("%-36s %12s %12s %10s\n", "", "isohyp", "CGAL", "ratio");
  printf("%-36s %10.3f s %10.3f s %9.2fx  (CGAL time / isohyp time)\n", "Delaunay build", iso_build,
         cgal_build, median(rb, reps));
  printf("%-36s %10.0f/s %10.0f/s %9.2fx  (isohyp rate / CGAL rate)\n", "Z0 cells per second",
         iso_rate, cgal_rate, median(rg, reps));
  printf("%-36s %12.1f\n", "isohyp memory, bytes per site", (double)mem / (double)sites);
  printf("%-36s %12.6g %12.6g  (mean Z0; should agree)\n", "check", check / ((double)nx * nx),
         cgal_check / ((double)nx * nx));
  if (!have_cgal) printf("(CGAL was not found at configure time: no CGAL column)\n");

  /* gdal_grid -a linear on the same M points and grid, as a whole process. */
  if (system("command -v gdal_grid >/dev/null 2>&1") == 0) {
    char dir[] = "/tmp/ih_bench_tin_XXXXXX";
    if (!mkdtemp(dir)) return 1;
    char csv[128], vrt[128], tif[128], cmd[1024];
    snprintf(csv, sizeof csv, "%s/pts.csv", dir);
    snprintf(vrt, sizeof vrt, "%s/pts.vrt", dir);
    snprintf(tif, sizeof tif, "%s/out.tif", dir);
    FILE *f = fopen(csv, "w");
    fprintf(f, "x,y,z\n");
    for (size_t i = 0; i < m; i++) fprintf(f, "%d,%d,%.17g\n", x[i], y[i], z[i]);
    fclose(f);
    f = fopen(vrt, "w");
    fprintf(f,
            "<OGRVRTDataSource><OGRVRTLayer name=\"pts\"><SrcDataSource>%s</SrcDataSource>"
            "<GeometryType>wkbPoint</GeometryType><GeometryField encoding=\"PointFromColumns\" "
            "x=\"x\" y=\"y\" z=\"z\"/></OGRVRTLayer></OGRVRTDataSource>\n",
            csv);
    fclose(f);
    snprintf(cmd, sizeof cmd,
             "gdal_grid -q -a linear -txe %.17g %.17g -tye %.17g %.17g -outsize %d %d -ot Float32 "
             "-of GTiff -l pts '%s' '%s' >/dev/null 2>&1",
             lo, lo + nx * d, lo, lo + nx * d, nx, nx, vrt, tif);
    double tgd[100];
    int ok = 1;
    for (int r = 0; r < reps && ok; r++) {
      double t0 = bench_wall_seconds();
      ok = system(cmd) == 0;
      tgd[r] = bench_wall_seconds() - t0;
    }
    if (ok) {
      double rate = (double)nx * nx / median(tgd, reps);
      printf("%-36s %10.0f/s %12s %9.2fx  (isohyp Z0 rate / gdal_grid rate)\n",
             "gdal_grid -a linear, whole process", rate, "", iso_rate / rate);
    } else {
      printf("gdal_grid failed: %s\n", cmd);
    }
    unlink(csv);
    unlink(vrt);
    unlink(tif);
    rmdir(dir);
  } else {
    printf("(gdal_grid not on the PATH: no gdal_grid line)\n");
  }
  free(x);
  free(y);
  free(z);
  free(grid);
  return 0;
}
