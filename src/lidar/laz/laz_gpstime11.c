/* src/lidar/laz/laz_gpstime11.c: LASzip's GPSTIME11 item decompressor, versions 1 and 2
 * (the 8-byte GPS time of point formats 1, 3, 4, 5).
 *
 * Follows LASzip 3.4's LASreadItemCompressed_GPSTIME11_v1 / _v2. The double is
 * predicted as the 64-bit integer of its bit pattern:
 *   v1: one sequence; after a zero difference a 3-symbol model says unchanged / a
 *       32-bit difference / a raw 64-bit value; otherwise a 512-symbol "multiplier"
 *       of the last difference selects one of 6 IntegerCompressor contexts
 *       (510 = raw 64-bit value, 511 = unchanged).
 *   v2: four interleaved sequences (multiple returns or flight lines mixing times):
 *       after a zero difference a 6-symbol model (unchanged, 32-bit difference, new
 *       sequence from a 64-bit value coded as predicted high word + raw low word,
 *       switch to sequence last+1..3); otherwise a 516-symbol multiplier model:
 *       0 = small difference, 1 = same as last, 2..499 multiples, 500 = large
 *       multiple, 501..510 negative multiples, 511 unchanged, 512 new sequence,
 *       513..515 switch sequence. The "extreme counter" adopts a difference as the
 *       new reference after 4 consecutive outliers.
 * Integer products wrap as LASzip's 32-bit arithmetic does (done in unsigned here to
 * stay defined in C). A switch of sequence decodes the point again in the new one;
 * a valid stream switches at most once per point, so a corrupt one that keeps
 * switching is cut off after 4 (LASzip would recurse without bound).
 */
#include <string.h>

#include "lidar/las_internal.h"
#include "lidar/laz/laz_items.h"

#define V1_MULTIMAX 512
#define V2_MULTI 500
#define V2_MULTI_MINUS (-10)
#define V2_MULTI_UNCHANGED (V2_MULTI - V2_MULTI_MINUS + 1) /* 511 */
#define V2_MULTI_CODE_FULL (V2_MULTI - V2_MULTI_MINUS + 2) /* 512 */
#define V2_MULTI_TOTAL (V2_MULTI - V2_MULTI_MINUS + 6)     /* 516 */

static inline int32_t mul32(int32_t a, int32_t b) { return (int32_t)((uint32_t)a * (uint32_t)b); }

int ih__laz_gpstime11_init(ih_laz_gpstime11 *g, int version) {
  memset(g, 0, sizeof *g);
  g->version = version;
  int bad;
  if (version == 1)
    bad = ih__arith_model_init(&g->m_multi, V1_MULTIMAX) || ih__arith_model_init(&g->m_0diff, 3) ||
          ih__intdec_init(&g->ic_time, 32, 6, 8, 0);
  else
    bad = ih__arith_model_init(&g->m_multi, V2_MULTI_TOTAL) || ih__arith_model_init(&g->m_0diff, 6) ||
          ih__intdec_init(&g->ic_time, 32, 9, 8, 0);
  if (bad) {
    ih__laz_gpstime11_free(g);
    return -1;
  }
  return 0;
}

void ih__laz_gpstime11_free(ih_laz_gpstime11 *g) {
  ih__arith_model_free(&g->m_multi);
  ih__arith_model_free(&g->m_0diff);
  ih__intdec_free(&g->ic_time);
}

void ih__laz_gpstime11_begin(ih_laz_gpstime11 *g, const uint8_t *first) {
  ih__arith_model_reset(&g->m_multi);
  ih__arith_model_reset(&g->m_0diff);
  ih__intdec_reset(&g->ic_time);
  g->last = g->next = 0;
  for (int i = 0; i < 4; i++) {
    g->last_time[i] = 0;
    g->last_diff[i] = 0;
    g->extreme_counter[i] = 0;
  }
  g->last_time[0] = ih_le64(first);
}

