/* tests/unit/test_las_restrict.c: the reader's box filter (ih_las_restrict and
 * ih_las_open_options.has_bbox, src/lidar/las_reader.c) against a brute-force filter:
 * every record of the file read without a box, decoded, and kept when its x, y lie in the
 * box (both ends included). On shared files of every kind the reader handles: chunked LAZ
 * (lasR_bcts_1.laz), plain LAS (lasR_Topography.las), both COPC files (whose chunks the
 * hierarchy lets the reader skip: checked that it does skip for a small box), a file read
 * from memory. Boxes: the middle of the points, one whose four edges are coordinates of
 * actual points (the ends are included), one wholly outside (no points), one holding all
 * points; read in odd-sized blocks so that windows and calls do not line up. The records
 * must be the same bytes in the same order; ih_las_restrict(NULL) gives all back. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "lidar/las_internal.h"
#include "unit/test_util.h"

/* Every record the reader hands out, read in blocks of `block`; *n records. */
static uint8_t *read_all(ih_las_reader *r, size_t block, size_t *n) {
  size_t rl = ih_las_get_header(r)->record_length, cap = 1024, got_all = 0;
  uint8_t *all = malloc(cap * rl), *buf = malloc(block * rl);
  for (;;) {
    size_t got = 0;
    ih_error e;
    if (ih_las_read_records(r, buf, block, &got, &e)) {
      fprintf(stderr, "read: %s\n", e.message);
      CHECK(0);
      break;
    }
    if (!got) break;
    if (got_all + got > cap) {
      while (got_all + got > cap) cap *= 2;
      all = realloc(all, cap * rl);
    }
    memcpy(all + got_all * rl, buf, got * rl);
    got_all += got;
  }
  free(buf);
  *n = got_all;
  return all;
}

static int in_box(const ih_las_header *h, const uint8_t *rec, const double *b) {
  ih_point p;
  ih_las_point_decode(h, rec, &p);
  return p.x >= b[0] && p.x <= b[2] && p.y >= b[1] && p.y <= b[3];
}

/* The box filter on r against the brute force over all[0..n). */
static void check_box(ih_las_reader *r, const uint8_t *all, size_t n, const double *box,
                      const char *what, size_t *kept) {
  const ih_las_header *h = ih_las_get_header(r);
  size_t rl = h->record_length, m = 0;
  uint8_t *want = malloc((n ? n : 1) * rl);
  for (size_t i = 0; i < n; i++)
    if (in_box(h, all + i * rl, box)) memcpy(want + m++ * rl, all + i * rl, rl);
  ih_error e;
  CHECK(ih_las_restrict(r, box, &e) == IH_OK);
  size_t got_n;
  uint8_t *got = read_all(r, 977, &got_n);
  CHECK_MSG(got_n == m, "%s: %s: %zu points in the box, brute force %zu", ih_las_path(r), what, got_n, m);
  CHECK_MSG(got_n == m && (m == 0 || !memcmp(got, want, m * rl)), "%s: %s: records differ",
            ih_las_path(r), what);
  free(got);
  /* again after a rewind: the box stays */
  CHECK(ih_las_rewind(r, &e) == IH_OK);
  got = read_all(r, 65536, &got_n);
  CHECK_MSG(got_n == m && (m == 0 || !memcmp(got, want, m * rl)), "%s: %s: differs after a rewind",
            ih_las_path(r), what);
  free(got);
  free(want);
  if (kept) *kept = m;
}

