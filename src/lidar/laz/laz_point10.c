/* src/lidar/laz/laz_point10.c: LASzip's POINT10 item decompressor, versions 1 and 2 (the
 * 20 core bytes of point formats 0–5).
 *
 * Follows LASzip 3.4's LASreadItemCompressed_POINT10_v1 / _v2 (lasreaditemcompressed_v1.cpp,
 * lasreaditemcompressed_v2.cpp, laszip_common_v2.hpp), which are the specification:
 *   v1: X and Y differences predicted by the median of the last three differences,
 *       Z by the last Z; the bit counts k of the X (and Y) corrections select the Y
 *       and Z contexts; then a 6-bit "changed values" symbol (intensity 32, return byte
 *       16, class 8, scan angle 4, user data 2, point source 1) says which other fields
 *       are coded: intensity and point source by an IntegerCompressor, the scan angle by
 *       one with 2 contexts (k < 3), the bytes by a 256-symbol model per previous value.
 *   v2: the changed-values symbol first (return byte 32, intensity 16, class 8, scan
 *       angle 4, user data 2, source 1); the return number r and count n pick a context
 *       m = number_return_map[n][r] and a level l = number_return_level[n][r];
 *       intensity is predicted per m (and kept when unchanged), the scan angle is a
 *       byte difference per scan direction; X and Y differences are predicted by a
 *       streaming median of the last 5 differences per m, Z by the last Z per level l,
 *       with contexts from n == 1 and the even part of the correction bit counts.
 * Written here (not linked from LASzip) because no Debian package ships LASzip for C,
 * and so that hostile input cannot overrun anything (see laz_items.h).
 */
#include <stdlib.h>
#include <string.h>

#include "lidar/las_internal.h"
#include "lidar/laz/laz_items.h"
#include "lidar/laz/laz_median5.h"

/* LASzip's number_return_map and number_return_level (laszip_common_v2.hpp), indexed
 * [n][r]; they also give distinct contexts to malformed r/n combinations. */
static const uint8_t return_map[8][8] = {
    {15, 14, 13, 12, 11, 10, 9, 8},   {14, 0, 1, 3, 6, 10, 10, 9},
    {13, 1, 2, 4, 7, 11, 11, 10},     {12, 3, 4, 5, 8, 12, 12, 11},
    {11, 6, 7, 8, 9, 13, 13, 12},     {10, 10, 11, 12, 13, 14, 14, 13},
    {9, 10, 11, 12, 13, 14, 15, 14},  {8, 9, 10, 11, 12, 13, 14, 15}};
static const uint8_t return_level[8][8] = {
    {0, 1, 2, 3, 4, 5, 6, 7}, {1, 0, 1, 2, 3, 4, 5, 6}, {2, 1, 0, 1, 2, 3, 4, 5},
    {3, 2, 1, 0, 1, 2, 3, 4}, {4, 3, 2, 1, 0, 1, 2, 3}, {5, 4, 3, 2, 1, 0, 1, 2},
    {6, 5, 4, 3, 2, 1, 0, 1}, {7, 6, 5, 4, 3, 2, 1, 0}};

enum { BYTE_RETURN = 0, BYTE_CLASS = 1, BYTE_USER = 2 };


static int32_t median3(const int32_t *d) {
  if (d[0] < d[1]) {
    if (d[1] < d[2]) return d[1];
    if (d[0] < d[2]) return d[2];
    return d[0];
  }
  if (d[0] < d[2]) return d[0];
  if (d[1] < d[2]) return d[2];
  return d[1];
}

int ih__laz_point10_init(ih_laz_point10 *p, int version) {
  memset(p, 0, sizeof *p);
  p->version = version;
  int bad = ih__arith_model_init(&p->m_changed, 64) || ih__arith_model_init(&p->spare, 256);
  if (version == 1) {
    bad = bad || ih__intdec_init(&p->ic_dx, 32, 1, 8, 0) || ih__intdec_init(&p->ic_dy, 32, 20, 8, 0) ||
          ih__intdec_init(&p->ic_z, 32, 20, 8, 0) || ih__intdec_init(&p->ic_intensity, 16, 1, 8, 0) ||
          ih__intdec_init(&p->ic_scan, 8, 2, 8, 0) || ih__intdec_init(&p->ic_source, 16, 1, 8, 0);
  } else {
    bad = bad || ih__intdec_init(&p->ic_intensity, 16, 4, 8, 0) ||
          ih__arith_model_init(&p->m_scan[0], 256) || ih__arith_model_init(&p->m_scan[1], 256) ||
          ih__intdec_init(&p->ic_source, 16, 1, 8, 0) || ih__intdec_init(&p->ic_dx, 32, 2, 8, 0) ||
          ih__intdec_init(&p->ic_dy, 32, 22, 8, 0) || ih__intdec_init(&p->ic_z, 32, 20, 8, 0);
  }
  if (bad) {
    ih__laz_point10_free(p);
    return -1;
  }
  return 0;
}