void ih__laz_gpstime11_v1_decode(ih_laz_gpstime11 *g, ih_arith_decoder *d, uint8_t *out) {
  if (g->last_diff[0] == 0) {
    uint32_t multi = ih_arith_decode_symbol(d, &g->m_0diff);
    if (multi == 1) {
      g->last_diff[0] = ih__intdec_decompress(&g->ic_time, d, 0, 0);
      g->last_time[0] += (uint64_t)(int64_t)g->last_diff[0];
    } else if (multi == 2) {
      g->last_time[0] = ih_arith_read_int64(d);
    }
  } else {
    int32_t multi = (int32_t)ih_arith_decode_symbol(d, &g->m_multi);
    int32_t last = g->last_diff[0], diff;
    if (multi < V1_MULTIMAX - 2) {
      if (multi == 1) {
        diff = ih__intdec_decompress(&g->ic_time, d, last, 1);
        g->last_diff[0] = diff;
        g->extreme_counter[0] = 0;
      } else if (multi == 0) {
        diff = ih__intdec_decompress(&g->ic_time, d, last / 4, 2);
        if (++g->extreme_counter[0] > 3) {
          g->last_diff[0] = diff;
          g->extreme_counter[0] = 0;
        }
      } else if (multi < 10) {
        diff = ih__intdec_decompress(&g->ic_time, d, mul32(multi, last), 3);
      } else if (multi < 50) {
        diff = ih__intdec_decompress(&g->ic_time, d, mul32(multi, last), 4);
      } else {
        diff = ih__intdec_decompress(&g->ic_time, d, mul32(multi, last), 5);
        if (multi == V1_MULTIMAX - 3 && ++g->extreme_counter[0] > 3) {
          g->last_diff[0] = diff;
          g->extreme_counter[0] = 0;
        }
      }
      g->last_time[0] += (uint64_t)(int64_t)diff;
    } else if (multi < V1_MULTIMAX - 1) {
      g->last_time[0] = ih_arith_read_int64(d);
    }
  }
  ih_st64(out, g->last_time[0]);
}

/* A new sequence: the high word predicted from the current sequence's, the low raw. */
static void v2_new_sequence(ih_laz_gpstime11 *g, ih_arith_decoder *d) {
  g->next = (g->next + 1) & 3;
  uint32_t hi = (uint32_t)ih__intdec_decompress(&g->ic_time, d,
                                                (int32_t)(uint32_t)(g->last_time[g->last] >> 32), 8);
  g->last_time[g->next] = ((uint64_t)hi << 32) | ih_arith_read_int(d);
  g->last = g->next;
  g->last_diff[g->last] = 0;
  g->extreme_counter[g->last] = 0;
}

void ih__laz_gpstime11_v2_decode(ih_laz_gpstime11 *g, ih_arith_decoder *d, uint8_t *out) {
  for (int tries = 0; tries < 4; tries++) {
    uint32_t last = g->last;
    if (g->last_diff[last] == 0) {
      uint32_t multi = ih_arith_decode_symbol(d, &g->m_0diff);
      if (multi == 1) {
        g->last_diff[last] = ih__intdec_decompress(&g->ic_time, d, 0, 0);
        g->last_time[last] += (uint64_t)(int64_t)g->last_diff[last];
        g->extreme_counter[last] = 0;
      } else if (multi == 2) {
        v2_new_sequence(g, d);
      } else if (multi > 2) {
        g->last = (last + multi - 2) & 3;
        continue;
      }
      break;
    }
    int32_t multi = (int32_t)ih_arith_decode_symbol(d, &g->m_multi);
    int32_t ld = g->last_diff[last];
    if (multi == 1) {
      g->last_time[last] += (uint64_t)(int64_t)ih__intdec_decompress(&g->ic_time, d, ld, 1);
      g->extreme_counter[last] = 0;
    } else if (multi < V2_MULTI_UNCHANGED) {
      int32_t diff;
      if (multi == 0) {
        diff = ih__intdec_decompress(&g->ic_time, d, 0, 7);
        if (++g->extreme_counter[last] > 3) {
          g->last_diff[last] = diff;
          g->extreme_counter[last] = 0;
        }
      } else if (multi < V2_MULTI) {
        diff = ih__intdec_decompress(&g->ic_time, d, mul32(multi, ld), multi < 10 ? 2 : 3);
      } else if (multi == V2_MULTI) {
        diff = ih__intdec_decompress(&g->ic_time, d, mul32(V2_MULTI, ld), 4);
        if (++g->extreme_counter[last] > 3) {
          g->last_diff[last] = diff;
          g->extreme_counter[last] = 0;
        }
      } else {
        multi = V2_MULTI - multi;
        if (multi > V2_MULTI_MINUS) {
          diff = ih__intdec_decompress(&g->ic_time, d, mul32(multi, ld), 5);
        } else {
          diff = ih__intdec_decompress(&g->ic_time, d, mul32(V2_MULTI_MINUS, ld), 6);
          if (++g->extreme_counter[last] > 3) {
            g->last_diff[last] = diff;
            g->extreme_counter[last] = 0;
          }
        }
      }
      g->last_time[last] += (uint64_t)(int64_t)diff;
    } else if (multi == V2_MULTI_CODE_FULL) {
      v2_new_sequence(g, d);
    } else if (multi > V2_MULTI_CODE_FULL) {
      g->last = (last + (uint32_t)multi - V2_MULTI_CODE_FULL) & 3;
      continue;
    }
    break;
  }
  ih_st64(out, g->last_time[g->last]);
}
