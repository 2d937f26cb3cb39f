/* src/lidar/copc.c: COPC 1.0 (https://copc.io): the info VLR, the hierarchy pages, box
 * and depth queries, and decoding one node (one LAZ chunk) with the LAZ decoder.
 *
 * Written here rather than taken from a library: the format is two small fixed-size
 * records; what matters is checking them against hostile files (see
 * include/isohyp/copc.h), and the decoding is the LAZ chunk decoder isohyp already has.
 * Opened on a reader, each hierarchy page and node is read into the reader's image
 * (ih__las_reader_load) just before it is parsed or decoded; a node's pages are given
 * back when the next node begins.
 */
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lidar/copc_internal.h"
#include "lidar/las_internal.h"
#include "lidar/laz/laz.h"

struct ih_copc {
  char *name;
  const ih_las_reader *reader; /* NULL: file[] holds every byte already */
  const uint8_t *file;
  uint64_t size;
  const ih_las_header *h;
  ih_copc_info info;
  ih_copc_node *nodes;
  size_t n_nodes;
  int max_depth;
  uint64_t level_points[IH_COPC_MAX_DEPTH + 1];
  size_t level_nodes[IH_COPC_MAX_DEPTH + 1];
  /* decoding */
  int vlr_ok;
  ih_laz_vlr vlr;
  ih_laz_decoder *dec;
  uint64_t left; /* records of the current node still to decode */
  uint64_t loaded_at, loaded_bytes; /* the node last read into the reader's image */
};

int ih_copc_detect(const ih_las_header *h) { return ih_las_find_vlr(h, "copc", 1) != NULL; }

void ih_copc_free(ih_copc *c) {
  if (!c) return;
  ih__laz_decoder_free(c->dec);
  free(c->nodes);
  free(c->name);
  free(c);
}

const ih_copc_info *ih_copc_get_info(const ih_copc *c) { return &c->info; }
size_t ih_copc_node_count(const ih_copc *c) { return c->n_nodes; }
const ih_copc_node *ih_copc_nodes(const ih_copc *c) { return c->nodes; }
int ih_copc_max_depth(const ih_copc *c) { return c->max_depth; }
uint64_t ih_copc_points_at_depth(const ih_copc *c, int d) {
  return d >= 0 && d <= IH_COPC_MAX_DEPTH ? c->level_points[d] : 0;
}
size_t ih_copc_nodes_at_depth(const ih_copc *c, int d) {
  return d >= 0 && d <= IH_COPC_MAX_DEPTH ? c->level_nodes[d] : 0;
}

/* A set of page offsets (open addressing, grows). */
typedef struct offset_set {
  uint64_t *slot; /* 0 = free; offsets are stored + 1 */
  size_t cap, n;
} offset_set;

