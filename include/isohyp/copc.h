/* isohyp/copc.h: Cloud Optimized Point Cloud (COPC 1.0) files: the octree hierarchy and
 * reading only the nodes a query needs.
 *
 * Follows the COPC 1.0 specification (https://copc.io): a LAS 1.4 / LAZ file with
 * point formats 6–8 whose first VLR, user "copc" record 1, is the 160-byte info record
 * (center x, y, z, halfsize, spacing, root hierarchy page offset and size, GPS time
 * min/max, 11 reserved u64), and whose EVLR "copc"/1000 holds hierarchy pages of
 * 32-byte entries (VoxelKey d, x, y, z as int32; offset u64; byteSize int32; pointCount
 * int32: -1 = the entry points to a child page at offset/byteSize, 0 = an empty node,
 * > 0 = a node whose points are one LAZ chunk at [offset, offset + byteSize)).
 *
 * The hierarchy is read in full when the file is opened (it is small: 32 bytes a
 * node) and checked against hostile files: every page and chunk lies inside the file,
 * no page is read twice (cycles), pages do not add up to more bytes than the file,
 * keys are inside the octree (0 <= x, y, z < 2^d, d <= IH_COPC_MAX_DEPTH) and unique,
 * no node claims more than 64 points a byte (+64, the LAZ chunk table's rule: real
 * chunks take bytes per point), and the node point counts add up to the header's
 * point count. Failures are
 * IH_ERR_FORMAT naming the file and the byte offset.
 *
 * Ownership: ih_copc_open() allocates, ih_copc_free() frees; an ih_copc reads from its
 * reader's image of the file, so it must be freed before the reader is closed. Reading nodes
 * (ih_copc_read_node, ih_copc_node_begin/read) uses the ih_copc's one LAZ decoder: one
 * thread at a time per ih_copc; everything else only reads it.
 */
#ifndef ISOHYP_COPC_H
#define ISOHYP_COPC_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/las.h"

#ifdef __cplusplus
extern "C" {
#endif

#define IH_COPC_MAX_DEPTH 30

typedef struct ih_copc_info {
  double center[3];
  double halfsize;   /* the root cube is center ± halfsize on every axis */
  double spacing;    /* point spacing at the root */
  uint64_t root_hier_offset, root_hier_size;
  double gpstime_min, gpstime_max;
} ih_copc_info;

typedef struct ih_copc_node {
  int32_t depth, x, y, z; /* VoxelKey */
  uint64_t offset;        /* the node's LAZ chunk in the file (0 when empty) */
  uint32_t bytes;
  uint32_t points;        /* 0: an empty node */
  double min[3], max[3];  /* the node's cube */
} ih_copc_node;

typedef struct ih_copc ih_copc;

/* 1 when the header has the COPC info VLR ("copc"/1). */
int ih_copc_detect(const ih_las_header *h);

/* Read the info VLR and the whole hierarchy of the file r has open. */
ih_status ih_copc_open(const ih_las_reader *r, ih_copc **out, ih_error *err);
void ih_copc_free(ih_copc *c);

const ih_copc_info *ih_copc_get_info(const ih_copc *c);
/* The nodes, sorted by depth then x, y, z (the root first). */
size_t ih_copc_node_count(const ih_copc *c);
const ih_copc_node *ih_copc_nodes(const ih_copc *c);
/* Deepest level that has a node (0 = only the root). */
int ih_copc_max_depth(const ih_copc *c);
/* Points and nodes at one depth. */
uint64_t ih_copc_points_at_depth(const ih_copc *c, int depth);
size_t ih_copc_nodes_at_depth(const ih_copc *c, int depth);

/* Indices (into ih_copc_nodes) of the non-empty nodes whose cube touches the box
 * box = {xmin, ymin, xmax, ymax} (NULL: everything) with depth <= max_depth (< 0: any),
 * in file order of their chunks. The cube is widened by one scale step on each side, so
 * a point on a cube's face is not lost to rounding. *idx is malloc'ed (NULL when
 * *n == 0); the caller frees it. */
ih_status ih_copc_query(const ih_copc *c, const double *box, int max_depth, size_t **idx,
                        size_t *n, ih_error *err);

/* Decode node i's points, raw records (header record_length bytes each), into out
 * (room for nodes[i].points records). */
ih_status ih_copc_read_node(ih_copc *c, size_t i, uint8_t *out, ih_error *err);

/* Streaming: start node i, then take up to max records at a time (*got = 0 at the
 * node's end). */
ih_status ih_copc_node_begin(ih_copc *c, size_t i, ih_error *err);
ih_status ih_copc_node_read(ih_copc *c, uint8_t *out, size_t max, size_t *got, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
