/* src/lidar/laz/laz_chunks.c: where the chunks of a LAZ file lie (ih__laz_chunks_read of laz.h).
 *
 * Follows LASzip 3.4's LASreadPoint::read_chunk_table (lasreadpoint.cpp) and laz-rs's
 * chunk_table.rs. Chunked files (compressors 2 and 3) start their point data with an
 * int64: the offset of the chunk table. A writer on a non-seekable stream leaves -1
 * there and appends the offset as the file's last 8 bytes; a writer that died before
 * finishing leaves its own position (offset_to_point_data) there. The table: u32
 * version (0), u32 number of chunks, then an arithmetic-coded stream (LASzip's
 * IntegerCompressor with 32 bits and 2 contexts) giving, chunk by chunk, the point
 * count (context 0, only for variable-size chunks) and the byte count (context 1), each
 * predicted by the previous chunk's. Chunk 0 starts right after the 8-byte offset,
 * each next one where the previous ends. With a fixed chunk size every chunk holds
 * chunk_size points but the last, which holds the rest; a chunk size of 0 means
 * variable chunks, as in LASzip.
 *
 * Unlike LASzip, a missing or unreadable chunk table is an error even with fixed-size
 * chunks (LASzip then walks the chunks one by one): the chunks are decoded in
 * parallel, so their starts must be known in advance.
 *
 * Point-wise files (compressor 1) have no table: one chunk covers the point data, from
 * offset_to_point_data to the first EVLR or the end of the file.
 *
 * Hostile tables are bounded: every chunk lies before the table, has at least one byte,
 * and claims at most 64 points per byte (+64; real chunks hold a few bytes per point);
 * the point counts add up to the header's; decoding stops as soon as one of these
 * fails or the table's stream runs out, so the work and memory stay proportional to
 * the file.
 */
#include <inttypes.h>
#include <stdlib.h>

#include "lidar/las_internal.h"
#include "lidar/laz/laz.h"
#include "lidar/laz/laz_arith.h"

#define MAX_POINTS_PER_BYTE 64

static int implausible(uint64_t points, uint64_t bytes) {
  return points > MAX_POINTS_PER_BYTE * bytes + MAX_POINTS_PER_BYTE;
}

static ih_status pointwise(const ih_las_header *h, uint64_t start, uint64_t end,
                           ih_laz_chunk **chunks, size_t *n_chunks, ih_error *err) {
  uint64_t bytes = end - start, pc = h->point_count;
  if (pc > UINT32_MAX - 1)
    return ih_fail(err, IH_ERR_UNSUPPORTED,
                   "point-wise LAZ with %" PRIu64 " points: more than 2^32 - 2 are not supported", pc);
  if (implausible(pc, bytes))
    return ih_fail(err, IH_ERR_FORMAT,
                   "corrupt LAZ: %" PRIu64 " bytes of point-wise compressed data cannot hold the "
                   "header's %" PRIu64 " points",
                   bytes, pc);
  ih_laz_chunk *c = malloc(sizeof *c);
  if (!c) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  c->offset = start;
  c->bytes = bytes;
  c->points = pc;
  *chunks = c;
  *n_chunks = 1;
  return IH_OK;
}