void ih__laz_point10_free(ih_laz_point10 *p) {
  ih__arith_model_free(&p->m_changed);
  ih__arith_model_free(&p->spare);
  ih__arith_model_free(&p->m_scan[0]);
  ih__arith_model_free(&p->m_scan[1]);
  ih__intdec_free(&p->ic_dx);
  ih__intdec_free(&p->ic_dy);
  ih__intdec_free(&p->ic_z);
  ih__intdec_free(&p->ic_intensity);
  ih__intdec_free(&p->ic_scan);
  ih__intdec_free(&p->ic_source);
  for (int k = 0; k < 3; k++)
    for (int i = 0; i < 256; i++) {
      if (p->m_byte[k][i]) {
        ih__arith_model_free(p->m_byte[k][i]);
        free(p->m_byte[k][i]);
        p->m_byte[k][i] = NULL;
      }
    }
}

static void load_last(ih_laz_point10 *p, const uint8_t *r) {
  p->x = (int32_t)ih_le32(r);
  p->y = (int32_t)ih_le32(r + 4);
  p->z = (int32_t)ih_le32(r + 8);
  p->intensity = ih_le16(r + 12);
  p->bits = r[14];
  p->cls = r[15];
  p->scan = r[16];
  p->user = r[17];
  p->source = ih_le16(r + 18);
}

static inline void store_last(const ih_laz_point10 *p, uint8_t *out) {
  ih_st32(out, (uint32_t)p->x);
  ih_st32(out + 4, (uint32_t)p->y);
  ih_st32(out + 8, (uint32_t)p->z);
  ih_st16(out + 12, p->intensity);
  out[14] = p->bits;
  out[15] = p->cls;
  out[16] = p->scan;
  out[17] = p->user;
  ih_st16(out + 18, p->source);
}

void ih__laz_point10_begin(ih_laz_point10 *p, const uint8_t *first) {
  /* a model created or reset in an earlier chunk is reset on its first use here */
  if (++p->cur_epoch == 0) {
    memset(p->epoch, 0, sizeof p->epoch);
    p->cur_epoch = 1;
  }
  ih__arith_model_reset(&p->m_changed);
  ih__intdec_reset(&p->ic_dx);
  ih__intdec_reset(&p->ic_dy);
  ih__intdec_reset(&p->ic_z);
  ih__intdec_reset(&p->ic_intensity);
  ih__intdec_reset(&p->ic_source);
  load_last(p, first);
  if (p->version == 1) {
    ih__intdec_reset(&p->ic_scan);
    for (int i = 0; i < 3; i++) p->last_x_diff[i] = p->last_y_diff[i] = 0;
    p->last_incr = 0;
  } else {
    ih__arith_model_reset(&p->m_scan[0]);
    ih__arith_model_reset(&p->m_scan[1]);
    for (int i = 0; i < 16; i++) {
      ih_median5_init(&p->med_x[i]);
      ih_median5_init(&p->med_y[i]);
      p->last_intensity[i] = 0;
    }
    memset(p->last_height, 0, sizeof p->last_height);
    p->intensity = 0; /* v2 predicts intensity from 0, not from the raw first point */
  }
}

/* The 256-symbol model for field `k` after previous value `v`, created or reset on
 * its first use in this chunk. */
static ih_arith_model *byte_model(ih_laz_point10 *p, int k, uint8_t v) {
  ih_arith_model *m = p->m_byte[k][v];
  if (m && p->epoch[k][v] == p->cur_epoch) return m;
  if (!m) {
    m = malloc(sizeof *m);
    if (!m || ih__arith_model_init(m, 256)) {
      free(m);
      p->nomem = 1;
      ih__arith_model_reset(&p->spare);
      return &p->spare;
    }
    p->m_byte[k][v] = m;
  } else {
    ih__arith_model_reset(m);
  }
  p->epoch[k][v] = p->cur_epoch;
  return m;
}

static inline uint32_t k_ctx(uint32_t k, uint32_t cap) { return k < cap ? k : cap; }

