/* src/lidar/las_reader.c: stream the point records of a LAS or LAZ file.
 *
 * The file is read with pread, never memory-mapped: a file that shrinks or changes
 * while it is read is an error ("FILE changed or was truncated while reading"), not a
 * SIGBUS; size and mtime are checked against the open's at every read. What the header,
 * chunk table and COPC parsers index by file offset (the header and VLRs, the EVLRs, the
 * chunk table, COPC hierarchy pages and nodes) is read into an image: an anonymous,
 * lazily committed mapping as large as the file, each byte at its file offset, filled
 * only where read (ih__las_reader_load), so those parsers work on one buffer as they
 * would on the file. Point data never goes through the image: plain LAS records are
 * read straight into the caller's buffer, and the compressed bytes of each window of
 * LAZ chunks into one reused buffer (`packed`), so the resident memory stays at a few
 * windows whatever the file's size. LAZ: the chunk table gives
 * independent chunks; a window of up to 2 × threads small chunks is decoded in
 * parallel (one decoder per thread), handed out in file order, then the next window.
 * Chunks larger than one slice (IH_SLICE records, and at most IH_SLICE_BYTES decoded:
 * COPC root nodes, old pointwise files with one stream for everything, chunks with
 * huge records) are decoded serially, a slice at a time, from the chunk read whole.
 *
 * Memory bound: the window never holds more than max(1, threads) × IH_SLICE_BYTES
 * decoded bytes (a small chunk is at most one slice, and the window takes chunks only
 * while they fit in that budget; it always takes one), whatever the chunk table claims:
 * a hostile table cannot make the reader allocate points × record_length for a whole
 * file. With real files (50 000-point chunks of 20–70-byte records, 1–3.5 MB) the
 * budget is not what limits the window, the 2 × threads count is. Decoders for threads
 * other than the first are created when a thread first needs one. Errors of a window
 * name its first corrupt chunk in file order, whichever thread found it.
 *
 * A box (ih_las_restrict): the records outside it are dropped where they are read (plain
 * LAS) or decoded (a window of LAZ chunks, compacted in place), before they are copied
 * out, so the caller sees exactly the records it would keep itself, in file order. COPC
 * files: the chunks of the hierarchy nodes whose cube does not touch the box (COPC 1.0,
 * ih_copc_query) are marked skipped and never read nor decoded. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "isohyp/copc.h"
#include "isohyp/parallel.h"
#include "lidar/las_internal.h"
#include "lidar/laz/laz.h"

#define IH_SLICE (1u << 20)             /* at most this many records per slice */
#define IH_SLICE_BYTES ((size_t)8 << 20) /* at most this many decoded bytes per slice */

struct ih_las_reader {
  char *path;
  int fd;                    /* -1: caller's memory (ih_las_open_memory) */
  const uint8_t *map;        /* the file's bytes: the image, or the caller's memory */
  uint8_t *image;            /* anonymous mapping of `size` bytes (fd >= 0) */
  uint64_t size;
  struct timespec mtime;     /* at open: a later load that sees another one fails */
  ih_las_header h;
  int threads;
  unsigned skip;
  uint64_t next_point; /* records handed out so far */
  /* LAZ */
  int laz;
  ih_laz_vlr vlr;
  ih_laz_chunk *chunks;
  size_t n_chunks;
  ih_laz_decoder **decoders; /* one per thread */
  size_t next_chunk;         /* first chunk not yet decoded */
  int in_big_chunk;          /* decoder[0] is part-way through chunks[next_chunk - 1] */
  uint64_t big_left;         /* points of the big chunk still to decode */
  uint8_t *window;           /* decoded records waiting to be handed out */
  size_t window_cap;         /* bytes */
  size_t window_records, window_pos;
  uint8_t *packed;           /* the compressed bytes of the window's chunks (fd >= 0) */
  size_t packed_cap;
  uint64_t packed_at;        /* file offset of packed[0] */
  /* the box of ih_las_restrict */
  int has_box;
  double box[4];
  uint8_t *chunk_skip;       /* per chunk, 1: no point of it lies in the box (COPC); NULL: none */
  size_t chunks_skipped;
};

const ih_las_header *ih_las_get_header(const ih_las_reader *r) { return &r->h; }
const char *ih_las_path(const ih_las_reader *r) { return r->path; }
const uint8_t *ih__las_reader_bytes(const ih_las_reader *r, uint64_t *size) {
  *size = r->size;
  if (ih__las_reader_load(r, 0, r->size, NULL)) return NULL;
  return r->map;
}

