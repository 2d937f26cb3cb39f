/* isohyp/parallel.h: run independent work items on several threads, and report progress.
 *
 * ih_parallel_for(n, threads, fn, ctx) calls fn(ctx, i, worker) once for every i in
 * [0, n), spread over `threads` POSIX threads that take items in order from a shared
 * counter (so early items finish first, which streaming readers rely on). worker is
 * the thread's index in [0, threads), for per-thread scratch memory. threads <= 0
 * means all cores. Items must not depend on each other. If fn returns non-zero the
 * remaining items are skipped and the first non-zero value is returned.
 */
#ifndef ISOHYP_PARALLEL_H
#define ISOHYP_PARALLEL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef int (*ih_work_fn)(void *ctx, size_t item, int worker);

/* The number of online cores (at least 1), or fewer when the process may run only on
 * fewer (its CPU affinity: a Slurm job's CPUs, taskset). */
int ih_cpu_count(void);

/* Resolve a thread-count option: <= 0 means ih_cpu_count(). */
int ih_threads_resolve(int threads);

int ih_parallel_for(size_t n, int threads, ih_work_fn fn, void *ctx);

/* Progress: the library calls this with done/total work units; it must be cheap and
 * thread-safe. Returning non-zero asks the work to stop (IH_ERR_CANCELLED). */
typedef int (*ih_progress_fn)(void *user, uint64_t done, uint64_t total);

typedef struct ih_progress {
  ih_progress_fn fn;
  void *user;
} ih_progress;

/* Seconds on the monotonic clock (for durations and time-left estimates). */
double ih_now_seconds(void);

#ifdef __cplusplus
}
#endif
#endif
