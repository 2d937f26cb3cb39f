/* tests/unit/test_laz_roundtrip.c: the LAZ item versions that no shared file holds
 * (GPSTIME11 v1, RGB12 v1, BYTE v1 and v2) decode what LASzip's writers encode.
 *
 * The writers are ported here, for this test only, from LASzip 3.4's
 * laswriteitemcompressed_v1.cpp / _v2.cpp (LASwriteItemCompressed_GPSTIME11_v1,
 * _RGB12_v1, _BYTE_v1, _BYTE_v2), on the encoder port of laz_test_encoder.h. Random but
 * lidar-like item sequences (regular GPS ticks with repeats, multiples, jumps of more
 * than 32 bits and negative steps; slowly varying colours; extra bytes that are
 * constant, walking or noise) are encoded as chunks of several lengths (the first
 * item raw, as in a LAZ chunk) and decoded with the library's item decompressors,
 * reusing one decompressor across chunks (each chunk restarts the models). The items
 * verified against real files (POINT10 v1/v2, GPSTIME11 v2, RGB12 v2) are in
 * test_laz_items.c.
 */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "unit/test_util.h"
#include "laz_test_encoder.h"
#include "lidar/laz/laz_items.h"

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static uint32_t below(uint32_t n) { return (uint32_t)(test_xorshift64(&rng) % n); }
static uint64_t ih_le64_test(const uint8_t *p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; i--) v = (v << 8) | p[i];
  return v;
}

/* ---- writers (LASzip) ---- */

typedef struct gps_writer {
  ih_arith_model m_multi, m_0diff;
  intenc ic;
  uint64_t last;
  int32_t last_diff, extreme;
} gps_writer;

static void gps_writer_init(gps_writer *w, uint64_t first) {
  if (ih__arith_model_init(&w->m_multi, 512) || ih__arith_model_init(&w->m_0diff, 3) ||
      ih__intdec_init(&w->ic.m, 32, 6, 8, 0))
    abort();
  w->last = first;
  w->last_diff = w->extreme = 0;
}

static void gps_writer_free(gps_writer *w) {
  ih__arith_model_free(&w->m_multi);
  ih__arith_model_free(&w->m_0diff);
  ih__intdec_free(&w->ic.m);
}

static void gps_v1_write(gps_writer *w, enc *e, uint64_t t) {
  int64_t d64 = (int64_t)(t - w->last);
  int32_t d = (int32_t)(uint32_t)d64;
  if (w->last_diff == 0) {
    if (t == w->last) {
      enc_symbol(e, &w->m_0diff, 0);
      return;
    }
    if (d64 == (int64_t)d) {
      enc_symbol(e, &w->m_0diff, 1);
      int_compress(&w->ic, e, 0, d, 0);
      w->last_diff = d;
    } else {
      enc_symbol(e, &w->m_0diff, 2);
      enc_int64(e, t);
    }
    w->last = t;
    return;
  }
  if (t == w->last) {
    enc_symbol(e, &w->m_multi, 511);
    return;
  }
  if (d64 == (int64_t)d) {
    float f = ((float)d / (float)w->last_diff) + 0.5f;
    int32_t multi = f >= 509.0f ? 509 : f <= 0.0f ? 0 : (int32_t)f;
    if (multi > 509) multi = 509;
    enc_symbol(e, &w->m_multi, (uint32_t)multi);
    int32_t ld = w->last_diff;
    int32_t prod = (int32_t)((uint32_t)multi * (uint32_t)ld);
    if (multi == 1) {
      int_compress(&w->ic, e, ld, d, 1);
      w->last_diff = d;
      w->extreme = 0;
    } else if (multi == 0) {
      int_compress(&w->ic, e, ld / 4, d, 2);
      if (++w->extreme > 3) {
        w->last_diff = d;
        w->extreme = 0;
      }
    } else if (multi < 10) {
      int_compress(&w->ic, e, prod, d, 3);
    } else if (multi < 50) {
      int_compress(&w->ic, e, prod, d, 4);
    } else {
      int_compress(&w->ic, e, prod, d, 5);
      if (multi == 509 && ++w->extreme > 3) {
        w->last_diff = d;
        w->extreme = 0;
      }
    }
  } else {
    enc_symbol(e, &w->m_multi, 510);
    enc_int64(e, t);
  }
  w->last = t;
}

typedef struct rgb_writer {
  ih_arith_model m_used;
  intenc ic;
  uint16_t last[3];
} rgb_writer;

