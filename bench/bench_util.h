/* bench/bench_util.h: what the benchmark programs share: wall time from the library's
 * monotonic clock (ih_now_seconds), CPU time of the calling thread or the whole process,
 * and ascending order of doubles for qsort (medians of repeated runs). Header-only. */
#ifndef IH_BENCH_UTIL_H
#define IH_BENCH_UTIL_H

#include <time.h>

#include "isohyp/parallel.h"

/* Seconds on the monotonic clock (only differences mean anything). */
static inline double bench_wall_seconds(void) { return ih_now_seconds(); }

/* CPU seconds used so far by the calling thread. */
static inline double bench_thread_cpu_seconds(void) {
  struct timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU seconds used so far by every thread of the process. */
static inline double bench_process_cpu_seconds(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* qsort comparator: doubles in ascending order. */
static inline int bench_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

#endif
