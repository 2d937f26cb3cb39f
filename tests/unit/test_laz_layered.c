/* tests/unit/test_laz_layered.c: the layered LAZ decoder (src/lidar/laz/laz_layered.c and
 * its items) on the shared LAZ 1.4 files, against the reference decoder's output.
 *
 * A small harness of its own (the LAZ dispatcher is written elsewhere): parse the
 * header and laszip VLR, read the chunk table (LASzip's format: i64 table offset at the
 * start of the point data; u32 version, u32 count, then per chunk, arithmetic coded
 * with a 32-bit, 2-context integer decompressor, the point count (variable chunks,
 * context 0) and the byte count (context 1), each predicted from the previous), decode
 * every chunk with ih__laz_layered_*, print "x y z classification intensity
 * return_number" lines as `isohyp points` does, and compare their sha256 with
 * ../shared/data/lidar/EXPECTED.tsv (the reference decoder's text; COPC sorted).
 * Round trip: synthetic points (4 scanner channels, GPS sequences, odd returns, RGB,
 * NIR, wave packets, extra bytes, constant fields) through a test-only port of LASzip's
 * writer (laz_test_encoder.h), item versions 3 and 4, decode exactly.
 * Then: partial decode calls equal one call; each IH_SKIP_* bit leaves every other
 * byte as the full decode has it and zeroes its own; skipping is faster (thread CPU
 * time); truncated, miscounted and corrupted chunks fail with IH_ERR_FORMAT (run it
 * on the ASan build for "never out of bounds").
 */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "lidar/las_internal.h"
#include "lidar/laz/laz.h"
#include "lidar/laz/laz_arith.h"
#include "lidar/laz/laz_layered.h"
#include "laz_test_encoder.h"

/* ---------- sha256 (FIPS 180-4) ---------- */
typedef struct {
  uint32_t h[8];
  uint8_t buf[64];
  size_t fill;
  uint64_t bits;
} sha256;

