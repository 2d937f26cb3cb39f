/* isohyp/cost.h: what a request will cost, estimated before any work starts, and the
 * limits a run refuses to go beyond (issue 12, "bounded work for every accepted value").
 *
 * Two kinds of cost:
 *   levels  the contour levels base + k·interval inside a DEM's height range: marching
 *           squares keeps a table of levels × columns and visits every level a cell
 *           spans, so the work grows with levels × cells. A run refuses more than
 *           IH_COST_MAX_LEVELS levels: 5000 levels are 500 m of relief at the table's
 *           finest interval (0.1 m) and 25 km at the standard 5 m, more than any terrain
 *           has; nobody reads a map with more (the server, src/server/cost.c, uses the
 *           same limit).
 *   bytes   cells × bytes a cell of a stage, against a memory budget: `--memory MIB` of
 *           map, contours and score (0, the default, is half of the physical memory, as
 *           the server uses). It is a limit of one run, not a tunable of the options
 *           table: a web user must not raise the server's budget through the JSON.
 * The messages state the estimate and the limit it exceeds, in the user's terms
 * (levels, interval, metres, MiB), so that a person can choose a value that works. */
#ifndef ISOHYP_COST_H
#define ISOHYP_COST_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

#define IH_COST_MAX_LEVELS 5000

/* Number of levels base + k·interval with zmin <= level <= zmax (0 when zmin > zmax or
 * the interval is not positive); a double, so that absurd counts do not overflow. */
double ih_cost_levels(double zmin, double zmax, double base, double interval);

/* The height range of the raster's valid cells; 0 when it has none (*zmin > *zmax). */
int ih_cost_height_range(const ih_raster *r, double *zmin, double *zmax);

/* IH_ERR_ARG when the levels base + k·interval inside [zmin, zmax] are more than
 * IH_COST_MAX_LEVELS: "interval 0.0001 m gives 503000 contour levels over the heights
 * 12.3..62.6 m (at most 5000): choose an interval of at least 0.0101 m". `unit` names
 * the heights' unit ("m"). */
ih_status ih_cost_check_levels(double zmin, double zmax, double base, double interval,
                               const char *unit, ih_error *err);

/* The same on a raster's own height range (no valid cell: IH_OK). */
ih_status ih_cost_check_raster_levels(const ih_raster *r, double base, double interval,
                                      const char *unit, ih_error *err);

/* The memory budget in bytes for a `memory` option in MiB: the value itself when > 0,
 * else half of the physical memory (1 GiB when that cannot be read). */
size_t ih_cost_memory_budget(double memory_mib);

/* IH_ERR_ARG when `bytes` exceed the budget: "WHAT needs about 2.9 GiB (5000 x 5000
 * cells at 0.5 m, 114 bytes a cell), over the memory budget of 1.0 GiB (--memory): ...".
 * what and detail are the caller's words ("the map", "5000 x 5000 cells at 0.5 m"). */
ih_status ih_cost_check_bytes(double bytes, size_t budget, const char *what,
                              const char *detail, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
