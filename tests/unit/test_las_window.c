/* tests/unit/test_las_window.c: the LAS reader's window of decoded LAZ chunks
 * (src/lidar/las_reader.c) on files made for it (laz_test_file.h: chunks encoded with the
 * test-only layered encoder, so every record can be compared with what was written):
 *   - big records: 478 bytes (POINT14 + 448 extra bytes in 7 BYTE14 items, as much as
 *     the test encoder takes) in chunks of 12 000 and 20 000 points, 5.5 and 9.1 MiB
 *     decoded, where a window of 2 × threads chunks would hold 11–23 MiB with 1–2
 *     threads: the window stays within threads × 8 MiB (the chunks over 8 MiB go through
 *     in slices) and every record comes back exactly as written, with 1, 2 and 4
 *     threads;
 *   - variable chunks of 1 to 3000 points, zero-point chunks among them, read in calls
 *     of odd sizes: every record back, in order, with 1, 2, 3 and 8 threads;
 *   - corrupt chunks: with chunks 2 and 5 of 8 broken, the error names chunk 2 (the
 *     first in file order) whatever the thread count, and it stays: the next call fails
 *     again instead of skipping the broken chunk;
 *   - hostile sizes, in a child process limited to 1 GiB of address space: a 20 KB LAZ
 *     file whose one chunk claims 1 000 000 records of 4030 bytes (allowed by the chunk
 *     table's 64-points-a-byte rule; the reader used to reserve 4 GB for it) fails as
 *     corrupt (IH_ERR_FORMAT, not out of memory) within an 8 MiB window, and a plain LAS
 *     file of 65 535-byte records is scanned (ih_las_scan used to take a 4 GB buffer).
 *     Skipped under the sanitizers, which reserve terabytes of address space. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/las.h"
#include "laz_test_file.h"
#include "lidar/las_internal.h"

#define MIB (1024.0 * 1024.0)

static char tmpdir[256];

/* Huge records: 478 bytes (POINT14 + 7 BYTE14 items of 64 bytes, as much as the test
 * encoder takes), chunks of 12 000 (5.5 MiB decoded) and 20 000 points (9.1 MiB). */
