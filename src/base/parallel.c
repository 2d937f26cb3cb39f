/* src/base/parallel.c: ih_parallel_for on POSIX threads with an atomic work counter.
 * Threads are started per call; callers give each call enough work (a LAZ chunk, a
 * DEM tile) that thread start-up (~20 µs) is negligible. */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "isohyp/parallel.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

int ih_cpu_count(void) {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  /* the CPUs this process may run on: a Slurm job's (task/affinity, task/cgroup), taskset's */
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    int k = CPU_COUNT(&set);
    if (k >= 1 && (n < 1 || k < n)) n = k;
  }
  return n < 1 ? 1 : (int)n;
}

int ih_threads_resolve(int threads) { return threads <= 0 ? ih_cpu_count() : threads; }

typedef struct {
  size_t n;
  ih_work_fn fn;
  void *ctx;
  atomic_size_t next;
  atomic_int result;
} parallel_job;

typedef struct {
  parallel_job *job;
  int worker;
} parallel_worker;

static void *parallel_run(void *arg) {
  parallel_worker *w = arg;
  parallel_job *job = w->job;
  for (;;) {
    if (atomic_load(&job->result) != 0) break;
    size_t i = atomic_fetch_add(&job->next, 1);
    if (i >= job->n) break;
    int rc = job->fn(job->ctx, i, w->worker);
    if (rc != 0) {
      int expected = 0;
      atomic_compare_exchange_strong(&job->result, &expected, rc);
      break;
    }
  }
  return NULL;
}

int ih_parallel_for(size_t n, int threads, ih_work_fn fn, void *ctx) {
  threads = ih_threads_resolve(threads);
  if ((size_t)threads > n) threads = n ? (int)n : 1;
  parallel_job job = {.n = n, .fn = fn, .ctx = ctx};
  atomic_init(&job.next, 0);
  atomic_init(&job.result, 0);
  if (threads <= 1) {
    parallel_worker w = {&job, 0};
    parallel_run(&w);
    return atomic_load(&job.result);
  }
  pthread_t *tids = calloc((size_t)threads, sizeof *tids);
  parallel_worker *ws = calloc((size_t)threads, sizeof *ws);
  if (!tids || !ws) {
    free(tids);
    free(ws);
    parallel_worker w = {&job, 0};
    parallel_run(&w);
    return atomic_load(&job.result);
  }
  int started = 0;
  for (int t = 1; t < threads; t++) {
    ws[t] = (parallel_worker){&job, t};
    if (pthread_create(&tids[t], NULL, parallel_run, &ws[t]) == 0) started = t;
    else break;
  }
  ws[0] = (parallel_worker){&job, 0};
  parallel_run(&ws[0]);
  for (int t = 1; t <= started; t++) pthread_join(tids[t], NULL);
  free(tids);
  free(ws);
  return atomic_load(&job.result);
}

double ih_now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