const uint8_t *ih__las_reader_image(const ih_las_reader *r, uint64_t *size) {
  *size = r->size;
  return r->map;
}

static ih_status changed(const ih_las_reader *r, ih_error *err) {
  return ih_fail(err, IH_ERR_IO, "%s changed or was truncated while reading", r->path);
}

/* pread n bytes at off into dst; a short read or a file whose size or mtime moved since
 * the open is the file changing under the reader. */
static ih_status read_at(const ih_las_reader *r, uint8_t *dst, uint64_t off, size_t n,
                         ih_error *err) {
  struct stat sb;
  if (fstat(r->fd, &sb) != 0 || (uint64_t)sb.st_size != r->size ||
      sb.st_mtim.tv_sec != r->mtime.tv_sec || sb.st_mtim.tv_nsec != r->mtime.tv_nsec)
    return changed(r, err);
  while (n > 0) {
    ssize_t got = pread(r->fd, dst, n, (off_t)off);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      return ih_fail(err, IH_ERR_IO, "%s: read error at byte %" PRIu64 ": %s", r->path, off,
                     strerror(errno));
    if (got == 0) return changed(r, err);
    dst += got;
    off += (uint64_t)got;
    n -= (size_t)got;
  }
  return IH_OK;
}

ih_status ih__las_reader_load(const ih_las_reader *r, uint64_t offset, uint64_t bytes,
                              ih_error *err) {
  if (r->fd < 0) return IH_OK; /* the caller's memory holds everything */
  if (offset > r->size || bytes > r->size - offset)
    return ih_fail(err, IH_ERR_FORMAT, "%s: bytes %" PRIu64 "..%" PRIu64 " lie outside the file's %"
                   PRIu64, r->path, offset, offset + bytes, r->size);
  return read_at(r, r->image + offset, offset, (size_t)bytes, err);
}

void ih__las_reader_release(const ih_las_reader *r, uint64_t offset, uint64_t bytes) {
  if (r->fd < 0 || offset > r->size) return;
  if (bytes > r->size - offset) bytes = r->size - offset;
  uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE);
  uint64_t from = (offset + page - 1) / page * page, to = (offset + bytes) / page * page;
  if (to > from) madvise(r->image + from, (size_t)(to - from), MADV_DONTNEED);
}

void ih_las_close(ih_las_reader *r) {
  if (!r) return;
  if (r->decoders) {
    for (int t = 0; t < r->threads; t++) ih__laz_decoder_free(r->decoders[t]);
    free(r->decoders);
  }
  free(r->chunks);
  free(r->chunk_skip);
  free(r->window);
  free(r->packed);
  ih__las_header_free(&r->h);
  if (r->image) munmap(r->image, r->size);
  if (r->fd >= 0) close(r->fd);
  free(r->path);
  free(r);
}

/* Read what ih__laz_chunks_read looks at: the table's offset at the start of the point
 * data (or in the last 8 bytes), and the table from there to the end of the file.
 * Offsets it would refuse are left for it to refuse. */
static ih_status load_chunk_table(ih_las_reader *r, ih_error *err) {
  uint64_t start = r->h.offset_to_point_data, size = r->size;
  if (r->fd < 0 || r->h.point_count == 0 || start + 8 > size) return IH_OK;
  ih_status st = ih__las_reader_load(r, start, 8, err);
  if (st) return st;
  int64_t table = (int64_t)ih_le64(r->map + start);
  if (table == -1 && size >= start + 16) {
    if ((st = ih__las_reader_load(r, size - 8, 8, err))) return st;
    table = (int64_t)ih_le64(r->map + size - 8);
  }
  if (table < (int64_t)(start + 8) || (uint64_t)table > size - 8) return IH_OK;
  return ih__las_reader_load(r, (uint64_t)table, size - (uint64_t)table, err);
}