static void test_huge_records(void) {
  enum { EXTRA = 7 * 64, RS = 30 + EXTRA, SMALL = 12000, BIG = 20000 };
  tlayout lay = {8, {{IH_LAZ_ITEM_POINT14, 30, 3}}};
  for (int i = 1; i < 8; i++) lay.items[i] = (ih_laz_item){IH_LAZ_ITEM_BYTE14, 64, 3};
  uint8_t *rs_small = malloc((size_t)SMALL * RS), *rs_big = malloc((size_t)BIG * RS);
  if (!rs_small || !rs_big) abort();
  synth(rs_small, SMALL, RS, 0);
  synth(rs_big, BIG, RS, 1000000);
  tbuf enc_chunks[2] = {{0}, {0}};
  t_encode_chunk(&lay, rs_small, SMALL, &enc_chunks[0]);
  t_encode_chunk(&lay, rs_big, BIG, &enc_chunks[1]);
  uint32_t pts[2] = {SMALL, BIG};
  /* 5 small chunks (27 MiB: more than 2 threads × 8 MiB), a big one, 2 small, a big one */
  size_t which[] = {0, 0, 0, 0, 0, 1, 0, 0, 1};
  size_t n_chunks = sizeof which / sizeof *which;
  char path[300];
  snprintf(path, sizeof path, "%s/huge_records.laz", tmpdir);
  CHECK(write_laz(path, &lay, IH_LAZ_VARIABLE_CHUNK, enc_chunks, pts, which, n_chunks));
  for (int threads = 1; threads <= 4; threads *= 2) {
    ih_error err;
    ih_las_reader *r;
    ih_las_open_options o = {.threads = threads};
    if (ih_las_open(path, &o, &r, &err)) {
      CHECK_MSG(0, "%s", err.message);
      continue;
    }
    CHECK(ih_las_get_header(r)->record_length == RS);
    uint8_t *buf = malloc((size_t)777 * RS);
    size_t j = 0, in_chunk = 0, got, bad = 0, max_window = 0;
    uint64_t total = 0;
    ih_status st;
    while ((st = ih_las_read_records(r, buf, 777, &got, &err)) == IH_OK && got) {
      for (size_t i = 0; i < got && j < n_chunks; i++) {
        const uint8_t *want = (which[j] ? rs_big : rs_small) + in_chunk * RS;
        if (memcmp(buf + i * RS, want, RS) != 0) bad++;
        if (++in_chunk == pts[which[j]]) in_chunk = 0, j++;
      }
      total += got;
      size_t w = ih__las_reader_window_capacity(r);
      if (w > max_window) max_window = w;
    }
    CHECK_MSG(st == IH_OK, "%s", err.message);
    CHECK_MSG(total == 7 * SMALL + 2 * BIG && bad == 0, "threads %d: %" PRIu64 " records, %zu differ",
              threads, total, bad);
    size_t limit = ih__las_reader_window_limit(r);
    printf("huge records (%d bytes), %d thread(s): window at most %.1f MiB, limit %.1f MiB "
           "(unbounded: %.1f MiB)\n", RS, threads, max_window / MIB, limit / MIB,
           (double)(threads * 2 < 5 ? threads * 2 : 5) * SMALL * RS / MIB);
    CHECK_MSG(max_window <= limit && limit == (size_t)threads * 8 * 1024 * 1024,
              "threads %d: window %zu, limit %zu", threads, max_window, limit);
    free(buf);
    ih_las_close(r);
  }
  free(enc_chunks[0].p);
  free(enc_chunks[1].p);
  free(rs_small);
  free(rs_big);
  remove(path);
}

/* Chunks of 1..3000 points and empty ones; records compared in order. */
static void test_variable_chunks(void) {
  enum { KINDS = 6 };
  static const uint32_t pts[KINDS] = {1, 2, 257, 1024, 1025, 3000};
  tlayout lay = {2, {{IH_LAZ_ITEM_POINT14, 30, 4}, {IH_LAZ_ITEM_RGB14, 6, 4}}};
  uint8_t *recs[KINDS];
  tbuf enc_chunks[KINDS];
  memset(enc_chunks, 0, sizeof enc_chunks);
  for (int k = 0; k < KINDS; k++) {
    recs[k] = malloc((size_t)pts[k] * 36);
    if (!recs[k]) abort();
    synth(recs[k], pts[k], 36, 1000u * (unsigned)k);
    t_encode_chunk(&lay, recs[k], pts[k], &enc_chunks[k]);
  }
  size_t which[] = {5, 0, 3, 4, 1, 2, 5, 5, 0, 3, 2, 1, 4, 4, 0, 5, 3};
  size_t n_chunks = sizeof which / sizeof *which;
  uint64_t total = 0;
  for (size_t j = 0; j < n_chunks; j++) total += pts[which[j]];
  char path[300];
  snprintf(path, sizeof path, "%s/variable.laz", tmpdir);
  CHECK(write_laz(path, &lay, IH_LAZ_VARIABLE_CHUNK, enc_chunks, pts, which, n_chunks));
  static const int threads_list[] = {1, 2, 3, 8};
  for (int ti = 0; ti < 4; ti++) {
    int threads = threads_list[ti];
    ih_error err;
    ih_las_reader *r;
    ih_las_open_options o = {.threads = threads};
    if (ih_las_open(path, &o, &r, &err)) {
      CHECK_MSG(0, "%s", err.message);
      continue;
    }
    uint8_t buf[1001 * 36];
    size_t j = 0, in_chunk = 0, got, bad = 0, call = 0;
    uint64_t n = 0;
    ih_status st;
    static const size_t sizes[] = {1, 1001, 7, 500, 999};
    while ((st = ih_las_read_records(r, buf, sizes[call++ % 5], &got, &err)) == IH_OK && got) {
      for (size_t i = 0; i < got && j < n_chunks; i++) {
        if (memcmp(buf + i * 36, recs[which[j]] + in_chunk * 36, 36) != 0) bad++;
        if (++in_chunk == pts[which[j]]) in_chunk = 0, j++;
      }
      n += got;
    }
    CHECK_MSG(st == IH_OK && n == total && bad == 0 && j == n_chunks,
              "threads %d: status %d, %" PRIu64 " of %" PRIu64 " records, %zu differ", threads, st, n,
              total, bad);
    ih_las_close(r);
  }
  for (int k = 0; k < KINDS; k++) {
    free(recs[k]);
    free(enc_chunks[k].p);
  }
  remove(path);
}

