/* tests/unit/test_laz_chunks.c: the LAZ chunk table reader (src/lidar/laz/laz_chunks.c) on
 * chunk tables made here with the encoder port (laz_test_encoder.h), so that variable-size
 * chunks (which no shared format 0–5 file has), the -1 offset with the real one at
 * the end, and hostile tables can be checked against the values written:
 * offsets, byte and point counts; the point counts must add up to the header's (a
 * mismatch names both); a chunk may not claim more than 64 points per byte (+64);
 * chunks must lie before the table and have bytes; a table whose stream runs out
 * stops at once. The shared files' real tables are checked in test_laz_items.c. */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "laz_test_encoder.h"
#include "lidar/laz/laz.h"

#define OTP 227 /* offset to the point data in the made-up files */

typedef struct fake {
  uint8_t *b;
  size_t n;
  ih_las_header h;
  ih_laz_vlr v;
} fake;

static void put_le(uint8_t *p, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; i++) p[i] = (uint8_t)(v >> (8 * i));
}

/* A file: OTP bytes of header, the table offset, the chunks (bytes[i] bytes of 0xA5),
 * the table (version, n_table, coded counts for the first n_coded chunks), `tail`
 * extra bytes. table_field: what to store as the offset (0: the real one). */
static void make(fake *f, uint32_t chunk_size, uint64_t header_points, const uint32_t *points,
                 const uint32_t *bytes, uint32_t n_table, uint32_t n_coded, int64_t table_field,
                 int append_offset) {
  memset(f, 0, sizeof *f);
  uint64_t chunks_len = 0;
  for (uint32_t i = 0; i < n_coded; i++) chunks_len += bytes[i];
  enc e;
  enc_init(&e);
  intenc ic;
  if (ih__intdec_init(&ic.m, 32, 2, 8, 0)) abort();
  uint32_t pp = 0, pb = 0;
  for (uint32_t i = 0; i < n_coded; i++) {
    if (chunk_size == IH_LAZ_VARIABLE_CHUNK) {
      int_compress(&ic, &e, (int32_t)pp, (int32_t)points[i], 0);
      pp = points[i];
    }
    int_compress(&ic, &e, (int32_t)pb, (int32_t)bytes[i], 1);
    pb = bytes[i];
  }
  if (n_coded) enc_done(&e);
  ih__intdec_free(&ic.m);
  uint64_t table = OTP + 8 + chunks_len;
  f->n = (size_t)(table + 8 + e.n + (append_offset ? 8 : 0));
  f->b = calloc(1, f->n);
  if (!f->b) abort();
  put_le(f->b + OTP, table_field ? (uint64_t)table_field : table, 8);
  memset(f->b + OTP + 8, 0xA5, (size_t)chunks_len);
  put_le(f->b + table, 0, 4);
  put_le(f->b + table + 4, n_table, 4);
  if (e.n) memcpy(f->b + table + 8, e.buf, e.n);
  if (append_offset) put_le(f->b + f->n - 8, table, 8);
  free(e.buf);
  f->h.offset_to_point_data = OTP;
  f->h.point_count = header_points;
  f->h.file_size = f->n;
  f->v.compressor = IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED;
  f->v.chunk_size = chunk_size;
  f->v.num_items = 1;
  f->v.items[0] = (ih_laz_item){IH_LAZ_ITEM_POINT10, 20, 2};
}

static ih_status run(fake *f, ih_laz_chunk **c, size_t *n, ih_error *e) {
  ih_error_clear(e);
  return ih__laz_chunks_read(f->b, f->n, &f->h, &f->v, c, n, e);
}

static void expect_error(fake *f, const char *w1, const char *w2) {
  ih_laz_chunk *c = (ih_laz_chunk *)1;
  size_t n = 99;
  ih_error e;
  ih_status st = run(f, &c, &n, &e);
  CHECK_MSG(st == IH_ERR_FORMAT, "status %d: %s", st, e.message);
  CHECK(c == NULL && n == 0);
  CHECK_MSG(strstr(e.message, w1) && (!w2 || strstr(e.message, w2)), "message '%s' lacks '%s' / '%s'",
            e.message, w1, w2 ? w2 : "");
  free(f->b);
}

static void expect_chunks(fake *f, const uint32_t *points, const uint32_t *bytes, size_t n_expect) {
  ih_laz_chunk *c;
  size_t n;
  ih_error e;
  CHECK_MSG(run(f, &c, &n, &e) == IH_OK, "%s", e.message);
  if (e.code) {
    free(f->b);
    return;
  }
  CHECK(n == n_expect);
  uint64_t off = OTP + 8;
  for (size_t i = 0; i < n && i < n_expect; i++) {
    CHECK_MSG(c[i].offset == off && c[i].bytes == bytes[i] && c[i].points == points[i],
              "chunk %zu: %" PRIu64 "/%" PRIu64 "/%" PRIu64 " expected %" PRIu64 "/%u/%u", i, c[i].offset,
              c[i].bytes, c[i].points, off, bytes[i], points[i]);
    off += bytes[i];
  }
  free(c);
  free(f->b);
}

