/* src/lidar/laz/laz_wave14.c: the WAVEPACKET14 item (29 bytes: descriptor index, u64
 * offset, u32 size, f32 return point, f32 x/y/z) of LASzip's layered compression,
 * versions 3 and 4, one layer.
 *
 * Follows LASreadItemCompressed_WAVEPACKET14_v3/_v4 of LASzip 3.4 (lasreaditem
 * compressed_v3.cpp, _v4.cpp), written anew in C: the index as a 256-symbol model; the
 * offset as "same", "last + last size", "last + a 32-bit difference" or a raw 64-bit
 * value (a 4-symbol model chosen by the last choice); size, return point and x/y/z as
 * integer corrections to the last values (floats by their bits). Version 3's context
 * switch as in laz_rgb14.c. No shared file holds wave packets: this item is checked
 * by tests/unit/test_laz_layered.c's round trip through a port of LASzip's writer only.
 * Written here because no Debian package ships a LAZ decoder for C.
 */
#include <stdlib.h>
#include <string.h>

#include "isohyp/las.h"
#include "lidar/las_internal.h"
#include "lidar/laz/laz_layered_items.h"

typedef struct {
  int used, alloc;
  uint8_t last[29];
  int32_t last_diff_32;
  uint32_t sym_last_offset_diff;
  ih_arith_model packet_index, offset_diff[4];
  ih_int_decompressor ic_offset_diff, ic_packet_size, ic_return_point, ic_xyz;
} wave_ctx;

struct ih_lz_wave14 {
  unsigned version;
  int requested, active, nomem;
  unsigned cur;
  ih_arith_decoder dec;
  wave_ctx ctx[4];
};

static void free_models(wave_ctx *c) {
  ih__arith_model_free(&c->packet_index);
  for (int i = 0; i < 4; i++) ih__arith_model_free(&c->offset_diff[i]);
  ih__intdec_free(&c->ic_offset_diff);
  ih__intdec_free(&c->ic_packet_size);
  ih__intdec_free(&c->ic_return_point);
  ih__intdec_free(&c->ic_xyz);
  c->alloc = 0;
}

static int ctx_create(ih_lz_wave14 *W, unsigned ci, const uint8_t *from) {
  wave_ctx *c = &W->ctx[ci];
  if (W->active) {
    if (!c->alloc) {
      int bad = ih__arith_model_init(&c->packet_index, 256);
      for (int i = 0; i < 4; i++) bad |= ih__arith_model_init(&c->offset_diff[i], 4);
      bad |= ih__intdec_init(&c->ic_offset_diff, 32, 1, 8, 0);
      bad |= ih__intdec_init(&c->ic_packet_size, 32, 1, 8, 0);
      bad |= ih__intdec_init(&c->ic_return_point, 32, 1, 8, 0);
      bad |= ih__intdec_init(&c->ic_xyz, 32, 3, 8, 0);
      if (bad) {
        free_models(c);
        W->nomem = 1;
        return -1;
      }
      c->alloc = 1;
    }
    ih__arith_model_reset(&c->packet_index);
    for (int i = 0; i < 4; i++) ih__arith_model_reset(&c->offset_diff[i]);
    ih__intdec_reset(&c->ic_offset_diff);
    ih__intdec_reset(&c->ic_packet_size);
    ih__intdec_reset(&c->ic_return_point);
    ih__intdec_reset(&c->ic_xyz);
  }
  c->last_diff_32 = 0;
  c->sym_last_offset_diff = 0;
  if (c->last != from) memcpy(c->last, from, 29);
  c->used = 1;
  return 0;
}

ih_lz_wave14 *ih__lz_wave14_new(unsigned version, unsigned skip) {
  ih_lz_wave14 *W = calloc(1, sizeof *W);
  if (!W) return NULL;
  W->version = version;
  W->requested = !(skip & IH_SKIP_WAVEPACKET);
  return W;
}

void ih__lz_wave14_free(ih_lz_wave14 *W) {
  if (!W) return;
  for (int c = 0; c < 4; c++) free_models(&W->ctx[c]);
  free(W);
}

int ih__lz_wave14_begin(ih_lz_wave14 *W, const uint8_t *first, const ih_lz_layer *layers,
                        uint8_t *first_out, unsigned ctx) {
  W->nomem = 0;
  W->active = W->requested && layers[0].len > 0;
  if (W->active) ih_lz_layer_open(&W->dec, &layers[0]);
  else memset(&W->dec, 0, sizeof W->dec);
  for (int c = 0; c < 4; c++) W->ctx[c].used = 0;
  W->cur = ctx & 3;
  if (W->requested) memcpy(first_out, first, 29);
  else memset(first_out, 0, 29);
  return ctx_create(W, W->cur, first_out);
}

static void decode_one(ih_arith_decoder *d, wave_ctx *c, uint8_t *last) {
  uint8_t item[29];
  item[0] = (uint8_t)ih_arith_decode_symbol(d, &c->packet_index);
  uint64_t last_offset = ih_le64(last + 1);
  uint32_t last_size = ih_le32(last + 9);
  c->sym_last_offset_diff = ih_arith_decode_symbol(d, &c->offset_diff[c->sym_last_offset_diff]);
  uint64_t offset;
  switch (c->sym_last_offset_diff) {
    case 0: offset = last_offset; break;
    case 1: offset = last_offset + last_size; break;
    case 2:
      c->last_diff_32 = ih__intdec_decompress(&c->ic_offset_diff, d, c->last_diff_32, 0);
      offset = last_offset + (uint64_t)(int64_t)c->last_diff_32;
      break;
    default: offset = ih_arith_read_int64(d); break;
  }
  ih_lz_st64(item + 1, offset);
  ih_lz_st32(item + 9, (uint32_t)ih__intdec_decompress(&c->ic_packet_size, d, (int32_t)last_size, 0));
  ih_lz_st32(item + 13, (uint32_t)ih__intdec_decompress(&c->ic_return_point, d, (int32_t)ih_le32(last + 13), 0));
  for (int k = 0; k < 3; k++)
    ih_lz_st32(item + 17 + 4 * k,
               (uint32_t)ih__intdec_decompress(&c->ic_xyz, d, (int32_t)ih_le32(last + 17 + 4 * k), (uint32_t)k));
  memcpy(last, item, 29);
}

void ih__lz_wave14_decode(ih_lz_wave14 *W, uint8_t *out, size_t stride, size_t n, const uint8_t *ctx) {
  for (size_t p = 0; p < n; p++, out += stride) {
    unsigned want = ctx[p] & 3, li = W->cur;
    if (want != W->cur) {
      unsigned old = W->cur;
      W->cur = want;
      if (!W->ctx[want].used) {
        if (ctx_create(W, want, W->ctx[old].last)) {
          memset(out, 0, 29);
          continue;
        }
        li = want;
      } else if (W->version >= 4) {
        li = want;
      }
    }
    if (W->nomem) {
      memset(out, 0, 29);
      continue;
    }
    uint8_t *last = W->ctx[li].last;
    if (W->active) decode_one(&W->dec, &W->ctx[W->cur], last);
    memcpy(out, last, 29);
  }
}

ih_status ih__lz_wave14_check(const ih_lz_wave14 *W, ih_error *err) {
  if (W->nomem) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the WAVEPACKET14 models");
  if (W->active && W->dec.overrun > IH_LZ_MAX_OVERRUN)
    return ih_fail(err, IH_ERR_FORMAT,
                   "WAVEPACKET14 layer 'wave packet' was read %u bytes past its end (corrupt or truncated chunk)",
                   W->dec.overrun);
  return IH_OK;
}