ih_status ih__laz_chunks_read(const uint8_t *file, uint64_t file_size, const ih_las_header *h,
                              const ih_laz_vlr *v, ih_laz_chunk **chunks, size_t *n_chunks,
                              ih_error *err) {
  *chunks = NULL;
  *n_chunks = 0;
  uint64_t start = h->offset_to_point_data, pc = h->point_count;
  if (start > file_size)
    return ih_fail(err, IH_ERR_FORMAT,
                   "the point data would start at byte %" PRIu64 " but the file has %" PRIu64 " bytes",
                   start, file_size);
  uint64_t data_end = file_size;
  if (h->evlr_count && h->evlr_offset >= start && h->evlr_offset < data_end) data_end = h->evlr_offset;
  if (v->compressor == IH_LAZ_COMPRESSOR_POINTWISE) {
    if (pc == 0) return IH_OK;
    return pointwise(h, start, data_end, chunks, n_chunks, err);
  }
  if (v->compressor != IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED &&
      v->compressor != IH_LAZ_COMPRESSOR_LAYERED_CHUNKED)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "laszip compressor %u is unknown", v->compressor);
  if (pc == 0) return IH_OK; /* nothing to decode, whatever the table says */

  uint64_t chunks_start = start + 8;
  if (chunks_start > file_size)
    return ih_fail(err, IH_ERR_FORMAT,
                   "truncated LAZ: the file ends at byte %" PRIu64 ", inside the chunk-table offset",
                   file_size);
  int64_t table = (int64_t)ih_le64(file + start);
  if (table == -1) {
    /* written to a non-seekable stream: the offset is the file's last 8 bytes */
    if (file_size < chunks_start + 8)
      return ih_fail(err, IH_ERR_FORMAT, "truncated LAZ: no room for the chunk table");
    table = (int64_t)ih_le64(file + file_size - 8);
  }
  if (table == (int64_t)start)
    return ih_fail(err, IH_ERR_FORMAT,
                   "the LAZ chunk table is missing: the compressor was interrupted before "
                   "writing it");
  if (table < (int64_t)chunks_start || (uint64_t)table > file_size - 8 || file_size < 8)
    return ih_fail(err, IH_ERR_FORMAT,
                   "the LAZ chunk table offset %" PRId64 " lies outside the point data (bytes %" PRIu64
                   "..%" PRIu64 "): the file is truncated or corrupt",
                   table, chunks_start, file_size);
  uint64_t t = (uint64_t)table;
  uint32_t version = ih_le32(file + t), n = ih_le32(file + t + 4);
  if (version != 0)
    return ih_fail(err, IH_ERR_FORMAT, "the LAZ chunk table at byte %" PRIu64 " has version %u (0 expected)",
                   t, version);
  int variable = v->chunk_size == IH_LAZ_VARIABLE_CHUNK || v->chunk_size == 0;
  uint64_t avail = t - chunks_start; /* bytes for the chunks */
  if (!variable) {
    uint64_t need = pc / v->chunk_size + (pc % v->chunk_size != 0);
    if (n != need)
      return ih_fail(err, IH_ERR_FORMAT,
                     "the LAZ chunk table lists %u chunks, but the header's %" PRIu64
                     " points in chunks of %u need %" PRIu64,
                     n, pc, v->chunk_size, need);
  }
  if (n == 0)
    return ih_fail(err, IH_ERR_FORMAT, "the LAZ chunk table lists no chunks but the header says %" PRIu64 " points", pc);
  if (n > avail)
    return ih_fail(err, IH_ERR_FORMAT,
                   "corrupt chunk table: %u chunks cannot fit in %" PRIu64 " bytes of point data", n, avail);

  ih_arith_decoder ad;
  ih__arith_init(&ad, file + t + 8, (size_t)(file_size - t - 8));
  ih_int_decompressor ic;
  if (ih__intdec_init(&ic, 32, 2, 8, 0)) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  size_t cap = n < 1024 ? n : 1024;
  ih_laz_chunk *c = malloc(cap * sizeof *c);
  if (!c) {
    ih__intdec_free(&ic);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  ih_status st = IH_OK;
  uint32_t prev_points = 0, prev_bytes = 0;
  uint64_t offset = chunks_start, points_sum = 0;
  for (uint32_t i = 0; i < n; i++) {
    if (i == cap) {
      size_t nc = cap * 2 < n ? cap * 2 : n;
      ih_laz_chunk *g = realloc(c, nc * sizeof *c);
      if (!g) {
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory for %u chunk entries", n);
        break;
      }
      c = g;
      cap = nc;
    }
    uint64_t points;
    if (variable) {
      prev_points = (uint32_t)ih__intdec_decompress(&ic, &ad, (int32_t)prev_points, 0);
      points = prev_points;
    } else {
      points = i + 1 < n ? v->chunk_size : pc - (uint64_t)(n - 1) * v->chunk_size;
    }
    prev_bytes = (uint32_t)ih__intdec_decompress(&ic, &ad, (int32_t)prev_bytes, 1);
    uint64_t bytes = prev_bytes;
    if (ad.overrun > 4) {
      st = ih_fail(err, IH_ERR_FORMAT,
                   "corrupt chunk table: its data ends (at the end of the file) after %u of %u chunks", i, n);
      break;
    }
    if (bytes == 0) {
      st = ih_fail(err, IH_ERR_FORMAT, "corrupt chunk table: chunk %u has 0 bytes", i);
      break;
    }
    if (bytes > t - offset) {
      st = ih_fail(err, IH_ERR_FORMAT,
                   "corrupt chunk table: chunk %u (%" PRIu64 " bytes at byte %" PRIu64
                   ") runs past the chunk table at byte %" PRIu64,
                   i, bytes, offset, t);
      break;
    }
    if (implausible(points, bytes)) {
      st = ih_fail(err, IH_ERR_FORMAT, "corrupt chunk table: chunk %u of %" PRIu64 " bytes claims %" PRIu64 " points",
                   i, bytes, points);
      break;
    }
    points_sum += points;
    if (points_sum > pc) {
      st = ih_fail(err, IH_ERR_FORMAT,
                   "the LAZ chunk table's point counts exceed the header's %" PRIu64
                   " points (%" PRIu64 " after chunk %u of %u)",
                   pc, points_sum, i, n);
      break;
    }
    c[i].offset = offset;
    c[i].bytes = bytes;
    c[i].points = points;
    offset += bytes;
  }
  ih__intdec_free(&ic);
  if (st == IH_OK && points_sum != pc)
    st = ih_fail(err, IH_ERR_FORMAT,
                 "the LAZ chunk table's point counts add up to %" PRIu64 " but the header says %" PRIu64
                 " points",
                 points_sum, pc);
  if (st) {
    free(c);
    return st;
  }
  *chunks = c;
  *n_chunks = n;
  return IH_OK;
}