static void rgb_v1_write(rgb_writer *w, enc *e, const uint16_t *c) {
  uint32_t sym = 0;
  for (int i = 0; i < 3; i++) {
    sym |= (uint32_t)((w->last[i] & 0xFF) != (c[i] & 0xFF)) << (2 * i);
    sym |= (uint32_t)((w->last[i] & 0xFF00) != (c[i] & 0xFF00)) << (2 * i + 1);
  }
  enc_symbol(e, &w->m_used, sym);
  for (int i = 0; i < 3; i++) {
    if (sym & (1u << (2 * i))) int_compress(&w->ic, e, w->last[i] & 255, c[i] & 255, 2 * i);
    if (sym & (1u << (2 * i + 1))) int_compress(&w->ic, e, w->last[i] >> 8, c[i] >> 8, 2 * i + 1);
  }
  memcpy(w->last, c, sizeof w->last);
}

typedef struct byte_writer {
  uint32_t number;
  intenc ic;              /* v1 */
  ih_arith_model m[16];   /* v2 */
  uint8_t last[16];
} byte_writer;

static void byte_write(byte_writer *w, int version, enc *e, const uint8_t *b) {
  for (uint32_t i = 0; i < w->number; i++) {
    if (version == 1) int_compress(&w->ic, e, w->last[i], b[i], i);
    else enc_symbol(e, &w->m[i], (uint32_t)(b[i] - w->last[i]) & 0xFF);
  }
  memcpy(w->last, b, w->number);
}

/* ---- item sequences ---- */

static void gps_sequence(uint64_t *t, size_t n) {
  double t0 = 271828.5 + below(1000);
  memcpy(&t[0], &t0, 8);
  int64_t tick = 100000 + below(5000000);
  for (size_t i = 1; i < n; i++) {
    uint32_t r = below(100);
    int64_t step;
    if (r < 45) step = tick;
    else if (r < 60) step = 0;
    else if (r < 67) step = tick * (2 + below(8));
    else if (r < 72) step = tick * (10 + below(600)); /* beyond the multiplier range too */
    else if (r < 80) step = tick / 3;
    else if (r < 85) step = -(int64_t)below(2000000);
    else if (r < 88) step = (int64_t)1 << (33 + below(20)); /* does not fit 32 bits */
    else if (r < 90) step = -((int64_t)1 << 40);
    else step = (int64_t)below(20000000);
    t[i] = t[i - 1] + (uint64_t)step;
  }
}

static void rgb_sequence(uint16_t (*c)[3], size_t n) {
  for (int k = 0; k < 3; k++) c[0][k] = (uint16_t)test_xorshift64(&rng);
  for (size_t i = 1; i < n; i++) {
    uint32_t r = below(100);
    for (int k = 0; k < 3; k++) {
      int v = c[i - 1][k];
      if (r < 30) v = c[i - 1][k];                           /* unchanged */
      else if (r < 70) v += (int)below(513) - 256;          /* small change: low byte */
      else if (r < 85) v = (v & 0xFF00) | below(256);        /* 8-bit colour, low byte only */
      else v = (int)below(65536);                           /* anything */
      c[i][k] = (uint16_t)v;
    }
    if (r >= 90) c[i][1] = c[i][2] = c[i][0]; /* grey */
  }
}

static void byte_sequence(uint8_t (*b)[16], size_t n, uint32_t number) {
  for (uint32_t k = 0; k < number; k++) b[0][k] = (uint8_t)test_xorshift64(&rng);
  for (size_t i = 1; i < n; i++)
    for (uint32_t k = 0; k < number; k++) {
      uint32_t mode = k % 3; /* constant, random walk, noise */
      if (mode == 0) b[i][k] = below(100) < 97 ? b[i - 1][k] : (uint8_t)test_xorshift64(&rng);
      else if (mode == 1) b[i][k] = (uint8_t)(b[i - 1][k] + below(7) - 3);
      else b[i][k] = (uint8_t)test_xorshift64(&rng);
    }
}

static const size_t chunk_lengths[] = {1, 2, 3, 1000, 25000, 7};
#define N_CHUNKS (sizeof chunk_lengths / sizeof *chunk_lengths)

static void check_stream(enc *e, ih_arith_decoder *d, const char *what, size_t chunk) {
  CHECK_MSG(d->overrun == 0 && (size_t)(d->p - e->buf) == e->n,
            "%s chunk %zu: decoder read %zu of %zu bytes, overrun %u", what, chunk,
            (size_t)(d->p - e->buf), e->n, d->overrun);
}

