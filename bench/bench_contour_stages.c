/* bench/bench_contour_stages.c: `bench_contour_stages DEM [INTERVAL [EPS [OUTDIR]]]`:
 * times each contour stage of isohyp on one DEM, and compares isohyp's simplifier with
 * GEOS's TopologyPreservingSimplifier at the same tolerance:
 *   read (ih_raster_read), extract (ih_contours_extract, median of 3), simplify
 *   (ih_contours_simplify, median of 3), GEOS TPS (GEOSTopologyPreserveSimplify on one
 *   MultiLineString of all lines, its conversion timed apart), and whether each
 *   simplified set is still simple (GEOSisSimple: no crossings or touches), and the
 *   GeoJSON write (ih_contours_write) when OUTDIR is given. IH_BENCH_NO_GEOS=1 skips
 *   GEOS (slow on large sets).
 * Wall-clock times; the machine may be shared, so these are indications only. */
#define _DEFAULT_SOURCE
#include <geos_c.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "isohyp/contour.h"
#include "isohyp/raster.h"

static ih_contour_set copy_set(const ih_contour_set *s) {
  ih_contour_set c = *s;
  size_t nv = ih_contour_set_vertices(s);
  c.lines = malloc((s->count ? s->count : 1) * sizeof *c.lines);
  c.pool_ = malloc((nv ? nv : 1) * 2 * sizeof(double));
  double *d = c.pool_;
  for (size_t i = 0; i < s->count; i++) {
    c.lines[i] = s->lines[i];
    c.lines[i].xy = d;
    memcpy(d, s->lines[i].xy, 2 * s->lines[i].n * sizeof(double));
    d += 2 * s->lines[i].n;
  }
  return c;
}

static GEOSGeometry *to_geos(GEOSContextHandle_t h, const ih_contour_set *s) {
  GEOSGeometry **g = malloc((s->count ? s->count : 1) * sizeof *g);
  for (size_t i = 0; i < s->count; i++)
    g[i] = GEOSGeom_createLineString_r(
        h, GEOSCoordSeq_copyFromBuffer_r(h, s->lines[i].xy, (unsigned)s->lines[i].n, 0, 0));
  GEOSGeometry *m = GEOSGeom_createCollection_r(h, GEOS_MULTILINESTRING, g, (unsigned)s->count);
  free(g);
  return m;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: bench_contour_stages DEM [INTERVAL [EPS [OUTDIR]]]\n");
    return 2;
  }
  double iv = argc > 2 ? atof(argv[2]) : 5, eps = argc > 3 ? atof(argv[3]) : 0.1;
  const char *outdir = argc > 4 ? argv[4] : NULL;
  ih_error err = {0};
  ih_raster r;
  double t0 = bench_wall_seconds();
  if (ih_raster_read(argv[1], 1, &r, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  double t_read = bench_wall_seconds() - t0, mpx = (double)r.nx * (double)r.ny / 1e6;
  ih_contour_options o = {iv, 0, IH_SADDLE_MEAN};
  ih_contour_set raw;
  double te[3], ts[3];
  for (int k = 0; k < 3; k++) {
    t0 = bench_wall_seconds();
    if (ih_contours_extract(&r, &o, &raw, &err)) {
      fprintf(stderr, "%s\n", err.message);
      return 1;
    }
    te[k] = bench_wall_seconds() - t0;
    if (k < 2) ih_contour_set_free(&raw);
  }
  qsort(te, 3, sizeof *te, bench_cmp_double);
  size_t nv = ih_contour_set_vertices(&raw);
  printf("DEM %zux%zu (%.1f Mpixel), interval %g: %zu lines, %zu vertices\n", r.nx, r.ny, mpx, iv,
         raw.count, nv);
  printf("read              %8.3f s\n", t_read);
  printf("extract (median)  %8.3f s  %7.1f Mpixel/s\n", te[1], mpx / te[1]);
  ih_contour_set simp = {0};
  ih_simplify_stats st = {0};
  for (int k = 0; k < 3; k++) {
    if (k) ih_contour_set_free(&simp);
    simp = copy_set(&raw);
    t0 = bench_wall_seconds();
    ih_contours_simplify(&simp, eps, &st, &err);
    ts[k] = bench_wall_seconds() - t0;
  }
  qsort(ts, 3, sizeof *ts, bench_cmp_double);
  printf("isohyp simplify   %8.3f s  eps %g: %zu -> %zu vertices, %zu shortcuts refused\n", ts[1],
         eps, st.vertices_in, st.vertices_out, st.topology_splits);
  GEOSContextHandle_t h = GEOS_init_r();
  if (getenv("IH_BENCH_NO_GEOS")) goto write;
  t0 = bench_wall_seconds();
  GEOSGeometry *g = to_geos(h, &raw);
  double t_conv = bench_wall_seconds() - t0;
  t0 = bench_wall_seconds();
  GEOSGeometry *gs = GEOSTopologyPreserveSimplify_r(h, g, eps);
  double t_tps = bench_wall_seconds() - t0;
  int gnv = gs ? GEOSGetNumCoordinates_r(h, gs) : -1;
  printf("GEOS TPS          %8.3f s  eps %g: %zu -> %d vertices (+ %.3f s to build the GEOS "
         "geometry)\n",
         t_tps, eps, nv, gnv, t_conv);
  GEOSGeometry *gm = to_geos(h, &simp);
  printf("simple after simplification: isohyp %s, GEOS %s\n",
         GEOSisSimple_r(h, gm) == 1 ? "yes" : "NO", gs && GEOSisSimple_r(h, gs) == 1 ? "yes" : "NO");
  GEOSGeom_destroy_r(h, gm);
  if (gs) GEOSGeom_destroy_r(h, gs);
  GEOSGeom_destroy_r(h, g);
write:
  GEOS_finish_r(h);
  if (outdir) {
    char path[4096];
    snprintf(path, sizeof path, "%s/stages.geojson", outdir);
    t0 = bench_wall_seconds();
    if (ih_contours_write(&simp, path, r.crs_wkt, &err)) fprintf(stderr, "%s\n", err.message);
    printf("write GeoJSON     %8.3f s  (%zu vertices)\n", bench_wall_seconds() - t0, st.vertices_out);
    ih_contour_set_free(&raw);
    raw = simp;
    simp.lines = NULL;
    simp.pool_ = NULL;
  }
  ih_contour_set_free(&simp);
  ih_contour_set_free(&raw);
  ih_raster_free(&r);
  return 0;
}
