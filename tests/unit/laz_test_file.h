/* tests/unit/laz_test_file.h: synthetic LAS 1.4 / LAZ files for the reader's tests
 * (test_memory_bound.c, test_las_window.c): lidar-like point format 6 records, the
 * header, the laszip VLR of a layered (compressor 3) file, the chunk table (encoded with
 * laz_test_encoder.h) and a whole file made of copies of a few chunks encoded once with the
 * test-only layered encoder (laz_test_encoder.h), plus a checksum of records. */
#ifndef IH_TESTS_LAZ_TEST_FILE_H
#define IH_TESTS_LAZ_TEST_FILE_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "laz_test_encoder.h"
#include "lidar/laz/laz.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static inline uint64_t next64(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return rng;
}

static inline void put_le(uint8_t *p, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; i++) p[i] = (uint8_t)(v >> (8 * i));
}

/* n lidar-like point format 6 records (30 bytes + extra zero bytes up to rs), starting
 * at point `first`: scan lines over a gentle terrain, noisy intensities, 1–2 returns. */
static inline void synth(uint8_t *recs, size_t n, size_t rs, uint64_t first) {
  memset(recs, 0, n * rs);
  for (size_t k = 0; k < n; k++) {
    uint64_t i = first + k;
    uint8_t *b = recs + k * rs;
    int32_t x = (int32_t)((i % 1000) * 37 + next64() % 17), y = (int32_t)((i / 1000) * 41 + next64() % 13);
    int32_t z = 20000 + (int32_t)((i % 1000) * 3) - (int32_t)((i / 1000) % 500) + (int32_t)(next64() % 40);
    unsigned nr = 1 + (unsigned)(next64() % 2), r = 1 + (unsigned)(next64() % nr);
    put_le(b, (uint32_t)x, 4);
    put_le(b + 4, (uint32_t)y, 4);
    put_le(b + 8, (uint32_t)z, 4);
    put_le(b + 12, 300 + next64() % 3000, 2);
    b[14] = (uint8_t)(r | nr << 4);
    b[15] = 0;
    b[16] = r == nr ? 2 : 5;
    put_le(b + 18, (uint16_t)(int16_t)((int)(i % 4000) - 2000), 2);
    put_le(b + 20, 7, 2);
    double t = 1.0e8 + (double)i * 1.0e-5;
    uint64_t tb;
    memcpy(&tb, &t, 8);
    put_le(b + 22, tb, 8);
    if (rs > 30) put_le(b + 30, i, rs - 30 < 4 ? rs - 30 : 4); /* extra bytes: a counter */
  }
}

/* A checksum of records, chained record after record: it depends on every byte and
 * on the order, not on how the records were cut into calls. */
static inline uint64_t checksum(const uint8_t *recs, size_t n, size_t rs, uint64_t sum) {
  for (size_t k = 0; k < n; k++) {
    const uint8_t *b = recs + k * rs;
    uint64_t x = 0, w;
    size_t i = 0;
    for (; i + 8 <= rs; i += 8) {
      memcpy(&w, b + i, 8);
      x = x * 0x9E3779B97F4A7C15ull + w;
    }
    for (; i < rs; i++) x = x * 131 + b[i];
    sum = sum * 0x100000001B3ull + x;
  }
  return sum;
}

static inline size_t write_header(uint8_t *h, uint8_t fmt, uint16_t rs, uint64_t points, uint32_t n_vlrs,
                           uint32_t offset) {
  memset(h, 0, 375);
  memcpy(h, "LASF", 4);
  put_le(h + 6, 0x11, 2); /* adjusted GPS time, WKT bit */
  h[24] = 1;
  h[25] = 4;
  memcpy(h + 26, "isohyp test", 11);
  put_le(h + 94, 375, 2);
  put_le(h + 96, offset, 4);
  put_le(h + 100, n_vlrs, 4);
  h[104] = fmt;
  put_le(h + 105, rs, 2);
  double scale = 0.01, zero = 0, mx = 1000, mn = 0;
  for (int i = 0; i < 3; i++) {
    memcpy(h + 131 + 8 * i, &scale, 8);
    memcpy(h + 155 + 8 * i, &zero, 8);
    memcpy(h + 179 + 16 * i, &mx, 8);
    memcpy(h + 187 + 16 * i, &mn, 8);
  }
  put_le(h + 247, points, 8);
  return 375;
}

