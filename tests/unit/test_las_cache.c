/* tests/unit/test_las_cache.c: the decoded-point cache of a map run (ih_las_stream with a
 * cache set by ih_las_cache_use, src/lidar/las_cache.c) against the reader itself.
 *
 * 1. Exactly the reader's points. On shared files of every kind (chunked LAZ
 *    lasR_bcts_1.laz, plain LAS lasR_Topography.las, both COPC files), the reference is
 *    every record handed out by ih_las_read_records and decoded with ih_las_point_decode,
 *    kept by the brute-force box test, with no cache. With a cache: the first pass (which
 *    decodes and writes it), a second pass over all points, one over a middle box and one
 *    whose edges are coordinates of actual points must give the same points in the same
 *    order with the same fields (X, Y, Z, x, y, z bit for bit, intensity, returns,
 *    classification, flags; the GPS time, which the cache does not keep, excepted), and
 *    only the first pass may decode (ih_las_cache_stats). A cache limited to a box serves
 *    a box inside it and decodes for one reaching out of it, or one that needs the GPS
 *    time, and still gives the reader's points; what a first pass without a box kept
 *    within the limit is compacted to the first box asked for (the cache's file then holds
 *    17 bytes for each of its points only).
 * 2. Bounded memory. A plain LAS of 3 million points written here (LAS 1.2 header and
 *    format 0 records by the specification's table, not by the library's writer) is
 *    cached: the temporary file holds 17 bytes a point (51 MB), while the process's
 *    resident memory grows by less than 8 MiB over a pass without the cache, writing and
 *    reading back; the cache's file is gone from its folder as soon as it is created.
 * 3. A map run decodes each input once. The full base map of lasR_bcts_1.laz
 *    (ih_mapmaker_run, every default layer) reports one decode (the density measure) and
 *    five passes served (DEM binning, vegetation, buildings, water, lakes), against six
 *    decodes with the cache off, and its .omap and GeoJSON
 *    are the same bytes as a run with the cache off (point_cache 0: every pass decodes).
 *    The same for a plan unit's run (the DEM's area and the core a box inside the file,
 *    at res 0.25 m: the cache then holds only the DEM's read box, a part of the file). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "isohyp/las.h"
#include "isohyp/las_cache.h"
#include "isohyp/mapmaker.h"
#include "unit/test_util.h"

#define GRID_SKIP                                                                              \
  (IH_SKIP_SCAN_ANGLE | IH_SKIP_USER_DATA | IH_SKIP_POINT_SOURCE | IH_SKIP_GPS_TIME | IH_SKIP_RGB | \
   IH_SKIP_NIR | IH_SKIP_EXTRA_BYTES | IH_SKIP_WAVEPACKET)

typedef struct pts {
  ih_point *p;
  size_t n, cap;
} pts;

static void push(pts *a, const ih_point *p) {
  if (a->n == a->cap) {
    a->cap = a->cap ? 2 * a->cap : 4096;
    a->p = realloc(a->p, a->cap * sizeof *a->p);
  }
  a->p[a->n++] = *p;
}

/* the reference: the reader's records, decoded, no cache, kept by the box test */
static pts reader_points(const char *path, const double *box) {
  pts a = {0};
  ih_las_open_options lo = {.threads = 2, .skip = GRID_SKIP};
  ih_las_reader *r;
  ih_error e;
  if (ih_las_open(path, &lo, &r, &e)) {
    fprintf(stderr, "%s\n", e.message);
    CHECK(0);
    return a;
  }
  const ih_las_header *h = ih_las_get_header(r);
  size_t rl = h->record_length, got;
  uint8_t *buf = malloc(5003 * rl);
  while (ih_las_read_records(r, buf, 5003, &got, &e) == IH_OK && got)
    for (size_t i = 0; i < got; i++) {
      ih_point p;
      ih_las_point_decode(h, buf + i * rl, &p);
      if (!box || (p.x >= box[0] && p.x <= box[2] && p.y >= box[1] && p.y <= box[3])) push(&a, &p);
    }
  free(buf);
  ih_las_close(r);
  return a;
}

static ih_status collect(void *user, const ih_point *p, size_t n, ih_error *err) {
  (void)err;
  for (size_t i = 0; i < n; i++) push(user, &p[i]);
  return IH_OK;
}