static uint64_t mix(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

/* 1 inserted, 0 already there, -1 out of memory. */
static int set_insert(offset_set *s, uint64_t v) {
  if ((s->n + 1) * 2 > s->cap) {
    size_t cap = s->cap ? s->cap * 2 : 64;
    uint64_t *slot = calloc(cap, sizeof *slot);
    if (!slot) return -1;
    for (size_t i = 0; i < s->cap; i++)
      if (s->slot[i]) {
        size_t j = mix(s->slot[i]) & (cap - 1);
        while (slot[j]) j = (j + 1) & (cap - 1);
        slot[j] = s->slot[i];
      }
    free(s->slot);
    s->slot = slot;
    s->cap = cap;
  }
  uint64_t key = v + 1;
  size_t j = mix(key) & (s->cap - 1);
  while (s->slot[j]) {
    if (s->slot[j] == key) return 0;
    j = (j + 1) & (s->cap - 1);
  }
  s->slot[j] = key;
  s->n++;
  return 1;
}

typedef struct page {
  uint64_t offset, size;
} page;

static int key_cmp(const void *a, const void *b) {
  const ih_copc_node *p = a, *q = b;
  if (p->depth != q->depth) return p->depth < q->depth ? -1 : 1;
  if (p->x != q->x) return p->x < q->x ? -1 : 1;
  if (p->y != q->y) return p->y < q->y ? -1 : 1;
  if (p->z != q->z) return p->z < q->z ? -1 : 1;
  return 0;
}

static void node_cube(const ih_copc_info *in, ih_copc_node *n) {
  double side = 2.0 * in->halfsize / (double)(1u << n->depth);
  int32_t k[3] = {n->x, n->y, n->z};
  for (int a = 0; a < 3; a++) {
    n->min[a] = in->center[a] - in->halfsize + side * k[a];
    n->max[a] = n->min[a] + side;
  }
}

/* reader: each hierarchy page is read into its image before it is parsed (NULL: file[]
 * holds everything). */
static ih_status parse(const uint8_t *file, uint64_t size, const ih_las_header *h,
                       const char *name, const ih_las_reader *reader, ih_copc **out,
                       ih_error *err) {
  *out = NULL;
  const ih_vlr *iv = ih_las_find_vlr(h, "copc", 1);
  if (!iv) return ih_fail(err, IH_ERR_FORMAT, "%s: not a COPC file (no 'copc' info VLR)", name);
  if (iv->length < 160 || !iv->data)
    return ih_fail(err, IH_ERR_FORMAT, "%s: the COPC info VLR at byte %" PRIu64 " has %" PRIu64
                   " bytes, 160 expected", name, iv->data_offset, iv->length);
  ih_copc *c = calloc(1, sizeof *c);
  if (!c || !(c->name = strdup(name))) {
    free(c);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
  }
  c->reader = reader;
  c->file = file;
  c->size = size;
  c->h = h;
  const uint8_t *d = iv->data;
  ih_copc_info *in = &c->info;
  for (int i = 0; i < 3; i++) in->center[i] = ih_led(d + 8 * i);
  in->halfsize = ih_led(d + 24);
  in->spacing = ih_led(d + 32);
  in->root_hier_offset = ih_le64(d + 40);
  in->root_hier_size = ih_le64(d + 48);
  in->gpstime_min = ih_led(d + 56);
  in->gpstime_max = ih_led(d + 64);
  ih_status st = IH_OK;
  if (!isfinite(in->center[0]) || !isfinite(in->center[1]) || !isfinite(in->center[2]) ||
      !(in->halfsize > 0) || !isfinite(in->halfsize)) {
    st = ih_fail(err, IH_ERR_FORMAT, "%s: the COPC info VLR has an unusable octree (center %g %g %g, "
                 "halfsize %g)", name, in->center[0], in->center[1], in->center[2], in->halfsize);
    ih_copc_free(c);
    return st;
  }

  size_t cap_nodes = 0, n_pages = 0, cap_pages = 0, next_page = 0;
  page *pages = NULL;
  offset_set seen = {0};
  uint64_t page_bytes = 0, total_points = 0;
  /* the root page */
  pages = malloc(16 * sizeof *pages);
  if (!pages) {
    st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
    goto done;
  }
  cap_pages = 16;
  pages[n_pages++] = (page){in->root_hier_offset, in->root_hier_size};
  if (set_insert(&seen, in->root_hier_offset) < 0) {
    st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
    goto done;
  }
  while (next_page < n_pages) {
    page pg = pages[next_page++];
    if (pg.size == 0 || pg.size % 32 != 0 || pg.offset > size || pg.size > size - pg.offset) {
      st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC hierarchy page at byte %" PRIu64 " of %" PRIu64
                   " bytes %s", name, pg.offset, pg.size,
                   pg.size == 0 || pg.size % 32 ? "is not a whole number of 32-byte entries"
                                                : "runs past the end of the file");
      goto done;
    }
    if (reader && (st = ih__las_reader_load(reader, pg.offset, pg.size, err))) goto done;
    page_bytes += pg.size;
    if (page_bytes > size) {
      st = ih_fail(err, IH_ERR_FORMAT, "%s: the COPC hierarchy pages add up to more bytes than the "
                   "file has (overlapping pages, at byte %" PRIu64 ")", name, pg.offset);
      goto done;
    }
    for (uint64_t e = 0; e < pg.size / 32; e++) {
      const uint8_t *p = file + pg.offset + 32 * e;
      uint64_t at = pg.offset + 32 * e;
      int32_t kd = (int32_t)ih_le32(p), kx = (int32_t)ih_le32(p + 4), ky = (int32_t)ih_le32(p + 8),
              kz = (int32_t)ih_le32(p + 12);
      uint64_t off = ih_le64(p + 16);
      int32_t bytes = (int32_t)ih_le32(p + 24), count = (int32_t)ih_le32(p + 28);
      if (kd < 0 || kd > IH_COPC_MAX_DEPTH) {
        st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC hierarchy entry at byte %" PRIu64 " has depth %d "
                     "(0..%d allowed)", name, at, kd, IH_COPC_MAX_DEPTH);
        goto done;
      }
      int64_t lim = (int64_t)1 << kd;
      if (kx < 0 || ky < 0 || kz < 0 || kx >= lim || ky >= lim || kz >= lim) {
        st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC hierarchy entry at byte %" PRIu64 " has key "
                     "%d-%d-%d-%d outside the octree", name, at, kd, kx, ky, kz);
        goto done;
      }
      if (bytes < 0 || count < -1) {
        st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC hierarchy entry %d-%d-%d-%d at byte %" PRIu64
                     " has byte size %d and point count %d", name, kd, kx, ky, kz, at, bytes, count);
        goto done;
      }
      if (count == -1) {
        if (bytes == 0 || off > size || (uint64_t)bytes > size - off) {
          st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC hierarchy entry %d-%d-%d-%d at byte %" PRIu64
                       " points to a page at byte %" PRIu64 " of %d bytes, outside the file's %" PRIu64
                       " bytes", name, kd, kx, ky, kz, at, off, bytes, size);
          goto done;
        }
        int ins = set_insert(&seen, off);
        if (ins < 0) {
          st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
          goto done;
        }
        if (ins == 0) {
          st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC hierarchy entry %d-%d-%d-%d at byte %" PRIu64
                       " points to the page at byte %" PRIu64 ", which was already read (a cycle)",
                       name, kd, kx, ky, kz, at, off);
          goto done;
        }
        if (n_pages == cap_pages) {
          page *np = realloc(pages, 2 * cap_pages * sizeof *np);
          if (!np) {
            st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
            goto done;
          }
          pages = np;
          cap_pages *= 2;
        }
        pages[n_pages++] = (page){off, (uint64_t)bytes};
        continue;
      }
      if (count > 0) {
        if (bytes == 0 || off < h->offset_to_point_data || off > size ||
            (uint64_t)bytes > size - off) {
          st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC node %d-%d-%d-%d (entry at byte %" PRIu64
                       ") has %d points in %d bytes at byte %" PRIu64 ", outside the point data "
                       "(bytes %u..%" PRIu64 ")", name, kd, kx, ky, kz, at, count, bytes, off,
                       h->offset_to_point_data, size);
          goto done;
        }
        if ((uint64_t)count > 64 * (uint64_t)bytes + 64) {
          st = ih_fail(err, IH_ERR_FORMAT, "%s: COPC node %d-%d-%d-%d (entry at byte %" PRIu64
                       ") claims %d points in %d bytes: more than 64 points a byte (+64) is "
                       "corrupt", name, kd, kx, ky, kz, at, count, bytes);
          goto done;
        }
        total_points += (uint64_t)count;
        if (total_points > h->point_count) {
          st = ih_fail(err, IH_ERR_FORMAT, "%s: the COPC nodes hold more points than the header's %"
                       PRIu64 " (at node %d-%d-%d-%d, entry at byte %" PRIu64 ")", name,
                       h->point_count, kd, kx, ky, kz, at);
          goto done;
        }
      }
      if (c->n_nodes == cap_nodes) {
        size_t nc = cap_nodes ? cap_nodes * 2 : 64;
        ih_copc_node *nn = realloc(c->nodes, nc * sizeof *nn);
        if (!nn) {
          st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
          goto done;
        }
        c->nodes = nn;
        cap_nodes = nc;
      }
      ih_copc_node *n = &c->nodes[c->n_nodes++];
      memset(n, 0, sizeof *n);
      n->depth = kd, n->x = kx, n->y = ky, n->z = kz;
      if (count > 0) {
        n->offset = off;
        n->bytes = (uint32_t)bytes;
        n->points = (uint32_t)count;
      }
      node_cube(in, n);
    }
  }
  if (total_points != h->point_count) {
    st = ih_fail(err, IH_ERR_FORMAT, "%s: the COPC nodes hold %" PRIu64 " points but the header "
                 "says %" PRIu64, name, total_points, h->point_count);
    goto done;
  }
  if (c->n_nodes) qsort(c->nodes, c->n_nodes, sizeof *c->nodes, key_cmp);
  for (size_t i = 0; i < c->n_nodes; i++) {
    const ih_copc_node *n = &c->nodes[i];
    if (i && key_cmp(n, n - 1) == 0) {
      st = ih_fail(err, IH_ERR_FORMAT, "%s: the COPC hierarchy lists node %d-%d-%d-%d twice", name,
                   n->depth, n->x, n->y, n->z);
      goto done;
    }
    c->level_nodes[n->depth]++;
    c->level_points[n->depth] += n->points;
    if (n->depth > c->max_depth) c->max_depth = n->depth;
  }
