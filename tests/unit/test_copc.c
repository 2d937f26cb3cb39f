/* tests/unit/test_copc.c: the COPC hierarchy of the two shared COPC files, parsed from
 * their headers (ih__las_header_parse + ih__copc_parse on the file's bytes):
 *   - node count and total points as ../shared/data/MANIFEST.tsv states them
 *     (laspy_simple.copc.laz: 65 nodes, 1065 points; pdal_lone-star.copc.laz: 15 nodes,
 *     518862 points), levels adding up;
 *   - every node against the raw 32-byte entries read here independently, and its cube
 *     from center/halfsize; the header bounds MANIFEST gives lie in the root cube;
 *   - box/depth queries against a brute-force filter over those raw entries;
 *   - corrupted hierarchies (page past the end, a page pointing to itself, absurd
 *     counts, bad keys, duplicates) fail with IH_ERR_FORMAT naming the file;
 *   - once the LAZ decoder is built: every node decodes to its point count, each point
 *     inside its node's cube (until then that part reports the decoder as missing). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "unit/test_util.h"
#include "lidar/copc_internal.h"
#include "lidar/las_internal.h"

static double rd(const uint8_t *p) {
  double d;
  memcpy(&d, p, 8);
  return d;
}
static int32_t ri(const uint8_t *p) {
  int32_t v;
  memcpy(&v, p, 4);
  return v;
}
static uint64_t ru(const uint8_t *p) {
  uint64_t v;
  memcpy(&v, p, 8);
  return v;
}

typedef struct raw {
  int32_t d, x, y, z, bytes, count;
  uint64_t off;
  double min[3], max[3];
} raw;

typedef struct copc_file {
  const char *name;
  size_t nodes;
  uint64_t points;
  double bmin[3], bmax[3]; /* MANIFEST bounds */
} copc_file;

static const copc_file cfiles[] = {
    {"laspy_simple.copc.laz", 65, 1065, {635619.85, 848899.70, 406.59}, {638982.55, 853535.43, 586.38}},
    {"pdal_lone-star.copc.laz", 15, 518862, {515368.60, 4918340.36, 2322.90},
     {515401.04, 4918381.12, 2338.58}},
};

static uint32_t rng = 12345;
static double frand(void) {
  rng = rng * 1103515245u + 12345u;
  return (double)(rng >> 8) / (double)(1u << 24);
}

/* The file's info VLR payload and its raw root-page entries, read without isohyp. */
static size_t raw_entries(const uint8_t *b, const ih_las_header *h, raw **out, double center[3],
                          double *half) {
  const ih_vlr *iv = ih_las_find_vlr(h, "copc", 1);
  *out = NULL;
  if (!iv) return 0;
  for (int i = 0; i < 3; i++) center[i] = rd(iv->data + 8 * i);
  *half = rd(iv->data + 24);
  uint64_t off = ru(iv->data + 40), size = ru(iv->data + 48);
  size_t n = (size_t)(size / 32);
  raw *r = calloc(n, sizeof *r);
  for (size_t i = 0; i < n; i++) {
    const uint8_t *p = b + off + 32 * i;
    r[i] = (raw){ri(p), ri(p + 4), ri(p + 8), ri(p + 12), ri(p + 24), ri(p + 28), ru(p + 16), {0}, {0}};
    double side = 2 * *half;
    for (int k = 0; k < r[i].d; k++) side /= 2;
    int32_t key[3] = {r[i].x, r[i].y, r[i].z};
    for (int a = 0; a < 3; a++) {
      r[i].min[a] = center[a] - *half + key[a] * side;
      r[i].max[a] = r[i].min[a] + side;
    }
  }
  *out = r;
  return n;
}

