/* src/lidar/laz/laz_arith.c: model set-up and adaptation for the LASzip arithmetic decoder
 * (see laz_arith.h for the algorithm and its sources). */
#include "lidar/laz/laz_arith.h"

#include <stdlib.h>
#include <string.h>

void ih__arith_init(ih_arith_decoder *d, const uint8_t *data, size_t len) {
  d->p = data;
  d->end = data + len;
  d->overrun = 0;
  d->length = IH_AC_MAX_LENGTH;
  d->value = (uint32_t)ih_arith_get_byte_(d) << 24;
  d->value |= (uint32_t)ih_arith_get_byte_(d) << 16;
  d->value |= (uint32_t)ih_arith_get_byte_(d) << 8;
  d->value |= (uint32_t)ih_arith_get_byte_(d);
}

void ih__arith_model_update(ih_arith_model *m) {
  if ((m->total_count += m->update_cycle) > IH_DM_MAX_COUNT) {
    m->total_count = 0;
    for (uint32_t n = 0; n < m->symbols; n++)
      m->total_count += (m->symbol_count[n] = (m->symbol_count[n] + 1) >> 1);
  }
  uint32_t sum = 0, s = 0;
  uint32_t scale = 0x80000000u / m->total_count;
  if (m->table_size == 0) {
    for (uint32_t k = 0; k < m->symbols; k++) {
      m->distribution[k] = (scale * sum) >> (31 - IH_DM_LENGTH_SHIFT);
      sum += m->symbol_count[k];
    }
  } else {
    for (uint32_t k = 0; k < m->symbols; k++) {
      m->distribution[k] = (scale * sum) >> (31 - IH_DM_LENGTH_SHIFT);
      sum += m->symbol_count[k];
      uint32_t w = m->distribution[k] >> m->table_shift;
      while (s < w) m->decoder_table[++s] = k - 1;
    }
    m->decoder_table[0] = 0;
    while (s <= m->table_size) m->decoder_table[++s] = m->symbols - 1;
  }
  m->update_cycle = (5 * m->update_cycle) >> 2;
  uint32_t max_cycle = (m->symbols + 6) << 3;
  if (m->update_cycle > max_cycle) m->update_cycle = max_cycle;
  m->symbols_until_update = m->update_cycle;
}

void ih__arith_model_reset(ih_arith_model *m) {
  m->total_count = 0;
  m->update_cycle = m->symbols;
  for (uint32_t k = 0; k < m->symbols; k++) m->symbol_count[k] = 1;
  ih__arith_model_update(m);
  m->symbols_until_update = m->update_cycle = (m->symbols + 6) >> 1;
}

int ih__arith_model_init(ih_arith_model *m, uint32_t symbols) {
  memset(m, 0, sizeof *m);
  if (symbols < 2 || symbols > (1u << 11)) return -1;
  m->symbols = symbols;
  m->last_symbol = symbols - 1;
  size_t words = 2 * (size_t)symbols;
  if (symbols > 16) {
    uint32_t table_bits = 3;
    while (symbols > (1u << (table_bits + 2))) ++table_bits;
    m->table_size = 1u << table_bits;
    m->table_shift = IH_DM_LENGTH_SHIFT - table_bits;
    words += m->table_size + 2;
  }
  m->distribution = calloc(words, sizeof *m->distribution);
  if (!m->distribution) return -1;
  m->symbol_count = m->distribution + symbols;
  m->decoder_table = m->table_size ? m->distribution + 2 * symbols : NULL;
  ih__arith_model_reset(m);
  return 0;
}

void ih__arith_model_free(ih_arith_model *m) {
  if (!m) return;
  free(m->distribution);
  memset(m, 0, sizeof *m);
}

void ih__arith_bit_model_init(ih_arith_bit_model *m) {
  m->bit_0_count = 1;
  m->bit_count = 2;
  m->bit_0_prob = 1u << (IH_BM_LENGTH_SHIFT - 1);
  m->update_cycle = m->bits_until_update = 4;
}

void ih__arith_bit_model_update(ih_arith_bit_model *m) {
  if ((m->bit_count += m->update_cycle) > IH_BM_MAX_COUNT) {
    m->bit_count = (m->bit_count + 1) >> 1;
    m->bit_0_count = (m->bit_0_count + 1) >> 1;
    if (m->bit_0_count == m->bit_count) ++m->bit_count;
  }
  uint32_t scale = 0x80000000u / m->bit_count;
  m->bit_0_prob = (m->bit_0_count * scale) >> (31 - IH_BM_LENGTH_SHIFT);
  m->update_cycle = (5 * m->update_cycle) >> 2;
  if (m->update_cycle > 64) m->update_cycle = 64;
  m->bits_until_update = m->update_cycle;
}

