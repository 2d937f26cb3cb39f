/* src/lidar/laz/laz_items.h: the per-item decompressors of LASzip's point-wise coding
 * (compressors 1 and 2, point formats 0–5): POINT10, GPSTIME11, RGB12 and BYTE
 * (extra bytes), item versions 1 and 2. Internal to src/lidar/.
 *
 * Each item keeps its models and its "last item" in a struct. The protocol, as in
 * LASzip's LASreadItemCompressed_*::init/read (lasreaditemcompressed_v1.cpp, _v2.cpp):
 * _init() allocates the models once (one decoder per thread), _begin() restarts every
 * model from the chunk's first, raw, item, and _decode() decodes the next item from the
 * chunk's shared arithmetic stream and writes its uncompressed little-endian bytes.
 * Nothing is allocated per point, except POINT10's lazily created per-value models,
 * at most 768 over a decoder's life; if one cannot be allocated, `nomem` is set, a
 * spare model stands in (the output is then garbage) and the caller reports the error.
 *
 * Decoded values are only ever used as array indices after masking (a 3-bit return
 * number, a byte), so a corrupt stream produces wrong records, never a bad access.
 */
#ifndef IH_LIDAR_LAZ_ITEMS_H
#define IH_LIDAR_LAZ_ITEMS_H

#include "lidar/laz/laz_median5.h"
#include <stddef.h>
#include <stdint.h>

#include "lidar/laz/laz_arith.h"

static inline void ih_st16(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
static inline void ih_st32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
  p[2] = (uint8_t)(v >> 16);
  p[3] = (uint8_t)(v >> 24);
}
static inline void ih_st64(uint8_t *p, uint64_t v) {
  ih_st32(p, (uint32_t)v);
  ih_st32(p + 4, (uint32_t)(v >> 32));
}

/* ---- POINT10 (20 bytes: X Y Z intensity, return byte, class, scan angle, user, source) */


typedef struct ih_laz_point10 {
  int version; /* 1 or 2 */
  /* the last point */
  int32_t x, y, z;
  uint16_t intensity, source;
  uint8_t bits, cls, scan, user;
  /* v1 state */
  int32_t last_x_diff[3], last_y_diff[3];
  int last_incr;
  /* v2 state */
  ih_median5 med_x[16], med_y[16];
  uint16_t last_intensity[16];
  int32_t last_height[8];
  /* models */
  ih_arith_model m_changed;
  ih_arith_model m_scan[2]; /* v2 */
  ih_int_decompressor ic_dx, ic_dy, ic_z, ic_intensity, ic_source;
  ih_int_decompressor ic_scan; /* v1 */
  /* per-value models of the return byte, class and user data, created on first use;
   * epoch[] says in which chunk a model was last reset (reset on first use per chunk) */
  ih_arith_model *m_byte[3][256];
  uint32_t epoch[3][256];
  uint32_t cur_epoch;
  ih_arith_model spare;
  int nomem;
} ih_laz_point10;

int ih__laz_point10_init(ih_laz_point10 *p, int version); /* 0, or -1 out of memory */
void ih__laz_point10_free(ih_laz_point10 *p);
void ih__laz_point10_begin(ih_laz_point10 *p, const uint8_t *first);
void ih__laz_point10_v1_decode(ih_laz_point10 *p, ih_arith_decoder *d, uint8_t *out);
void ih__laz_point10_v2_decode(ih_laz_point10 *p, ih_arith_decoder *d, uint8_t *out);

/* ---- GPSTIME11 (8 bytes: the double's bit pattern, predicted as a 64-bit integer) */

typedef struct ih_laz_gpstime11 {
  int version;
  uint32_t last, next;         /* v2: current and most recently started sequence */
  uint64_t last_time[4];       /* v1 uses [0] */
  int32_t last_diff[4];
  int32_t extreme_counter[4];
  ih_arith_model m_multi, m_0diff;
  ih_int_decompressor ic_time;
} ih_laz_gpstime11;

int ih__laz_gpstime11_init(ih_laz_gpstime11 *g, int version);
void ih__laz_gpstime11_free(ih_laz_gpstime11 *g);
void ih__laz_gpstime11_begin(ih_laz_gpstime11 *g, const uint8_t *first);
void ih__laz_gpstime11_v1_decode(ih_laz_gpstime11 *g, ih_arith_decoder *d, uint8_t *out);
void ih__laz_gpstime11_v2_decode(ih_laz_gpstime11 *g, ih_arith_decoder *d, uint8_t *out);

/* ---- RGB12 (6 bytes: R G B, 16 bits each) */

typedef struct ih_laz_rgb12 {
  int version;
  uint16_t last[3];
  ih_arith_model m_used;
  ih_arith_model m_diff[6];   /* v2 */
  ih_int_decompressor ic_rgb; /* v1 */
} ih_laz_rgb12;

int ih__laz_rgb12_init(ih_laz_rgb12 *c, int version);
void ih__laz_rgb12_free(ih_laz_rgb12 *c);
void ih__laz_rgb12_begin(ih_laz_rgb12 *c, const uint8_t *first);
void ih__laz_rgb12_v1_decode(ih_laz_rgb12 *c, ih_arith_decoder *d, uint8_t *out);
void ih__laz_rgb12_v2_decode(ih_laz_rgb12 *c, ih_arith_decoder *d, uint8_t *out);

/* ---- BYTE (extra bytes, `number` of them) */

typedef struct ih_laz_byte {
  int version;
  uint32_t number;
  uint8_t *last;              /* [number] */
  ih_arith_model *m_byte;     /* v2: [number] */
  ih_int_decompressor ic_byte; /* v1: `number` contexts */
} ih_laz_byte;

int ih__laz_byte_init(ih_laz_byte *b, int version, uint32_t number);
void ih__laz_byte_free(ih_laz_byte *b);
void ih__laz_byte_begin(ih_laz_byte *b, const uint8_t *first);
void ih__laz_byte_v1_decode(ih_laz_byte *b, ih_arith_decoder *d, uint8_t *out);
void ih__laz_byte_v2_decode(ih_laz_byte *b, ih_arith_decoder *d, uint8_t *out);

#endif
