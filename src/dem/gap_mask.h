/* src/dem/gap_mask.h: cells far from every real point are marked missing (NaN).
 * Sibson's Z0 with ghost corners extrapolates over the whole unit, which is right for
 * a small gap (a pond, a building) and wrong far outside the survey, where neighbouring
 * units also stop agreeing (their ghost corners differ). A cell is kept when a real
 * point lies within max_gap of its centre; distances come from a two-pass chamfer
 * transform (weights 1 and √2 per cell, within 8% of Euclidean) on the unit's raster
 * extended by the gap, so points just outside the raster count too. */
#ifndef IH_DEM_GAP_MASK_H
#define IH_DEM_GAP_MASK_H

#include <stddef.h>

#include "dem/point_bins.h"
#include "isohyp/raster.h"

/* The two-pass chamfer distance transform (weights 1 and √2 per cell) of d, nx x ny
 * cells, in place: cells holding 0 are the seeds, every other cell must hold a value at
 * least as large as any distance (1e30f), and ends with its distance in cells to the
 * nearest seed. */
void ih__chamfer(float *d, size_t nx, size_t ny);

/* Set r's cells with no point of pts within max_gap (CRS units) to NaN. Returns the
 * number of cells masked, or (size_t)-1 when out of memory. */
size_t ih__gap_mask(ih_raster *r, const ih_bin_point *pts, size_t n, double max_gap);



/* Set r's cells whose centre lies outside the convex hull of pts to NaN (Sibson's Z0
 * extrapolates there from the ghost corners only, and units would disagree). Returns
 * the number of cells masked, or (size_t)-1 when out of memory. */
size_t ih__hull_mask(ih_raster *r, const ih_bin_point *pts, size_t n);
#endif
