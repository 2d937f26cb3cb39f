/* tests/unit/test_contour_topology.c: no two contours cross or touch, before and after
 * simplification, checked with GEOS (independent of the library's own predicates).
 *
 * All lines of a set (every level) go into one GEOS MultiLineString; GEOSisSimple is
 * true exactly when every line is simple and lines meet only at end points of open
 * lines (the OGC rule), and marching-squares ends never coincide, so "simple" means no
 * crossing and no touching anywhere. Grids: the shared 1 m DTM, a noisy egg-crate (many
 * saddles) and grids of small integers (every cell a saddle or a sample exactly at a
 * level). Also: a naive per-line RDP (no topology check) at the same tolerance DOES
 * make crossings on the saddle-rich grid, so the check is not vacuous, and on the DTM
 * the nesting of rings (which ring contains which line's first vertex) is unchanged.
 */
#include <geos_c.h>
#include <string.h>

#include "check.h"
#include "unit/contour_util.h"

static GEOSContextHandle_t gh;

static GEOSGeometry *line_geom(const ih_polyline *l) {
  GEOSCoordSequence *cs = GEOSCoordSeq_copyFromBuffer_r(gh, l->xy, (unsigned)l->n, 0, 0);
  return GEOSGeom_createLineString_r(gh, cs);
}

/* 1 simple, 0 not, -1 GEOS failed. */
static int set_simple(const ih_contour_set *s) {
  GEOSGeometry **g = malloc((s->count ? s->count : 1) * sizeof *g);
  for (size_t i = 0; i < s->count; i++) g[i] = line_geom(&s->lines[i]);
  GEOSGeometry *m = GEOSGeom_createCollection_r(gh, GEOS_MULTILINESTRING, g, (unsigned)s->count);
  char r = GEOSisSimple_r(gh, m);
  GEOSGeom_destroy_r(gh, m);
  free(g);
  return r == 1 ? 1 : r == 0 ? 0 : -1;
}

/* Plain RDP on one line range, no topology: keeps vertices in keep[]. */
static void naive_rdp(const double *xy, size_t a, size_t b, double eps, char *keep) {
  if (b <= a + 1) return;
  double dmax = -1;
  size_t f = a + 1;
  for (size_t k = a + 1; k < b; k++) {
    double d = seg_dist(xy[2 * k], xy[2 * k + 1], xy[2 * a], xy[2 * a + 1], xy[2 * b], xy[2 * b + 1]);
    if (d > dmax) dmax = d, f = k;
  }
  if (dmax <= eps) return;
  keep[f] = 1;
  naive_rdp(xy, a, f, eps, keep);
  naive_rdp(xy, f, b, eps, keep);
}

static void naive_simplify(ih_contour_set *s, double eps) {
  for (size_t i = 0; i < s->count; i++) {
    ih_polyline *l = &s->lines[i];
    char *keep = calloc(l->n, 1);
    keep[0] = keep[l->n - 1] = 1;
    if (l->closed && l->n > 4) {
      size_t h = l->n / 2; /* split the ring in two halves */
      keep[h] = 1;
      naive_rdp(l->xy, 0, h, eps, keep);
      naive_rdp(l->xy, h, l->n - 1, eps, keep);
    } else {
      naive_rdp(l->xy, 0, l->n - 1, eps, keep);
    }
    size_t q = 0;
    for (size_t k = 0; k < l->n; k++)
      if (keep[k]) l->xy[2 * q] = l->xy[2 * k], l->xy[2 * q + 1] = l->xy[2 * k + 1], q++;
    l->n = q;
    free(keep);
  }
}

/* For every ring A and every line B != A: is B's first vertex inside A? */
static char *nesting(const ih_contour_set *s) {
  size_t n = s->count;
  char *m = calloc(n * n + 1, 1);
  for (size_t a = 0; a < n; a++) {
    if (!s->lines[a].closed || s->lines[a].n < 4) continue;
    GEOSGeometry *ring = GEOSGeom_createLinearRing_r(
        gh, GEOSCoordSeq_copyFromBuffer_r(gh, s->lines[a].xy, (unsigned)s->lines[a].n, 0, 0));
    GEOSGeometry *poly = GEOSGeom_createPolygon_r(gh, ring, NULL, 0);
    const GEOSPreparedGeometry *pp = GEOSPrepare_r(gh, poly);
    for (size_t b = 0; b < n; b++) {
      if (b == a) continue;
      GEOSGeometry *pt = GEOSGeom_createPointFromXY_r(gh, s->lines[b].xy[0], s->lines[b].xy[1]);
      m[a * n + b] = GEOSPreparedContains_r(gh, pp, pt) == 1;
      GEOSGeom_destroy_r(gh, pt);
    }
    GEOSPreparedGeom_destroy_r(gh, pp);
    GEOSGeom_destroy_r(gh, poly);
  }
  return m;
}