/* 8 chunks of 2000 points, chunks 2 and 5 broken (their point count field). */
static void test_first_error(void) {
  tlayout lay = {1, {{IH_LAZ_ITEM_POINT14, 30, 3}}};
  uint8_t *recs = malloc(2000 * 30);
  if (!recs) abort();
  synth(recs, 2000, 30, 0);
  tbuf good = {0};
  t_encode_chunk(&lay, recs, 2000, &good);
  tbuf chunks[2] = {good, {0}};
  chunks[1].p = malloc(good.n);
  chunks[1].n = good.n;
  memcpy(chunks[1].p, good.p, good.n);
  chunks[1].p[30] ^= 1; /* the count after the first record: 2001 */
  uint32_t pts[2] = {2000, 2000};
  size_t which[8] = {0, 0, 1, 0, 0, 1, 0, 0};
  char path[300];
  snprintf(path, sizeof path, "%s/broken.laz", tmpdir);
  CHECK(write_laz(path, &lay, 2000, chunks, pts, which, 8));
  static const int threads_list[] = {1, 2, 3, 4, 8};
  for (int ti = 0; ti < 5; ti++) {
    int threads = threads_list[ti];
    ih_error err;
    ih_las_reader *r;
    ih_las_open_options o = {.threads = threads};
    if (ih_las_open(path, &o, &r, &err)) {
      CHECK_MSG(0, "%s", err.message);
      continue;
    }
    uint8_t *buf = malloc(3000 * 30);
    size_t got;
    uint64_t n = 0;
    ih_status st;
    while ((st = ih_las_read_records(r, buf, 3000, &got, &err)) == IH_OK && got) n += got;
    CHECK_MSG(st == IH_ERR_FORMAT && strstr(err.message, "chunk 2 ") && strstr(err.message, "2001"),
              "threads %d: status %d: %s", threads, st, err.message);
    CHECK_MSG(n <= 4000, "threads %d: %" PRIu64 " records before the broken chunk 2", threads, n);
    ih_error err2;
    st = ih_las_read_records(r, buf, 3000, &got, &err2);
    CHECK_MSG(st == IH_ERR_FORMAT && got == 0 && strstr(err2.message, "chunk 2 "),
              "threads %d: the next call: status %d, %zu records: %s", threads, st, got, err2.message);
    free(buf);
    ih_las_close(r);
  }
  free(good.p);
  free(chunks[1].p);
  free(recs);
  remove(path);
}

