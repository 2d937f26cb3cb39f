/* isohyp/las_cache.h: the lidar of one map run decoded once (issue 13, "Speed").
 *
 * A map run reads its point files seven times: the DEM's density measure and its binning,
 * then vegetation, buildings, class 9 water, lakes without returns and the intensity
 * filter, each over the DEM's grid. Decoding LAZ is most of that work. A point cache
 * keeps, on the first pass over a file, a compact record of every point handed out
 * (the integer X, Y, Z, intensity, return number and count, classification and flags:
 * 17 bytes), within the cache's box, in a temporary file; every later pass over the same
 * file whose box lies inside what the cache holds streams the records back and filters
 * them with the reader's own box test, so it sees exactly the points, in the same order,
 * with the same fields, that decoding the file would give it.
 *
 * What a pass gets from the cache (src/lidar/las_cache.c):
 *   - x, y, z recomputed from X, Y, Z with the file's scale and offset by the arithmetic of
 *     ih_las_point_decode, so they are the same doubles;
 *   - gps_time is not kept and reads 0: a pass that does not skip IH_SKIP_GPS_TIME is
 *     given the file decoded (no map pass needs it);
 *   - fields a pass skips hold what the first pass decoded (for layered LAZ the reader
 *     gives 0 there instead; a pass never reads a field it skips).
 * A pass whose box is not inside the cached box, or that needs the GPS time, decodes the
 * file (and ih_las_cache_stats counts it).
 *
 * Memory is bounded: the cache holds one block of IH_LAS_CACHE_BLOCK records while it
 * writes or reads (ih_las_cache_memory()), whatever the number of points; the records
 * are in the file. The file is created beside the output (ih__temp_name's naming) and
 * unlinked as soon as it is open, so nothing is left on disk on any path: an error, a
 * cancel, a signal or a kill.
 *
 * Which cache a pass uses: the passes call ih_las_stream (or ih_las_each_point) with a
 * path, as they did before, and the cache that the calling thread has set with
 * ih_las_cache_use serves them; with none set, the file is decoded as always. A map run
 * (ih_mapmaker_run, src/pipeline/map_run.c) sets one for its own duration, so every stage
 * shares it without a parameter of its own, and two runs on two threads (the server) do
 * not see each other's.
 *
 * Written here, not taken from a library: PDAL and LAStools have no decoded-point cache
 * that their C API exposes, and the records are isohyp's own ih_point fields. */
#ifndef ISOHYP_LAS_CACHE_H
#define ISOHYP_LAS_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/las.h"

#ifdef __cplusplus
extern "C" {
#endif

#define IH_LAS_CACHE_RECORD 17   /* bytes a cached point */
#define IH_LAS_CACHE_BLOCK 16384 /* records held in memory while writing or reading */

typedef struct ih_las_cache ih_las_cache;

/* A new, empty cache whose file is the temporary name of near_path (its folder, see
 * src/base/output_set.h), created and unlinked at once. Errors name the folder. */
ih_status ih_las_cache_new(const char *near_path, ih_las_cache **out, ih_error *err);
/* near_path NULL: a cache that keeps nothing and only counts the passes, each a decode
 * (a map run with point_cache off, for tests and benchmarks). */
void ih_las_cache_free(ih_las_cache *c); /* closes (and so removes) the file; NULL ok */

/* Keep only points with box[0] <= x <= box[2], box[1] <= y <= box[3] of the files
 * cached from now on (NULL: every point); a pass asking for more decodes the file.
 * A map unit's DEM sets the largest box any of the run's passes may ask for. What a first
 * pass without a box of its own keeps (a unit's density measure, which reads the whole
 * file) is then compacted, in place, to the box of the first pass that has one (the
 * DEM's reading), so the later grid passes read back only their unit's points. */
void ih_las_cache_limit(ih_las_cache *c, const double *box);

/* Set the cache of the calling thread (NULL: none); returns the one set before. */
ih_las_cache *ih_las_cache_use(ih_las_cache *c);
/* The calling thread's cache, or NULL. */
ih_las_cache *ih_las_cache_current(void);

typedef struct ih_las_cache_stats {
  uint64_t decodes;      /* passes that decoded a file (the first, and every fallback) */
  uint64_t served;       /* passes served from the cache */
  uint64_t fallbacks;    /* of the decodes, passes the cache could not serve after the first */
  uint64_t files;        /* files held */
  uint64_t points;       /* records held, all files */
  uint64_t file_bytes;   /* size of the temporary file */
} ih_las_cache_stats;
void ih_las_cache_get_stats(const ih_las_cache *c, ih_las_cache_stats *s);

/* The heap the cache holds besides its small index: the block buffer, the same for any
 * number of points. */
size_t ih_las_cache_memory(void);

/* One pass over the points of path with opts (box, skip, threads as ih_las_open takes
 * them), handed to fn in blocks, in file order; fn returning non-zero stops the pass with
 * that status (its message in err). Served from the calling thread's cache when it can;
 * else the file is decoded, and when the thread's cache holds nothing of path yet, the
 * points are written to it as they pass. */
typedef ih_status (*ih_las_block_fn)(void *user, const ih_point *pts, size_t n, ih_error *err);
ih_status ih_las_stream(const char *path, const ih_las_open_options *opts, ih_las_block_fn fn,
                        void *user, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
