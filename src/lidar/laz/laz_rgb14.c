/* src/lidar/laz/laz_rgb14.c: the RGB14 (6 bytes, 1 layer) and RGBNIR14 (8 bytes, layers
 * RGB and NIR) items of LASzip's layered compression, versions 3 and 4.
 *
 * Follows LASreadItemCompressed_RGB14_v3/_v4 and RGBNIR14_v3/_v4 of LASzip 3.4
 * (lasreaditemcompressed_v3.cpp, _v4.cpp), written anew in C: per scanner-channel
 * context, a "bytes used" symbol says which of the 6 colour bytes changed; red's low
 * and high bytes are coded as differences to the last red, green's and blue's as
 * differences to the last value shifted by red's (and, for blue, green's) change,
 * clamped to 0..255; when bit 6 is clear the point is grey (green = blue = red).
 * NIR: a 4-symbol "bytes used" and a difference per byte. RGB14 and RGBNIR14 differ
 * only in the NIR layer, so they share this code. Version 3 keeps predicting from the
 * previous context's last colour when it switches to a context already in use
 * (LASzip's behaviour, reproduced); version 4 switches to that context's own.
 * Written here because no Debian package ships a LAZ decoder for C.
 */
#include <stdlib.h>
#include <string.h>

#include "isohyp/las.h"
#include "lidar/laz/laz_layered_items.h"

typedef struct {
  int used;
  unsigned alloc; /* bit 0: RGB models, bit 1: NIR models */
  uint16_t last[4];
  ih_arith_model rgb_used, rgb_diff[6];
  ih_arith_model nir_used, nir_diff[2];
} rgb_ctx;

struct ih_lz_rgb14 {
  int nir;            /* RGBNIR14 */
  unsigned version;
  int req_rgb, req_nir;
  int act_rgb, act_nir; /* requested and non-empty in this chunk */
  int nomem;
  unsigned cur;
  ih_arith_decoder drgb, dnir;
  rgb_ctx ctx[4];
};

static void free_models(rgb_ctx *c) {
  ih__arith_model_free(&c->rgb_used);
  for (int i = 0; i < 6; i++) ih__arith_model_free(&c->rgb_diff[i]);
  ih__arith_model_free(&c->nir_used);
  for (int i = 0; i < 2; i++) ih__arith_model_free(&c->nir_diff[i]);
  c->alloc = 0;
}

static int ctx_create(ih_lz_rgb14 *R, unsigned ci, const uint16_t *from) {
  rgb_ctx *c = &R->ctx[ci];
  if (R->act_rgb) {
    if (!(c->alloc & 1)) {
      int bad = ih__arith_model_init(&c->rgb_used, 128);
      for (int i = 0; i < 6; i++) bad |= ih__arith_model_init(&c->rgb_diff[i], 256);
      if (bad) {
        free_models(c);
        R->nomem = 1;
        return -1;
      }
      c->alloc |= 1;
    }
    ih__arith_model_reset(&c->rgb_used);
    for (int i = 0; i < 6; i++) ih__arith_model_reset(&c->rgb_diff[i]);
  }
  if (R->act_nir) {
    if (!(c->alloc & 2)) {
      int bad = ih__arith_model_init(&c->nir_used, 4);
      for (int i = 0; i < 2; i++) bad |= ih__arith_model_init(&c->nir_diff[i], 256);
      if (bad) {
        free_models(c);
        R->nomem = 1;
        return -1;
      }
      c->alloc |= 2;
    }
    ih__arith_model_reset(&c->nir_used);
    for (int i = 0; i < 2; i++) ih__arith_model_reset(&c->nir_diff[i]);
  }
  uint16_t v[4];
  memcpy(v, from, sizeof v);
  memcpy(c->last, v, sizeof v);
  c->used = 1;
  return 0;
}

ih_lz_rgb14 *ih__lz_rgb14_new(int nir, unsigned version, unsigned skip) {
  ih_lz_rgb14 *R = calloc(1, sizeof *R);
  if (!R) return NULL;
  R->nir = nir;
  R->version = version;
  R->req_rgb = !(skip & IH_SKIP_RGB);
  R->req_nir = nir && !(skip & IH_SKIP_NIR);
  return R;
}

void ih__lz_rgb14_free(ih_lz_rgb14 *R) {
  if (!R) return;
  for (int c = 0; c < 4; c++) free_models(&R->ctx[c]);
  free(R);
}

static void pack(const ih_lz_rgb14 *R, const uint16_t *v, uint8_t *o) {
  ih_lz_st16(o, v[0]);
  ih_lz_st16(o + 2, v[1]);
  ih_lz_st16(o + 4, v[2]);
  if (R->nir) ih_lz_st16(o + 6, v[3]);
}

int ih__lz_rgb14_begin(ih_lz_rgb14 *R, const uint8_t *first, const ih_lz_layer *layers,
                       uint8_t *first_out, unsigned ctx) {
  uint16_t v[4] = {0, 0, 0, 0};
  if (R->req_rgb)
    for (int i = 0; i < 3; i++) v[i] = (uint16_t)(first[2 * i] | first[2 * i + 1] << 8);
  if (R->req_nir) v[3] = (uint16_t)(first[6] | first[7] << 8);
  R->nomem = 0;
  R->act_rgb = R->req_rgb && layers[0].len > 0;
  R->act_nir = R->req_nir && layers[1].len > 0;
  if (R->act_rgb) ih_lz_layer_open(&R->drgb, &layers[0]);
  else memset(&R->drgb, 0, sizeof R->drgb);
  if (R->act_nir) ih_lz_layer_open(&R->dnir, &layers[1]);
  else memset(&R->dnir, 0, sizeof R->dnir);
  for (int c = 0; c < 4; c++) R->ctx[c].used = 0;
  R->cur = ctx & 3;
  pack(R, v, first_out);
  return ctx_create(R, R->cur, v);
}

