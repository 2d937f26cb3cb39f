/* src/water/wat_internal.h: the water stage's steps, shared between its files. */
#ifndef IH_WAT_INTERNAL_H
#define IH_WAT_INTERNAL_H

#include <stdint.h>

#include "isohyp/water.h"

/* The water grid's classes (wat_run.c), as ih_veg_sieve and ih_veg_polygonize take them. */
enum { IH__WAT_WATER = 1, IH__WAT_LAND = 2, IH__WAT_SHALLOW = 3 };

/* Lakes without returns (wat_gaps.c): sets g (dem nx x ny, all 0 on entry) to 1 in the
 * no-return areas taken for lakes, and appends them to out->lake (out->lakes,
 * out->gaps_not_level). Reads the inputs once. */
ih_status ih__wat_gap_lakes(const char *const *inputs, size_t n_inputs, const ih_raster *dem,
                            double u2m, const ih_wat_options *o, uint8_t *g, ih_wat_set *out,
                            ih_error *err);

/* Shallow water (wat_shallow.c): turns the IH__WAT_WATER cells of g (dem nx x ny, classes
 * above) where emergent returns stand among the water's into IH__WAT_SHALLOW; sets
 * out->shallow_emergent. Reads the inputs once, and not at all without water cells. */
ih_status ih__wat_shallow(const char *const *inputs, size_t n_inputs, const ih_raster *dem, double u2m,
                          const ih_wat_options *o, uint8_t *g, ih_wat_set *out, ih_error *err);
#endif
