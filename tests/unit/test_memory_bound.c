/* tests/unit/test_memory_bound.c: the LAS reader's memory does not grow with the file.
 *
 * include/isohyp/las.h promises streaming: the file is mapped, consumed ranges are
 * released (MADV_DONTNEED) and LAZ chunks are decoded a bounded window at a time. This
 * test measures it from outside: it writes synthetic files of two sizes into a temporary
 * folder (removed at the end), a LAZ 1.4 file (point format 6, layered chunks of 50 000
 * points, the chunk encoded once with the test-only encoder of laz_test_encoder.h and
 * repeated, the chunk table with laz_test_encoder.h's: laz_test_file.h) of 5 M and 20 M
 * points and a plain LAS 1.4 file of 1 M and 4 M points, then decodes every point of each in a fresh process (this program,
 * run again with --decode) and takes that process's peak resident set size from the
 * kernel (wait4's ru_maxrss). Checked, for each kind:
 *   - every point came back (count, and a checksum of all the records against the
 *     checksum of what was written);
 *   - the larger file's peak is within 6 MiB of the smaller one's, though it holds 4
 *     times the points (a reader that kept decoded records or mapped pages would grow
 *     by hundreds of MB: 20 M records are 600 MB);
 *   - the peak is under 64 MiB + the reader's window limit (threads × 8 MiB, here 2
 *     threads), and under the larger file's own size (which a reader keeping the
 *     mapped pages would exceed);
 *   - the window the reader allocated is within its limit.
 * Under the sanitizers (slower, with their own memory) the files are 4 times smaller,
 * the absolute bound is 160 MiB + the window limit and the file-size check is left out;
 * the difference check is the same.
 */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "unit/test_util.h"
#include "isohyp/las.h"
#include "laz_test_file.h"
#include "lidar/las_internal.h"

extern char **environ;

#define CHUNK 50000
#define THREADS 2
#define MIB (1024.0 * 1024.0)

static char tmpdir[256];

/* ---- the child: decode everything, report ---- */