static void check_grid(const char *name, const ih_raster *g, double base, double iv, int nest,
                       int want_naive_crossing, int rules) {
  for (int rule = 0; rule < rules; rule++) {
    ih_contour_options o = {iv, base, rule ? IH_SADDLE_FIXED : IH_SADDLE_MEAN};
    ih_contour_set raw;
    ih_error err = {0};
    CHECK(ih_contours_extract(g, &o, &raw, &err) == IH_OK);
    int sr = set_simple(&raw);
    CHECK_MSG(sr == 1, "%s (%s): raw contours not simple (%d)", name, rule ? "fixed" : "mean", sr);
    char *n0 = nest ? nesting(&raw) : NULL;
    const double eps[] = {0.1, 0.5, 2.0};
    for (size_t e = 0; e < sizeof eps / sizeof *eps; e++) {
      ih_contour_set s = copy_set(&raw);
      ih_simplify_stats st;
      CHECK(ih_contours_simplify(&s, eps[e], &st, &err) == IH_OK);
      int ss = set_simple(&s);
      CHECK_MSG(ss == 1, "%s (%s): simplified at %g not simple (%d)", name, rule ? "fixed" : "mean",
                eps[e], ss);
      size_t bad_rings = 0;
      for (size_t i = 0; i < s.count; i++)
        if (s.lines[i].closed && (s.lines[i].n < 4 || s.lines[i].xy[0] != s.lines[i].xy[2 * s.lines[i].n - 2]))
          bad_rings++;
      CHECK(bad_rings == 0);
      if (n0) {
        /* the lines ih_contours_simplify dropped (extent under eps) leave the set in
         * order; each kept one keeps its first vertex: map them back to the raw lines
         * and compare the nesting of the kept ones */
        char *n1 = nesting(&s);
        size_t *of = malloc((s.count + 1) * sizeof *of), r = 0, mapped = 0;
        for (size_t i = 0; i < s.count; i++) {
          while (r < raw.count && (raw.lines[r].level != s.lines[i].level ||
                                   raw.lines[r].xy[0] != s.lines[i].xy[0] ||
                                   raw.lines[r].xy[1] != s.lines[i].xy[1]))
            r++;
          if (r < raw.count) of[i] = r++, mapped++;
        }
        CHECK_MSG(mapped == s.count, "%s: %zu of %zu simplified lines found in the raw set", name,
                  mapped, s.count);
        CHECK(st.lines_dropped == raw.count - s.count);
        size_t changed = 0;
        for (size_t a = 0; a < s.count && mapped == s.count; a++)
          for (size_t b = 0; b < s.count; b++)
            changed += n1[a * s.count + b] != n0[of[a] * raw.count + of[b]];
        CHECK_MSG(changed == 0, "%s: nesting changed at %g (%zu pairs)", name, eps[e], changed);
        free(of);
        free(n1);
      }
      ih_contour_set t = copy_set(&raw);
      naive_simplify(&t, eps[e]);
      int ns = set_simple(&t);
      printf("%s, %s rule, eps %g: %zu lines, %zu -> %zu vertices, %zu shortcuts refused; "
             "naive RDP %s\n",
             name, rule ? "fixed" : "mean", eps[e], s.count, st.vertices_in, st.vertices_out,
             st.topology_splits, ns == 1 ? "simple" : "NOT simple");
      if (want_naive_crossing && e == 2)
        CHECK_MSG(ns == 0, "%s: naive RDP at %g made no crossing: the test proves nothing", name, eps[e]);
      ih_contour_set_free(&t);
      ih_contour_set_free(&s);
    }
    free(n0);
    ih_contour_set_free(&raw);
  }
}

static double eggcrate(double x, double y, const void *ctx) {
  (void)ctx;
  return 100 + 3 * sin(x * 0.9) * sin(y * 0.8) + sin(x * 0.05 + y * 0.07);
}

int main(void) {
  gh = GEOS_init_r();
  uint64_t seed = 7;
  /* noisy egg-crate, saddle-rich */
  ih_raster g = make_grid(200, 140, 500, 900, 1, eggcrate, NULL);
  for (size_t q = 0; q < g.nx * g.ny; q++) g.z[q] += (float)(0.6 * (urand(&seed) - 0.5));
  check_grid("egg-crate 200x140", &g, 0, 0.5, 0, 1, 2);
  /* small integers: checkerboard saddles and samples exactly at the levels */
  for (size_t j = 0; j < g.ny; j++)
    for (size_t i = 0; i < g.nx; i++)
      g.z[j * g.nx + i] = (float)(((i + j) % 2) * 2 + (urand(&seed) < 0.3 ? 1 : 0));
  check_grid("integer checkerboard", &g, 0, 1, 0, 0, 2);
  ih_raster_free(&g);
  /* the shared DTM */
  const char *shared = check_shared();
  char path[1024];
  snprintf(path, sizeof path, "%s/data/dem/alsroads_j5gr_dtm_north.tif", shared);
  ih_raster dem;
  ih_error err = {0};
  CHECK_MSG(ih_raster_read(path, 1, &dem, &err) == IH_OK, "%s", err.message);
  if (dem.z) {
    check_grid("alsroads DTM, interval 5", &dem, 0, 5, 1, 0, 2);
    check_grid("alsroads DTM, interval 1", &dem, 0, 1, 0, 0, 1);
    ih_raster_free(&dem);
  }
  GEOS_finish_r(gh);
  return check_summary();
}