static void test_gps_v1(void) {
  ih_laz_gpstime11 g;
  CHECK(ih__laz_gpstime11_init(&g, 1) == 0);
  for (size_t c = 0; c < N_CHUNKS; c++) {
    size_t n = chunk_lengths[c];
    uint64_t *t = malloc(n * sizeof *t);
    gps_sequence(t, n);
    gps_writer w;
    gps_writer_init(&w, t[0]);
    enc e;
    enc_init(&e);
    for (size_t i = 1; i < n; i++) gps_v1_write(&w, &e, t[i]);
    enc_done(&e);
    uint8_t raw[8], out[8];
    ih_st64(raw, t[0]);
    ih__laz_gpstime11_begin(&g, raw);
    ih_arith_decoder d;
    ih__arith_init(&d, e.buf, e.n);
    size_t bad = 0;
    for (size_t i = 1; i < n; i++) {
      ih__laz_gpstime11_v1_decode(&g, &d, out);
      if (ih_le64_test(out) != t[i] && bad++ < 3)
        fprintf(stderr, "gps v1 chunk %zu item %zu: %" PRIx64 " expected %" PRIx64 "\n", c, i,
                ih_le64_test(out), t[i]);
    }
    CHECK_MSG(bad == 0, "GPSTIME11 v1 chunk %zu: %zu of %zu differ", c, bad, n);
    if (n > 1) check_stream(&e, &d, "GPSTIME11 v1", c);
    gps_writer_free(&w);
    free(e.buf);
    free(t);
  }
  ih__laz_gpstime11_free(&g);
}

static void test_rgb_v1(void) {
  ih_laz_rgb12 dec;
  CHECK(ih__laz_rgb12_init(&dec, 1) == 0);
  for (size_t c = 0; c < N_CHUNKS; c++) {
    size_t n = chunk_lengths[c];
    uint16_t(*col)[3] = malloc(n * sizeof *col);
    rgb_sequence(col, n);
    rgb_writer w;
    if (ih__arith_model_init(&w.m_used, 64) || ih__intdec_init(&w.ic.m, 8, 6, 8, 0)) abort();
    memcpy(w.last, col[0], sizeof w.last);
    enc e;
    enc_init(&e);
    for (size_t i = 1; i < n; i++) rgb_v1_write(&w, &e, col[i]);
    enc_done(&e);
    uint8_t raw[6], out[6];
    for (int k = 0; k < 3; k++) ih_st16(raw + 2 * k, col[0][k]);
    ih__laz_rgb12_begin(&dec, raw);
    ih_arith_decoder d;
    ih__arith_init(&d, e.buf, e.n);
    size_t bad = 0;
    for (size_t i = 1; i < n; i++) {
      ih__laz_rgb12_v1_decode(&dec, &d, out);
      for (int k = 0; k < 3; k++)
        if ((uint16_t)(out[2 * k] | out[2 * k + 1] << 8) != col[i][k]) {
          bad++;
          break;
        }
    }
    CHECK_MSG(bad == 0, "RGB12 v1 chunk %zu: %zu of %zu differ", c, bad, n);
    if (n > 1) check_stream(&e, &d, "RGB12 v1", c);
    ih__arith_model_free(&w.m_used);
    ih__intdec_free(&w.ic.m);
    free(e.buf);
    free(col);
  }
  ih__laz_rgb12_free(&dec);
}

static void test_byte(int version, uint32_t number) {
  ih_laz_byte dec;
  CHECK(ih__laz_byte_init(&dec, version, number) == 0);
  for (size_t c = 0; c < N_CHUNKS; c++) {
    size_t n = chunk_lengths[c];
    uint8_t(*b)[16] = malloc(n * sizeof *b);
    byte_sequence(b, n, number);
    byte_writer w;
    memset(&w, 0, sizeof w);
    w.number = number;
    if (version == 1) {
      if (ih__intdec_init(&w.ic.m, 8, number, 8, 0)) abort();
    } else {
      for (uint32_t k = 0; k < number; k++)
        if (ih__arith_model_init(&w.m[k], 256)) abort();
    }
    memcpy(w.last, b[0], number);
    enc e;
    enc_init(&e);
    for (size_t i = 1; i < n; i++) byte_write(&w, version, &e, b[i]);
    enc_done(&e);
    uint8_t out[16];
    ih__laz_byte_begin(&dec, b[0]);
    ih_arith_decoder d;
    ih__arith_init(&d, e.buf, e.n);
    size_t bad = 0;
    for (size_t i = 1; i < n; i++) {
      if (version == 1) ih__laz_byte_v1_decode(&dec, &d, out);
      else ih__laz_byte_v2_decode(&dec, &d, out);
      if (memcmp(out, b[i], number)) bad++;
    }
    CHECK_MSG(bad == 0, "BYTE v%d x%u chunk %zu: %zu of %zu differ", version, number, c, bad, n);
    if (n > 1) check_stream(&e, &d, "BYTE", c);
    if (version == 1) ih__intdec_free(&w.ic.m);
    else
      for (uint32_t k = 0; k < number; k++) ih__arith_model_free(&w.m[k]);
    free(e.buf);
    free(b);
  }
  ih__laz_byte_free(&dec);
}

int main(void) {
  test_gps_v1();
  test_rgb_v1();
  for (int v = 1; v <= 2; v++) {
    test_byte(v, 1);
    test_byte(v, 3);
    test_byte(v, 16);
  }
  return check_summary();
}