done:
  free(pages);
  free(seen.slot);
  if (st) {
    ih_copc_free(c);
    return st;
  }
  *out = c;
  return IH_OK;
}

ih_status ih__copc_parse(const uint8_t *file, uint64_t size, const ih_las_header *h,
                         const char *name, ih_copc **out, ih_error *err) {
  return parse(file, size, h, name, NULL, out, err);
}

ih_status ih_copc_open(const ih_las_reader *r, ih_copc **out, ih_error *err) {
  uint64_t size;
  const uint8_t *file = ih__las_reader_image(r, &size);
  return parse(file, size, ih_las_get_header(r), ih_las_path(r), r, out, err);
}

typedef struct hit {
  uint64_t offset;
  size_t i;
} hit;

static int hit_cmp(const void *a, const void *b) {
  const hit *p = a, *q = b;
  if (p->offset != q->offset) return p->offset < q->offset ? -1 : 1;
  return p->i < q->i ? -1 : p->i > q->i;
}

ih_status ih_copc_query(const ih_copc *c, const double *box, int max_depth, size_t **idx,
                        size_t *n, ih_error *err) {
  *idx = NULL;
  *n = 0;
  if (c->n_nodes == 0) return IH_OK;
  hit *hits = malloc(c->n_nodes * sizeof *hits);
  if (!hits) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", c->name);
  double ex = fabs(c->h->scale[0]), ey = fabs(c->h->scale[1]);
  size_t k = 0;
  for (size_t i = 0; i < c->n_nodes; i++) {
    const ih_copc_node *nd = &c->nodes[i];
    if (nd->points == 0 || (max_depth >= 0 && nd->depth > max_depth)) continue;
    if (box && (nd->min[0] - ex > box[2] || nd->max[0] + ex < box[0] || nd->min[1] - ey > box[3] ||
                nd->max[1] + ey < box[1]))
      continue;
    hits[k++] = (hit){nd->offset, i};
  }
  if (k == 0) {
    free(hits);
    return IH_OK;
  }
  qsort(hits, k, sizeof *hits, hit_cmp);
  size_t *out = malloc(k * sizeof *out);
  if (!out) {
    free(hits);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", c->name);
  }
  for (size_t i = 0; i < k; i++) out[i] = hits[i].i;
  free(hits);
  *idx = out;
  *n = k;
  return IH_OK;
}