static void test_reader(ih_las_reader *r, int copc) {
  const ih_las_header *h = ih_las_get_header(r);
  size_t rl = h->record_length, n;
  uint8_t *all = read_all(r, 4099, &n);
  CHECK_MSG(n == h->point_count, "%s: %zu records, header %llu", ih_las_path(r), n,
            (unsigned long long)h->point_count);
  double lo[2] = {1e308, 1e308}, hi[2] = {-1e308, -1e308};
  for (size_t i = 0; i < n; i++) {
    ih_point p;
    ih_las_point_decode(h, all + i * rl, &p);
    double c[2] = {p.x, p.y};
    for (int a = 0; a < 2; a++) {
      if (c[a] < lo[a]) lo[a] = c[a];
      if (c[a] > hi[a]) hi[a] = c[a];
    }
  }
  double w = hi[0] - lo[0], d = hi[1] - lo[1];
  double mid[4] = {lo[0] + 0.35 * w, lo[1] + 0.35 * d, lo[0] + 0.65 * w, lo[1] + 0.65 * d};
  size_t k;
  check_box(r, all, n, mid, "the middle", &k);
  CHECK_MSG(k > 0 && k < n, "%s: the middle box holds %zu of %zu points", ih_las_path(r), k, n);
  /* edges on actual points: the coordinates of points n/3 and 2n/3 */
  ih_point a, b;
  ih_las_point_decode(h, all + (n / 3) * rl, &a);
  ih_las_point_decode(h, all + (2 * n / 3) * rl, &b);
  double edge[4] = {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.x < b.x ? b.x : a.x,
                    a.y < b.y ? b.y : a.y};
  check_box(r, all, n, edge, "edges on points", &k);
  CHECK_MSG(k >= 2, "%s: a box with two points at its corners holds %zu", ih_las_path(r), k);
  double out[4] = {hi[0] + 10, hi[1] + 10, hi[0] + 20, hi[1] + 20};
  check_box(r, all, n, out, "outside", &k);
  CHECK(k == 0);
  double whole[4] = {lo[0], lo[1], hi[0], hi[1]};
  check_box(r, all, n, whole, "all points", &k);
  CHECK(k == n);
  if (copc) { /* a box of a tenth of the extent in each axis: some nodes' chunks unread */
    double small[4] = {lo[0] + 0.45 * w, lo[1] + 0.45 * d, lo[0] + 0.55 * w, lo[1] + 0.55 * d};
    check_box(r, all, n, small, "a small box", &k);
    CHECK_MSG(ih__las_reader_chunks_skipped(r) > 0, "%s: a small box skips no COPC chunk",
              ih_las_path(r));
  }
  ih_error e;
  CHECK(ih_las_restrict(r, NULL, &e) == IH_OK);
  size_t again;
  uint8_t *un = read_all(r, 4099, &again);
  CHECK(again == n && !memcmp(un, all, n * rl));
  free(un);
  free(all);
}

int main(void) {
  const char *shared = check_shared();
  const struct {
    const char *name;
    int copc;
  } files[] = {{"lasR_bcts_1.laz", 0},
               {"lasR_Topography.las", 0},
               {"laspy_simple.copc.laz", 1},
               {"pdal_lone-star.copc.laz", 1}};
  for (size_t f = 0; f < sizeof files / sizeof *files; f++) {
    char path[4096];
    snprintf(path, sizeof path, "%s/data/lidar/%s", shared, files[f].name);
    ih_las_open_options lo = {.threads = 2};
    ih_las_reader *r;
    ih_error e;
    if (ih_las_open(path, &lo, &r, &e)) {
      fprintf(stderr, "%s\n", e.message);
      CHECK(0);
      continue;
    }
    test_reader(r, files[f].copc);
    ih_las_close(r);
  }
  /* from memory, and the box given at the open */
  char path[4096];
  snprintf(path, sizeof path, "%s/data/lidar/laspy_simple.copc.laz", shared);
  uint64_t size;
  uint8_t *bytes = test_slurp(path, &size);
  CHECK(bytes != NULL);
  if (bytes) {
    ih_las_reader *r;
    ih_error e;
    CHECK(ih_las_open_memory(bytes, (size_t)size, path, NULL, &r, &e) == IH_OK);
    test_reader(r, 1);
    ih_las_close(r);
    ih_las_open_options lo = {.threads = 1, .has_bbox = 1, .bbox = {636500, 850000, 637500, 851500}};
    CHECK(ih_las_open_memory(bytes, (size_t)size, path, NULL, &r, &e) == IH_OK);
    size_t n;
    uint8_t *all = read_all(r, 1000, &n);
    ih_las_close(r);
    CHECK(ih_las_open_memory(bytes, (size_t)size, path, &lo, &r, &e) == IH_OK);
    size_t m, want = 0, rl = ih_las_get_header(r)->record_length;
    uint8_t *got = read_all(r, 1000, &m);
    for (size_t i = 0; i < n; i++) want += in_box(ih_las_get_header(r), all + i * rl, lo.bbox);
    CHECK_MSG(m == want && want > 0, "open with a box: %zu points, brute force %zu", m, want);
    ih_las_close(r);
    free(got);
    free(all);
    free(bytes);
  }
  /* a box that is not one */
  snprintf(path, sizeof path, "%s/data/lidar/lasR_bcts_1.laz", shared);
  ih_las_reader *r;
  ih_error e;
  if (ih_las_open(path, NULL, &r, &e) == IH_OK) {
    double bad[4] = {10, 0, 0, 10};
    CHECK(ih_las_restrict(r, bad, &e) == IH_ERR_ARG);
    CHECK(strstr(e.message, "lasR_bcts_1.laz") != NULL);
    ih_las_close(r);
  }
  return check_summary();
}
