/* bench/bench_laz_decode.c: points per second decoding LAS/LAZ files with isohyp's
 * reader, on 1 thread and on all cores; median of R runs per case.
 * Usage: bench_laz_decode [-r RUNS] FILE...   Prints one line per file and thread
 * count: "FILE threads=T points=N median_s=S mpts_per_s=M", plus peak RSS. */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "bench_util.h"
#include "isohyp/las.h"
#include "isohyp/parallel.h"

static int decode_once(const char *path, int threads, double *seconds, uint64_t *points) {
  ih_error err = {0};
  ih_las_reader *r;
  ih_las_open_options o = {.threads = threads};
  double t0 = bench_wall_seconds();
  if (ih_las_open(path, &o, &r, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return 1;
  }
  size_t rl = ih_las_get_header(r)->record_length, cap = 50000;
  uint8_t *buf = malloc(cap * rl);
  uint64_t n = 0;
  uint32_t sink = 0;
  for (;;) {
    size_t got;
    if (ih_las_read_records(r, buf, cap, &got, &err)) {
      fprintf(stderr, "%s\n", err.message);
      free(buf);
      ih_las_close(r);
      return 1;
    }
    if (!got) break;
    for (size_t i = 0; i < got; i++) sink += buf[i * rl];
    n += got;
  }
  *seconds = bench_wall_seconds() - t0;
  *points = n + (sink & 0); /* keep the loop */
  free(buf);
  ih_las_close(r);
  return 0;
}

int main(int argc, char **argv) {
  int runs = 5, first = 1;
  if (argc > 2 && !strcmp(argv[1], "-r")) {
    runs = atoi(argv[2]);
    first = 3;
  }
  if (first >= argc || runs < 1) {
    fprintf(stderr, "usage: bench_laz_decode [-r RUNS] FILE...\n");
    return 2;
  }
  int all = ih_cpu_count();
  for (int f = first; f < argc; f++) {
    int counts[2] = {1, all};
    for (int c = 0; c < (all > 1 ? 2 : 1); c++) {
      double *t = calloc((size_t)runs, sizeof *t);
      uint64_t pts = 0;
      for (int i = 0; i < runs; i++)
        if (decode_once(argv[f], counts[c], &t[i], &pts)) return 1;
      qsort(t, (size_t)runs, sizeof *t, bench_cmp_double);
      double med = t[runs / 2];
      printf("%s threads=%d points=%llu median_s=%.4f mpts_per_s=%.3f\n", argv[f], counts[c],
             (unsigned long long)pts, med, pts / med / 1e6);
      free(t);
    }
  }
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  printf("peak_rss_mib=%.1f\n", ru.ru_maxrss / 1024.0);
  return 0;
}