int main(void) {
  fake f;
  /* variable chunks, as COPC and PDAL's writers make them */
  static const uint32_t vp[] = {1000, 500, 3, 70000, 1}, vb[] = {4000, 2000, 40, 250000, 20};
  make(&f, IH_LAZ_VARIABLE_CHUNK, 71504, vp, vb, 5, 5, 0, 0);
  expect_chunks(&f, vp, vb, 5);
  /* chunk size 0 also means variable chunks (LASzip) */
  make(&f, IH_LAZ_VARIABLE_CHUNK, 71504, vp, vb, 5, 5, 0, 0);
  f.v.chunk_size = 0;
  expect_chunks(&f, vp, vb, 5);
  /* fixed chunks: only byte counts are stored, the last chunk holds the rest */
  static const uint32_t fp[] = {1000, 1000, 500}, fb[] = {9000, 8000, 4100};
  make(&f, 1000, 2500, fp, fb, 3, 3, 0, 0);
  expect_chunks(&f, fp, fb, 3);
  /* -1: the offset is the file's last 8 bytes (a writer on a non-seekable stream) */
  make(&f, 1000, 2500, fp, fb, 3, 3, -1, 1);
  expect_chunks(&f, fp, fb, 3);
  /* no points: no chunks, whatever follows */
  make(&f, 1000, 0, fp, fb, 3, 3, 0, 0);
  expect_chunks(&f, fp, fb, 0);

  /* point counts that do not add up to the header's: both numbers named */
  make(&f, IH_LAZ_VARIABLE_CHUNK, 71600, vp, vb, 5, 5, 0, 0);
  expect_error(&f, "71504", "71600");
  make(&f, IH_LAZ_VARIABLE_CHUNK, 1600, vp, vb, 5, 5, 0, 0);
  expect_error(&f, "exceed", "1600");
  make(&f, 1000, 3500, fp, fb, 3, 3, 0, 0);
  expect_error(&f, "3500", "need 4");
  /* a chunk of 12 bytes claiming 10^9 points */
  static const uint32_t hp[] = {100, 1000000000}, hb[] = {500, 12};
  make(&f, IH_LAZ_VARIABLE_CHUNK, 1000000100, hp, hb, 2, 2, 0, 0);
  expect_error(&f, "chunk 1 of 12 bytes claims 1000000000 points", NULL);
  /* ... the bound is 64 points per byte + 64: 64 * 12 + 64 = 832 pass, 833 fail */
  static const uint32_t bp_ok[] = {832}, bp_bad[] = {833}, bb[] = {12};
  make(&f, IH_LAZ_VARIABLE_CHUNK, 832, bp_ok, bb, 1, 1, 0, 0);
  expect_chunks(&f, bp_ok, bb, 1);
  make(&f, IH_LAZ_VARIABLE_CHUNK, 833, bp_bad, bb, 1, 1, 0, 0);
  expect_error(&f, "claims 833 points", NULL);
  /* a chunk of 0 bytes */
  static const uint32_t zp[] = {10, 10}, zb[] = {300, 0};
  make(&f, IH_LAZ_VARIABLE_CHUNK, 20, zp, zb, 2, 2, 0, 0);
  expect_error(&f, "chunk 1 has 0 bytes", NULL);
  /* the table claims 4 billion chunks, codes 3: stops when its stream runs out, at
   * once (n > the bytes of point data) or after the coded ones */
  make(&f, IH_LAZ_VARIABLE_CHUNK, 71504, vp, vb, 4000000000u, 3, 0, 0);
  expect_error(&f, "4000000000 chunks cannot fit", NULL);
  make(&f, IH_LAZ_VARIABLE_CHUNK, 71504, vp, vb, 200000, 3, 0, 0);
  expect_error(&f, "corrupt chunk table", NULL);
  /* byte counts running past the table: the table offset moved 1000 bytes earlier */
  make(&f, 1000, 2500, fp, fb, 3, 3, 0, 0);
  uint64_t real_table = OTP + 8 + 9000 + 8000 + 4100;
  memmove(f.b + real_table - 1000, f.b + real_table, f.n - real_table);
  f.n -= 1000;
  f.h.file_size = f.n;
  put_le(f.b + OTP, real_table - 1000, 8);
  expect_error(&f, "chunk 2", "runs past the chunk table");
  /* offsets: inside the chunks' own start, past the end, at itself, version != 0 */
  make(&f, 1000, 2500, fp, fb, 3, 3, OTP + 4, 0);
  expect_error(&f, "lies outside", NULL);
  make(&f, 1000, 2500, fp, fb, 3, 3, 1 << 30, 0);
  expect_error(&f, "lies outside", NULL);
  make(&f, 1000, 2500, fp, fb, 3, 3, OTP, 0);
  expect_error(&f, "missing", "interrupted");
  make(&f, 1000, 2500, fp, fb, 3, 3, -1, 0); /* -1 and no offset at the end */
  expect_error(&f, "lies outside", NULL);
  make(&f, 1000, 2500, fp, fb, 3, 3, 0, 0);
  f.b[OTP + 8 + 21100] = 1;
  expect_error(&f, "version 1", NULL);

  /* point-wise (compressor 1): one chunk from the point data to the first EVLR */
  make(&f, 0, 5000, fp, fb, 0, 0, 0, 0);
  f.v.compressor = IH_LAZ_COMPRESSOR_POINTWISE;
  f.n = f.h.file_size = OTP + 6000; /* 1000 bytes of EVLR after the points */
  f.b = realloc(f.b, f.n);
  if (!f.b) abort();
  f.h.evlr_count = 1;
  f.h.evlr_offset = OTP + 5000;
  {
    ih_laz_chunk *c;
    size_t n;
    ih_error e;
    CHECK(run(&f, &c, &n, &e) == IH_OK && n == 1 && c[0].offset == OTP && c[0].bytes == 5000 &&
          c[0].points == 5000);
    free(c);
    f.h.point_count = 64 * 5000 + 65;
    CHECK(run(&f, &c, &n, &e) == IH_ERR_FORMAT && strstr(e.message, "cannot hold"));
  }
  free(f.b);
  return check_summary();
}
