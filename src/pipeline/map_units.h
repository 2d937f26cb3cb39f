/* src/pipeline/map_units.h: a large lidar survey's map as work units, merged
 * (src/pipeline/map_units.c), for ih_mapmaker_run (src/pipeline/map_run.c). */
#ifndef ISOHYP_PIPELINE_MAP_UNITS_H
#define ISOHYP_PIPELINE_MAP_UNITS_H

#include "isohyp/mapmaker.h"

/* 1 when these inputs and options may be mapped in units (the size is not yet looked at). */
int ih__map_units_apply(const char *const *inputs, size_t n, const ih_mapmaker_options *o);

/* When the inputs' headers' bounds exceed o->map_unit on a side (and ih__map_units_apply):
 * the whole map run in units, *done = 1, its status returned. Else *done = 0, IH_OK, and
 * nothing was touched: the caller maps in memory. */
ih_status ih__map_units_run(const char *const *inputs, size_t n, const ih_mapmaker_options *o,
                            ih_mapmaker_summary *s, int *done, ih_error *err);

#endif