static pts stream_points(const char *path, const double *box, unsigned skip) {
  pts a = {0};
  ih_las_open_options lo = {.threads = 2, .skip = skip};
  if (box) {
    lo.has_bbox = 1;
    memcpy(lo.bbox, box, sizeof lo.bbox);
  }
  ih_error e;
  if (ih_las_stream(path, &lo, collect, &a, &e)) {
    fprintf(stderr, "%s\n", e.message);
    CHECK(0);
  }
  return a;
}

static int same_point(const ih_point *a, const ih_point *b) {
  return a->X == b->X && a->Y == b->Y && a->Z == b->Z && !memcmp(&a->x, &b->x, sizeof a->x) &&
         !memcmp(&a->y, &b->y, sizeof a->y) && !memcmp(&a->z, &b->z, sizeof a->z) &&
         a->intensity == b->intensity && a->return_number == b->return_number &&
         a->number_of_returns == b->number_of_returns && a->classification == b->classification &&
         a->flags == b->flags;
}

static void check_same(const pts *want, const pts *got, const char *path, const char *what) {
  size_t bad = SIZE_MAX; /* the first difference */
  if (got->n != want->n) bad = got->n < want->n ? got->n : want->n;
  for (size_t i = 0; bad == SIZE_MAX && i < want->n; i++)
    if (!same_point(&want->p[i], &got->p[i])) bad = i;
  CHECK_MSG(bad == SIZE_MAX, "%s: %s: %zu points, reader %zu, first difference at %zu", path, what,
            got->n, want->n, bad);
}

