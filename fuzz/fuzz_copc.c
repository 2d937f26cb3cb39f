/* fuzz/fuzz_copc.c: libFuzzer target for COPC files: the hierarchy (ih_copc_open on a
 * memory reader; when the file's LAZ chunk table is unreadable, ih__copc_parse on the
 * parsed header, as a reader of the nodes alone would), box and depth queries, and
 * reading every node the queries return, streamed (ih_copc_node_begin/read) and whole
 * (ih_copc_read_node).
 *
 * Checked besides crashes, hangs and leaks (abort when violated): the nodes hold exactly
 * the header's point count, are sorted by key with counts per depth that add up; a
 * query returns valid indices of non-empty nodes, in file order, inside the depth
 * limit; and a node streamed in slices gives the same records as read whole. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/copc.h"
#include "isohyp/las.h"
#include "lidar/copc_internal.h"
#include "lidar/las_internal.h"

#define SLICE 1000
#define MAX_POINTS 200000 /* points decoded per input: enough for any seed, bounded time */

static void check_query(ih_copc *c, const double *box, int depth, uint64_t *budget,
                        const ih_las_header *h, uint8_t *a, uint8_t *b) {
  ih_error err;
  size_t *idx, n;
  if (ih_copc_query(c, box, depth, &idx, &n, &err)) return;
  const ih_copc_node *nodes = ih_copc_nodes(c);
  size_t rl = h->record_length;
  for (size_t k = 0; k < n; k++) {
    if (idx[k] >= ih_copc_node_count(c)) abort();
    const ih_copc_node *nd = &nodes[idx[k]];
    if (nd->points == 0 || (depth >= 0 && nd->depth > depth)) abort();
    if (k && nodes[idx[k - 1]].offset > nd->offset) abort();
    if (nd->points > *budget) continue;
    *budget -= nd->points;
    /* streamed, in slices */
    size_t got_all = 0, got;
    ih_status st = ih_copc_node_begin(c, idx[k], &err);
    while (st == IH_OK) {
      size_t want = nd->points - got_all < SLICE ? nd->points - got_all : SLICE;
      st = ih_copc_node_read(c, a, SLICE, &got, &err);
      if (st || got == 0) break;
      if (got != want) abort();
      if (got_all == 0) memcpy(b, a, got * rl); /* keep the first slice */
      got_all += got;
    }
    if (st == IH_OK && got_all != nd->points) abort();
    /* whole, for the small nodes: the first slice must match */
    if (st == IH_OK && nd->points <= SLICE) {
      if (ih_copc_read_node(c, idx[k], a, &err) == IH_OK && memcmp(a, b, nd->points * rl) != 0)
        abort();
    }
  }
  free(idx);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  ih_error err;
  ih_las_reader *r = NULL;
  ih_copc *c = NULL;
  ih_las_header h;
  int own_header = 0;
  ih_las_open_options o = {.threads = 1};
  const ih_las_header *hp;
  if (ih_las_open_memory(data, size, "fuzz", &o, &r, &err) == IH_OK) {
    hp = ih_las_get_header(r);
    if (ih_copc_open(r, &c, &err)) c = NULL;
  } else {
    if (ih__las_header_parse(data, size, "fuzz", &h, &err)) return 0;
    own_header = 1;
    hp = &h;
    if (ih__copc_parse(data, size, hp, "fuzz", &c, &err)) c = NULL;
  }
  if (c) {
    const ih_copc_node *nodes = ih_copc_nodes(c);
    size_t nn = ih_copc_node_count(c);
    uint64_t total = 0, by_depth = 0;
    size_t count_by_depth = 0;
    for (size_t i = 0; i < nn; i++) {
      total += nodes[i].points;
      if (i && (nodes[i - 1].depth > nodes[i].depth)) abort();
      if (nodes[i].depth > ih_copc_max_depth(c)) abort();
    }
    for (int d = -1; d <= IH_COPC_MAX_DEPTH + 1; d++) {
      by_depth += ih_copc_points_at_depth(c, d);
      count_by_depth += ih_copc_nodes_at_depth(c, d);
    }
    if (total != hp->point_count || by_depth != total || count_by_depth != nn) abort();
    const ih_copc_info *in = ih_copc_get_info(c);
    size_t rl = hp->record_length;
    uint8_t *a = malloc(SLICE * rl), *b = malloc(SLICE * rl);
    if (!a || !b) abort();
    uint64_t budget = MAX_POINTS;
    check_query(c, NULL, -1, &budget, hp, a, b);
    double q[4] = {in->center[0] - in->halfsize / 2, in->center[1] - in->halfsize / 2,
                   in->center[0], in->center[1]};
    check_query(c, q, 1, &budget, hp, a, b);
    if (nn) {
      const ih_copc_node *last = &nodes[nn - 1];
      double q2[4] = {last->min[0], last->min[1], last->max[0], last->max[1]};
      check_query(c, q2, last->depth, &budget, hp, a, b);
    }
    free(a);
    free(b);
    ih_copc_free(c);
  }
  if (own_header) ih__las_header_free(&h);
  ih_las_close(r);
  return 0;
}