static ih_status open_laz(ih_las_reader *r, ih_error *err) {
  const ih_vlr *v = ih_las_find_vlr(&r->h, "laszip encoded", 22204);
  if (!v)
    return ih_fail(err, IH_ERR_FORMAT, "%s: compressed point format but no 'laszip encoded' VLR",
                   r->path);
  ih_status st = ih__laz_vlr_parse(v->data, v->length, &r->vlr, err);
  if (st) return ih_error_prefix(err, "%s: ", r->path);
  size_t rs = ih__laz_record_size(&r->vlr);
  if (rs != r->h.record_length)
    return ih_fail(err, IH_ERR_FORMAT, "%s: LAZ items make %zu-byte records but the header says %u",
                   r->path, rs, r->h.record_length);
  st = load_chunk_table(r, err);
  if (st) return st;
  st = ih__laz_chunks_read(r->map, r->size, &r->h, &r->vlr, &r->chunks, &r->n_chunks, err);
  if (st) return ih_error_prefix(err, "%s: ", r->path);
  r->decoders = calloc((size_t)r->threads, sizeof *r->decoders);
  if (!r->decoders) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", r->path);
  /* Decoder 0 now, so that unsupported items fail the open; the others when a thread
   * first needs one (a small file never allocates the models of idle threads). */
  st = ih__laz_decoder_new(&r->vlr, r->skip, &r->decoders[0], err);
  if (st) return ih_error_prefix(err, "%s: ", r->path);
  r->laz = 1;
  return IH_OK;
}

/* Read what ih__las_header_parse looks at: the header, the VLRs up to the point data
 * and (LAS 1.4) the EVLRs from their offset to the end of the file. */
static ih_status load_header(ih_las_reader *r, ih_error *err) {
  uint64_t size = r->size;
  ih_status st = ih__las_reader_load(r, 0, size < 375 ? size : 375, err);
  if (st || size < 227) return st;
  uint64_t points_at = ih_le32(r->map + 96);
  if ((st = ih__las_reader_load(r, 0, points_at < size ? points_at : size, err))) return st;
  if (size >= 375 && r->map[24] == 1 && r->map[25] >= 4 && ih_le32(r->map + 243) > 0) {
    uint64_t evlrs_at = ih_le64(r->map + 235);
    if (evlrs_at < size) st = ih__las_reader_load(r, evlrs_at, size - evlrs_at, err);
  }
  return st;
}

/* Parse the header and prepare the point stream of r->map[0..r->size). */
static ih_status open_mapped(ih_las_reader *r, ih_error *err) {
  ih_status st = load_header(r, err);
  if (st) return st;
  st = ih__las_header_parse(r->map, r->size, r->path, &r->h, err);
  if (st) return st;
  if (r->h.compressed) return open_laz(r, err);
  uint64_t avail = (r->size - r->h.offset_to_point_data) / r->h.record_length;
  if (r->h.point_count > avail)
    return ih_fail(err, IH_ERR_FORMAT, "%s: truncated: the header says %" PRIu64
                   " points but the file holds %" PRIu64 " records of %u bytes", r->path,
                   r->h.point_count, avail, r->h.record_length);
  return IH_OK;
}

/* Records per slice: a chunk with more is decoded serially, this many at a time. */
static size_t slice_records(const ih_las_reader *r) {
  size_t n = IH_SLICE_BYTES / r->h.record_length; /* record_length >= 20 */
  return n < IH_SLICE ? n : IH_SLICE;
}

size_t ih__las_reader_window_limit(const ih_las_reader *r) {
  return (size_t)r->threads * IH_SLICE_BYTES;
}
size_t ih__las_reader_window_capacity(const ih_las_reader *r) { return r->window_cap; }

static ih_las_reader *reader_new(const char *name, const ih_las_open_options *opts) {
  ih_las_reader *r = calloc(1, sizeof *r);
  if (!r) return NULL;
  r->fd = -1;
  r->path = strdup(name);
  r->threads = ih_threads_resolve(opts ? opts->threads : 0);
  r->skip = opts ? opts->skip : 0;
  if (!r->path) {
    free(r);
    return NULL;
  }
  return r;
}

