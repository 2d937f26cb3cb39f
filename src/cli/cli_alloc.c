/* src/cli/cli_alloc.c: the process's allocator setting of the commands that run maps
 * (`isohyp map`, `demo`, `run` and `serve`; main.c calls cli_tune_allocator once, at
 * program start). Process-wide, so it belongs to the program, not to the library, which
 * leaves the process's settings alone.
 *
 * glibc raises its mmap threshold to the largest block freed (up to 32 MiB, mallopt(3),
 * M_MMAP_THRESHOLD), so a map's rasters, freed, come back from the heap for the next
 * raster and fragment it: a map in work units (src/pipeline/map_units.c) peaked ~17 MiB
 * above a lone unit's (800 m demo at 2 points a m², 400 m units: 119 MiB against 102 MiB
 * with the threshold fixed; 600 m of 2 x 2 demo copies, 250 m units: 109 against 96 MiB,
 * tests/map/test_map_units.sh). A fixed 1 MiB threshold (which ends the raising) maps
 * every raster on its own and unmaps it when freed; the one-machine map of the same
 * 600 m peaks lower with it too (110 against 130 MiB). With it, a malloc_trim(0) between
 * units gains nothing (the same peaks within 0.5 MiB), so the library calls none.
 * Elsewhere than glibc this does nothing.
 */
#include <stdlib.h> /* first: a libc header defines __GLIBC__ */
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "cli/cli.h"

void cli_tune_allocator(void) {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
}
