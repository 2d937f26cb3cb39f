/* tests/unit/test_cpu_count.c: ih_cpu_count (include/isohyp/parallel.h), the default thread
 * count, is the number of CPUs the process may run on: the kernel's affinity mask
 * (sched_getaffinity, what Slurm's task/affinity and task/cgroup and taskset set), not
 * every online core; so a Slurm task of --cpus-per-task=1 runs one thread. Checked
 * against the mask read here, then with the mask cut to one CPU. */
#define _GNU_SOURCE
#include <sched.h>
#include <stdio.h>
#include <unistd.h>

#include "check.h"
#include "isohyp/parallel.h"

int main(void) {
  cpu_set_t set;
  CHECK(sched_getaffinity(0, sizeof set, &set) == 0);
  int allowed = CPU_COUNT(&set);
  long online = sysconf(_SC_NPROCESSORS_ONLN);
  CHECK(ih_cpu_count() == (allowed < online ? allowed : (int)online));
  CHECK(ih_threads_resolve(0) == ih_cpu_count());
  CHECK(ih_threads_resolve(3) == 3);
  /* one CPU of the mask */
  int first = -1;
  for (int c = 0; c < CPU_SETSIZE && first < 0; c++)
    if (CPU_ISSET(c, &set)) first = c;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  CHECK(sched_setaffinity(0, sizeof one, &one) == 0);
  CHECK(ih_cpu_count() == 1);
  CHECK(ih_threads_resolve(0) == 1);
  return check_summary();
}
