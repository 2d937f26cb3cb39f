/* tests/unit/test_laz_arith.c: the LASzip arithmetic decoder and integer decompressor
 * (src/lidar/laz/laz_arith.h) against an independent encoder.
 *
 * The encoder (laz_test_encoder.h) is a port, for the tests only, of the compression side of
 * LASzip 3.4 (arithmeticencoder.cpp: encodeBit, encodeSymbol, writeBits/Byte/Short/Int/
 * Int64, done; integercompressor.cpp: compress/writeCorrector). Random streams of bits,
 * symbols (2..2048-symbol models, with and without the decoder's lookup table), raw
 * bits and integers, and integer corrections for many (bits, contexts, bits_high,
 * range) set-ups are encoded and must decode to the same values, the decoder must end
 * exactly where the encoder's output ends (the property LASzip's "chunk is corrupt"
 * check relies on), and a truncated stream must decode without reading past its
 * buffer (counted as overrun). The models are the library's: both sides adapt them
 * identically by construction, so what is checked is the coder arithmetic, the
 * corrector mapping and the model adaptation's effect on decodability.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "unit/test_util.h"
#include "laz_test_encoder.h"
#include "lidar/laz/laz_arith.h"

/* ---- random numbers ---- */

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint32_t below(uint32_t n) { return (uint32_t)(test_xorshift64(&rng) % n); }

/* A skewed symbol: mostly small ones, so the models adapt far from uniform. */
static uint32_t skewed(uint32_t n) {
  uint32_t r = below(100);
  if (r < 60) return below(n < 3 ? n : 3);
  if (r < 90) return below(n < 20 ? n : 20);
  return below(n);
}

/* ---- 1: mixed streams of every coder operation ---- */

enum { OP_BIT, OP_SYMBOL, OP_BITS, OP_BYTE, OP_SHORT, OP_INT, OP_INT64, OP_COUNT };
#define N_MODELS 12

static void test_mixed_stream(unsigned seed, size_t n_ops) {
  static const uint32_t sizes[N_MODELS] = {2, 3, 6, 16, 17, 64, 128, 256, 512, 516, 1024, 2048};
  ih_arith_model enc_m[N_MODELS], dec_m[N_MODELS];
  ih_arith_bit_model enc_b[3], dec_b[3];
  for (int i = 0; i < N_MODELS; i++) {
    CHECK(ih__arith_model_init(&enc_m[i], sizes[i]) == 0);
    CHECK(ih__arith_model_init(&dec_m[i], sizes[i]) == 0);
  }
  for (int i = 0; i < 3; i++) {
    ih__arith_bit_model_init(&enc_b[i]);
    ih__arith_bit_model_init(&dec_b[i]);
  }
  ih_arith_model bad_model;
  CHECK(ih__arith_model_init(&bad_model, 1) == -1 && ih__arith_model_init(&bad_model, 2049) == -1);

  uint32_t *ops = malloc(n_ops * 3 * sizeof *ops);
  uint64_t *vals = malloc(n_ops * sizeof *vals);
  rng = 0x9E3779B97F4A7C15ull ^ seed;
  enc e;
  enc_init(&e);
  for (size_t i = 0; i < n_ops; i++) {
    uint32_t op = below(100) < 70 ? (below(2) ? OP_BIT : OP_SYMBOL) : below(OP_COUNT);
    uint32_t which = 0, bits = 0;
    uint64_t v = 0;
    switch (op) {
      case OP_BIT:
        which = below(3);
        v = which == 0 ? (below(100) < 95) : which == 1 ? below(2) : (below(100) < 3);
        enc_bit(&e, &enc_b[which], (uint32_t)v);
        break;
      case OP_SYMBOL:
        which = below(N_MODELS);
        v = skewed(sizes[which]);
        enc_symbol(&e, &enc_m[which], (uint32_t)v);
        break;
      case OP_BITS:
        bits = 1 + below(32);
        v = (uint32_t)test_xorshift64(&rng) & (bits == 32 ? 0xFFFFFFFFu : (1u << bits) - 1);
        enc_bits(&e, bits, (uint32_t)v);
        break;
      case OP_BYTE: v = below(256); enc_byte(&e, (uint32_t)v); break;
      case OP_SHORT: v = below(65536); enc_short(&e, (uint32_t)v); break;
      case OP_INT: v = (uint32_t)test_xorshift64(&rng); enc_int(&e, (uint32_t)v); break;
      default: v = test_xorshift64(&rng); enc_int64(&e, v); break;
    }
    ops[3 * i] = op;
    ops[3 * i + 1] = which;
    ops[3 * i + 2] = bits;
    vals[i] = v;
  }
  enc_done(&e);

  ih_arith_decoder d;
  ih__arith_init(&d, e.buf, e.n);
  size_t bad = 0;
  for (size_t i = 0; i < n_ops; i++) {
    uint32_t op = ops[3 * i], which = ops[3 * i + 1], bits = ops[3 * i + 2];
    uint64_t got;
    switch (op) {
      case OP_BIT: got = ih_arith_decode_bit(&d, &dec_b[which]); break;
      case OP_SYMBOL: got = ih_arith_decode_symbol(&d, &dec_m[which]); break;
      case OP_BITS: got = ih_arith_read_bits(&d, bits); break;
      case OP_BYTE: got = ih_arith_read_byte(&d); break;
      case OP_SHORT: got = ih_arith_read_short(&d); break;
      case OP_INT: got = ih_arith_read_int(&d); break;
      default: got = ih_arith_read_int64(&d); break;
    }
    if (got != vals[i] && bad++ < 5)
      fprintf(stderr, "seed %u op %zu (kind %u): decoded %llu, encoded %llu\n", seed, i, op,
              (unsigned long long)got, (unsigned long long)vals[i]);
  }
  CHECK_MSG(bad == 0, "seed %u: %zu of %zu values differ", seed, bad, n_ops);
  CHECK(d.overrun == 0);
  CHECK_MSG((size_t)(d.p - e.buf) == e.n, "decoder read %zu of %zu bytes", (size_t)(d.p - e.buf), e.n);

  /* the same stream cut in half: decodes (garbage) without reading past the cut */
  for (int i = 0; i < N_MODELS; i++) ih__arith_model_reset(&dec_m[i]);
  for (int i = 0; i < 3; i++) ih__arith_bit_model_init(&dec_b[i]);
  size_t cut = e.n / 2;
  uint8_t *half = malloc(cut); /* exact size: ASan catches any read past it */
  memcpy(half, e.buf, cut);
  ih__arith_init(&d, half, cut);
  size_t out_of_range = 0;
  for (size_t i = 0; i < n_ops; i++) {
    uint32_t op = ops[3 * i], which = ops[3 * i + 1], bits = ops[3 * i + 2];
    switch (op) {
      case OP_BIT: ih_arith_decode_bit(&d, &dec_b[which]); break;
      case OP_SYMBOL: out_of_range += ih_arith_decode_symbol(&d, &dec_m[which]) >= sizes[which]; break;
      case OP_BITS: ih_arith_read_bits(&d, bits); break;
      default: ih_arith_read_int(&d); break;
    }
  }
  CHECK(out_of_range == 0);
  CHECK(d.overrun > 4);
  CHECK(d.p == half + cut);
  free(half);
  for (int i = 0; i < N_MODELS; i++) {
    ih__arith_model_free(&enc_m[i]);
    ih__arith_model_free(&dec_m[i]);
  }
  free(e.buf);
  free(ops);
  free(vals);
}

