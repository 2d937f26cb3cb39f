/* src/lidar/laz/laz_layered_items.h: the per-item decoders of LASzip's layered (v3/v4)
 * compression, as laz_layered.c drives them (see laz_layered.h for the chunk format).
 * Internal to src/lidar/.
 *
 * Each item decoder:
 *   *_new(): allocates its state (models come later, when a context first needs
 *       them); returns NULL when out of memory;
 *   *_begin(): starts a chunk from the item's bytes of the first (raw) point and its
 *       layers; writes the first point's output bytes (skipped fields zeroed); marks
 *       every context unused; returns 0, or -1 when out of memory;
 *   *_decode(): decodes n points into out + i·stride. POINT14 writes the context each
 *       point hands to the other items into ctx[i]; the others read it;
 *   *_check(): after a batch: IH_OK, or the error of a layer that ran past its end
 *       (more than IH_LZ_MAX_OVERRUN bytes), a corrupt value, or out of memory.
 * Decoding never allocates after a context's models exist, reads nothing outside the
 * layers it was given, and indexes no array with an unchecked decoded value.
 */
#ifndef IH_LIDAR_LAZ_LAYERED_ITEMS_H
#define IH_LIDAR_LAZ_LAYERED_ITEMS_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "lidar/laz/laz_arith.h"

/* The arithmetic decoder looks 4 bytes ahead; a valid stream never reads beyond. */
#define IH_LZ_MAX_OVERRUN 4u

typedef struct ih_lz_layer {
  const uint8_t *data;
  uint32_t len;
} ih_lz_layer;

/* Point a decoder at a layer (len 0 allowed: reads zeros, counted as overrun). */
static inline void ih_lz_layer_open(ih_arith_decoder *d, const ih_lz_layer *l) {
  ih__arith_init(d, l->data, l->len);
}

/* The models an item creates lazily: a lookup by index with "valid in this chunk"
 * bits. fallback: a model of the same size used when allocation fails (the failure
 * is reported by *_check(); decoding goes on harmlessly until then). */
static inline ih_arith_model *ih_lz_lazy_model(ih_arith_model *arr, uint64_t *alloc,
                                               uint64_t *valid, unsigned i, uint32_t symbols,
                                               ih_arith_model *fallback, int *nomem) {
  uint64_t bit = (uint64_t)1 << i;
  if (!(*valid & bit)) {
    if (!(*alloc & bit)) {
      if (ih__arith_model_init(&arr[i], symbols)) {
        *nomem = 1;
        return fallback;
      }
      *alloc |= bit;
    } else {
      ih__arith_model_reset(&arr[i]);
    }
    *valid |= bit;
  }
  return &arr[i];
}

/* U8_FOLD of LASzip on a sum of two bytes: the sum modulo 256. */
static inline uint8_t ih_lz_fold(uint32_t v) { return (uint8_t)(v & 0xFFu); }
static inline uint8_t ih_lz_clamp(int32_t v) { return v <= 0 ? 0 : v >= 255 ? 255 : (uint8_t)v; }

static inline void ih_lz_st16(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
static inline void ih_lz_st32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
  p[2] = (uint8_t)(v >> 16);
  p[3] = (uint8_t)(v >> 24);
}
static inline void ih_lz_st64(uint8_t *p, uint64_t v) {
  ih_lz_st32(p, (uint32_t)v);
  ih_lz_st32(p + 4, (uint32_t)(v >> 32));
}

/* ---- POINT14 (30 bytes, 9 layers) ---- */
#define IH_LZ_P14_LAYERS 9
typedef struct ih_lz_point14 ih_lz_point14;
ih_lz_point14 *ih__lz_point14_new(unsigned version, unsigned skip);
void ih__lz_point14_free(ih_lz_point14 *p);
int ih__lz_point14_begin(ih_lz_point14 *p, const uint8_t *first, const ih_lz_layer *layers,
                         uint8_t *first_out, uint8_t *ctx);
void ih__lz_point14_decode(ih_lz_point14 *p, uint8_t *out, size_t stride, size_t n, uint8_t *ctx);
ih_status ih__lz_point14_check(const ih_lz_point14 *p, ih_error *err);
/* The name of layer i (0..8), for messages. */
const char *ih__lz_point14_layer_name(unsigned i);

/* ---- RGB14 (6 bytes, 1 layer) and RGBNIR14 (8 bytes, 2 layers) ---- */
typedef struct ih_lz_rgb14 ih_lz_rgb14;
ih_lz_rgb14 *ih__lz_rgb14_new(int nir, unsigned version, unsigned skip);
void ih__lz_rgb14_free(ih_lz_rgb14 *r);
int ih__lz_rgb14_begin(ih_lz_rgb14 *r, const uint8_t *first, const ih_lz_layer *layers,
                       uint8_t *first_out, unsigned ctx);
void ih__lz_rgb14_decode(ih_lz_rgb14 *r, uint8_t *out, size_t stride, size_t n, const uint8_t *ctx);
ih_status ih__lz_rgb14_check(const ih_lz_rgb14 *r, ih_error *err);

/* ---- BYTE14 (n bytes, n layers) ---- */
typedef struct ih_lz_byte14 ih_lz_byte14;
ih_lz_byte14 *ih__lz_byte14_new(unsigned nbytes, unsigned version, unsigned skip);
void ih__lz_byte14_free(ih_lz_byte14 *b);
int ih__lz_byte14_begin(ih_lz_byte14 *b, const uint8_t *first, const ih_lz_layer *layers,
                        uint8_t *first_out, unsigned ctx);
void ih__lz_byte14_decode(ih_lz_byte14 *b, uint8_t *out, size_t stride, size_t n, const uint8_t *ctx);
ih_status ih__lz_byte14_check(const ih_lz_byte14 *b, ih_error *err);

/* ---- WAVEPACKET14 (29 bytes, 1 layer) ---- */
typedef struct ih_lz_wave14 ih_lz_wave14;
ih_lz_wave14 *ih__lz_wave14_new(unsigned version, unsigned skip);
void ih__lz_wave14_free(ih_lz_wave14 *w);
int ih__lz_wave14_begin(ih_lz_wave14 *w, const uint8_t *first, const ih_lz_layer *layers,
                        uint8_t *first_out, unsigned ctx);
void ih__lz_wave14_decode(ih_lz_wave14 *w, uint8_t *out, size_t stride, size_t n, const uint8_t *ctx);
ih_status ih__lz_wave14_check(const ih_lz_wave14 *w, ih_error *err);

#endif