static void test_file(const char *shared, const copc_file *cf) {
  char path[1024];
  snprintf(path, sizeof path, "%s/data/lidar/%s", shared, cf->name);
  uint64_t size;
  uint8_t *b = test_slurp(path, &size);
  CHECK_MSG(b != NULL, "%s unreadable", path);
  if (!b) return;
  ih_las_header h;
  ih_error err = {0};
  CHECK(ih__las_header_parse(b, size, path, &h, &err) == IH_OK);
  CHECK(ih_copc_detect(&h));
  ih_copc *c = NULL;
  CHECK_MSG(ih__copc_parse(b, size, &h, path, &c, &err) == IH_OK, "%s", err.message);
  if (!c) {
    ih__las_header_free(&h);
    free(b);
    return;
  }
  CHECK(ih_copc_node_count(c) == cf->nodes);
  CHECK(h.point_count == cf->points);
  const ih_copc_node *nodes = ih_copc_nodes(c);
  uint64_t sum = 0, lsum = 0;
  size_t lnodes = 0;
  for (size_t i = 0; i < ih_copc_node_count(c); i++) sum += nodes[i].points;
  for (int d = 0; d <= ih_copc_max_depth(c); d++) {
    lsum += ih_copc_points_at_depth(c, d);
    lnodes += ih_copc_nodes_at_depth(c, d);
  }
  CHECK(sum == cf->points && lsum == cf->points && lnodes == cf->nodes);
  const ih_copc_info *in = ih_copc_get_info(c);
  for (int a = 0; a < 3; a++) {
    /* MANIFEST rounds to 0.01; the writers put the bounds on the cube's faces */
    CHECK(cf->bmin[a] >= in->center[a] - in->halfsize - 0.01 &&
          cf->bmax[a] <= in->center[a] + in->halfsize + 0.01);
  }
  CHECK(in->spacing > 0);

  /* every node against the raw entries (these files have one page, no pointers) */
  raw *r;
  double center[3] = {0, 0, 0}, half = 0;
  size_t nr = raw_entries(b, &h, &r, center, &half);
  CHECK(nr == cf->nodes);
  int maxd = 0;
  for (size_t i = 0; i < nr; i++) {
    CHECK(r[i].count >= 0);
    if (r[i].d > maxd) maxd = r[i].d;
    int found = 0;
    for (size_t j = 0; j < ih_copc_node_count(c); j++) {
      const ih_copc_node *n = &nodes[j];
      if (n->depth == r[i].d && n->x == r[i].x && n->y == r[i].y && n->z == r[i].z) {
        found++;
        CHECK(n->points == (uint32_t)r[i].count && n->bytes == (uint32_t)r[i].bytes &&
              n->offset == r[i].off);
        for (int a = 0; a < 3; a++) {
          CHECK_NEAR(n->min[a], r[i].min[a], 1e-9);
          CHECK_NEAR(n->max[a], r[i].max[a], 1e-9);
        }
      }
    }
    CHECK(found == 1);
  }
  CHECK(ih_copc_max_depth(c) == maxd);
  for (size_t j = 1; j < ih_copc_node_count(c); j++) CHECK(nodes[j - 1].depth <= nodes[j].depth);

  /* queries against brute force */
  double lo[2] = {center[0] - half, center[1] - half}, ext = 2 * half;
  int subsets = 0; /* queries that picked some nodes but not all */
  for (int q = 0; q < 60; q++) {
    double box[4];
    double *bp = box;
    if (q == 0) {
      bp = NULL; /* everything */
    } else if (q == 1) {
      box[0] = lo[0] - 10 * ext, box[1] = lo[1] - 10 * ext, box[2] = lo[0] - 5 * ext,
      box[3] = lo[1] - 5 * ext; /* outside */
    } else {
      double w = ext * (q < 30 ? 0.05 : 0.4) * frand(), hh = ext * 0.3 * frand();
      box[0] = lo[0] + ext * frand() - w / 2;
      box[1] = lo[1] + ext * frand() - hh / 2;
      box[2] = box[0] + w;
      box[3] = box[1] + hh;
    }
    int depth = q == 0 || q % 5 == 4 ? -1 : q % 5; /* 0..3 and any */
    size_t *idx = NULL, n = 0;
    CHECK(ih_copc_query(c, bp, depth, &idx, &n, &err) == IH_OK);
    double ex = h.scale[0], ey = h.scale[1];
    size_t want = 0;
    for (size_t i = 0; i < nr; i++) {
      int hit = r[i].count > 0 && (depth < 0 || r[i].d <= depth) &&
                (!bp || (r[i].min[0] - ex <= box[2] && r[i].max[0] + ex >= box[0] &&
                         r[i].min[1] - ey <= box[3] && r[i].max[1] + ey >= box[1]));
      if (!hit) continue;
      want++;
      int in_result = 0;
      for (size_t k = 0; k < n; k++) {
        const ih_copc_node *nd = &nodes[idx[k]];
        if (nd->depth == r[i].d && nd->x == r[i].x && nd->y == r[i].y && nd->z == r[i].z) in_result = 1;
      }
      CHECK(in_result);
    }
    CHECK_MSG(n == want, "query %d: %zu nodes, brute force %zu", q, n, want);
    for (size_t k = 1; k < n; k++) CHECK(nodes[idx[k - 1]].offset < nodes[idx[k]].offset);
    if (n > 0 && n < cf->nodes) subsets++;
    if (q == 0) CHECK(n == cf->nodes);
    if (q == 1) CHECK(n == 0);
    free(idx);
  }

  CHECK_MSG(subsets >= 20, "only %d of 60 queries were proper subsets", subsets);

  /* decoding (needs the LAZ decoder) */
  size_t rl = h.record_length;
  int decoder = 1;
  for (size_t i = 0; i < ih_copc_node_count(c) && decoder; i++) {
    const ih_copc_node *nd = &nodes[i];
    uint8_t *buf = malloc((size_t)nd->points * rl + 1);
    ih_status st = ih_copc_read_node(c, i, buf, &err);
    if (st == IH_ERR_UNSUPPORTED && strstr(err.message, "not built yet")) {
      printf("NOTE: %s: node decoding not checked: %s\n", cf->name, err.message);
      decoder = 0;
    } else {
      CHECK_MSG(st == IH_OK, "%s", err.message);
      size_t outside = 0;
      for (uint32_t k = 0; st == IH_OK && k < nd->points; k++) {
        ih_point p;
        ih_las_point_decode(&h, buf + k * rl, &p);
        double v[3] = {p.x, p.y, p.z};
        for (int a = 0; a < 3; a++)
          if (v[a] < nd->min[a] - h.scale[a] || v[a] > nd->max[a] + h.scale[a]) outside++;
      }
      CHECK_MSG(outside == 0, "%s node %d-%d-%d-%d: %zu coordinates outside its cube", cf->name,
                nd->depth, nd->x, nd->y, nd->z, outside);
    }
    free(buf);
  }
  free(r);
  ih_copc_free(c);
  ih__las_header_free(&h);
  free(b);
}