void ih__laz_point10_v1_decode(ih_laz_point10 *p, ih_arith_decoder *d, uint8_t *out) {
  int32_t median_x = median3(p->last_x_diff), median_y = median3(p->last_y_diff);
  int32_t x_diff = ih__intdec_decompress(&p->ic_dx, d, median_x, 0);
  p->x = (int32_t)((uint32_t)p->x + (uint32_t)x_diff);
  uint32_t k_bits = p->ic_dx.k;
  int32_t y_diff = ih__intdec_decompress(&p->ic_dy, d, median_y, k_ctx(k_bits, 19));
  p->y = (int32_t)((uint32_t)p->y + (uint32_t)y_diff);
  k_bits = (k_bits + p->ic_dy.k) / 2;
  p->z = ih__intdec_decompress(&p->ic_z, d, p->z, k_ctx(k_bits, 19));

  uint32_t changed = ih_arith_decode_symbol(d, &p->m_changed);
  if (changed) {
    if (changed & 32)
      p->intensity = (uint16_t)ih__intdec_decompress(&p->ic_intensity, d, p->intensity, 0);
    if (changed & 16) p->bits = (uint8_t)ih_arith_decode_symbol(d, byte_model(p, BYTE_RETURN, p->bits));
    if (changed & 8) p->cls = (uint8_t)ih_arith_decode_symbol(d, byte_model(p, BYTE_CLASS, p->cls));
    if (changed & 4) p->scan = (uint8_t)ih__intdec_decompress(&p->ic_scan, d, p->scan, k_bits < 3);
    if (changed & 2) p->user = (uint8_t)ih_arith_decode_symbol(d, byte_model(p, BYTE_USER, p->user));
    if (changed & 1) p->source = (uint16_t)ih__intdec_decompress(&p->ic_source, d, p->source, 0);
  }
  p->last_x_diff[p->last_incr] = x_diff;
  p->last_y_diff[p->last_incr] = y_diff;
  if (++p->last_incr > 2) p->last_incr = 0;
  store_last(p, out);
}

void ih__laz_point10_v2_decode(ih_laz_point10 *p, ih_arith_decoder *d, uint8_t *out) {
  uint32_t changed = ih_arith_decode_symbol(d, &p->m_changed);
  uint32_t r, n, m, l;
  if (changed) {
    if (changed & 32) p->bits = (uint8_t)ih_arith_decode_symbol(d, byte_model(p, BYTE_RETURN, p->bits));
    r = p->bits & 7;
    n = (p->bits >> 3) & 7;
    m = return_map[n][r];
    l = return_level[n][r];
    if (changed & 16) {
      p->intensity = (uint16_t)ih__intdec_decompress(&p->ic_intensity, d, p->last_intensity[m],
                                                     m < 3 ? m : 3);
      p->last_intensity[m] = p->intensity;
    } else {
      p->intensity = p->last_intensity[m];
    }
    if (changed & 8) p->cls = (uint8_t)ih_arith_decode_symbol(d, byte_model(p, BYTE_CLASS, p->cls));
    if (changed & 4) {
      uint32_t v = ih_arith_decode_symbol(d, &p->m_scan[(p->bits >> 6) & 1]);
      p->scan = (uint8_t)(v + p->scan);
    }
    if (changed & 2) p->user = (uint8_t)ih_arith_decode_symbol(d, byte_model(p, BYTE_USER, p->user));
    if (changed & 1) p->source = (uint16_t)ih__intdec_decompress(&p->ic_source, d, p->source, 0);
  } else {
    /* nothing else changed: the intensity stays the previous point's (LASzip) */
    r = p->bits & 7;
    n = (p->bits >> 3) & 7;
    m = return_map[n][r];
    l = return_level[n][r];
  }
  uint32_t n1 = (n == 1);
  int32_t diff = ih__intdec_decompress(&p->ic_dx, d, p->med_x[m].v[2], n1);
  p->x = (int32_t)((uint32_t)p->x + (uint32_t)diff);
  ih_median5_add(&p->med_x[m], diff);

  uint32_t k_bits = p->ic_dx.k;
  diff = ih__intdec_decompress(&p->ic_dy, d, p->med_y[m].v[2],
                               n1 + (k_bits < 20 ? (k_bits & ~1u) : 20));
  p->y = (int32_t)((uint32_t)p->y + (uint32_t)diff);
  ih_median5_add(&p->med_y[m], diff);

  k_bits = (p->ic_dx.k + p->ic_dy.k) / 2;
  p->z = ih__intdec_decompress(&p->ic_z, d, p->last_height[l],
                               n1 + (k_bits < 18 ? (k_bits & ~1u) : 18));
  p->last_height[l] = p->z;
  store_last(p, out);
}
