/* src/lidar/laz/laz_arith.h: the arithmetic decoder of LASzip and its adaptive models.
 *
 * This is the range coder of Amir Said's FastAC ("Introduction to Arithmetic Coding —
 * Theory and Practice", HP Labs 2004) as LASzip adapted it (arithmeticdecoder.cpp,
 * arithmeticmodel.cpp, integercompressor.cpp of LASzip 3.4): 32-bit state, byte-wise
 * renormalisation, adaptive multi-symbol models (15-bit probabilities, decoder lookup
 * table for more than 16 symbols) and adaptive bit models (13-bit probabilities), and
 * the IntegerCompressor's corrector coding (a symbol for the number of bits k of the
 * correction, then k bits, the low ones raw above bits_high). Bit-exactness with
 * LASzip is the whole point, so every update rule follows LASzip's arithmetic exactly.
 * Written here because no Debian package ships a LAZ decoder for C.
 *
 * Reading never goes past the buffer: bytes past the end read as 0 and are counted in
 * `overrun`; callers turn an overrun beyond the coder's 4-byte look-ahead into an error.
 * All arithmetic on the coder state is unsigned (wrap-around is intended).
 */
#ifndef IH_LIDAR_LAZ_ARITH_H
#define IH_LIDAR_LAZ_ARITH_H

#include <stddef.h>
#include <stdint.h>

#define IH_AC_MIN_LENGTH 0x01000000u
#define IH_AC_MAX_LENGTH 0xFFFFFFFFu
#define IH_BM_LENGTH_SHIFT 13
#define IH_BM_MAX_COUNT (1u << IH_BM_LENGTH_SHIFT)
#define IH_DM_LENGTH_SHIFT 15
#define IH_DM_MAX_COUNT (1u << IH_DM_LENGTH_SHIFT)

typedef struct ih_arith_decoder {
  const uint8_t *p, *end;
  uint32_t value, length;
  uint32_t overrun; /* bytes read past the end */
} ih_arith_decoder;

typedef struct ih_arith_model {
  uint32_t *distribution, *symbol_count, *decoder_table;
  uint32_t total_count, update_cycle, symbols_until_update;
  uint32_t symbols, last_symbol, table_size, table_shift;
} ih_arith_model;

typedef struct ih_arith_bit_model {
  uint32_t update_cycle, bits_until_update;
  uint32_t bit_0_prob, bit_0_count, bit_count;
} ih_arith_bit_model;

/* Start decoding data[0..len): reads the first 4 bytes. */
void ih__arith_init(ih_arith_decoder *d, const uint8_t *data, size_t len);

/* Multi-symbol model with 2..2048 symbols. Allocates; returns 0, or -1 when out of
 * memory or symbols is out of range. ih__arith_model_reset() restores the initial state
 * without allocating (a new chunk). */
int ih__arith_model_init(ih_arith_model *m, uint32_t symbols);
void ih__arith_model_reset(ih_arith_model *m);
void ih__arith_model_free(ih_arith_model *m);
void ih__arith_model_update(ih_arith_model *m);

void ih__arith_bit_model_init(ih_arith_bit_model *m);
void ih__arith_bit_model_update(ih_arith_bit_model *m);

static inline uint8_t ih_arith_get_byte_(ih_arith_decoder *d) {
  if (d->p < d->end) return *d->p++;
  d->overrun++;
  return 0;
}

static inline void ih_arith_renorm_(ih_arith_decoder *d) {
  do {
    d->value = (d->value << 8) | ih_arith_get_byte_(d);
  } while ((d->length <<= 8) < IH_AC_MIN_LENGTH);
}

static inline uint32_t ih_arith_decode_bit(ih_arith_decoder *d, ih_arith_bit_model *m) {
  uint32_t x = m->bit_0_prob * (d->length >> IH_BM_LENGTH_SHIFT);
  uint32_t sym = (d->value >= x);
  if (sym == 0) {
    d->length = x;
    ++m->bit_0_count;
  } else {
    d->value -= x;
    d->length -= x;
  }
  if (d->length < IH_AC_MIN_LENGTH) ih_arith_renorm_(d);
  if (--m->bits_until_update == 0) ih__arith_bit_model_update(m);
  return sym;
}