static const uint32_t K256[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

static uint32_t ror(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

static void sha_block(sha256 *s, const uint8_t *p) {
  uint32_t w[64], a[8];
  for (int i = 0; i < 16; i++)
    w[i] = (uint32_t)p[4 * i] << 24 | (uint32_t)p[4 * i + 1] << 16 | (uint32_t)p[4 * i + 2] << 8 | p[4 * i + 3];
  for (int i = 16; i < 64; i++) {
    uint32_t s0 = ror(w[i - 15], 7) ^ ror(w[i - 15], 18) ^ (w[i - 15] >> 3);
    uint32_t s1 = ror(w[i - 2], 17) ^ ror(w[i - 2], 19) ^ (w[i - 2] >> 10);
    w[i] = w[i - 16] + s0 + w[i - 7] + s1;
  }
  memcpy(a, s->h, sizeof a);
  for (int i = 0; i < 64; i++) {
    uint32_t S1 = ror(a[4], 6) ^ ror(a[4], 11) ^ ror(a[4], 25);
    uint32_t ch = (a[4] & a[5]) ^ (~a[4] & a[6]);
    uint32_t t1 = a[7] + S1 + ch + K256[i] + w[i];
    uint32_t S0 = ror(a[0], 2) ^ ror(a[0], 13) ^ ror(a[0], 22);
    uint32_t mj = (a[0] & a[1]) ^ (a[0] & a[2]) ^ (a[1] & a[2]);
    uint32_t t2 = S0 + mj;
    memmove(a + 1, a, 7 * sizeof a[0]);
    a[4] += t1;
    a[0] = t1 + t2;
  }
  for (int i = 0; i < 8; i++) s->h[i] += a[i];
}

static void sha_init(sha256 *s) {
  static const uint32_t h0[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  memcpy(s->h, h0, sizeof h0);
  s->fill = 0;
  s->bits = 0;
}

static void sha_add(sha256 *s, const void *data, size_t n) {
  const uint8_t *p = data;
  s->bits += (uint64_t)n * 8;
  while (n) {
    size_t k = 64 - s->fill < n ? 64 - s->fill : n;
    memcpy(s->buf + s->fill, p, k);
    s->fill += k;
    p += k;
    n -= k;
    if (s->fill == 64) {
      sha_block(s, s->buf);
      s->fill = 0;
    }
  }
}

static void sha_hex(sha256 *s, char hex[65]) {
  uint64_t bits = s->bits;
  uint8_t pad = 0x80, z = 0, len[8];
  sha_add(s, &pad, 1);
  while (s->fill != 56) sha_add(s, &z, 1);
  for (int i = 0; i < 8; i++) len[i] = (uint8_t)(bits >> (56 - 8 * i));
  sha_add(s, len, 8);
  for (int i = 0; i < 8; i++) snprintf(hex + 8 * i, 9, "%08x", s->h[i]);
}

/* ---------- a LAZ file and its chunks ---------- */
typedef struct {
  uint64_t offset, bytes, points;
} chunk;

typedef struct {
  const char *name;
  uint8_t *file;
  size_t size;
  ih_las_header h;
  ih_laz_vlr v;
  chunk *chunks;
  size_t n_chunks;
  size_t rs;
} lazfile;

static int read_chunk_table(lazfile *f) {
  uint64_t pd = f->h.offset_to_point_data;
  if (pd + 8 > f->size) return -1;
  uint64_t table = ih_le64(f->file + pd);
  if (table + 8 > f->size || table < pd + 8) return -1;
  if (ih_le32(f->file + table) != 0) return -1;
  uint32_t n = ih_le32(f->file + table + 4);
  f->chunks = calloc(n ? n : 1, sizeof *f->chunks);
  f->n_chunks = n;
  ih_arith_decoder d;
  ih__arith_init(&d, f->file + table + 8, f->size - table - 8);
  ih_int_decompressor ic;
  if (ih__intdec_init(&ic, 32, 2, 8, 0)) return -1;
  int variable = f->v.chunk_size == IH_LAZ_VARIABLE_CHUNK;
  uint32_t prev_pts = 0, prev_bytes = 0;
  uint64_t at = pd + 8, total = 0;
  for (uint32_t i = 0; i < n; i++) {
    uint32_t pts;
    if (variable) {
      pts = (uint32_t)ih__intdec_decompress(&ic, &d, (int32_t)prev_pts, 0);
      prev_pts = pts;
    } else {
      uint64_t left = f->h.point_count - total;
      pts = left < f->v.chunk_size ? (uint32_t)left : f->v.chunk_size;
    }
    uint32_t bytes = (uint32_t)ih__intdec_decompress(&ic, &d, (int32_t)prev_bytes, 1);
    prev_bytes = bytes;
    f->chunks[i] = (chunk){at, bytes, pts};
    at += bytes;
    total += pts;
  }
  ih__intdec_free(&ic);
  if (at > table || total != f->h.point_count) return -1;
  return 0;
}

static int lazfile_open(const char *dir, const char *name, lazfile *f) {
  memset(f, 0, sizeof *f);
  f->name = name;
  char path[1024];
  snprintf(path, sizeof path, "%s/data/lidar/%s", dir, name);
  FILE *fp = fopen(path, "rb");
  if (!fp) return -1;
  fseek(fp, 0, SEEK_END);
  f->size = (size_t)ftell(fp);
  fseek(fp, 0, SEEK_SET);
  f->file = malloc(f->size);
  if (fread(f->file, 1, f->size, fp) != f->size) {
    fclose(fp);
    return -1;
  }
  fclose(fp);
  ih_error err = {0};
  if (ih__las_header_parse(f->file, f->size, name, &f->h, &err)) {
    fprintf(stderr, "%s\n", err.message);
    return -1;
  }
  const ih_vlr *vl = ih_las_find_vlr(&f->h, "laszip encoded", 22204);
  if (!vl || ih__laz_vlr_parse(vl->data, vl->length, &f->v, &err)) return -1;
  f->rs = ih__laz_record_size(&f->v);
  return read_chunk_table(f);
}

static void lazfile_close(lazfile *f) {
  ih__las_header_free(&f->h);
  free(f->chunks);
  free(f->file);
}

static double thread_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Decode chunks [0, max_chunks) into out (their points × rs). 0 on success. */
static int decode_chunks(lazfile *f, unsigned skip, uint8_t *out, size_t max_chunks, double *cpu) {
  ih_error err = {0};
  ih_laz_layered *l;
  if (ih__laz_layered_new(&f->v, skip, &l, &err)) {
    fprintf(stderr, "%s: create: %s\n", f->name, err.message);
    return -1;
  }
  double t0 = thread_cpu();
  int rc = 0;
  for (size_t c = 0; c < f->n_chunks && c < max_chunks && !rc; c++) {
    const chunk *k = &f->chunks[c];
    if (ih__laz_layered_begin(l, f->file + k->offset, (size_t)k->bytes, k->points, &err) ||
        ih__laz_layered_decode(l, out, (size_t)k->points, &err)) {
      fprintf(stderr, "%s: chunk %zu: %s\n", f->name, c, err.message);
      rc = -1;
    }
    out += k->points * f->rs;
  }
  if (cpu) *cpu = thread_cpu() - t0;
  ih__laz_layered_free(l);
  return rc;
}

static uint64_t points_in(const lazfile *f, size_t max_chunks) {
  uint64_t n = 0;
  for (size_t c = 0; c < f->n_chunks && c < max_chunks; c++) n += f->chunks[c].points;
  return n;
}

/* As src/cli/cmd_points.c. */
static int scale_decimals(double scale) {
  for (int d = 0; d <= 10; d++) {
    double v = scale * pow(10.0, d);
    if (fabs(v - nearbyint(v)) < 1e-6) return d;
  }
  return 10;
}

static int cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static void text_sha(const lazfile *f, const uint8_t *recs, uint64_t n, int sorted, char hex[65]) {
  int dx = scale_decimals(f->h.scale[0]), dy = scale_decimals(f->h.scale[1]),
      dz = scale_decimals(f->h.scale[2]);
  sha256 s;
  sha_init(&s);
  char **lines = sorted ? malloc(n * sizeof *lines) : NULL;
  char line[256];
  for (uint64_t i = 0; i < n; i++) {
    ih_point p;
    ih_las_point_decode(&f->h, recs + i * f->rs, &p);
    int len = snprintf(line, sizeof line, "%.*f %.*f %.*f %u %u %u\n", dx, p.x, dy, p.y, dz, p.z,
                       p.classification, p.intensity, p.return_number);
    if (sorted) {
      line[len - 1] = 0;
      lines[i] = strdup(line);
    } else {
      sha_add(&s, line, (size_t)len);
    }
  }
  if (sorted) {
    qsort(lines, n, sizeof *lines, cmp_str);
    for (uint64_t i = 0; i < n; i++) {
      sha_add(&s, lines[i], strlen(lines[i]));
      sha_add(&s, "\n", 1);
      free(lines[i]);
    }
    free(lines);
  }
  sha_hex(&s, hex);
}

/* The expected sha256 and order of a file, from EXPECTED.tsv. */
static int expected(const char *dir, const char *name, char sha[65], int *sorted) {
  char path[1024], line[4096];
  snprintf(path, sizeof path, "%s/data/lidar/EXPECTED.tsv", dir);
  FILE *fp = fopen(path, "r");
  if (!fp) return -1;
  int found = -1;
  while (fgets(line, sizeof line, fp)) {
    char *file = strtok(line, "\t"), *order = strtok(NULL, "\t"), *h = strtok(NULL, "\t");
    if (file && order && h && !strcmp(file, name) && strlen(h) == 64) {
      memcpy(sha, h, 65);
      *sorted = !strcmp(order, "sorted");
      found = 0;
      break;
    }
  }
  fclose(fp);
  return found;
}

/* ---------- the checks ---------- */

static void check_reference(const char *dir, const char *name) {
  lazfile f;
  int ok = lazfile_open(dir, name, &f) == 0;
  CHECK_MSG(ok, "%s: open / chunk table", name);
  if (!ok) return;
  CHECK(f.v.compressor == IH_LAZ_COMPRESSOR_LAYERED_CHUNKED);
  /* The layers fill each chunk exactly (no slack in the writers' output). */
  uint64_t n = f.h.point_count;
  uint8_t *recs = malloc(n * f.rs);
  double cpu = 0;
  int rc = decode_chunks(&f, 0, recs, SIZE_MAX, &cpu);
  CHECK_MSG(rc == 0, "%s decodes", name);
  if (rc == 0) {
    char want[65], got[65];
    int sorted = 0;
    CHECK_MSG(expected(dir, name, want, &sorted) == 0, "%s in EXPECTED.tsv", name);
    text_sha(&f, recs, n, sorted, got);
    CHECK_MSG(!strcmp(got, want), "%s: text sha256 %s, expected %s", name, got, want);
    printf("%s: %" PRIu64 " points, %zu chunks, %.3f s CPU, %.2f M points/s\n", name, n, f.n_chunks,
           cpu, n / cpu / 1e6);
  }
  free(recs);
  lazfile_close(&f);
}

/* Decoding a chunk in pieces gives what one call gives. */
static void check_pieces(const char *dir) {
  lazfile f;
  if (lazfile_open(dir, "laspy_simple.copc.laz", &f)) {
    CHECK(!"open laspy_simple.copc.laz");
    return;
  }
  /* the biggest chunk */
  size_t big = 0;
  for (size_t c = 1; c < f.n_chunks; c++)
    if (f.chunks[c].points > f.chunks[big].points) big = c;
  const chunk *k = &f.chunks[big];
  size_t np = (size_t)k->points;
  uint8_t *a = malloc(np * f.rs), *b = malloc(np * f.rs);
  ih_error err = {0};
  ih_laz_layered *l;
  CHECK(ih__laz_layered_new(&f.v, 0, &l, &err) == IH_OK);
  CHECK(ih__laz_layered_begin(l, f.file + k->offset, k->bytes, np, &err) == IH_OK);
  CHECK(ih__laz_layered_decode(l, a, np, &err) == IH_OK);
  CHECK(ih__laz_layered_begin(l, f.file + k->offset, k->bytes, np, &err) == IH_OK);
  size_t done = 0, step[] = {1, 1, 7, 300, 255, 257};
  for (int i = 0; done < np; i++) {
    size_t s = i < 6 ? step[i] : 1000;
    if (s > np - done) s = np - done;
    CHECK(ih__laz_layered_decode(l, b + done * f.rs, s, &err) == IH_OK);
    done += s;
  }
  CHECK_MSG(!memcmp(a, b, np * f.rs), "chunk %zu decoded in pieces differs", big);
  /* asking for more than the chunk holds */
  CHECK(ih__laz_layered_decode(l, b, 1, &err) == IH_ERR_ARG);
  ih__laz_layered_free(l);
  free(a);
  free(b);
  lazfile_close(&f);
}

/* The bytes IH_SKIP_* bit `bit` zeroes, as a mask over a record of file f. */
static void skip_mask(const lazfile *f, unsigned bit, uint8_t *mask) {
  memset(mask, 0, f->rs);
  size_t off = 0;
  for (unsigned i = 0; i < f->v.num_items; i++) {
    const ih_laz_item *it = &f->v.items[i];
    uint8_t *m = mask + off;
    switch (it->type) {
      case IH_LAZ_ITEM_POINT14:
        if (bit == IH_SKIP_INTENSITY) m[12] = m[13] = 0xFF;
        if (bit == IH_SKIP_CLASSIFICATION) m[15] = 0xCF, m[16] = 0xFF;
        if (bit == IH_SKIP_USER_DATA) m[17] = 0xFF;
        if (bit == IH_SKIP_SCAN_ANGLE) m[18] = m[19] = 0xFF;
        if (bit == IH_SKIP_POINT_SOURCE) m[20] = m[21] = 0xFF;
        if (bit == IH_SKIP_GPS_TIME) memset(m + 22, 0xFF, 8);
        break;
      case IH_LAZ_ITEM_RGB14:
        if (bit == IH_SKIP_RGB) memset(m, 0xFF, 6);
        break;
      case IH_LAZ_ITEM_RGBNIR14:
        if (bit == IH_SKIP_RGB) memset(m, 0xFF, 6);
        if (bit == IH_SKIP_NIR) memset(m + 6, 0xFF, 2);
        break;
      case IH_LAZ_ITEM_BYTE14:
        if (bit == IH_SKIP_EXTRA_BYTES) memset(m, 0xFF, it->size);
        break;
      case IH_LAZ_ITEM_WAVEPACKET14:
        if (bit == IH_SKIP_WAVEPACKET) memset(m, 0xFF, it->size);
        break;
    }
    off += it->size;
  }
}

static void check_skips(const char *dir, const char *name, size_t max_chunks) {
  lazfile f;
  if (lazfile_open(dir, name, &f)) {
    CHECK_MSG(0, "open %s", name);
    return;
  }
  uint64_t n = points_in(&f, max_chunks);
  uint8_t *full = malloc(n * f.rs), *part = malloc(n * f.rs), *mask = malloc(f.rs),
          *all = calloc(f.rs, 1);
  CHECK(decode_chunks(&f, 0, full, max_chunks, NULL) == 0);
  unsigned every = 0;
  for (unsigned bit = 1; bit <= IH_SKIP_WAVEPACKET; bit <<= 1) {
    every |= bit;
    skip_mask(&f, bit, mask);
    for (size_t j = 0; j < f.rs; j++) all[j] |= mask[j];
    int nonzero_before = 0;
    for (size_t j = 0; j < f.rs; j++) nonzero_before |= mask[j];
    CHECK(decode_chunks(&f, bit, part, max_chunks, NULL) == 0);
    size_t bad = 0, field_was_set = 0;
    for (uint64_t i = 0; i < n; i++)
      for (size_t j = 0; j < f.rs; j++) {
        uint8_t fb = full[i * f.rs + j], pb = part[i * f.rs + j];
        if (pb != (uint8_t)(fb & ~mask[j])) bad++;
        if (fb & mask[j]) field_was_set = 1;
      }
    CHECK_MSG(bad == 0, "%s: skip bit 0x%x: %zu bytes differ from the full decode with the field zeroed",
              name, bit, bad);
    (void)nonzero_before;
    (void)field_was_set;
  }
  /* everything skipped at once, and timing */
  double t_full = 1e9, t_skip = 1e9, t;
  for (int r = 0; r < 2; r++) {
    CHECK(decode_chunks(&f, 0, full, max_chunks, &t) == 0);
    if (t < t_full) t_full = t;
    CHECK(decode_chunks(&f, every, part, max_chunks, &t) == 0);
    if (t < t_skip) t_skip = t;
  }
  size_t bad = 0;
  for (uint64_t i = 0; i < n; i++)
    for (size_t j = 0; j < f.rs; j++)
      if (part[i * f.rs + j] != (uint8_t)(full[i * f.rs + j] & ~all[j])) bad++;
  CHECK_MSG(bad == 0, "%s: all skipped: %zu bytes differ", name, bad);
  CHECK_MSG(t_skip < t_full, "%s: skipping everything (%.3f s) is not faster than the full decode (%.3f s)",
            name, t_skip, t_full);
  printf("%s (%" PRIu64 " points): full %.3f s (%.2f M/s), all skippable layers skipped %.3f s (%.2f M/s)\n",
         name, n, t_full, n / t_full / 1e6, t_skip, n / t_skip / 1e6);
  free(full);
  free(part);
  free(mask);
  free(all);
  lazfile_close(&f);
}

/* A file's fields that the skip test covers must actually vary, or the test proves
 * nothing: check the extra-bytes file has non-zero GPS, intensity, RGB, NIR, bytes. */
static void check_fields_present(const char *dir) {
  lazfile f;
  if (lazfile_open(dir, "pdal_las_with_several_extra_byte_bloc.laz", &f)) return;
  uint64_t n = points_in(&f, 1);
  uint8_t *recs = malloc(n * f.rs);
  CHECK(decode_chunks(&f, 0, recs, 1, NULL) == 0);
  unsigned bits[] = {IH_SKIP_INTENSITY, IH_SKIP_CLASSIFICATION, IH_SKIP_GPS_TIME, IH_SKIP_RGB,
                     IH_SKIP_NIR, IH_SKIP_EXTRA_BYTES, IH_SKIP_POINT_SOURCE};
  uint8_t *mask = malloc(f.rs);
  for (size_t b = 0; b < sizeof bits / sizeof bits[0]; b++) {
    skip_mask(&f, bits[b], mask);
    int set = 0;
    for (uint64_t i = 0; i < n && !set; i++)
      for (size_t j = 0; j < f.rs; j++) set |= recs[i * f.rs + j] & mask[j];
    CHECK_MSG(set, "field of skip bit 0x%x is all zero in the first chunk", bits[b]);
  }
  free(mask);
  free(recs);
  lazfile_close(&f);
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void) {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return (uint32_t)(rng_state >> 16);
}

/* Decode one (possibly damaged) chunk; returns the status. Never crashes (ASan). */
static ih_status try_chunk(const ih_laz_vlr *v, const uint8_t *data, size_t len, uint64_t np,
                           uint8_t *out, ih_error *err) {
  ih_laz_layered *l;
  ih_status st = ih__laz_layered_new(v, 0, &l, err);
  if (st) return st;
  st = ih__laz_layered_begin(l, data, len, np, err);
  if (!st) st = ih__laz_layered_decode(l, out, (size_t)np, err);
  ih__laz_layered_free(l);
  return st;
}

static void check_corruption(const char *dir, const char *name, int iters) {
  lazfile f;
  if (lazfile_open(dir, name, &f)) {
    CHECK_MSG(0, "open %s", name);
    return;
  }
  const chunk *k = &f.chunks[0];
  size_t len = (size_t)k->bytes, np = (size_t)k->points;
  uint8_t *out = malloc(np * f.rs);
  ih_error err = {0};
  /* the layers fill the chunk exactly */
  size_t nl = 0;
  for (unsigned i = 0; i < f.v.num_items; i++)
    nl += f.v.items[i].type == IH_LAZ_ITEM_POINT14 ? 9 : f.v.items[i].type == IH_LAZ_ITEM_RGBNIR14 ? 2
          : f.v.items[i].type == IH_LAZ_ITEM_BYTE14 ? f.v.items[i].size : 1;
  uint64_t sum = f.rs + 4 + 4 * nl;
  for (size_t j = 0; j < nl; j++) sum += ih_le32(f.file + k->offset + f.rs + 4 + 4 * j);
  CHECK_MSG(sum == len, "%s chunk 0: layers sum to %" PRIu64 " of %zu bytes", name, sum, len);

  /* every truncation fails at begin, with a message naming the layer */
  uint8_t *copy = malloc(len);
  memcpy(copy, f.file + k->offset, len);
  for (int t = 0; t < 40; t++) {
    size_t cut = t < 8 ? (size_t)t : rnd() % len;
    uint8_t *tr = malloc(cut ? cut : 1); /* exact size: ASan catches any over-read */
    memcpy(tr, copy, cut);
    ih_status st = try_chunk(&f.v, tr, cut, np, out, &err);
    CHECK_MSG(st == IH_ERR_FORMAT, "%s truncated to %zu of %zu bytes: status %d", name, cut, len, st);
    free(tr);
  }
  printf("truncated: %s\n", err.message);
  /* a count field that disagrees */
  CHECK(try_chunk(&f.v, copy, len, np + 1, out, &err) == IH_ERR_FORMAT);
  printf("count: %s\n", err.message);
  CHECK(try_chunk(&f.v, copy, len, np, out, &err) == IH_OK);
  /* the XY layer cut short (sizes rewritten, so begin accepts it): decoding overruns */
  {
    uint8_t *c2 = malloc(len);
    memcpy(c2, copy, len);
    uint32_t xy = ih_le32(c2 + f.rs + 4);
    uint32_t newxy = 16;
    c2[f.rs + 4] = (uint8_t)newxy;
    c2[f.rs + 5] = c2[f.rs + 6] = c2[f.rs + 7] = 0;
    /* give the freed bytes to the last layer so the total still fits */
    size_t last = f.rs + 4 + 4 * nl - 4;
    uint32_t lastn = ih_le32(c2 + last) + (xy - newxy);
    for (int b = 0; b < 4; b++) c2[last + b] = (uint8_t)(lastn >> (8 * b));
    ih_status st = try_chunk(&f.v, c2, len, np, out, &err);
    CHECK_MSG(st == IH_ERR_FORMAT, "%s: XY layer cut to 16 bytes: status %d", name, st);
    printf("XY cut: %s\n", err.message);
    free(c2);
  }
  /* random damage to the layer bytes: any status, no crash, no out-of-bounds read */
  int failed = 0;
  for (int t = 0; t < iters; t++) {
    uint8_t *c2 = malloc(len);
    memcpy(c2, copy, len);
    int flips = 1 + (int)(rnd() % 8);
    for (int i = 0; i < flips; i++) {
      size_t at = f.rs + 4 + 4 * nl + rnd() % (len - f.rs - 4 - 4 * nl);
      c2[at] ^= (uint8_t)(1 + rnd() % 255);
    }
    ih_status st = try_chunk(&f.v, c2, len, np, out, &err);
    CHECK(st == IH_OK || st == IH_ERR_FORMAT);
    failed += st != IH_OK;
    free(c2);
  }
  /* random garbage everywhere after the first point, layer table included */
  for (int t = 0; t < iters; t++) {
    uint8_t *c2 = malloc(len);
    memcpy(c2, copy, len);
    for (size_t i = f.rs + 4; i < len; i++)
      if (rnd() % 4 == 0) c2[i] = (uint8_t)rnd();
    ih_status st = try_chunk(&f.v, c2, len, np, out, &err);
    CHECK(st == IH_OK || st == IH_ERR_FORMAT);
    free(c2);
  }
  printf("%s: %d of %d damaged chunks reported as corrupt\n", name, failed, iters);
  free(copy);
  free(out);
  lazfile_close(&f);
}


/* ---------- round trip through the test encoder (laz_test_encoder.h) ---------- */

static void st32(uint8_t *p, uint32_t v) {
  for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> (8 * i));
}

/* Synthetic points for layout lay: several scanner channels switching back and forth,
 * interleaved GPS sequences with jumps, odd returns, flags, colours; chunk c varies
 * what stays constant (0-byte layers). */
static void synth(const tlayout *lay, size_t rs, uint8_t *recs, size_t n, int c) {
  struct {
    int32_t x, y, z;
    uint64_t t;
    int32_t dt;
  } ch[4];
  for (int k = 0; k < 4; k++) {
    ch[k].x = 100000 * k + (int32_t)(rnd() % 1000);
    ch[k].y = -50000 + 7000 * k;
    ch[k].z = 2000 + k;
    double t0 = 123456.75 + 1000.0 * k;
    memcpy(&ch[k].t, &t0, 8);
    ch[k].dt = 1000 + (int32_t)(rnd() % 500);
  }
  unsigned chan = c == 0 ? 2 : (unsigned)(c % 4), n_ret = 1, r = 1;
  uint32_t intensity = 300, cls = 2, flags = 0, user = 7, src = 11;
  int32_t sa = -1200;
  uint16_t rgb[4] = {1000, 2000, 3000, 4000};
  uint8_t eb0 = 42, eb1 = 0;
  for (size_t i = 0; i < n; i++) {
    uint8_t *o = recs + i * rs;
    uint32_t u = rnd();
    if (u % 17 == 0) chan = (chan + 1 + rnd() % 3) & 3;     /* channel switch */
    if (c == 2 && i % 50 < 25) chan = (unsigned)(i / 50) & 3; /* long runs */
    if (r >= n_ret || u % 5 == 0) {                         /* a new pulse */
      n_ret = 1 + rnd() % 5;
      if (u % 97 == 0) n_ret = 8 + rnd() % 8;               /* many returns */
      if (u % 89 == 0) n_ret = 0;                           /* invalid, occurs in files */
      r = 1;
      if (u % 83 == 0) r = rnd() % 16;
      uint32_t g = rnd() % 100;
      if (g < 70) ch[chan].t += (uint64_t)(int64_t)ch[chan].dt;
      else if (g < 80) ch[chan].t += (uint64_t)(int64_t)ch[chan].dt * (2 + rnd() % 600);
      else if (g < 85) ch[chan].t -= (uint64_t)(int64_t)ch[chan].dt * (1 + rnd() % 12);
      else if (g < 90) ch[chan].t += (uint64_t)1 << (33 + rnd() % 8); /* huge jump */
      else if (g < 93) ch[chan].t -= (uint64_t)1 << (33 + rnd() % 4);
      else if (g < 96) ch[chan].t += rnd() % 3;
      else ch[chan].dt = 1 + (int32_t)(rnd() % 100000);
    } else {
      r++;
      if (u % 31 == 0) r = (r + 3) & 15;
    }
    ch[chan].x += (int32_t)(rnd() % 401) - 200;
    ch[chan].y += (int32_t)(rnd() % 41) - 20;
    ch[chan].z += (int32_t)(rnd() % 21) - 10;
    if (u % 1009 == 0) ch[chan].x += 10000000;
    if (c != 1) intensity = (intensity + rnd() % 64) & 0xFFFF;
    if (rnd() % 9 == 0) cls = rnd() % 5 == 0 ? rnd() % 256 : 1 + rnd() % 6;
    if (rnd() % 13 == 0) flags = rnd() % 64;
    if (rnd() % 7 == 0) sa = (int32_t)(rnd() % 60001) - 30000;
    if (c != 1 && rnd() % 11 == 0) user = rnd() % 256;
    if (rnd() % 300 == 0) src = rnd() % 65536;
    st32(o, (uint32_t)ch[chan].x);
    st32(o + 4, (uint32_t)ch[chan].y);
    st32(o + 8, (uint32_t)ch[chan].z);
    o[12] = (uint8_t)intensity, o[13] = (uint8_t)(intensity >> 8);
    o[14] = (uint8_t)(r | n_ret << 4);
    o[15] = (uint8_t)((flags & 15) | chan << 4 | ((flags >> 4) & 3) << 6);
    o[16] = (uint8_t)cls;
    o[17] = (uint8_t)user;
    o[18] = (uint8_t)sa, o[19] = (uint8_t)((uint32_t)sa >> 8);
    o[20] = (uint8_t)src, o[21] = (uint8_t)(src >> 8);
    st32(o + 22, (uint32_t)ch[chan].t);
    st32(o + 26, (uint32_t)(ch[chan].t >> 32));
    size_t off = 30;
    for (unsigned it = 1; it < lay->n_items; it++) {
      const ih_laz_item *item = &lay->items[it];
      if (item->type == IH_LAZ_ITEM_WAVEPACKET14) {
        uint8_t *w = o + off;
        uint64_t wo = i ? (uint64_t)ih_le32(w - rs + 1) | (uint64_t)ih_le32(w - rs + 5) << 32 : 60000;
        uint32_t wsize = i ? ih_le32(w - rs + 9) : 256, g = rnd() % 10;
        if (g < 3) wo += wsize;
        else if (g < 5) wo += (uint64_t)(int64_t)(int32_t)(rnd() % 100000 - 50000);
        else if (g == 5) wo += (uint64_t)1 << (32 + rnd() % 20);
        if (rnd() % 5 == 0) wsize = 64 + rnd() % 1000;
        w[0] = (uint8_t)(1 + (rnd() % 7 == 0));
        st32(w + 1, (uint32_t)wo);
        st32(w + 5, (uint32_t)(wo >> 32));
        st32(w + 9, wsize);
        for (int k = 0; k < 4; k++) st32(w + 13 + 4 * k, rnd() % 4 ? ih_le32(i ? w - rs + 13 + 4 * k : w) : rnd());
      } else if (item->type == IH_LAZ_ITEM_BYTE14) {
        if (rnd() % 3 == 0) eb1 = (uint8_t)rnd();
        for (unsigned b = 0; b < item->size; b++) o[off + b] = b == 0 ? eb0 : (uint8_t)(eb1 + b);
      } else {
        int grey = rnd() % 4 == 0;
        for (int k = 0; k < 4; k++) {
          if (rnd() % 3 == 0) rgb[k] = (uint16_t)(rgb[k] + (rnd() % 2 ? rnd() % 300 : (uint16_t)-(int)(rnd() % 300)));
          if (c == 1 && k == 3) rgb[3] = 555; /* NIR constant in chunk 1 */
        }
        for (int k = 0; k < 3; k++) {
          uint16_t v = grey ? rgb[0] : rgb[k];
          o[off + 2 * k] = (uint8_t)v, o[off + 2 * k + 1] = (uint8_t)(v >> 8);
        }
        if (item->type == IH_LAZ_ITEM_RGBNIR14) o[off + 6] = (uint8_t)rgb[3], o[off + 7] = (uint8_t)(rgb[3] >> 8);
      }
      off += item->size;
    }
  }
}

static void check_roundtrip(unsigned version, unsigned n_items, const ih_laz_item *extra) {
  tlayout lay = {0};
  lay.n_items = n_items;
  lay.items[0] = (ih_laz_item){IH_LAZ_ITEM_POINT14, 30, (uint16_t)version};
  for (unsigned i = 1; i < n_items; i++) {
    lay.items[i] = extra[i - 1];
    lay.items[i].version = (uint16_t)version;
  }
  ih_laz_vlr v = {0};
  v.compressor = IH_LAZ_COMPRESSOR_LAYERED_CHUNKED;
  v.chunk_size = 5000;
  v.num_items = (uint16_t)n_items;
  memcpy(v.items, lay.items, sizeof lay.items[0] * n_items);
  size_t rs = ih__laz_record_size(&v);
  const size_t sizes[] = {5000, 1, 2, 3000, 777};
  ih_error err = {0};
  ih_laz_layered *full, *skipped;
  CHECK(ih__laz_layered_new(&v, 0, &full, &err) == IH_OK);
  unsigned every = 0x3FF;
  CHECK(ih__laz_layered_new(&v, every, &skipped, &err) == IH_OK);
  uint8_t *mask = calloc(rs, 1), *m1 = malloc(rs);
  lazfile fake = {0};
  fake.v = v;
  fake.rs = rs;
  for (unsigned bit = 1; bit <= IH_SKIP_WAVEPACKET; bit <<= 1) {
    skip_mask(&fake, bit, m1);
    for (size_t j = 0; j < rs; j++) mask[j] |= m1[j];
  }
  tbuf chunk = {0};
  size_t bad_total = 0, bad_skip = 0, checked = 0;
  for (int c = 0; c < 5; c++) {
    size_t n = sizes[c];
    uint8_t *recs = malloc(n * rs), *out = malloc(n * rs);
    synth(&lay, rs, recs, n, c);
    t_encode_chunk(&lay, recs, n, &chunk);
    ih_status st = ih__laz_layered_begin(full, chunk.p, chunk.n, n, &err);
    if (!st) st = ih__laz_layered_decode(full, out, n, &err);
    CHECK_MSG(st == IH_OK, "v%u round trip chunk %d: %s", version, c, err.message);
    size_t bad = 0, first_bad = SIZE_MAX;
    for (size_t i = 0; i < n * rs; i++)
      if (out[i] != recs[i]) {
        bad++;
        if (first_bad == SIZE_MAX) first_bad = i;
      }
    if (bad)
      fprintf(stderr, "v%u items %u chunk %d: %zu bytes differ, first at point %zu byte %zu\n", version,
              n_items, c, bad, first_bad / rs, first_bad % rs);
    bad_total += bad;
    st = ih__laz_layered_begin(skipped, chunk.p, chunk.n, n, &err);
    if (!st) st = ih__laz_layered_decode(skipped, out, n, &err);
    CHECK(st == IH_OK);
    for (size_t i = 0; i < n; i++)
      for (size_t j = 0; j < rs; j++)
        if (out[i * rs + j] != (uint8_t)(recs[i * rs + j] & ~mask[j])) bad_skip++;
    checked += n;
    free(recs);
    free(out);
  }
  CHECK_MSG(bad_total == 0, "v%u, %u items: round trip differs in %zu bytes", version, n_items, bad_total);
  CHECK_MSG(bad_skip == 0, "v%u, %u items: skipped round trip differs in %zu bytes", version, n_items, bad_skip);
  printf("round trip v%u, items POINT14", version);
  for (unsigned i = 1; i < n_items; i++) printf(" + type %u", lay.items[i].type);
  printf(": %zu points in 5 chunks through one decoder\n", checked);
  free(chunk.p);
  free(mask);
  free(m1);
  ih__laz_layered_free(full);
  ih__laz_layered_free(skipped);
}

static void check_create_errors(void) {
  ih_laz_vlr v = {0};
  ih_error err = {0};
  ih_laz_layered *l = NULL;
  v.compressor = IH_LAZ_COMPRESSOR_LAYERED_CHUNKED;
  v.num_items = 1;
  v.items[0] = (ih_laz_item){IH_LAZ_ITEM_POINT10, 20, 2};
  CHECK(ih__laz_layered_new(&v, 0, &l, &err) == IH_ERR_UNSUPPORTED && !l);
  v.items[0] = (ih_laz_item){IH_LAZ_ITEM_POINT14, 30, 2};
  CHECK(ih__laz_layered_new(&v, 0, &l, &err) == IH_ERR_UNSUPPORTED && !l);
  v.num_items = 2;
  v.items[0] = (ih_laz_item){IH_LAZ_ITEM_POINT14, 30, 3};
  v.items[1] = (ih_laz_item){IH_LAZ_ITEM_RGB12, 6, 2};
  CHECK(ih__laz_layered_new(&v, 0, &l, &err) == IH_ERR_UNSUPPORTED && !l);
  v.items[1] = (ih_laz_item){IH_LAZ_ITEM_WAVEPACKET14, 29, 4};
  CHECK(ih__laz_layered_new(&v, 0, &l, &err) == IH_OK && l);
  ih__laz_layered_free(l);
  /* zero points: begin accepts any bytes, decode of 0 works, of 1 fails */
  v.num_items = 1;
  CHECK(ih__laz_layered_new(&v, 0, &l, &err) == IH_OK);
  uint8_t out[30];
  CHECK(ih__laz_layered_begin(l, NULL, 0, 0, &err) == IH_OK);
  CHECK(ih__laz_layered_decode(l, out, 0, &err) == IH_OK);
  CHECK(ih__laz_layered_decode(l, out, 1, &err) == IH_ERR_ARG);
  /* a one-point chunk: the first point raw, then the count and 9 empty layers */
  uint8_t one[30 + 4 + 36] = {0};
  for (int i = 0; i < 30; i++) one[i] = (uint8_t)(i * 37 + 1);
  one[30] = 1;
  CHECK(ih__laz_layered_begin(l, one, sizeof one, 1, &err) == IH_OK);
  CHECK(ih__laz_layered_decode(l, out, 1, &err) == IH_OK);
  CHECK(!memcmp(out, one, 30));
  ih__laz_layered_free(l);
}

int main(void) {
  const char *dir = check_shared();
  check_create_errors();
  {
    const ih_laz_item rgbnir_bytes[] = {{IH_LAZ_ITEM_RGBNIR14, 8, 3}, {IH_LAZ_ITEM_BYTE14, 2, 3}};
    const ih_laz_item rgb[] = {{IH_LAZ_ITEM_RGB14, 6, 3}};
    const ih_laz_item wave[] = {{IH_LAZ_ITEM_WAVEPACKET14, 29, 3}, {IH_LAZ_ITEM_BYTE14, 1, 3}};
    for (unsigned ver = 3; ver <= 4; ver++) {
      check_roundtrip(ver, 1, NULL);
      check_roundtrip(ver, 2, rgb);
      check_roundtrip(ver, 3, rgbnir_bytes);
      check_roundtrip(ver, 3, wave);
    }
  }
  check_reference(dir, "laspy_1_4_w_evlr.laz");
  check_reference(dir, "pdal_las_with_several_extra_byte_bloc.laz");
  check_reference(dir, "laspy_simple.copc.laz");
  check_reference(dir, "pdal_lone-star.copc.laz");
  check_pieces(dir);
  check_fields_present(dir);
  check_skips(dir, "pdal_las_with_several_extra_byte_bloc.laz", 3);
  check_skips(dir, "laspy_simple.copc.laz", SIZE_MAX);
  check_corruption(dir, "laspy_1_4_w_evlr.laz", 60);
  check_corruption(dir, "laspy_simple.copc.laz", 60);
  check_corruption(dir, "pdal_las_with_several_extra_byte_bloc.laz", 6);
  return check_summary();
}
