/* tests/unit/test_las_truncated.c: a lidar file that shrinks or changes while the LAS
 * reader (src/lidar/las_reader.c, src/lidar/copc.c) reads it is an error, never a crash.
 * The reader used to memory-map the file: a file truncated after the open killed the
 * process with SIGBUS at the first record past the new end. Copies of real files of
 * ../shared/data/lidar/ (chunked LAZ, plain LAS, COPC, LAS 1.4 with EVLRs) are opened,
 * their first records (first COPC node) read (laspy_1_4_w_evlr.laz, one small chunk read
 * whole by the first call: nothing is read first), and then
 *   - nothing is done: every point of the header comes back (the control);
 *   - the file is truncated to half: the read fails with IH_ERR_IO and
 *     "FILE changed or was truncated while reading", naming the file;
 *   - it is rewritten in place, same size, with another mtime: the same error;
 *   - it is replaced by rename: the reader keeps reading the file it opened, and every
 *     point comes back. */
#define _DEFAULT_SOURCE
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "check.h"
#include "isohyp/copc.h"
#include "isohyp/las.h"

static char tmpdir[256];

static int copy_file(const char *from, const char *to) {
  FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
  int ok = in && out;
  char buf[65536];
  size_t n;
  while (ok && (n = fread(buf, 1, sizeof buf, in)) > 0) ok = fwrite(buf, 1, n, out) == n;
  if (in) fclose(in);
  if (out && fclose(out)) ok = 0;
  return ok ? 0 : -1;
}

enum change { NONE, TRUNCATE, REWRITE, RENAME };

static void apply(enum change how, const char *path, const char *other) {
  struct stat sb;
  if (stat(path, &sb)) abort();
  if (how == TRUNCATE && truncate(path, sb.st_size / 2)) abort();
  if (how == REWRITE) {
    int fd = open(path, O_WRONLY);
    char b = 0;
    if (fd < 0 || pwrite(fd, &b, 1, sb.st_size / 2) != 1) abort();
    struct timespec t[2] = {{0, UTIME_OMIT}, {sb.st_mtim.tv_sec + 10, 0}};
    if (futimens(fd, t)) abort();
    close(fd);
  }
  if (how == RENAME && (copy_file(path, other) || rename(other, path))) abort();
}

/* Every record of r, or the first error; *points: how many came back. The change is
 * made after the first records (the first COPC node). */
static ih_status read_all(ih_las_reader *r, enum change how, const char *path, const char *other,
                          int change_first, uint64_t *points, ih_error *err) {
  if (change_first) apply(how, path, other);
  else if (how == NONE) change_first = 1; /* nothing to do later either */
  const ih_las_header *h = ih_las_get_header(r);
  size_t cap = 4096;
  uint8_t *buf = malloc(cap * h->record_length);
  if (!buf) abort();
  ih_status st = IH_OK;
  *points = 0;
  if (ih_copc_detect(h)) {
    ih_copc *c = NULL;
    st = ih_copc_open(r, &c, err);
    size_t n = st ? 0 : ih_copc_node_count(c);
    const ih_copc_node *nodes = st ? NULL : ih_copc_nodes(c);
    for (size_t i = 0; i < n && !st; i++) {
      uint8_t *nb = malloc((size_t)(nodes[i].points + 1) * h->record_length);
      if (!nb) abort();
      st = ih_copc_read_node(c, i, nb, err);
      if (!st) *points += nodes[i].points;
      if (i == 0 && !change_first) apply(how, path, other);
      free(nb);
    }
    ih_copc_free(c);
  } else {
    size_t got;
    while ((st = ih_las_read_records(r, buf, cap, &got, err)) == IH_OK && got) {
      if (*points == 0 && !change_first) apply(how, path, other);
      *points += got;
    }
  }
  free(buf);
  return st;
}

static void check_file(const char *shared, const char *name, int change_first, enum change how) {
  static const char *what[] = {"untouched", "truncated", "rewritten", "replaced"};
  char src[512], path[512], other[512];
  snprintf(src, sizeof src, "%s/data/lidar/%s", shared, name);
  snprintf(path, sizeof path, "%s/%s", tmpdir, name);
  snprintf(other, sizeof other, "%s/other-%s", tmpdir, name);
  if (copy_file(src, path)) {
    CHECK_MSG(0, "cannot copy %s", src);
    return;
  }
  ih_las_open_options o = {.threads = 2};
  ih_las_reader *r = NULL;
  ih_error err = {0};
  CHECK_MSG(ih_las_open(path, &o, &r, &err) == IH_OK, "%s", err.message);
  if (!r) return;
  uint64_t want = ih_las_get_header(r)->point_count, points = 0;
  ih_status st = read_all(r, how, path, other, change_first, &points, &err);
  if (how == NONE || how == RENAME) {
    CHECK_MSG(st == IH_OK && points == want, "%s %s: %s, %llu of %llu points", name, what[how],
              st ? err.message : "ok", (unsigned long long)points, (unsigned long long)want);
  } else {
    char expect[600];
    snprintf(expect, sizeof expect, "%s changed or was truncated while reading", path);
    CHECK_MSG(st == IH_ERR_IO && strstr(err.message, expect), "%s %s: status %d, '%s'", name,
              what[how], st, st ? err.message : "no error");
  }
  ih_las_close(r);
  unlink(path);
}

int main(void) {
  const char *shared = check_shared();
  if (!shared) return 77;
  snprintf(tmpdir, sizeof tmpdir, "/tmp/ih_truncated_XXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const char *files[] = {"lasR_bcts_1.laz", "lasR_Topography.las", "laspy_simple.copc.laz",
                         "laspy_1_4_w_evlr.laz"};
  for (size_t f = 0; f < sizeof files / sizeof *files; f++)
    for (int how = NONE; how <= RENAME; how++)
      check_file(shared, files[f], f == 3, (enum change)how);
  rmdir(tmpdir);
  return check_summary();
}