static ih_status ensure_decoder(ih_copc *c, ih_error *err) {
  if (c->dec) return IH_OK;
  const ih_vlr *v = ih_las_find_vlr(c->h, "laszip encoded", 22204);
  if (!v)
    return ih_fail(err, IH_ERR_FORMAT, "%s: COPC file without a 'laszip encoded' VLR", c->name);
  ih_status st = ih__laz_vlr_parse(v->data, (size_t)v->length, &c->vlr, err);
  if (st) return ih_error_prefix(err, "%s: ", c->name);
  if (ih__laz_record_size(&c->vlr) != c->h->record_length)
    return ih_fail(err, IH_ERR_FORMAT, "%s: LAZ items make %zu-byte records but the header says %u",
                   c->name, ih__laz_record_size(&c->vlr), c->h->record_length);
  st = ih__laz_decoder_new(&c->vlr, 0, &c->dec, err);
  if (st) {
    c->dec = NULL;
    return ih_error_prefix(err, "%s: ", c->name);
  }
  return IH_OK;
}

ih_status ih_copc_node_begin(ih_copc *c, size_t i, ih_error *err) {
  c->left = 0;
  if (i >= c->n_nodes)
    return ih_fail(err, IH_ERR_ARG, "%s: COPC node %zu of %zu does not exist", c->name, i,
                   c->n_nodes);
  const ih_copc_node *nd = &c->nodes[i];
  if (nd->points == 0) return IH_OK;
  ih_status st = ensure_decoder(c, err);
  if (st) return st;
  if (c->reader) {
    /* the previous node's pages go first: the new node may share its first page */
    ih__las_reader_release(c->reader, c->loaded_at, c->loaded_bytes);
    c->loaded_at = nd->offset;
    c->loaded_bytes = nd->bytes;
    if ((st = ih__las_reader_load(c->reader, nd->offset, nd->bytes, err))) return st;
  }
  st = ih__laz_decoder_begin(c->dec, c->file + nd->offset, nd->bytes, nd->points, err);
  if (st)
    return ih_error_prefix(err, "%s: COPC node %d-%d-%d-%d (byte %" PRIu64 "): ", c->name, nd->depth,
                           nd->x, nd->y, nd->z, nd->offset);
  c->left = nd->points;
  return IH_OK;
}

ih_status ih_copc_node_read(ih_copc *c, uint8_t *out, size_t max, size_t *got, ih_error *err) {
  *got = 0;
  size_t n = c->left < max ? (size_t)c->left : max;
  if (n == 0) return IH_OK;
  ih_status st = ih__laz_decoder_decode(c->dec, out, n, err);
  if (st) {
    c->left = 0;
    return ih_error_prefix(err, "%s: COPC node: ", c->name);
  }
  c->left -= n;
  *got = n;
  return IH_OK;
}

ih_status ih_copc_read_node(ih_copc *c, size_t i, uint8_t *out, ih_error *err) {
  ih_status st = ih_copc_node_begin(c, i, err);
  if (st || c->left == 0) return st;
  size_t got;
  return ih_copc_node_read(c, out, (size_t)c->left, &got, err);
}
