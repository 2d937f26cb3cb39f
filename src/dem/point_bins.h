/* src/dem/point_bins.h: distribute points to DEM work units (tiles plus overlap) in
 * bounded memory. Internal to the DEM stage.
 *
 * Tiles are implicit: tile (i, j) covers [ox + i·T, ox + (i+1)·T) × [oy + j·T, ...) for
 * the tile size T (cells × resolution), and its work unit extends that by the overlap
 * on every side. A point goes to every work unit that contains it (up to 4 with an
 * overlap under half a tile), so no planning pass over the files is needed and every
 * file is read once. Points are kept in per-tile bins; when the bins together pass
 * the memory budget, the largest bins are appended to a per-tile spill file in a
 * private temporary directory and freed. ih__bins_take() hands back all the points of
 * one tile (memory + spill) and forgets them, so tiles can be gridded one by one.
 */
#ifndef IH_DEM_POINT_BINS_H
#define IH_DEM_POINT_BINS_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"

typedef struct ih_tile_key {
  int32_t i, j;
} ih_tile_key;

typedef struct ih_bin_point {
  double x, y, z;
} ih_bin_point;

typedef struct ih_bins ih_bins;

typedef struct ih_bins_options {
  double origin_x, origin_y; /* tile (0,0) starts here */
  double tile_size;          /* core side, CRS units */
  double overlap;            /* added on each side, CRS units, < tile_size / 2 */
  size_t memory_budget;      /* bytes of points held in memory before spilling */
  const char *temp_dir;      /* where the spill directory is made; NULL: $TMPDIR or /tmp */
} ih_bins_options;

ih_status ih__bins_new(const ih_bins_options *o, ih_bins **out, ih_error *err);
/* Removes the spill directory and everything in it. */
void ih__bins_free(ih_bins *b);

/* Add points (CRS units). Not thread-safe: one producer. */
ih_status ih__bins_add(ih_bins *b, const ih_bin_point *p, size_t n, ih_error *err);

/* The tiles that hold at least one point, sorted by (j, i). *keys is malloc'ed. */
ih_status ih__bins_keys(const ih_bins *b, ih_tile_key **keys, size_t *n, ih_error *err);

/* All points of a tile's work unit, in the order they were added; *pts is malloc'ed
 * (NULL, 0 for an unknown tile). The tile's bin is released. Thread-safe against
 * other ih__bins_take calls on different tiles once adding has finished. */
ih_status ih__bins_take(ih_bins *b, ih_tile_key key, ih_bin_point **pts, size_t *n, ih_error *err);

/* Totals: points added (counting each copy into an overlap), bytes spilled so far. */
uint64_t ih__bins_point_copies(const ih_bins *b);
uint64_t ih__bins_spilled_bytes(const ih_bins *b);
size_t ih__bins_memory_in_use(const ih_bins *b);

#endif
