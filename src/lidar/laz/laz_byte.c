/* src/lidar/laz/laz_byte.c: LASzip's BYTE item decompressor, versions 1 and 2 (the extra
 * bytes after a point format's base record).
 *
 * Follows LASzip 3.4's LASreadItemCompressed_BYTE_v1 / _v2:
 *   v1: each byte is an IntegerCompressor(8 bits) correction of the same byte of the
 *       last point, one context per byte position;
 *   v2: each byte is a difference to the last point's, one 256-symbol model per byte
 *       position, folded into 0..255.
 * Written here for the same reasons as laz_point10.c.
 */
#include <stdlib.h>
#include <string.h>

#include "lidar/laz/laz_items.h"

int ih__laz_byte_init(ih_laz_byte *b, int version, uint32_t number) {
  memset(b, 0, sizeof *b);
  b->version = version;
  b->number = number;
  if (number == 0) return -1;
  b->last = calloc(number, 1);
  int bad = !b->last;
  if (!bad && version == 1) {
    bad = ih__intdec_init(&b->ic_byte, 8, number, 8, 0);
  } else if (!bad) {
    b->m_byte = calloc(number, sizeof *b->m_byte);
    bad = !b->m_byte;
    for (uint32_t i = 0; !bad && i < number; i++) bad = ih__arith_model_init(&b->m_byte[i], 256);
  }
  if (bad) {
    ih__laz_byte_free(b);
    return -1;
  }
  return 0;
}

void ih__laz_byte_free(ih_laz_byte *b) {
  if (b->m_byte) {
    for (uint32_t i = 0; i < b->number; i++) ih__arith_model_free(&b->m_byte[i]);
    free(b->m_byte);
    b->m_byte = NULL;
  }
  ih__intdec_free(&b->ic_byte);
  free(b->last);
  b->last = NULL;
}

void ih__laz_byte_begin(ih_laz_byte *b, const uint8_t *first) {
  if (b->version == 1)
    ih__intdec_reset(&b->ic_byte);
  else
    for (uint32_t i = 0; i < b->number; i++) ih__arith_model_reset(&b->m_byte[i]);
  memcpy(b->last, first, b->number);
}

void ih__laz_byte_v1_decode(ih_laz_byte *b, ih_arith_decoder *d, uint8_t *out) {
  for (uint32_t i = 0; i < b->number; i++)
    b->last[i] = out[i] = (uint8_t)ih__intdec_decompress(&b->ic_byte, d, b->last[i], i);
}

void ih__laz_byte_v2_decode(ih_laz_byte *b, ih_arith_decoder *d, uint8_t *out) {
  for (uint32_t i = 0; i < b->number; i++)
    b->last[i] = out[i] = (uint8_t)(b->last[i] + ih_arith_decode_symbol(d, &b->m_byte[i]));
}