/* In the child: the checks; returns the number of failures. */
static int hostile_child(const char *laz, const char *las) {
  struct rlimit rl = {(rlim_t)1 << 30, (rlim_t)1 << 30};
  if (setrlimit(RLIMIT_AS, &rl) != 0) return 100;
  int bad = 0;
  ih_error err;
  ih_las_reader *r;
  ih_las_open_options o = {.threads = 2};
  if (ih_las_open(laz, &o, &r, &err)) {
    fprintf(stderr, "open: %s\n", err.message);
    return 1;
  }
  uint8_t *buf = malloc(100 * 4030);
  size_t got;
  ih_status st;
  while (buf && (st = ih_las_read_records(r, buf, 100, &got, &err)) == IH_OK && got) {
  }
  if (st != IH_ERR_FORMAT || !strstr(err.message, "XY")) {
    fprintf(stderr, "huge chunk: status %d (IH_ERR_FORMAT %d expected): %s\n", st, IH_ERR_FORMAT,
            err.message);
    bad++;
  }
  if (ih__las_reader_window_capacity(r) > ((size_t)8 << 20)) {
    fprintf(stderr, "huge chunk: window of %zu bytes\n", ih__las_reader_window_capacity(r));
    bad++;
  }
  free(buf);
  ih_las_close(r);
  if (ih_las_open(las, &o, &r, &err)) {
    fprintf(stderr, "open: %s\n", err.message);
    return bad + 1;
  }
  ih_las_stats *stats = malloc(sizeof *stats);
  st = stats ? ih_las_scan(r, stats, &err) : IH_ERR_NOMEM;
  if (st != IH_OK || stats->points != 50) {
    fprintf(stderr, "65535-byte records: status %d: %s\n", st, err.message);
    bad++;
  }
  free(stats);
  ih_las_close(r);
  return bad;
}

static void test_hostile_sizes(void) {
  if (IH_SANITIZED) {
    printf("hostile sizes: skipped under the sanitizers\n");
    return;
  }
  /* the LAZ file: one chunk, the first record, the count, a layer table of zeros */
  tlayout lay = {2, {{IH_LAZ_ITEM_POINT14, 30, 3}, {IH_LAZ_ITEM_BYTE14, 4000, 3}}};
  enum { RS = 4030, LAYERS = 9 + 4000, N = 1000000 };
  tbuf chunk = {0};
  chunk.n = RS + 4 + 4 * LAYERS;
  chunk.p = calloc(1, chunk.n);
  if (!chunk.p) abort();
  synth(chunk.p, 1, RS, 0);
  put_le(chunk.p + RS, N, 4);
  uint32_t pts = N;
  size_t which = 0;
  char laz[300], las[300];
  snprintf(laz, sizeof laz, "%s/huge_chunk.laz", tmpdir);
  snprintf(las, sizeof las, "%s/long_records.las", tmpdir);
  CHECK(write_laz(laz, &lay, IH_LAZ_VARIABLE_CHUNK, &chunk, &pts, &which, 1));
  free(chunk.p);
  /* the LAS file: 50 records of 65 535 bytes (format 6 and extra bytes) */
  uint8_t head[375];
  write_header(head, 6, 65535, 50, 0, 375);
  uint8_t *recs = malloc((size_t)50 * 65535);
  FILE *f = fopen(las, "wb");
  CHECK(recs && f);
  if (recs && f) {
    synth(recs, 50, 65535, 0);
    CHECK(fwrite(head, 1, 375, f) == 375 && fwrite(recs, 65535, 50, f) == 50);
  }
  if (f) fclose(f);
  free(recs);
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) _exit(hostile_child(laz, las));
  int status = 0;
  CHECK(pid > 0 && waitpid(pid, &status, 0) == pid);
  CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0,
            "hostile sizes under a 1 GiB address space: %d failure(s) (status %d)",
            WIFEXITED(status) ? WEXITSTATUS(status) : -1, status);
  remove(laz);
  remove(las);
}

int main(void) {
  const char *base = getenv("TMPDIR");
  snprintf(tmpdir, sizeof tmpdir, "%s/ih_las_window_XXXXXX", base && *base ? base : "/tmp");
  if (!mkdtemp(tmpdir)) {
    fprintf(stderr, "cannot make a temporary folder: %s\n", strerror(errno));
    return 1;
  }
  test_huge_records();
  test_variable_chunks();
  test_first_error();
  test_hostile_sizes();
  rmdir(tmpdir);
  return check_summary();
}