static int decode_main(const char *path, int threads, const char *out) {
  ih_error err;
  ih_las_reader *r;
  ih_las_open_options o = {.threads = threads};
  if (ih_las_open(path, &o, &r, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  size_t rs = ih_las_get_header(r)->record_length, cap = 16384;
  uint8_t *buf = malloc(cap * rs);
  uint64_t n = 0, sum = 0;
  ih_status st = IH_OK;
  for (size_t got; buf && (st = ih_las_read_records(r, buf, cap, &got, &err)) == IH_OK && got;) {
    sum = checksum(buf, got, rs, sum);
    n += got;
  }
  if (st) fprintf(stderr, "%s\n", err.message);
  FILE *f = fopen(out, "w");
  if (!f) return 1;
  fprintf(f, "%" PRIu64 " %" PRIu64 " %zu %zu\n", n, sum, ih__las_reader_window_capacity(r),
          ih__las_reader_window_limit(r));
  fclose(f);
  free(buf);
  ih_las_close(r);
  return st ? 1 : 0;
}

typedef struct measured {
  int ok;
  uint64_t points, sum;
  size_t window, limit;
  double rss_mib, seconds;
} measured;

static measured measure(const char *self, const char *path) {
  measured m = {0};
  char out[300], threads[8];
  snprintf(out, sizeof out, "%s/result.txt", tmpdir);
  snprintf(threads, sizeof threads, "%d", THREADS);
  char *argv[] = {(char *)self, "--decode", (char *)path, threads, out, NULL};
  struct timeval t0, t1;
  gettimeofday(&t0, NULL);
  pid_t pid;
  if (posix_spawn(&pid, self, NULL, NULL, argv, environ) != 0) return m;
  int status;
  struct rusage ru;
  if (wait4(pid, &status, 0, &ru) != pid) return m;
  gettimeofday(&t1, NULL);
  m.seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-6 * (double)(t1.tv_usec - t0.tv_usec);
  m.rss_mib = (double)ru.ru_maxrss / 1024.0; /* KiB on Linux */
  FILE *f = fopen(out, "r");
  if (f && fscanf(f, "%" SCNu64 " %" SCNu64 " %zu %zu", &m.points, &m.sum, &m.window, &m.limit) == 4)
    m.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (f) fclose(f);
  remove(out);
  return m;
}

static double file_mib(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 ? (double)sb.st_size / MIB : 0;
}

static void compare(const char *what, const char *small, const char *big, const measured *ms,
                    const measured *mb, uint64_t n_small, uint64_t n_big, uint64_t s_small,
                    uint64_t s_big) {
  CHECK_MSG(ms->ok && mb->ok, "%s: the decoding process failed", what);
  CHECK_MSG(ms->points == n_small && mb->points == n_big, "%s: %" PRIu64 "/%" PRIu64
            " points decoded, %" PRIu64 "/%" PRIu64 " written", what, ms->points, mb->points,
            n_small, n_big);
  CHECK_MSG(ms->sum == s_small && mb->sum == s_big, "%s: the decoded records differ from the written ones",
            what);
  double limit_mib = (double)mb->limit / MIB;
  double bound = (IH_SANITIZED ? 160 : 64) + limit_mib;
  printf("%s: %" PRIu64 " points (%.1f MiB file): peak RSS %.1f MiB, %.2f s; %" PRIu64
         " points (%.1f MiB file): peak RSS %.1f MiB, %.2f s; window %.1f MiB (limit %.1f MiB); "
         "bound %.0f MiB\n",
         what, n_small, file_mib(small), ms->rss_mib, ms->seconds, n_big, file_mib(big),
         mb->rss_mib, mb->seconds, (double)mb->window / MIB, limit_mib, bound);
  CHECK_MSG(mb->rss_mib - ms->rss_mib <= 6.0,
            "%s: the peak RSS grew from %.1f to %.1f MiB with 4 times the points", what,
            ms->rss_mib, mb->rss_mib);
  CHECK_MSG(mb->rss_mib <= bound, "%s: peak RSS %.1f MiB over the bound %.0f MiB", what,
            mb->rss_mib, bound);
  if (!IH_SANITIZED) /* the sanitizers' own 50-60 MiB exceed the smaller files there */
    CHECK_MSG(mb->rss_mib < file_mib(big), "%s: peak RSS %.1f MiB not under the file's %.1f MiB",
              what, mb->rss_mib, file_mib(big));
  CHECK_MSG(mb->window <= mb->limit && ms->window <= ms->limit, "%s: window %zu over its limit %zu",
            what, mb->window, mb->limit);
}

/* ---- the files ---- */

static void test_laz(const char *self) {
  uint64_t n_small = IH_SANITIZED ? 1250000 : 5000000, n_big = 4 * n_small;
  tlayout lay = {1, {{IH_LAZ_ITEM_POINT14, 30, 3}}};
  uint8_t *recs = malloc((size_t)CHUNK * 30);
  if (!recs) abort();
  synth(recs, CHUNK, 30, 0);
  tbuf chunk = {0};
  t_encode_chunk(&lay, recs, CHUNK, &chunk);
  uint64_t s_small = 0, s_big = 0; /* chained over the copies, as the decoder sees them */
  for (uint64_t i = 0; i < n_big / CHUNK; i++) {
    s_big = checksum(recs, CHUNK, 30, s_big);
    if (i + 1 == n_small / CHUNK) s_small = s_big;
  }
  free(recs);
  char small[300], big[300];
  snprintf(small, sizeof small, "%s/small.laz", tmpdir);
  snprintf(big, sizeof big, "%s/big.laz", tmpdir);
  size_t *which = calloc(n_big / CHUNK, sizeof *which);
  uint32_t pts = CHUNK;
  if (!which) abort();
  CHECK(write_laz(small, &lay, CHUNK, &chunk, &pts, which, n_small / CHUNK));
  CHECK(write_laz(big, &lay, CHUNK, &chunk, &pts, which, n_big / CHUNK));
  free(which);
  free(chunk.p);
  measured ms = measure(self, small), mb = measure(self, big);
  compare("LAZ (format 6, layered, 50000-point chunks, 2 threads)", small, big, &ms, &mb, n_small,
          n_big, s_small, s_big);
  remove(small);
  remove(big);
}

static int write_las(const char *path, uint64_t n, uint64_t *sum) {
  uint8_t head[375];
  write_header(head, 6, 30, n, 0, 375);
  FILE *f = fopen(path, "wb");
  int ok = f && fwrite(head, 1, 375, f) == 375;
  size_t block = 65536;
  uint8_t *recs = malloc(block * 30);
  *sum = 0;
  for (uint64_t done = 0; ok && recs && done < n; done += block) {
    size_t k = n - done < block ? (size_t)(n - done) : block;
    synth(recs, k, 30, done);
    *sum = checksum(recs, k, 30, *sum);
    ok = fwrite(recs, 30, k, f) == k;
  }
  free(recs);
  if (f && fclose(f) != 0) ok = 0;
  return ok && recs;
}

static void test_las(const char *self) {
  uint64_t n_small = IH_SANITIZED ? 250000 : 1000000, n_big = 4 * n_small, s_small, s_big;
  char small[300], big[300];
  snprintf(small, sizeof small, "%s/small.las", tmpdir);
  snprintf(big, sizeof big, "%s/big.las", tmpdir);
  CHECK(write_las(small, n_small, &s_small));
  CHECK(write_las(big, n_big, &s_big));
  measured ms = measure(self, small), mb = measure(self, big);
  compare("plain LAS (format 6)", small, big, &ms, &mb, n_small, n_big, s_small, s_big);
  remove(small);
  remove(big);
}

static void cleanup(void) {
  if (tmpdir[0]) rmdir(tmpdir);
}

int main(int argc, char **argv) {
  if (argc == 5 && strcmp(argv[1], "--decode") == 0) return decode_main(argv[2], atoi(argv[3]), argv[4]);
  const char *base = getenv("TMPDIR");
  snprintf(tmpdir, sizeof tmpdir, "%s/ih_memory_bound_XXXXXX", base && *base ? base : "/tmp");
  if (!mkdtemp(tmpdir)) {
    fprintf(stderr, "cannot make a temporary folder: %s\n", strerror(errno));
    return 1;
  }
  atexit(cleanup);
  char self[4096];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    fprintf(stderr, "cannot find /proc/self/exe\n");
    return 1;
  }
  self[n] = '\0';
  test_laz(self);
  test_las(self);
  return check_summary();
}