static void put32(uint8_t *p, uint32_t v) { memcpy(p, &v, 4); }
static void put64(uint8_t *p, uint64_t v) { memcpy(p, &v, 8); }

/* Parse after corrupting a copy of the file with fn; expect IH_ERR_FORMAT with `word`. */
static void corrupt(const char *path, const uint8_t *orig, uint64_t size,
                    void (*fn)(uint8_t *b, uint64_t size, uint64_t info, uint64_t page),
                    const char *word) {
  uint8_t *b = malloc(size);
  memcpy(b, orig, size);
  ih_las_header h;
  ih_error err = {0};
  if (ih__las_header_parse(b, size, path, &h, &err) != IH_OK) {
    CHECK(0);
    free(b);
    return;
  }
  const ih_vlr *iv = ih_las_find_vlr(&h, "copc", 1);
  uint64_t info = iv->data_offset, page = ru(b + info + 40);
  fn(b, size, info, page);
  ih_copc *c = NULL;
  ih_status st = ih__copc_parse(b, size, &h, path, &c, &err);
  CHECK_MSG(st == IH_ERR_FORMAT && c == NULL, "%s: status %d", word, st);
  CHECK_MSG(strstr(err.message, path) && strstr(err.message, word), "wanted \"%s\" in: %s", word,
            err.message);
  ih_copc_free(c);
  ih__las_header_free(&h);
  free(b);
}

