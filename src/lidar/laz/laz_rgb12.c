/* src/lidar/laz/laz_rgb12.c: LASzip's RGB12 item decompressor, versions 1 and 2 (the
 * 6-byte colour of point formats 2, 3, 5).
 *
 * Follows LASzip 3.4's LASreadItemCompressed_RGB12_v1 / _v2:
 *   v1: a 64-symbol model says which of the six bytes (R lo, R hi, G lo, ...) changed;
 *       each changed byte is an IntegerCompressor(8 bits) correction of the last value,
 *       one context per byte.
 *   v2: a 128-symbol model: bits 0–5 which bytes changed, bit 6 whether G and B differ
 *       from R at all (else they copy R); R's bytes are coded as byte differences, G's
 *       and B's are predicted from the last value plus R's change (B: the mean of R's
 *       and G's changes), clamped to 0..255, then a byte difference (one model per
 *       byte) folded into 0..255.
 * Written here for the same reasons as laz_point10.c.
 */
#include <string.h>

#include "lidar/las_internal.h"
#include "lidar/laz/laz_items.h"

int ih__laz_rgb12_init(ih_laz_rgb12 *c, int version) {
  memset(c, 0, sizeof *c);
  c->version = version;
  int bad;
  if (version == 1) {
    bad = ih__arith_model_init(&c->m_used, 64) || ih__intdec_init(&c->ic_rgb, 8, 6, 8, 0);
  } else {
    bad = ih__arith_model_init(&c->m_used, 128);
    for (int i = 0; i < 6; i++) bad = bad || ih__arith_model_init(&c->m_diff[i], 256);
  }
  if (bad) {
    ih__laz_rgb12_free(c);
    return -1;
  }
  return 0;
}

void ih__laz_rgb12_free(ih_laz_rgb12 *c) {
  ih__arith_model_free(&c->m_used);
  for (int i = 0; i < 6; i++) ih__arith_model_free(&c->m_diff[i]);
  ih__intdec_free(&c->ic_rgb);
}

void ih__laz_rgb12_begin(ih_laz_rgb12 *c, const uint8_t *first) {
  ih__arith_model_reset(&c->m_used);
  if (c->version == 1)
    ih__intdec_reset(&c->ic_rgb);
  else
    for (int i = 0; i < 6; i++) ih__arith_model_reset(&c->m_diff[i]);
  for (int i = 0; i < 3; i++) c->last[i] = ih_le16(first + 2 * i);
}

void ih__laz_rgb12_v1_decode(ih_laz_rgb12 *c, ih_arith_decoder *d, uint8_t *out) {
  uint32_t sym = ih_arith_decode_symbol(d, &c->m_used);
  for (int i = 0; i < 3; i++) {
    uint32_t lo = c->last[i] & 0xFF, hi = c->last[i] >> 8;
    if (sym & (1u << (2 * i))) lo = (uint32_t)ih__intdec_decompress(&c->ic_rgb, d, (int32_t)lo, 2 * i) & 0xFF;
    if (sym & (1u << (2 * i + 1)))
      hi = (uint32_t)ih__intdec_decompress(&c->ic_rgb, d, (int32_t)hi, 2 * i + 1) & 0xFF;
    c->last[i] = (uint16_t)(lo | (hi << 8));
  }
  for (int i = 0; i < 3; i++) ih_st16(out + 2 * i, c->last[i]);
}

static inline int32_t clamp8(int32_t v) { return v <= 0 ? 0 : v >= 255 ? 255 : v; }

void ih__laz_rgb12_v2_decode(ih_laz_rgb12 *c, ih_arith_decoder *d, uint8_t *out) {
  uint32_t sym = ih_arith_decode_symbol(d, &c->m_used);
  const uint16_t *l = c->last;
  uint32_t item[3];
  int32_t diff;
  if (sym & 1)
    item[0] = (ih_arith_decode_symbol(d, &c->m_diff[0]) + (l[0] & 0xFF)) & 0xFF;
  else
    item[0] = l[0] & 0xFF;
  if (sym & 2)
    item[0] |= ((ih_arith_decode_symbol(d, &c->m_diff[1]) + (l[0] >> 8)) & 0xFF) << 8;
  else
    item[0] |= l[0] & 0xFF00;
  if (sym & (1 << 6)) {
    diff = (int32_t)(item[0] & 0xFF) - (int32_t)(l[0] & 0xFF);
    if (sym & (1 << 2))
      item[1] = (ih_arith_decode_symbol(d, &c->m_diff[2]) + (uint32_t)clamp8(diff + (l[1] & 0xFF))) & 0xFF;
    else
      item[1] = l[1] & 0xFF;
    if (sym & (1 << 4)) {
      uint32_t corr = ih_arith_decode_symbol(d, &c->m_diff[4]);
      diff = (diff + ((int32_t)(item[1] & 0xFF) - (int32_t)(l[1] & 0xFF))) / 2;
      item[2] = (corr + (uint32_t)clamp8(diff + (l[2] & 0xFF))) & 0xFF;
    } else {
      item[2] = l[2] & 0xFF;
    }
    diff = (int32_t)(item[0] >> 8) - (int32_t)(l[0] >> 8);
    if (sym & (1 << 3))
      item[1] |= ((ih_arith_decode_symbol(d, &c->m_diff[3]) + (uint32_t)clamp8(diff + (l[1] >> 8))) & 0xFF) << 8;
    else
      item[1] |= l[1] & 0xFF00;
    if (sym & (1 << 5)) {
      uint32_t corr = ih_arith_decode_symbol(d, &c->m_diff[5]);
      diff = (diff + ((int32_t)(item[1] >> 8) - (int32_t)(l[1] >> 8))) / 2;
      item[2] |= ((corr + (uint32_t)clamp8(diff + (l[2] >> 8))) & 0xFF) << 8;
    } else {
      item[2] |= l[2] & 0xFF00;
    }
  } else {
    item[1] = item[0];
    item[2] = item[0];
  }
  for (int i = 0; i < 3; i++) {
    c->last[i] = (uint16_t)item[i];
    ih_st16(out + 2 * i, item[i]);
  }
}