static inline void decode_rgb(ih_arith_decoder *d, rgb_ctx *c, uint16_t *last) {
  uint32_t sym = ih_arith_decode_symbol(d, &c->rgb_used);
  uint32_t lo0 = last[0] & 0xFF, hi0 = last[0] >> 8;
  uint32_t lo1 = last[1] & 0xFF, hi1 = last[1] >> 8;
  uint32_t lo2 = last[2] & 0xFF, hi2 = last[2] >> 8;
  uint32_t rl = lo0, rh = hi0, gl, gh, bl, bh;
  if (sym & 1) rl = ih_lz_fold(ih_arith_decode_symbol(d, &c->rgb_diff[0]) + lo0);
  if (sym & 2) rh = ih_lz_fold(ih_arith_decode_symbol(d, &c->rgb_diff[1]) + hi0);
  if (sym & (1u << 6)) {
    int32_t diff = (int32_t)rl - (int32_t)lo0;
    gl = lo1;
    if (sym & 4) gl = ih_lz_fold(ih_arith_decode_symbol(d, &c->rgb_diff[2]) + ih_lz_clamp(diff + (int32_t)lo1));
    bl = lo2;
    if (sym & 16) {
      uint32_t corr = ih_arith_decode_symbol(d, &c->rgb_diff[4]);
      diff = (diff + ((int32_t)gl - (int32_t)lo1)) / 2;
      bl = ih_lz_fold(corr + ih_lz_clamp(diff + (int32_t)lo2));
    }
    diff = (int32_t)rh - (int32_t)hi0;
    gh = hi1;
    if (sym & 8) gh = ih_lz_fold(ih_arith_decode_symbol(d, &c->rgb_diff[3]) + ih_lz_clamp(diff + (int32_t)hi1));
    bh = hi2;
    if (sym & 32) {
      uint32_t corr = ih_arith_decode_symbol(d, &c->rgb_diff[5]);
      diff = (diff + ((int32_t)gh - (int32_t)hi1)) / 2;
      bh = ih_lz_fold(corr + ih_lz_clamp(diff + (int32_t)hi2));
    }
  } else {
    gl = bl = rl;
    gh = bh = rh;
  }
  last[0] = (uint16_t)(rl | rh << 8);
  last[1] = (uint16_t)(gl | gh << 8);
  last[2] = (uint16_t)(bl | bh << 8);
}

static inline void decode_nir(ih_arith_decoder *d, rgb_ctx *c, uint16_t *last) {
  uint32_t sym = ih_arith_decode_symbol(d, &c->nir_used);
  uint32_t lo = last[3] & 0xFF, hi = last[3] >> 8;
  if (sym & 1) lo = ih_lz_fold(ih_arith_decode_symbol(d, &c->nir_diff[0]) + lo);
  if (sym & 2) hi = ih_lz_fold(ih_arith_decode_symbol(d, &c->nir_diff[1]) + hi);
  last[3] = (uint16_t)(lo | hi << 8);
}

void ih__lz_rgb14_decode(ih_lz_rgb14 *R, uint8_t *out, size_t stride, size_t n, const uint8_t *ctx) {
  for (size_t i = 0; i < n; i++, out += stride) {
    unsigned want = ctx[i] & 3, li = R->cur;
    if (want != R->cur) {
      unsigned old = R->cur;
      R->cur = want;
      if (!R->ctx[want].used) {
        if (ctx_create(R, want, R->ctx[old].last)) {
          memset(out, 0, R->nir ? 8 : 6);
          continue;
        }
        li = want;
      } else if (R->version >= 4) {
        li = want;
      } /* else version 3: go on predicting from (and updating) the old context's last */
    }
    if (R->nomem) {
      memset(out, 0, R->nir ? 8 : 6);
      continue;
    }
    rgb_ctx *c = &R->ctx[R->cur];
    uint16_t *last = R->ctx[li].last;
    if (R->act_rgb) decode_rgb(&R->drgb, c, last);
    if (R->act_nir) decode_nir(&R->dnir, c, last);
    pack(R, last, out);
  }
}

ih_status ih__lz_rgb14_check(const ih_lz_rgb14 *R, ih_error *err) {
  const char *item = R->nir ? "RGBNIR14" : "RGB14";
  if (R->nomem) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the %s models", item);
  if (R->act_rgb && R->drgb.overrun > IH_LZ_MAX_OVERRUN)
    return ih_fail(err, IH_ERR_FORMAT, "%s layer 'RGB' was read %u bytes past its end (corrupt or truncated chunk)",
                   item, R->drgb.overrun);
  if (R->act_nir && R->dnir.overrun > IH_LZ_MAX_OVERRUN)
    return ih_fail(err, IH_ERR_FORMAT, "%s layer 'NIR' was read %u bytes past its end (corrupt or truncated chunk)",
                   item, R->dnir.overrun);
  return IH_OK;
}