int ih__intdec_init(ih_int_decompressor *ic, uint32_t bits, uint32_t contexts, uint32_t bits_high,
                    uint32_t range) {
  memset(ic, 0, sizeof *ic);
  ic->bits = bits;
  ic->contexts = contexts;
  ic->bits_high = bits_high;
  ic->range = range;
  if (range) {
    ic->corr_bits = 0;
    ic->corr_range = range;
    while (range) {
      range >>= 1;
      ic->corr_bits++;
    }
    if (ic->corr_range == (1u << (ic->corr_bits - 1))) ic->corr_bits--;
    ic->corr_min = -(int32_t)(ic->corr_range / 2);
    ic->corr_max = (int32_t)((uint32_t)ic->corr_min + ic->corr_range - 1);
  } else if (bits && bits < 32) {
    ic->corr_bits = bits;
    ic->corr_range = 1u << bits;
    ic->corr_min = -(int32_t)(ic->corr_range / 2);
    ic->corr_max = (int32_t)((uint32_t)ic->corr_min + ic->corr_range - 1);
  } else {
    ic->corr_bits = 32;
    ic->corr_range = 0;
    ic->corr_min = INT32_MIN;
    ic->corr_max = INT32_MAX;
  }
  ic->m_bits = calloc(contexts, sizeof *ic->m_bits);
  ic->m_corr = calloc(ic->corr_bits + 1, sizeof *ic->m_corr);
  if (!ic->m_bits || !ic->m_corr) {
    ih__intdec_free(ic);
    return -1;
  }
  for (uint32_t i = 0; i < contexts; i++)
    if (ih__arith_model_init(&ic->m_bits[i], ic->corr_bits + 1)) {
      ih__intdec_free(ic);
      return -1;
    }
  ih__arith_bit_model_init(&ic->m_corr0);
  for (uint32_t i = 1; i <= ic->corr_bits; i++) {
    uint32_t symbols = i <= bits_high ? 1u << i : 1u << bits_high;
    if (ih__arith_model_init(&ic->m_corr[i], symbols)) {
      ih__intdec_free(ic);
      return -1;
    }
  }
  return 0;
}

void ih__intdec_reset(ih_int_decompressor *ic) {
  for (uint32_t i = 0; i < ic->contexts; i++) ih__arith_model_reset(&ic->m_bits[i]);
  ih__arith_bit_model_init(&ic->m_corr0);
  for (uint32_t i = 1; i <= ic->corr_bits; i++) ih__arith_model_reset(&ic->m_corr[i]);
  ic->k = 0;
}

void ih__intdec_free(ih_int_decompressor *ic) {
  if (ic->m_bits)
    for (uint32_t i = 0; i < ic->contexts; i++) ih__arith_model_free(&ic->m_bits[i]);
  if (ic->m_corr)
    for (uint32_t i = 1; i <= ic->corr_bits; i++) ih__arith_model_free(&ic->m_corr[i]);
  free(ic->m_bits);
  free(ic->m_corr);
  ic->m_bits = NULL;
  ic->m_corr = NULL;
}

static int32_t read_corrector(ih_int_decompressor *ic, ih_arith_decoder *d, ih_arith_model *mb) {
  uint32_t c;
  uint32_t k = ic->k = ih_arith_decode_symbol(d, mb);
  if (k) {
    if (k < 32) {
      if (k <= ic->bits_high) {
        c = ih_arith_decode_symbol(d, &ic->m_corr[k]);
      } else {
        uint32_t k1 = k - ic->bits_high;
        c = ih_arith_decode_symbol(d, &ic->m_corr[k]);
        uint32_t c1 = ih_arith_read_bits(d, k1);
        c = (c << k1) | c1;
      }
      /* map c into the ranges [-(2^k - 1), -(2^(k-1))] and [2^(k-1), 2^k - 1] */
      if (c >= (1u << (k - 1))) c += 1;
      else c -= (uint32_t)((1u << k) - 1);
      return (int32_t)c;
    }
    return ic->corr_min;
  }
  return (int32_t)ih_arith_decode_bit(d, &ic->m_corr0);
}

int32_t ih__intdec_decompress(ih_int_decompressor *ic, ih_arith_decoder *d, int32_t pred,
                              uint32_t context) {
  if (context >= ic->contexts) context = 0; /* callers pass valid contexts; corrupt input only */
  uint32_t real = (uint32_t)pred + (uint32_t)read_corrector(ic, d, &ic->m_bits[context]);
  if ((int32_t)real < 0) real += ic->corr_range;
  else if (real >= ic->corr_range) real -= ic->corr_range;
  return (int32_t)real;
}
