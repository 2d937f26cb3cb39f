/* src/water/wat_internal.h: the water stage's steps, shared between its files. */
#ifndef IH_WAT_INTERNAL_H
#define IH_WAT_INTERNAL_H

#include <stdint.h>

#include "isohyp/water.h"

/* Lakes without returns (wat_gaps.c): sets g (dem nx x ny, all 0 on entry) to 1 in the
 * no-return areas taken for lakes, and appends them to out->lake (out->lakes,
 * out->gaps_not_level). Reads the inputs once. */
ih_status ih__wat_gap_lakes(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                            double u2m, const ih_wat_options *o, uint8_t *g, ih_wat_set *out,
                            ih_error *err);
#endif
