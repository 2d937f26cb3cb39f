/* src/lidar/laz/laz_byte14.c: the BYTE14 item (the extra bytes of point formats 6–10) of
 * LASzip's layered compression, versions 3 and 4: one layer per byte, each byte coded
 * as its difference (mod 256) to the same byte of the last point, with one 256-symbol
 * model per byte and scanner-channel context.
 *
 * Follows LASreadItemCompressed_BYTE14_v3/_v4 of LASzip 3.4 (lasreaditemcompressed_
 * v3.cpp, _v4.cpp), written anew in C, with version 3's context-switch behaviour
 * (see laz_rgb14.c). Written here because no Debian package ships a LAZ decoder for C.
 */
#include <stdlib.h>
#include <string.h>

#include "isohyp/las.h"
#include "lidar/laz/laz_layered_items.h"

typedef struct {
  int used;
  uint8_t *alloc;      /* [nbytes]: model i exists */
  uint8_t *last;       /* [nbytes] */
  ih_arith_model *m;   /* [nbytes] */
} byte_ctx;

struct ih_lz_byte14 {
  unsigned nbytes, version;
  int requested, nomem;
  unsigned cur;
  uint8_t *active;            /* [nbytes]: layer requested and non-empty */
  ih_arith_decoder *dec;      /* [nbytes] */
  byte_ctx ctx[4];
};

ih_lz_byte14 *ih__lz_byte14_new(unsigned nbytes, unsigned version, unsigned skip) {
  ih_lz_byte14 *B = calloc(1, sizeof *B);
  if (!B) return NULL;
  B->nbytes = nbytes;
  B->version = version;
  B->requested = !(skip & IH_SKIP_EXTRA_BYTES);
  B->active = calloc(nbytes, 1);
  B->dec = calloc(nbytes, sizeof *B->dec);
  int bad = !B->active || !B->dec;
  for (int c = 0; c < 4 && !bad; c++) {
    B->ctx[c].last = calloc(nbytes, 1);
    B->ctx[c].alloc = calloc(nbytes, 1);
    B->ctx[c].m = calloc(nbytes, sizeof *B->ctx[c].m);
    bad = !B->ctx[c].last || !B->ctx[c].alloc || !B->ctx[c].m;
  }
  if (bad) {
    ih__lz_byte14_free(B);
    return NULL;
  }
  return B;
}

void ih__lz_byte14_free(ih_lz_byte14 *B) {
  if (!B) return;
  for (int c = 0; c < 4; c++) {
    if (B->ctx[c].m)
      for (unsigned i = 0; i < B->nbytes; i++) ih__arith_model_free(&B->ctx[c].m[i]);
    free(B->ctx[c].m);
    free(B->ctx[c].alloc);
    free(B->ctx[c].last);
  }
  free(B->active);
  free(B->dec);
  free(B);
}

/* Models exist only for layers that ever had bytes, so a hostile file cannot make
 * the decoder allocate more model memory than it provides layers. */
static int ctx_create(ih_lz_byte14 *B, unsigned ci, const uint8_t *from) {
  byte_ctx *c = &B->ctx[ci];
  for (unsigned i = 0; i < B->nbytes; i++) {
    if (!B->active[i]) continue;
    if (!c->alloc[i]) {
      if (ih__arith_model_init(&c->m[i], 256)) {
        B->nomem = 1;
        return -1;
      }
      c->alloc[i] = 1;
    } else {
      ih__arith_model_reset(&c->m[i]);
    }
  }
  if (c->last != from) memcpy(c->last, from, B->nbytes);
  c->used = 1;
  return 0;
}

int ih__lz_byte14_begin(ih_lz_byte14 *B, const uint8_t *first, const ih_lz_layer *layers,
                        uint8_t *first_out, unsigned ctx) {
  B->nomem = 0;
  for (unsigned i = 0; i < B->nbytes; i++) {
    B->active[i] = B->requested && layers[i].len > 0;
    if (B->active[i]) ih_lz_layer_open(&B->dec[i], &layers[i]);
    else memset(&B->dec[i], 0, sizeof B->dec[i]);
  }
  for (int c = 0; c < 4; c++) B->ctx[c].used = 0;
  B->cur = ctx & 3;
  if (B->requested) memcpy(first_out, first, B->nbytes);
  else memset(first_out, 0, B->nbytes);
  return ctx_create(B, B->cur, first_out);
}

void ih__lz_byte14_decode(ih_lz_byte14 *B, uint8_t *out, size_t stride, size_t n, const uint8_t *ctx) {
  const unsigned nb = B->nbytes;
  for (size_t p = 0; p < n; p++, out += stride) {
    unsigned want = ctx[p] & 3, li = B->cur;
    if (want != B->cur) {
      unsigned old = B->cur;
      B->cur = want;
      if (!B->ctx[want].used) {
        if (ctx_create(B, want, B->ctx[old].last)) {
          memset(out, 0, nb);
          continue;
        }
        li = want;
      } else if (B->version >= 4) {
        li = want;
      }
    }
    if (B->nomem) {
      memset(out, 0, nb);
      continue;
    }
    ih_arith_model *m = B->ctx[B->cur].m;
    uint8_t *last = B->ctx[li].last;
    for (unsigned i = 0; i < nb; i++) {
      if (B->active[i]) last[i] = ih_lz_fold(last[i] + ih_arith_decode_symbol(&B->dec[i], &m[i]));
      out[i] = last[i];
    }
  }
}

ih_status ih__lz_byte14_check(const ih_lz_byte14 *B, ih_error *err) {
  if (B->nomem) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the BYTE14 models");
  for (unsigned i = 0; i < B->nbytes; i++)
    if (B->active[i] && B->dec[i].overrun > IH_LZ_MAX_OVERRUN)
      return ih_fail(err, IH_ERR_FORMAT,
                     "BYTE14 layer 'extra byte %u' was read %u bytes past its end (corrupt or truncated chunk)",
                     i, B->dec[i].overrun);
  return IH_OK;
}
