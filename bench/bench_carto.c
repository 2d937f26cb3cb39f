/* bench/bench_carto.c: time the cartography stage (ih_carto_build: dots, index contours,
 * slope lines, Bezier fitting) on the contours of a DEM.
 * Usage: bench_carto [-r RUNS] [-t THREADS] [-i INTERVAL] [-s RDP_EPSILON] [-b BEZIER_ERROR]
 *                    [DEM]   (default ../shared/data/dem/alsroads_j5gr_dtm_north.tif)
 * The contours are extracted once (and simplified when -s > 0); only ih_carto_build is
 * timed. Prints the median and minimum wall time of RUNS runs (and the calling thread's CPU
 * time, the better figure on a busy machine with -t 1) and the stage's counts. */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "isohyp/carto.h"
#include "isohyp/contour.h"
#include "isohyp/raster.h"

int main(int argc, char **argv) {
  int runs = 11, a = 1;
  double interval = 5, eps = 0;
  const char *path = IH_SOURCE_DIR "/../shared/data/dem/alsroads_j5gr_dtm_north.tif";
  ih_carto_options o;
  ih_carto_options_default(&o);
  for (; a < argc && argv[a][0] == '-'; a++) {
    if (!strcmp(argv[a], "-r") && a + 1 < argc) runs = atoi(argv[++a]);
    else if (!strcmp(argv[a], "-t") && a + 1 < argc) o.threads = atoi(argv[++a]);
    else if (!strcmp(argv[a], "-i") && a + 1 < argc) interval = atof(argv[++a]);
    else if (!strcmp(argv[a], "-s") && a + 1 < argc) eps = atof(argv[++a]);
    else if (!strcmp(argv[a], "-b") && a + 1 < argc) o.bezier_error = atof(argv[++a]);
    else {
      fprintf(stderr, "bench_carto: unknown option %s\n", argv[a]);
      return 2;
    }
  }
  if (a < argc) path = argv[a];
  if (runs < 1) runs = 1;
  ih_error err = {0};
  ih_raster dem;
  if (ih_raster_read(path, 1, &dem, &err)) {
    fprintf(stderr, "bench_carto: %s\n", err.message);
    return 1;
  }
  ih_contour_options co;
  ih_contour_options_default(&co);
  co.interval = interval;
  ih_contour_set cs;
  if (ih_contours_extract(&dem, &co, &cs, &err) || (eps > 0 && ih_contours_simplify(&cs, eps, NULL, &err))) {
    fprintf(stderr, "bench_carto: %s\n", err.message);
    return 1;
  }
  double *t = malloc(runs * sizeof *t), *c = malloc(runs * sizeof *c);
  ih_carto_stats s = {0};
  for (int r = 0; r < runs; r++) {
    ih_carto_set out;
    double t0 = bench_wall_seconds(), c0 = bench_thread_cpu_seconds();
    if (ih_carto_build(&cs, &dem, NULL, &o, &out, &s, &err)) {
      fprintf(stderr, "bench_carto: %s\n", err.message);
      return 1;
    }
    t[r] = bench_wall_seconds() - t0;
    c[r] = bench_thread_cpu_seconds() - c0;
    ih_carto_set_free(&out);
  }
  qsort(t, runs, sizeof *t, bench_cmp_double);
  qsort(c, runs, sizeof *c, bench_cmp_double);
  printf("dem %zux%zu, interval %g, rdp %g, bezier %g, threads %d: %zu lines, %zu vertices\n", dem.nx,
         dem.ny, interval, eps, o.bezier_error, o.threads, cs.count, ih_contour_set_vertices(&cs));
  printf("carto: wall median %.2f ms, min %.2f ms; this thread's CPU median %.2f ms, min %.2f ms; %d runs\n",
         1e3 * t[runs / 2], 1e3 * t[0], 1e3 * c[runs / 2], 1e3 * c[0], runs);
  printf("dropped %zu, knolls %zu, elongated %zu, depressions %zu, nested %zu, contours %zu, index %zu, "
         "slope lines %zu, winding disagreements %zu\n",
         s.loops_dropped, s.knolls, s.elongated_knolls, s.depressions, s.nested_dots_dropped, s.contours,
         s.index_contours, s.slope_lines, s.winding_disagreements);
  printf("fit: %zu vertices in, %zu out (%zu curves, %zu straight, %zu corners)\n", s.vertices_in,
         s.vertices_out, s.curves, s.straights, s.corners);
  free(t);
  free(c);
  ih_contour_set_free(&cs);
  ih_raster_free(&dem);
  return 0;
}