static inline uint32_t ih_arith_decode_symbol(ih_arith_decoder *d, ih_arith_model *m) {
  uint32_t n, sym, x, y = d->length;
  if (m->decoder_table) {
    d->length >>= IH_DM_LENGTH_SHIFT;
    uint32_t dv = d->value / d->length;
    uint32_t t = dv >> m->table_shift;
    if (t > m->table_size) t = m->table_size; /* corrupt input only */
    sym = m->decoder_table[t];
    n = m->decoder_table[t + 1] + 1;
    while (n > sym + 1) {
      uint32_t k = (sym + n) >> 1;
      if (m->distribution[k] > dv) n = k;
      else sym = k;
    }
    x = m->distribution[sym] * d->length;
    if (sym != m->last_symbol) y = m->distribution[sym + 1] * d->length;
  } else {
    x = sym = 0;
    d->length >>= IH_DM_LENGTH_SHIFT;
    uint32_t k = (n = m->symbols) >> 1;
    do {
      uint32_t z = d->length * m->distribution[k];
      if (z > d->value) {
        n = k;
        y = z;
      } else {
        sym = k;
        x = z;
      }
    } while ((k = (sym + n) >> 1) != sym);
  }
  d->value -= x;
  d->length = y - x;
  if (d->length < IH_AC_MIN_LENGTH) ih_arith_renorm_(d);
  ++m->symbol_count[sym];
  if (--m->symbols_until_update == 0) ih__arith_model_update(m);
  return sym;
}

/* Raw bits (1..32) and fixed-size integers, as LASzip's readBits/readByte/readShort/
 * readInt/readInt64. */
static inline uint32_t ih_arith_read_short(ih_arith_decoder *d) {
  d->length >>= 16;
  uint32_t sym = d->value / d->length;
  d->value -= d->length * sym;
  if (d->length < IH_AC_MIN_LENGTH) ih_arith_renorm_(d);
  return sym & 0xFFFFu;
}

static inline uint32_t ih_arith_read_bits(ih_arith_decoder *d, uint32_t bits) {
  if (bits > 19) {
    uint32_t lo = ih_arith_read_short(d);
    bits -= 16;
    uint32_t hi = ih_arith_read_bits(d, bits) << 16;
    return hi | lo;
  }
  d->length >>= bits;
  uint32_t sym = d->value / d->length;
  d->value -= d->length * sym;
  if (d->length < IH_AC_MIN_LENGTH) ih_arith_renorm_(d);
  return sym;
}

static inline uint8_t ih_arith_read_byte(ih_arith_decoder *d) {
  d->length >>= 8;
  uint32_t sym = d->value / d->length;
  d->value -= d->length * sym;
  if (d->length < IH_AC_MIN_LENGTH) ih_arith_renorm_(d);
  return (uint8_t)sym;
}

static inline uint32_t ih_arith_read_int(ih_arith_decoder *d) {
  uint32_t lo = ih_arith_read_short(d);
  uint32_t hi = ih_arith_read_short(d);
  return (hi << 16) | lo;
}

static inline uint64_t ih_arith_read_int64(ih_arith_decoder *d) {
  uint64_t lo = ih_arith_read_int(d);
  uint64_t hi = ih_arith_read_int(d);
  return (hi << 32) | lo;
}

/* LASzip's IntegerCompressor, decompression side. */
typedef struct ih_int_decompressor {
  uint32_t bits, contexts, bits_high, range;
  uint32_t corr_bits, corr_range;
  int32_t corr_min, corr_max;
  uint32_t k; /* bit count of the last correction (LASzip's getK()) */
  ih_arith_model *m_bits;      /* [contexts] */
  ih_arith_bit_model m_corr0;  /* corrector for k == 0 */
  ih_arith_model *m_corr;      /* [corr_bits + 1], index 0 unused */
} ih_int_decompressor;

/* As LASzip's IntegerCompressor(dec, bits, contexts, bits_high, range) followed by
 * initDecompressor(). Returns 0, or -1 when out of memory. */
int ih__intdec_init(ih_int_decompressor *ic, uint32_t bits, uint32_t contexts, uint32_t bits_high,
                    uint32_t range);
/* Reset every model to its initial state (a new chunk); no allocation. */
void ih__intdec_reset(ih_int_decompressor *ic);
void ih__intdec_free(ih_int_decompressor *ic);
/* The value pred + correction, wrapped into the corrector range. */
int32_t ih__intdec_decompress(ih_int_decompressor *ic, ih_arith_decoder *d, int32_t pred,
                              uint32_t context);

#endif