static void c_root_past_end(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)page;
  put64(b + info + 40, size + 64);
}
static void c_root_size(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)page, (void)size;
  put64(b + info + 48, ru(b + info + 48) + 1);
}
static void c_root_huge(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)page;
  put64(b + info + 48, (size + 1024) / 32 * 32);
}
static void c_self_cycle(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size;
  uint8_t *e = b + page + 32; /* entry 1 points back at its own page */
  put64(e + 16, page);
  put32(e + 24, (uint32_t)ru(b + info + 48));
  put32(e + 28, 0xffffffffu);
}
static void c_absurd_count(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)info;
  put32(b + page + 32 + 28, (uint32_t)ru(b + 247) + 1); /* the header's count + 1 */
}
static void c_negative_count(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)info;
  put32(b + page + 32 + 28, (uint32_t)-5);
}
static void c_node_past_end(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)info;
  put64(b + page + 32 + 16, size - 10);
}
static void c_child_past_end(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)info;
  put64(b + page + 32 + 16, size + 4096);
  put32(b + page + 32 + 24, 64);
  put32(b + page + 32 + 28, 0xffffffffu);
}
static void c_deep(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)info;
  put32(b + page + 32, 40);
}
static void c_key_outside(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)info;
  put32(b + page + 32 + 4, 7); /* depth 1 allows 0..1 */
}
static void c_duplicate(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)info;
  memcpy(b + page + 64, b + page + 32, 16); /* entry 2 gets entry 1's key */
}
static void c_dense(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)info;
  put32(b + page + 32 + 24, 1); /* entry 1: 200 points in 1 byte */
  put32(b + page + 32 + 28, 200);
}
static void c_halfsize(uint8_t *b, uint64_t size, uint64_t info, uint64_t page) {
  (void)size, (void)page;
  put64(b + info + 24, 0);
}

int main(void) {
  const char *shared = check_shared();
  for (size_t i = 0; i < sizeof cfiles / sizeof *cfiles; i++) test_file(shared, &cfiles[i]);

  char path[1024];
  snprintf(path, sizeof path, "%s/data/lidar/laspy_simple.copc.laz", shared);
  uint64_t size;
  uint8_t *b = test_slurp(path, &size);
  CHECK(b != NULL);
  if (b) {
    corrupt(path, b, size, c_root_past_end, "past the end");
    corrupt(path, b, size, c_root_size, "32-byte entries");
    corrupt(path, b, size, c_root_huge, "past the end");
    corrupt(path, b, size, c_self_cycle, "cycle");
    corrupt(path, b, size, c_absurd_count, "more points than the header");
    corrupt(path, b, size, c_negative_count, "point count -5");
    corrupt(path, b, size, c_node_past_end, "outside the point data");
    corrupt(path, b, size, c_child_past_end, "outside the file");
    corrupt(path, b, size, c_deep, "depth 40");
    corrupt(path, b, size, c_key_outside, "outside the octree");
    corrupt(path, b, size, c_duplicate, "twice");
    corrupt(path, b, size, c_halfsize, "halfsize");
    corrupt(path, b, size, c_dense, "claims 200 points in 1 bytes");
    free(b);
  }
  /* a file that is not COPC */
  snprintf(path, sizeof path, "%s/data/lidar/lazperf_point10.las", shared);
  b = test_slurp(path, &size);
  if (b) {
    ih_las_header h;
    ih_error err = {0};
    ih_copc *c = NULL;
    CHECK(ih__las_header_parse(b, size, path, &h, &err) == IH_OK);
    CHECK(!ih_copc_detect(&h));
    CHECK(ih__copc_parse(b, size, &h, path, &c, &err) == IH_ERR_FORMAT && c == NULL);
    ih__las_header_free(&h);
    free(b);
  }
  return check_summary();
}
