/* src/buildings/bld_internal.h: between the building stage's pass over the points
 * (bld_run.c) and its roof detection (bld_roofs.c). Not installed. */
#ifndef IH_BLD_INTERNAL_H
#define IH_BLD_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/buildings.h"
#include "isohyp/las.h"

typedef struct ih__bld_roofs ih__bld_roofs;

/* Accumulators for an nx x ny grid of `cell` CRS units from (x0, y0) (north-west), heights
 * above `dem`; NULL when out of memory. */
ih__bld_roofs *ih__bld_roofs_new(const ih_raster *dem, size_t nx, size_t ny, double x0, double y0,
                                 double cell, double unit_to_metre, const ih_bld_options *o);
/* One return (an ih_las_each_point callback's point). */
void ih__bld_roofs_add(ih__bld_roofs *r, const ih_point *p);
/* Sets g[k] = 1 for the roof cells; returns the single returns on them. */
size_t ih__bld_roofs_mark(const ih__bld_roofs *r, uint8_t *g);
void ih__bld_roofs_free(ih__bld_roofs *r);

#endif
