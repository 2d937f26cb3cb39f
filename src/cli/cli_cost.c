/* src/cli/cli_cost.c: the commands' check of what a DEM will cost before any work
 * (include/isohyp/cost.h): contour levels, and cells × bytes against --memory. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "isohyp/cost.h"
#include "isohyp/raster.h"

/* Bytes a cell each command holds besides a bounded working set: contours the DEM, the
 * method's result and naive/optimize's first-cover values (4 + 4 + 4) and the lines;
 * score the DEM, the re-interpolation and its sites (measured: bench/bench_map_memory.sh
 * explains how). */
static double bytes_per_cell(const char *cmd) { return !strcmp(cmd, "score") ? 48.0 : 24.0; }

int cli_check_cost(const ih_raster *dem, double base, double interval, double memory_mib,
                   const char *cmd) {
  ih_error err = {0};
  ih_status st = IH_OK;
  if (interval > 0) st = ih_cost_check_raster_levels(dem, base, interval, NULL, &err);
  if (!st) {
    double per = bytes_per_cell(cmd);
    char detail[128];
    snprintf(detail, sizeof detail, "%zu x %zu cells, %.0f bytes a cell", dem->nx, dem->ny, per);
    st = ih_cost_check_bytes((double)dem->nx * (double)dem->ny * per + 64.0 * 1048576, ih_cost_memory_budget(memory_mib),
                             "this DEM", detail, &err);
  }
  if (!st) return 0;
  fprintf(stderr, "isohyp %s: %s\n", cmd, err.message);
  return 1;
}