static void test_file(const char *path) {
  pts all = reader_points(path, NULL);
  CHECK_MSG(all.n > 100, "%s: %zu points", path, all.n);
  if (all.n < 3) return;
  double lo[2] = {1e308, 1e308}, hi[2] = {-1e308, -1e308};
  for (size_t i = 0; i < all.n; i++) {
    double c[2] = {all.p[i].x, all.p[i].y};
    for (int a = 0; a < 2; a++) lo[a] = fmin(lo[a], c[a]), hi[a] = fmax(hi[a], c[a]);
  }
  double w = hi[0] - lo[0], d = hi[1] - lo[1];
  double mid[4] = {lo[0] + 0.3 * w, lo[1] + 0.3 * d, lo[0] + 0.7 * w, lo[1] + 0.7 * d};
  const ih_point *a = &all.p[all.n / 3], *b = &all.p[2 * all.n / 3];
  double edge[4] = {fmin(a->x, b->x), fmin(a->y, b->y), fmax(a->x, b->x), fmax(a->y, b->y)};
  pts want_mid = reader_points(path, mid), want_edge = reader_points(path, edge);
  CHECK_MSG(want_mid.n > 0 && want_mid.n < all.n, "%s: the middle box holds %zu", path, want_mid.n);

  char near[4096];
  snprintf(near, sizeof near, "%s/cache_near.omap", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
  ih_las_cache *c;
  ih_error e;
  CHECK(ih_las_cache_new(near, &c, &e) == IH_OK);
  CHECK(ih_las_cache_use(c) == NULL);
  CHECK(ih_las_cache_current() == c);
  pts g = stream_points(path, NULL, GRID_SKIP | IH_SKIP_INTENSITY); /* the first, writing pass */
  check_same(&all, &g, path, "first pass");
  free(g.p);
  g = stream_points(path, NULL, GRID_SKIP);
  check_same(&all, &g, path, "all points from the cache");
  free(g.p);
  g = stream_points(path, mid, GRID_SKIP);
  check_same(&want_mid, &g, path, "middle box from the cache");
  free(g.p);
  g = stream_points(path, edge, GRID_SKIP);
  check_same(&want_edge, &g, path, "box with points on its edges, from the cache");
  free(g.p);
  ih_las_cache_stats s;
  ih_las_cache_get_stats(c, &s);
  CHECK_MSG(s.decodes == 1 && s.served == 3 && s.fallbacks == 0 && s.points == all.n &&
                s.file_bytes == all.n * (uint64_t)IH_LAS_CACHE_RECORD,
            "%s: decodes %llu served %llu fallbacks %llu points %llu", path,
            (unsigned long long)s.decodes, (unsigned long long)s.served,
            (unsigned long long)s.fallbacks, (unsigned long long)s.points);
  CHECK(ih_las_cache_use(NULL) == c);
  ih_las_cache_free(c);

  /* limited to the middle box: the first pass (all points) keeps only those */
  CHECK(ih_las_cache_new(near, &c, &e) == IH_OK);
  ih_las_cache_limit(c, mid);
  ih_las_cache_use(c);
  g = stream_points(path, NULL, GRID_SKIP);
  check_same(&all, &g, path, "first pass of a limited cache");
  free(g.p);
  ih_las_cache_stats s0;
  ih_las_cache_get_stats(c, &s0);
  CHECK_MSG(s0.points == want_mid.n, "%s: a limited cache holds %llu points, the limit %zu", path,
            (unsigned long long)s0.points, want_mid.n);
  double inner[4] = {mid[0] + 0.1 * w, mid[1] + 0.1 * d, mid[2] - 0.1 * w, mid[3] - 0.1 * d};
  pts want_inner = reader_points(path, inner);
  g = stream_points(path, inner, GRID_SKIP); /* served, and compacts the cache to inner */
  check_same(&want_inner, &g, path, "a box inside the limit");
  free(g.p);
  ih_las_cache_get_stats(c, &s);
  CHECK_MSG(s.decodes == 1 && s.served == 1 && s.points == want_inner.n &&
                s.file_bytes == want_inner.n * (uint64_t)IH_LAS_CACHE_RECORD,
            "%s: compacted to %llu points, the box holds %zu", path, (unsigned long long)s.points,
            want_inner.n);
  g = stream_points(path, inner, GRID_SKIP); /* from the compacted records */
  check_same(&want_inner, &g, path, "the same box again, compacted");
  free(g.p);
  g = stream_points(path, mid, GRID_SKIP); /* the limit, but more than the compacted box: decoded */
  check_same(&want_mid, &g, path, "a box beyond the compacted one");
  free(g.p);
  g = stream_points(path, edge, GRID_SKIP); /* reaches out of the limit: decoded */
  check_same(&want_edge, &g, path, "a box beyond the limit");
  free(g.p);
  g = stream_points(path, inner, GRID_SKIP & ~(unsigned)IH_SKIP_GPS_TIME); /* needs the GPS time */
  check_same(&want_inner, &g, path, "a pass that needs the GPS time");
  free(g.p);
  ih_las_cache_get_stats(c, &s);
  CHECK_MSG(s.decodes == 4 && s.fallbacks == 3 && s.served == 2, "%s: limited: decodes %llu fallbacks %llu",
            path, (unsigned long long)s.decodes, (unsigned long long)s.fallbacks);
  ih_las_cache_use(NULL);
  ih_las_cache_free(c);
  /* no cache set: the file decoded, as always */
  g = stream_points(path, mid, GRID_SKIP);
  check_same(&want_mid, &g, path, "no cache");
  free(g.p);
  free(all.p);
  free(want_mid.p);
  free(want_edge.p);
  free(want_inner.p);
}

/* ---- 2. memory ---------------------------------------------------------------------- */

static void le(uint8_t *p, uint64_t v, int n) {
  for (int i = 0; i < n; i++) p[i] = (uint8_t)(v >> (8 * i));
}

static void led(uint8_t *p, double d) {
  uint64_t v;
  memcpy(&v, &d, 8);
  le(p, v, 8);
}

/* a LAS 1.2, point format 0 file of n points on 1000 x 1000 m (ASPRS LAS 1.2, table 3 and 4) */
static int write_las(const char *path, size_t n) {
  FILE *f = fopen(path, "wb");
  if (!f) return 0;
  uint8_t h[227] = {'L', 'A', 'S', 'F'};
  h[24] = 1, h[25] = 2;
  le(h + 94, 227, 2);  /* header size */
  le(h + 96, 227, 4);  /* offset to point data */
  h[104] = 0;          /* format 0 */
  le(h + 105, 20, 2);  /* record length */
  le(h + 107, n, 4);   /* point count */
  le(h + 111, n, 4);   /* of return 1 */
  for (int k = 0; k < 3; k++) led(h + 131 + 8 * k, 0.01), led(h + 155 + 8 * k, k == 2 ? 0 : 500000);
  led(h + 179, 501000), led(h + 187, 500000), led(h + 195, 501000), led(h + 203, 500000);
  led(h + 211, 400), led(h + 219, 0);
  int ok = fwrite(h, 1, sizeof h, f) == sizeof h;
  uint64_t s = 0x9e3779b97f4a7c15ull;
  uint8_t r[20 * 4096];
  for (size_t i = 0; i < n && ok;) {
    size_t m = 0;
    for (; m < 4096 && i < n; m++, i++) {
      uint8_t *q = r + 20 * m;
      memset(q, 0, 20);
      le(q, test_xorshift64(&s) % 100000, 4);
      le(q + 4, test_xorshift64(&s) % 100000, 4);
      le(q + 8, test_xorshift64(&s) % 40000, 4);
      le(q + 12, test_xorshift64(&s) & 0xffff, 2);
      unsigned nr = 1 + (unsigned)(test_xorshift64(&s) % 5), rn = 1 + (unsigned)(test_xorshift64(&s) % nr);
      q[14] = (uint8_t)(rn | nr << 3);
      q[15] = (uint8_t)(1 + test_xorshift64(&s) % 9);
    }
    ok = fwrite(r, 20, m, f) == m;
  }
  return fclose(f) == 0 && ok;
}

static long rss_kib(void) {
  FILE *f = fopen("/proc/self/statm", "r");
  long size = 0, res = 0;
  if (!f) return -1;
  if (fscanf(f, "%ld %ld", &size, &res) != 2) res = -1;
  fclose(f);
  return res < 0 ? -1 : res * (sysconf(_SC_PAGESIZE) / 1024);
}

static uint64_t n_seen;
static ih_status count(void *user, const ih_point *p, size_t n, ih_error *err) {
  (void)user, (void)p, (void)err;
  n_seen += n;
  return IH_OK;
}

static size_t entries(const char *dir) {
  DIR *d = opendir(dir);
  size_t n = 0;
  if (!d) return 0;
  for (struct dirent *e; (e = readdir(d));) n += e->d_name[0] != '.' || strstr(e->d_name, "isohyp") != NULL;
  closedir(d);
  return n;
}

static void test_memory(void) {
  char dir[] = "/tmp/ih_las_cache_XXXXXX";
  if (!mkdtemp(dir)) {
    CHECK(0);
    return;
  }
  char las[4096], near[4096];
  snprintf(las, sizeof las, "%s/big.las", dir);
  snprintf(near, sizeof near, "%s/out/map.omap", dir);
  const size_t n = 3000000;
  CHECK(write_las(las, n));
  char out[4096];
  snprintf(out, sizeof out, "%s/out", dir);
  mkdir(out, 0700);
  ih_las_open_options lo = {.threads = 2, .skip = GRID_SKIP};
  ih_error e;
  n_seen = 0;
  CHECK(ih_las_stream(las, &lo, count, NULL, &e) == IH_OK); /* no cache: the baseline */
  CHECK(n_seen == n);
  long r0 = rss_kib();
  ih_las_cache *c;
  CHECK(ih_las_cache_new(near, &c, &e) == IH_OK);
  CHECK_MSG(entries(out) == 0, "the cache's file is visible in %s", out);
  ih_las_cache_use(c);
  n_seen = 0;
  CHECK(ih_las_stream(las, &lo, count, NULL, &e) == IH_OK);
  long r1 = rss_kib();
  CHECK(ih_las_stream(las, &lo, count, NULL, &e) == IH_OK);
  long r2 = rss_kib();
  ih_las_cache_stats s;
  ih_las_cache_get_stats(c, &s);
  CHECK(n_seen == 2 * n && s.decodes == 1 && s.served == 1);
  CHECK(s.file_bytes == (uint64_t)n * IH_LAS_CACHE_RECORD);
  CHECK(ih_las_cache_memory() < 2u << 20);
  printf("memory: %zu points, cache file %.1f MB, resident %ld KiB without the cache, %ld writing, %ld "
         "reading back (bound %zu bytes of blocks)\n",
         n, s.file_bytes / 1e6, r0, r1, r2, ih_las_cache_memory());
  if (!IH_SANITIZED && r0 > 0)
    CHECK_MSG(r1 - r0 < 8192 && r2 - r0 < 8192, "resident memory grew by %ld and %ld KiB with the cache",
              r1 - r0, r2 - r0);
  ih_las_cache_use(NULL);
  ih_las_cache_free(c);
  CHECK(entries(out) == 0);
  unlink(las);
  rmdir(out);
  CHECK(rmdir(dir) == 0); /* nothing left */
}

/* ---- 3. a map run --------------------------------------------------------------------- */

static int same_file(const char *a, const char *b) {
  uint64_t na, nb;
  uint8_t *x = test_slurp(a, &na), *y = test_slurp(b, &nb);
  int same = x && y && na == nb && !memcmp(x, y, (size_t)na);
  free(x);
  free(y);
  return same;
}

/* One map of lasR_bcts_1.laz with the cache and one without; with area, as a plan's unit
 * runs it (src/cluster/unit_run.c): the DEM's area and the core a box in the middle of
 * the file, GeoJSON only. */
static void test_map(const char *shared, int area) {
  char in[4096], dir[] = "/tmp/ih_las_cache_map_XXXXXX";
  snprintf(in, sizeof in, "%s/data/lidar/lasR_bcts_1.laz", shared);
  if (!mkdtemp(dir)) {
    CHECK(0);
    return;
  }
  double box[4] = {0};
  if (area) {
    ih_las_reader *r;
    ih_error e;
    CHECK(ih_las_open(in, NULL, &r, &e) == IH_OK);
    const ih_las_header *h = ih_las_get_header(r);
    double w = h->max[0] - h->min[0], d = h->max[1] - h->min[1];
    box[0] = h->min[0] + 0.45 * w, box[1] = h->min[1] + 0.45 * d;
    box[2] = h->min[0] + 0.55 * w, box[3] = h->min[1] + 0.55 * d;
    ih_las_close(r);
  }
  char omap[2][4096], gj[2][4096];
  ih_mapmaker_summary s[2];
  for (int k = 0; k < 2; k++) {
    snprintf(omap[k], sizeof omap[k], "%s/m%d.omap", dir, k);
    snprintf(gj[k], sizeof gj[k], "%s/m%d.geojson", dir, k);
    ih_mapmaker_options o;
    ih_mapmaker_options_default(&o);
    o.out_omap = area ? NULL : omap[k];
    o.out_geojson = gj[k];
    o.templates = 0;
    o.dem.threads = 2;
    o.point_cache = k == 0;
    if (area) {
      o.dem.area = (ih_dem_area_shape){.kind = IH_DEM_AREA_BOX, .box = {box[0], box[1], box[2], box[3]},
                                       .name = "the middle"};
      o.has_core = 1;
      memcpy(o.core, box, sizeof o.core);
      o.relief.north_lines = 0;
      o.dem.res = 0.25; /* a DEM read box (and cache) of part of the file: no density pass */
    }
    const char *inputs[1] = {in};
    ih_error e;
    ih_status st = ih_mapmaker_run(inputs, 1, &o, &s[k], &e);
    CHECK_MSG(st == IH_OK, "map run %d: %s", k, st ? e.message : "");
  }
  const char *what = area ? "a unit's map" : "the map";
  /* the passes: the density measure (res auto only), the DEM's reading, vegetation,
   * buildings, class 9 water, lakes */
  const size_t passes = area ? 5 : 6;
  CHECK_MSG(s[0].lidar_decodes == 1 && s[0].lidar_cache_served == passes - 1 && s[0].lidar_cache_bytes > 0,
            "%s with the cache: %zu decodes, %zu passes from the cache", what, s[0].lidar_decodes,
            s[0].lidar_cache_served);
  CHECK_MSG(s[1].lidar_decodes == passes && s[1].lidar_cache_served == 0, "%s without the cache: %zu decodes",
            what, s[1].lidar_decodes);
  printf("%s: %zu decode and %zu passes from a %.1f MB cache; %zu decodes without it\n", what,
         s[0].lidar_decodes, s[0].lidar_cache_served, s[0].lidar_cache_bytes / 1e6, s[1].lidar_decodes);
  if (!area) CHECK_MSG(same_file(omap[0], omap[1]), "the .omap differs with the cache");
  if (area) /* the unit's cache holds part of the file's 531662 points */
    CHECK_MSG(s[0].lidar_cache_bytes < 531662ull * IH_LAS_CACHE_RECORD * 9 / 10, "a unit's cache: %.1f MB",
              s[0].lidar_cache_bytes / 1e6);
  CHECK_MSG(same_file(gj[0], gj[1]), "%s: the GeoJSON differs with the cache", what);
  CHECK(ih_las_cache_current() == NULL);
  for (int k = 0; k < 2; k++) unlink(omap[k]), unlink(gj[k]), ih_mapmaker_summary_free(&s[k]);
  CHECK_MSG(rmdir(dir) == 0, "%s: files left behind", dir); /* no cache file either */
}

int main(void) {
  const char *shared = check_shared();
  const char *files[] = {"lasR_bcts_1.laz", "lasR_Topography.las", "laspy_simple.copc.laz",
                         "pdal_lone-star.copc.laz"};
  for (size_t f = 0; f < sizeof files / sizeof *files; f++) {
    char path[4096];
    snprintf(path, sizeof path, "%s/data/lidar/%s", shared, files[f]);
    test_file(path);
  }
  test_memory();
  test_map(shared, 0);
  test_map(shared, 1);
  return check_summary();
}
