/* src/server/cost.h: what a preview or a map will cost, estimated from the request before
 * any work starts (issue 12, item 6), so that a value the options table accepts but that
 * would run for minutes or exhaust memory (basemap 0.001 m: 76,000 levels) is refused at
 * once with the estimate in the message. See cost.c for the model. */
#ifndef IH_SERVER_COST_H
#define IH_SERVER_COST_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/options.h"
#include "server/catalog.h"

/* The preview of a tile of `in` (3 x 3 tiles) with options o (and cmp when compare): fails
 * with IH_ERR_ARG saying the levels, cells and bytes when a contour set has more than
 * IH_COST_MAX_LEVELS (isohyp/cost.h) levels or the estimate exceeds the budget. */
ih_status cost_check_preview(const serve_snapshot *in, const ih_params *o, const ih_params *cmp,
                             ih_error *err);

/* A map of the inputs' part ext (xmin, ymin, xmax, ymax in their CRS) whose heights span
 * [zmin, zmax]; lidar: gridded at o->res, DEM: at its pixel size px (map units). */
ih_status cost_check_map(const double ext[4], double zmin, double zmax, int lidar, double px,
                         const ih_params *o, ih_error *err);

#endif