ih_status ih_las_open(const char *path, const ih_las_open_options *opts, ih_las_reader **out,
                      ih_error *err) {
  *out = NULL;
  ih_las_reader *r = reader_new(path, opts);
  if (!r) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  r->fd = open(path, O_RDONLY);
  if (r->fd < 0) {
    int e = errno;
    ih_las_close(r);
    return ih_fail(err, IH_ERR_IO, "%s: cannot open: %s", path, strerror(e));
  }
  struct stat sb;
  if (fstat(r->fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    ih_las_close(r);
    return ih_fail(err, IH_ERR_IO, "%s: not a regular file", path);
  }
  r->size = (uint64_t)sb.st_size;
  r->mtime = sb.st_mtim;
  if (r->size == 0) {
    ih_las_close(r);
    return ih_fail(err, IH_ERR_FORMAT, "%s: empty file", path);
  }
  /* Nothing is committed until a page is written; released pages are given back. */
  void *m = r->size > SIZE_MAX ? MAP_FAILED
                               : mmap(NULL, (size_t)r->size, PROT_READ | PROT_WRITE,
                                      MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (m == MAP_FAILED) {
    int e = errno;
    ih_las_close(r);
    return ih_fail(err, IH_ERR_NOMEM, "%s: cannot reserve %" PRIu64 " bytes to read it into: %s",
                   path, r->size, strerror(e));
  }
  r->image = m;
  r->map = m;
  ih_status st = open_mapped(r, err);
  if (!st && opts && opts->has_bbox) st = ih_las_restrict(r, opts->bbox, err);
  if (st) {
    ih_las_close(r);
    return st;
  }
  *out = r;
  return IH_OK;
}

ih_status ih_las_open_memory(const uint8_t *data, size_t size, const char *name,
                             const ih_las_open_options *opts, ih_las_reader **out,
                             ih_error *err) {
  *out = NULL;
  ih_las_reader *r = reader_new(name, opts);
  if (!r) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
  r->map = data;
  r->size = size;
  if (size == 0) {
    ih_las_close(r);
    return ih_fail(err, IH_ERR_FORMAT, "%s: empty file", name);
  }
  ih_status st = open_mapped(r, err);
  if (!st && opts && opts->has_bbox) st = ih_las_restrict(r, opts->bbox, err);
  if (st) {
    ih_las_close(r);
    return st;
  }
  *out = r;
  return IH_OK;
}

ih_status ih_las_rewind(ih_las_reader *r, ih_error *err) {
  (void)err;
  r->next_point = 0;
  r->next_chunk = 0;
  r->in_big_chunk = 0;
  r->big_left = 0;
  r->window_records = r->window_pos = 0;
  return IH_OK;
}

/* Keep, in place and in order, the n records of rec[] whose decoded x, y lie in the box
 * (ih_las_point_decode's own arithmetic: the same test a caller would make). */
static size_t keep_in_box(const ih_las_reader *r, uint8_t *rec, size_t n) {
  size_t rl = r->h.record_length, k = 0;
  const double *b = r->box;
  for (size_t i = 0; i < n; i++) {
    ih_point p;
    ih_las_point_decode(&r->h, rec + i * rl, &p);
    if (!(p.x >= b[0] && p.x <= b[2] && p.y >= b[1] && p.y <= b[3])) continue;
    if (k != i) memmove(rec + k * rl, rec + i * rl, rl);
    k++;
  }
  return k;
}

static int u64_cmp(const void *a, const void *b) {
  uint64_t p = *(const uint64_t *)a, q = *(const uint64_t *)b;
  return p < q ? -1 : p > q;
}

/* COPC: mark the chunks of the nodes whose cube does not touch the box. A chunk that is
 * no node's is kept (decoded and filtered); a hierarchy that cannot be read marks
 * nothing (the records are still filtered: the hierarchy is only a shortcut). */
static ih_status mark_copc_chunks(ih_las_reader *r) {
  ih_copc *c = NULL;
  ih_error e;
  if (ih_copc_open(r, &c, &e)) return IH_OK;
  size_t *hit = NULL, n_hit = 0, n_nodes = ih_copc_node_count(c);
  const ih_copc_node *nodes = ih_copc_nodes(c);
  uint64_t *all = malloc((n_nodes ? n_nodes : 1) * sizeof *all);
  uint64_t *in = NULL;
  ih_status st = IH_OK;
  if (!all || ih_copc_query(c, r->box, -1, &hit, &n_hit, &e) ||
      !(in = malloc((n_hit ? n_hit : 1) * sizeof *in)) ||
      !(r->chunk_skip = calloc(r->n_chunks ? r->n_chunks : 1, 1))) {
    st = ih_fail(&e, IH_ERR_NOMEM, "%s: out of memory", r->path);
    goto out;
  }
  size_t n_all = 0;
  for (size_t i = 0; i < n_nodes; i++)
    if (nodes[i].points) all[n_all++] = nodes[i].offset;
  for (size_t i = 0; i < n_hit; i++) in[i] = nodes[hit[i]].offset;
  qsort(all, n_all, sizeof *all, u64_cmp);
  qsort(in, n_hit, sizeof *in, u64_cmp);
  for (size_t k = 0; k < r->n_chunks; k++) {
    uint64_t off = r->chunks[k].offset;
    if (r->chunks[k].points && bsearch(&off, all, n_all, sizeof off, u64_cmp) &&
        !bsearch(&off, in, n_hit, sizeof off, u64_cmp)) {
      r->chunk_skip[k] = 1;
      r->chunks_skipped++;
    }
  }
out:
  free(all);
  free(in);
  free(hit);
  ih_copc_free(c);
  return st;
}

ih_status ih_las_restrict(ih_las_reader *r, const double *box, ih_error *err) {
  free(r->chunk_skip);
  r->chunk_skip = NULL;
  r->chunks_skipped = 0;
  r->has_box = box != NULL;
  if (box) {
    if (!(box[0] <= box[2] && box[1] <= box[3]))
      return ih_fail(err, IH_ERR_ARG, "%s: the box %g %g %g %g is not xmin, ymin, xmax, ymax", r->path,
                     box[0], box[1], box[2], box[3]);
    memcpy(r->box, box, sizeof r->box);
    if (r->laz && ih_copc_detect(&r->h)) {
      ih_status st = mark_copc_chunks(r);
      if (st) return ih_fail(err, st, "%s: out of memory", r->path);
    }
  }
  return ih_las_rewind(r, err);
}

size_t ih__las_reader_chunks_skipped(const ih_las_reader *r) { return r->chunks_skipped; }

static int chunk_skipped(const ih_las_reader *r, size_t k) {
  return r->chunks[k].points == 0 || (r->chunk_skip && r->chunk_skip[k]);
}

/* The compressed bytes [offset, offset + bytes) of a run of chunks: read into the reused
 * `packed` buffer (a reader of memory points into it instead). chunk_data() then gives
 * where a chunk of the run starts. */
static ih_status read_chunks(ih_las_reader *r, uint64_t offset, uint64_t bytes, ih_error *err) {
  r->packed_at = offset;
  if (r->fd < 0) return IH_OK;
  if (bytes > SIZE_MAX) return ih_fail(err, IH_ERR_NOMEM, "%s: chunks too large", r->path);
  if (bytes > r->packed_cap) {
    uint8_t *p = realloc(r->packed, (size_t)bytes);
    if (!p)
      return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory for %" PRIu64 " compressed bytes",
                     r->path, bytes);
    r->packed = p;
    r->packed_cap = (size_t)bytes;
  }
  return read_at(r, r->packed, offset, (size_t)bytes, err);
}

static const uint8_t *chunk_data(const ih_las_reader *r, const ih_laz_chunk *c) {
  return r->fd < 0 ? r->map + c->offset : r->packed + (c->offset - r->packed_at);
}

static ih_status window_reserve(ih_las_reader *r, size_t bytes, ih_error *err) {
  if (bytes <= r->window_cap) return IH_OK;
  uint8_t *w = realloc(r->window, bytes);
  if (!w) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory for %zu decoded bytes", r->path, bytes);
  r->window = w;
  r->window_cap = bytes;
  return IH_OK;
}

typedef struct {
  ih_las_reader *r;
  size_t first_chunk;
  size_t *out_offset; /* record index of each chunk in the window */
  ih_error *errs;     /* one per thread: its failure with the lowest chunk index */
  size_t *err_chunk;  /* one per thread: that index (SIZE_MAX: none) */
} window_job;

static int decode_one_chunk(void *ctx, size_t i, int worker) {
  window_job *job = ctx;
  ih_las_reader *r = job->r;
  const ih_laz_chunk *c = &r->chunks[job->first_chunk + i];
  ih_error e;
  if (!r->decoders[worker] &&
      ih__laz_decoder_new(&r->vlr, r->skip, &r->decoders[worker], &e)) { /* only NOMEM */
    ih_error_prefix(&e, "%s: ", r->path);
    if (i < job->err_chunk[worker]) {
      job->errs[worker] = e;
      job->err_chunk[worker] = i;
    }
    return 1;
  }
  ih_laz_decoder *d = r->decoders[worker];
  uint8_t *out = r->window + job->out_offset[i] * r->h.record_length;
  if (ih__laz_decoder_begin(d, chunk_data(r, c), (size_t)c->bytes, c->points, &e) ||
      ih__laz_decoder_decode(d, out, (size_t)c->points, &e)) {
    ih_error_prefix(&e, "%s: chunk %zu (byte %" PRIu64 "): ", r->path, job->first_chunk + i,
                    c->offset);
    if (i < job->err_chunk[worker]) {
      job->errs[worker] = e;
      job->err_chunk[worker] = i;
    }
    return 1;
  }
  return 0;
}

/* Decode the next window of records; window_records = 0 at the end. */
static ih_status fill_window(ih_las_reader *r, ih_error *err) {
  size_t rl = r->h.record_length, slice = slice_records(r);
  r->window_records = r->window_pos = 0;
  if (r->in_big_chunk) {
    size_t n = r->big_left < slice ? (size_t)r->big_left : slice;
    ih_status st = window_reserve(r, n * rl, err);
    if (st) return st;
    st = ih__laz_decoder_decode(r->decoders[0], r->window, n, err);
    if (st) return ih_error_prefix(err, "%s: chunk %zu: ", r->path, r->next_chunk - 1);
    r->big_left -= n;
    if (r->big_left == 0) r->in_big_chunk = 0;
    r->window_records = r->has_box ? keep_in_box(r, r->window, n) : n;
    return IH_OK;
  }
  while (r->next_chunk < r->n_chunks && chunk_skipped(r, r->next_chunk)) r->next_chunk++;
  if (r->next_chunk >= r->n_chunks) return IH_OK;
  const ih_laz_chunk *c = &r->chunks[r->next_chunk];
  if (c->points > slice) {
    ih_status st = read_chunks(r, c->offset, c->bytes, err);
    if (st) return st;
    st = ih__laz_decoder_begin(r->decoders[0], chunk_data(r, c), (size_t)c->bytes,
                                        c->points, err);
    if (st) return ih_error_prefix(err, "%s: chunk %zu (byte %" PRIu64 "): ", r->path,
                                   r->next_chunk, c->offset);
    r->next_chunk++;
    r->in_big_chunk = 1;
    r->big_left = c->points;
    return fill_window(r, err);
  }
  /* A run of small chunks, decoded in parallel: at most 2 × threads of them, and only
   * while their records fit in the budget (the first one always does: it is <= slice). */
  size_t max_chunks = (size_t)r->threads * 2, n = 0;
  uint64_t total = 0, budget = ih__las_reader_window_limit(r) / rl;
  size_t offsets[256];
  if (max_chunks > 256) max_chunks = 256;
  while (n < max_chunks && r->next_chunk + n < r->n_chunks) {
    const ih_laz_chunk *k = &r->chunks[r->next_chunk + n];
    if (k->points > slice || (n > 0 && total + k->points > budget)) break;
    if (r->chunk_skip && r->chunk_skip[r->next_chunk + n]) break; /* not read: ends the run */
    offsets[n] = (size_t)total;
    total += k->points;
    n++;
  }
  ih_status st = window_reserve(r, (size_t)total * rl, err);
  if (st) return st;
  const ih_laz_chunk *first = &r->chunks[r->next_chunk], *end = &r->chunks[r->next_chunk + n - 1];
  st = read_chunks(r, first->offset, end->offset + end->bytes - first->offset, err);
  if (st) return st;
  ih_error *errs = calloc((size_t)r->threads, sizeof *errs);
  size_t *err_chunk = malloc((size_t)r->threads * sizeof *err_chunk);
  if (!errs || !err_chunk) {
    free(errs);
    free(err_chunk);
    return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", r->path);
  }
  for (int t = 0; t < r->threads; t++) err_chunk[t] = SIZE_MAX;
  window_job job = {r, r->next_chunk, offsets, errs, err_chunk};
  int failed = ih_parallel_for(n, r->threads, decode_one_chunk, &job);
  if (failed) {
    /* Chunks are started in order, so every chunk before a failed one was decoded:
     * the lowest failure is the window's first corrupt chunk, on any run. */
    int first = -1;
    for (int t = 0; t < r->threads; t++)
      if (err_chunk[t] != SIZE_MAX && (first < 0 || err_chunk[t] < err_chunk[first])) first = t;
    if (first >= 0 && err) *err = errs[first];
    st = first >= 0 ? errs[first].code : IH_ERR_FORMAT;
    free(errs);
    free(err_chunk);
    return st;
  }
  free(errs);
  free(err_chunk);
  r->next_chunk += n;
  r->window_records = r->has_box ? keep_in_box(r, r->window, (size_t)total) : (size_t)total;
  return IH_OK;
}

ih_status ih_las_read_records(ih_las_reader *r, uint8_t *buf, size_t max_records, size_t *got,
                              ih_error *err) {
  *got = 0;
  size_t rl = r->h.record_length;
  if (!r->laz) { /* next_point: the records read, handed out or dropped by the box */
    while (*got < max_records && r->next_point < r->h.point_count) {
      uint64_t left = r->h.point_count - r->next_point;
      size_t n = left < max_records - *got ? (size_t)left : max_records - *got;
      uint64_t off = r->h.offset_to_point_data + r->next_point * rl;
      uint8_t *dst = buf + *got * rl;
      if (r->fd >= 0) {
        ih_status st = read_at(r, dst, off, n * rl, err);
        if (st) return st;
      } else {
        memcpy(dst, r->map + off, n * rl);
      }
      r->next_point += n;
      *got += r->has_box ? keep_in_box(r, dst, n) : n;
    }
    return IH_OK;
  }
  while (*got < max_records) {
    if (r->window_pos == r->window_records) {
      if (!r->has_box && r->next_point >= r->h.point_count) break;
      ih_status st;
      do /* a window the box leaves empty: the next, until the chunks are done */
        st = fill_window(r, err);
      while (!st && r->window_records == 0 && (r->in_big_chunk || r->next_chunk < r->n_chunks));
      if (st) return st;
      if (r->window_records == 0) break;
    }
    size_t n = r->window_records - r->window_pos;
    if (n > max_records - *got) n = max_records - *got;
    memcpy(buf + *got * rl, r->window + r->window_pos * rl, n * rl);
    r->window_pos += n;
    *got += n;
    r->next_point += n;
  }
  return IH_OK;
}

ih_status ih_las_scan(ih_las_reader *r, ih_las_stats *s, ih_error *err) {
  memset(s, 0, sizeof *s);
  for (int i = 0; i < 3; i++) {
    s->min[i] = 1e308;
    s->max[i] = -1e308;
  }
  ih_status st = ih_las_rewind(r, err);
  if (st) return st;
  size_t rl = r->h.record_length, cap = ((size_t)4 << 20) / rl; /* 4 MiB, whatever rl */
  uint8_t *buf = malloc(cap * rl);
  if (!buf) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", r->path);
  for (;;) {
    size_t got;
    st = ih_las_read_records(r, buf, cap, &got, err);
    if (st || got == 0) break;
    for (size_t i = 0; i < got; i++) {
      ih_point p;
      ih_las_point_decode(&r->h, buf + i * rl, &p);
      s->class_count[p.classification]++;
      s->return_count[p.return_number & 15]++;
      double c[3] = {p.x, p.y, p.z};
      for (int k = 0; k < 3; k++) {
        if (c[k] < s->min[k]) s->min[k] = c[k];
        if (c[k] > s->max[k]) s->max[k] = c[k];
      }
    }
    s->points += got;
  }
  free(buf);
  if (st == IH_OK) st = ih_las_rewind(r, err);
  return st;
}

void ih_las_compression_name(const ih_las_reader *r, char *buf, size_t size) {
  if (!r->laz) {
    snprintf(buf, size, "none");
    return;
  }
  const char *kind = r->vlr.compressor == IH_LAZ_COMPRESSOR_POINTWISE ? "LAZ pointwise (v1, not chunked)"
                     : r->vlr.compressor == IH_LAZ_COMPRESSOR_LAYERED_CHUNKED ? "LAZ layered-chunked (v3 items)"
                                                                              : "LAZ pointwise-chunked (v2 items)";
  if (r->vlr.compressor == IH_LAZ_COMPRESSOR_POINTWISE)
    snprintf(buf, size, "%s", kind);
  else if (r->vlr.chunk_size == IH_LAZ_VARIABLE_CHUNK)
    snprintf(buf, size, "%s, variable chunks, %zu chunks", kind, r->n_chunks);
  else
    snprintf(buf, size, "%s, %u points a chunk, %zu chunks", kind, r->vlr.chunk_size, r->n_chunks);
}
