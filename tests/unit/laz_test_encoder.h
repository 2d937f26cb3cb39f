/* tests/unit/laz_test_encoder.h: a test-only ENCODER for LAZ, so that the decoder can be
 * checked on data the shared files lack. Two layers of it:
 *  - LASzip's arithmetic coder and integer compressor, compression side: a port of LASzip
 *    3.4's arithmeticencoder.cpp (encodeBit, encodeSymbol, writeBits/Byte/Short/Int/Int64,
 *    done) and integercompressor.cpp (compress, writeCorrector), writing to a growable
 *    buffer (enc_*, int_compress);
 *  - the layered chunks of point formats 6-10 (POINT14, RGB14, RGBNIR14, BYTE14,
 *    WAVEPACKET14; item versions 3 and 4) on top of it, following the writer side of
 *    laswriteitemcompressed_v3.cpp / _v4.cpp and laswritepoint.cpp (t_encode_chunk):
 *    several scanner channels, every GPS-time branch, odd return numbers, unchanged
 *    (0-byte) layers.
 * Written anew in C, independently of src/lidar/laz/laz_*.c: only the adaptive models and
 * their update rule, which LASzip's encoder and decoder share (ArithmeticModel), come from
 * src/lidar/laz/laz_arith.h. Deliberately simple: every model is allocated up front, nothing
 * is optimised. Compiled once (laz_test_encoder.c) and linked into the LAZ tests. */
#ifndef IH_TESTS_LAZ_TEST_ENCODER_H
#define IH_TESTS_LAZ_TEST_ENCODER_H

#include <stddef.h>
#include <stdint.h>

#include "lidar/laz/laz.h"
#include "lidar/laz/laz_arith.h"

/* ---- a growable byte buffer ---- */
typedef struct {
  uint8_t *p;
  size_t n, cap;
} tbuf;
void tb_put(tbuf *b, uint8_t v);
void tb_put32(tbuf *b, uint32_t v); /* little-endian */
void tb_append(tbuf *b, const uint8_t *p, size_t n);

/* ---- LASzip's ArithmeticEncoder: the bytes are buf[0..n), malloc'd (free(buf)) ---- */
typedef struct enc {
  uint8_t *buf;
  size_t n, cap;
  uint32_t base, length;
} enc;
void enc_init(enc *e);    /* a new, empty encoder */
void enc_restart(enc *e); /* empty again, keeping its buffer */
void enc_done(enc *e);    /* flush: the stream is complete */
void enc_bit(enc *e, ih_arith_bit_model *m, uint32_t sym);
void enc_symbol(enc *e, ih_arith_model *m, uint32_t sym);
void enc_raw(enc *e, uint32_t shift, uint32_t sym); /* shift <= 19 */
void enc_short(enc *e, uint32_t v);
void enc_bits(enc *e, uint32_t bits, uint32_t sym);
void enc_byte(enc *e, uint32_t v);
void enc_int(enc *e, uint32_t v);
void enc_int64(enc *e, uint64_t v);

/* ---- LASzip's IntegerCompressor, compression side: the models are the decompressor's
 * (same parameters and layout); k is the bit count of the last correction ---- */
typedef struct intenc {
  ih_int_decompressor m;
  uint32_t k;
} intenc;
void int_compress(intenc *ic, enc *e, int32_t pred, int32_t real, uint32_t ctx);
void int_compress_models(ih_int_decompressor *m, enc *e, int32_t pred, int32_t real, uint32_t ctx);

/* ---- layered chunks ---- */
typedef struct {
  unsigned n_items;
  ih_laz_item items[8];
} tlayout;

/* Encode recs[0..n) (record size = sum of item sizes) as one layered chunk into out. */
void t_encode_chunk(const tlayout *lay, const uint8_t *recs, size_t n, tbuf *out);

#endif