/* ---- 2: the integer compressor ---- */

typedef struct icase {
  uint32_t bits, contexts, bits_high, range;
} icase;

/* corr_bits/corr_range/corr_min/corr_max as integercompressor.cpp derives them */
static void expected_params(const icase *c, uint32_t *cb, uint32_t *cr, int64_t *cmin, int64_t *cmax) {
  if (c->range) {
    uint32_t r = c->range, b = 0;
    while (r) {
      r >>= 1;
      b++;
    }
    if (c->range == (1u << (b - 1))) b--;
    *cb = b;
    *cr = c->range;
  } else if (c->bits && c->bits < 32) {
    *cb = c->bits;
    *cr = 1u << c->bits;
  } else {
    *cb = 32;
    *cr = 0;
    *cmin = INT32_MIN;
    *cmax = INT32_MAX;
    return;
  }
  *cmin = -(int64_t)(*cr / 2);
  *cmax = *cmin + *cr - 1;
}

static void test_integer(const icase *c, unsigned seed, size_t n) {
  intenc ie;
  ih_int_decompressor id;
  int ok = ih__intdec_init(&ie.m, c->bits, c->contexts, c->bits_high, c->range) == 0;
  CHECK(ok);
  if (!ok) return;
  ok = ih__intdec_init(&id, c->bits, c->contexts, c->bits_high, c->range) == 0;
  CHECK(ok);
  if (!ok) return;
  uint32_t cb, cr;
  int64_t cmin, cmax;
  expected_params(c, &cb, &cr, &cmin, &cmax);
  CHECK_MSG(id.corr_bits == cb && id.corr_range == cr && id.corr_min == cmin && id.corr_max == cmax,
            "bits %u range %u: corr_bits %u/%u range %u/%u min %d/%lld max %d/%lld", c->bits, c->range,
            id.corr_bits, cb, id.corr_range, cr, id.corr_min, (long long)cmin, id.corr_max,
            (long long)cmax);
  /* value domain: [0, range) or [0, 2^bits) or all of int32 */
  uint64_t domain = c->range ? c->range : c->bits < 32 ? (1ull << c->bits) : (1ull << 32);
  int32_t *pred = malloc(n * sizeof *pred), *real = malloc(n * sizeof *real);
  uint32_t *ctx = malloc(n * sizeof *ctx), *kk = malloc(n * sizeof *kk);
  rng = 0xD1B54A32D192ED03ull ^ ((uint64_t)seed << 20);
  enc e;
  enc_init(&e);
  int64_t prev = 0;
  for (size_t i = 0; i < n; i++) {
    int64_t p = prev, r;
    uint32_t kind = below(100);
    if (kind < 50) r = p + (int64_t)(below(9)) - 4;                 /* tiny changes */
    else if (kind < 75) r = p + (int64_t)below(2001) - 1000;        /* moderate */
    else if (kind < 85) r = (int64_t)(test_xorshift64(&rng) % domain);           /* anything */
    else if (kind < 90) r = p;                                      /* same */
    else if (kind < 95) r = 0;                                      /* an extreme */
    else r = (int64_t)domain - 1;
    if (domain == (1ull << 32)) {
      r = (int32_t)(uint32_t)r; /* int32 domain, wrapping */
      p = (int32_t)(uint32_t)p;
      if (kind >= 95) r = below(2) ? INT32_MIN : INT32_MAX;
      if (kind >= 90 && kind < 95) p = below(2) ? INT32_MAX : INT32_MIN;
    } else {
      r = ((r % (int64_t)domain) + (int64_t)domain) % (int64_t)domain;
    }
    pred[i] = (int32_t)p;
    real[i] = (int32_t)r;
    ctx[i] = below(c->contexts);
    int_compress(&ie, &e, pred[i], real[i], ctx[i]);
    kk[i] = ie.k;
    prev = r;
  }
  enc_done(&e);
  ih_arith_decoder d;
  ih__arith_init(&d, e.buf, e.n);
  size_t bad = 0, badk = 0;
  for (size_t i = 0; i < n; i++) {
    int32_t got = ih__intdec_decompress(&id, &d, pred[i], ctx[i]);
    if (got != real[i] && bad++ < 3)
      fprintf(stderr, "bits %u ctx %u bh %u range %u: #%zu pred %d real %d got %d\n", c->bits,
              c->contexts, c->bits_high, c->range, i, pred[i], real[i], got);
    if (id.k != kk[i]) badk++;
  }
  CHECK_MSG(bad == 0, "bits %u contexts %u bits_high %u range %u: %zu of %zu differ", c->bits,
            c->contexts, c->bits_high, c->range, bad, n);
  CHECK(badk == 0);
  CHECK(d.overrun == 0 && (size_t)(d.p - e.buf) == e.n);

  /* after a reset the decompressor decodes the same stream again (a new chunk) */
  ih__intdec_reset(&id);
  ih__arith_init(&d, e.buf, e.n);
  bad = 0;
  for (size_t i = 0; i < n; i++)
    if (ih__intdec_decompress(&id, &d, pred[i], ctx[i]) != real[i]) bad++;
  CHECK_MSG(bad == 0, "after reset: %zu differ", bad);

  ih__intdec_free(&ie.m);
  ih__intdec_free(&id);
  free(e.buf);
  free(pred);
  free(real);
  free(ctx);
  free(kk);
}