/* The laszip VLR (header + payload) for compressor 3 with the given items. */
static inline size_t laszip_vlr(uint8_t *v, const tlayout *lay, uint32_t chunk_size) {
  memset(v, 0, 54);
  memcpy(v + 2, "laszip encoded", 14);
  put_le(v + 18, 22204, 2);
  size_t len = 34 + 6 * (size_t)lay->n_items;
  put_le(v + 20, len, 2);
  uint8_t *p = v + 54;
  memset(p, 0, len);
  put_le(p, IH_LAZ_COMPRESSOR_LAYERED_CHUNKED, 2);
  p[4] = 3;
  p[5] = 4;
  put_le(p + 12, chunk_size, 4);
  put_le(p + 16, UINT64_MAX, 8);
  put_le(p + 24, UINT64_MAX, 8);
  put_le(p + 32, lay->n_items, 2);
  for (unsigned i = 0; i < lay->n_items; i++) {
    put_le(p + 34 + 6 * i, lay->items[i].type, 2);
    put_le(p + 36 + 6 * i, lay->items[i].size, 2);
    put_le(p + 38 + 6 * i, lay->items[i].version, 2);
  }
  return 54 + len;
}

/* The chunk table for chunks of the given sizes (and, variable, point counts). */
static inline void chunk_table(enc *e, const uint32_t *points, const uint64_t *bytes, size_t n, int variable) {
  enc_init(e);
  intenc ic;
  if (ih__intdec_init(&ic.m, 32, 2, 8, 0)) abort();
  uint32_t pp = 0, pb = 0;
  for (size_t i = 0; i < n; i++) {
    if (variable) {
      int_compress(&ic, e, (int32_t)pp, (int32_t)points[i], 0);
      pp = points[i];
    }
    int_compress(&ic, e, (int32_t)pb, (int32_t)bytes[i], 1);
    pb = (uint32_t)bytes[i];
  }
  enc_done(e);
  ih__intdec_free(&ic.m);
}

/* A LAZ file of chunks: chunk j is encoded[which[j]] (copies of a few chunks encoded
 * once), enc_points[k] the points of encoded[k]; chunk_size IH_LAZ_VARIABLE_CHUNK or
 * the fixed size. Returns 1 when written. */
static inline int write_laz(const char *path, const tlayout *lay, uint32_t chunk_size, const tbuf *encoded,
                     const uint32_t *enc_points, const size_t *which, size_t n_chunks) {
  size_t rs = 0;
  for (unsigned i = 0; i < lay->n_items; i++) rs += lay->items[i].size;
  uint8_t head[375 + 54 + 34 + 6 * 8];
  uint64_t total = 0;
  uint64_t *bytes = malloc(n_chunks * sizeof *bytes);
  uint32_t *points = malloc(n_chunks * sizeof *points);
  if (!bytes || !points) abort();
  uint64_t body = 0;
  for (size_t j = 0; j < n_chunks; j++) {
    bytes[j] = encoded[which[j]].n;
    points[j] = enc_points[which[j]];
    total += points[j];
    body += bytes[j];
  }
  uint8_t *vlr = head + 375;
  size_t vl = laszip_vlr(vlr, lay, chunk_size);
  uint32_t offset = (uint32_t)(375 + vl);
  write_header(head, 6 | 0x80, (uint16_t)rs, total, 1, offset);
  enc e;
  chunk_table(&e, points, bytes, n_chunks, chunk_size == IH_LAZ_VARIABLE_CHUNK);
  uint8_t toff[8], tab[8];
  put_le(toff, offset + 8 + body, 8);
  put_le(tab, 0, 4);
  put_le(tab + 4, n_chunks, 4);
  FILE *f = fopen(path, "wb");
  int ok = f && fwrite(head, 1, offset, f) == offset && fwrite(toff, 1, 8, f) == 8;
  for (size_t j = 0; ok && j < n_chunks; j++)
    ok = fwrite(encoded[which[j]].p, 1, bytes[j], f) == bytes[j];
  ok = ok && fwrite(tab, 1, 8, f) == 8 && fwrite(e.buf, 1, e.n, f) == e.n;
  if (f && fclose(f) != 0) ok = 0;
  free(e.buf);
  free(bytes);
  free(points);
  return ok;
}

#endif