int main(void) {
  for (unsigned s = 1; s <= 6; s++) test_mixed_stream(s, 60000);
  /* the set-ups LASzip's v1/v2 items and chunk table use, and odd ones */
  static const icase cases[] = {
      {32, 2, 8, 0},  {32, 1, 8, 0},  {32, 20, 8, 0}, {32, 22, 8, 0}, {32, 9, 8, 0},
      {16, 4, 8, 0},  {16, 1, 8, 0},  {8, 6, 8, 0},   {8, 2, 8, 0},   {8, 1, 8, 0},
      {32, 3, 11, 0}, {32, 2, 4, 0},  {20, 3, 8, 0},  {24, 2, 10, 0}, {12, 2, 1, 0},
      {1, 1, 8, 0},   {2, 1, 8, 0},   {0, 1, 8, 1000}, {0, 2, 8, 256}, {0, 1, 8, 3},
      {0, 1, 4, 65537}, {31, 2, 8, 0}};
  for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) test_integer(&cases[i], (unsigned)i, 30000);
  /* models have at most 2^11 symbols, so bits_high > 11 cannot be set up (LASzip would
   * go on with a broken model): the init must say so, not crash later */
  ih_int_decompressor big;
  CHECK(ih__intdec_init(&big, 32, 1, 12, 0) == -1);
  return check_summary();
}
