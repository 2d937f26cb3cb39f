/* fuzz/fuzz_laz_chunk.c: libFuzzer target for one LAZ chunk straight into the chunk
 * decoder (ih__laz_decoder_* of src/lidar/laz/laz.h), every item layout the reader supports,
 * without the file and chunk-table framing around it.
 *
 * Input: byte 0: bits 0-3 the item layout (the table below; fuzz/make_seeds.py has the
 * same list), bit 4 for the point-wise layouts: compressor 1 (a single stream, no exact
 * end) instead of 2, bits 5-7 the slicing of the decode calls; byte 1, bits 0-1: the
 * IH_SKIP_* mask: none, all, the even bits, the odd bits (so every layer is decoded and
 * skipped, next to neighbours of both kinds); bytes 2-3: the point count (LE); the rest:
 * the chunk.
 *
 * Besides "no crash, no hang, no leak", three properties are checked, each a bug when it
 * fails (abort): (1) decoding is deterministic and each begin() restarts every model:
 * the same chunk twice through one decoder gives the same status, count and bytes (a
 * hash); (2) how the points are asked for (4096 at a time or in slices of 1, 7, 255,
 * ...) does not change them;
 * (3) skipping fields does not change the others: X, Y, Z and the returns byte (all of
 * the record for the point-wise layouts, which ignore the mask) are those of a full
 * decode; and a chunk a full decode accepts is accepted sliced and with skipped fields. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/las.h"
#include "lidar/laz/laz.h"

typedef struct layout {
  int layered;
  unsigned n;
  ih_laz_item items[4];
} layout;

#define P10(v) {IH_LAZ_ITEM_POINT10, 20, v}
#define GPS(v) {IH_LAZ_ITEM_GPSTIME11, 8, v}
#define RGB(v) {IH_LAZ_ITEM_RGB12, 6, v}
#define BYTES(n, v) {IH_LAZ_ITEM_BYTE, n, v}
#define P14(v) {IH_LAZ_ITEM_POINT14, 30, v}
#define RGB14(v) {IH_LAZ_ITEM_RGB14, 6, v}
#define NIR14(v) {IH_LAZ_ITEM_RGBNIR14, 8, v}
#define WAVE14(v) {IH_LAZ_ITEM_WAVEPACKET14, 29, v}
#define BYTE14(n, v) {IH_LAZ_ITEM_BYTE14, n, v}

static const layout layouts[16] = {
    {0, 1, {P10(1)}},
    {0, 4, {P10(1), GPS(1), RGB(1), BYTES(3, 1)}},
    {0, 1, {P10(2)}},
    {0, 2, {P10(2), GPS(2)}},
    {0, 3, {P10(2), GPS(2), RGB(2)}},
    {0, 4, {P10(2), GPS(2), RGB(2), BYTES(4, 2)}},
    {0, 2, {P10(2), BYTES(5, 2)}},
    {1, 1, {P14(3)}},
    {1, 2, {P14(3), RGB14(3)}},
    {1, 3, {P14(3), NIR14(3), BYTE14(4, 3)}},
    {1, 1, {P14(4)}},
    {1, 2, {P14(4), RGB14(4)}},
    {1, 3, {P14(4), NIR14(4), BYTE14(4, 4)}},
    {1, 3, {P14(3), RGB14(3), WAVE14(3)}},
    {1, 4, {P14(4), NIR14(4), WAVE14(4), BYTE14(2, 4)}},
    {1, 2, {P14(3), BYTE14(1, 3)}},
};

#define BLOCK 4096  /* records compared at a time */
#define MAX_REC 128 /* bytes: the largest record of the table is 69 */

static const size_t slices[8] = {BLOCK, 1, 7, 255, 256, 1023, 1025, 300};

typedef struct run {
  ih_laz_decoder *d;
  ih_status st;
  size_t done; /* records delivered */
  uint64_t hash;
} run;

/* Decode the next k records of r's chunk into out, in calls of `step`; 0 on failure. */
static int next_block(run *r, size_t k, size_t step, size_t rs, uint8_t *out) {
  ih_error err;
  memset(out, 0xA5, k * rs);
  for (size_t i = 0; i < k;) {
    size_t m = step < k - i ? step : k - i;
    r->st = ih__laz_decoder_decode(r->d, out + i * rs, m, &err);
    if (r->st) return 0;
    i += m;
    r->done += m;
  }
  for (size_t i = 0; i < k * rs; i++) r->hash = (r->hash ^ out[i]) * 0x100000001b3ull;
  return 1;
}

static void start(run *r, const uint8_t *chunk, size_t len, size_t n) {
  ih_error err;
  r->done = 0;
  r->hash = 0xcbf29ce484222325ull;
  r->st = ih__laz_decoder_begin(r->d, chunk, len, n, &err);
}

static uint8_t buf_a[BLOCK * MAX_REC], buf_b[BLOCK * MAX_REC];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 4) return 0;
  const layout *lay = &layouts[data[0] & 15];
  size_t step = slices[data[0] >> 5];
  static const unsigned masks[4] = {0, 0x3FF, 0x155, 0x2AA}; /* none, all, even, odd bits */
  unsigned skip = masks[data[1] & 3];
  size_t n = (size_t)data[2] | (size_t)data[3] << 8;
  const uint8_t *chunk = data + 4;
  size_t len = size - 4;

  ih_laz_vlr v;
  memset(&v, 0, sizeof v);
  v.compressor = lay->layered ? IH_LAZ_COMPRESSOR_LAYERED_CHUNKED
                 : data[0] & 16 ? IH_LAZ_COMPRESSOR_POINTWISE
                                : IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED;
  v.chunk_size = IH_LAZ_VARIABLE_CHUNK;
  v.num_items = (uint16_t)lay->n;
  memcpy(v.items, lay->items, lay->n * sizeof *lay->items);
  size_t rs = ih__laz_record_size(&v);
  if (rs > MAX_REC) abort();

  /* The decoders are kept from one input to the next (per layout, compressor and mask),
   * as the reader keeps one per thread for a whole file: creating the models of 4
   * scanner contexts costs more than most inputs' decoding, and a model that begin()
   * fails to restart shows up as a difference between two decoders' histories. */
  static ih_laz_decoder *cache[32][4];
  unsigned key = (data[0] & 15) | (lay->layered ? 0 : (data[0] & 16)), m = data[1] & 3;
  ih_error err;
  run a = {0}, b = {0};
  if (!cache[key][0] && ih__laz_decoder_new(&v, 0, &cache[key][0], &err)) abort();
  if (!cache[key][m] && ih__laz_decoder_new(&v, skip, &cache[key][m], &err)) abort();
  a.d = cache[key][0];
  b.d = cache[key][m];
  if (m == 0) { /* a second unmasked decoder, with its own history */
    static ih_laz_decoder *second[32];
    if (!second[key] && ih__laz_decoder_new(&v, 0, &second[key], &err)) abort();
    b.d = second[key];
  }
  int cmp_all = !lay->layered || skip == 0;

  /* a: everything, a block per call; b: the mask, in slices of `step`; block by block */
  start(&a, chunk, len, n);
  start(&b, chunk, len, n);
  int a_ok = a.st == IH_OK, b_ok = b.st == IH_OK;
  for (size_t at = 0; at < n && (a_ok || b_ok); at += BLOCK) {
    size_t k = n - at < BLOCK ? n - at : BLOCK;
    if (a_ok) a_ok = next_block(&a, k, BLOCK, rs, buf_a);
    if (b_ok) b_ok = next_block(&b, k, step, rs, buf_b);
    if (a_ok && !b_ok) abort(); /* skipping or slicing never adds a failure */
    if (a_ok && b_ok) {
      if (cmp_all) {
        if (memcmp(buf_a, buf_b, k * rs) != 0) abort(); /* (2), (3) */
      } else {
        for (size_t i = 0; i < k; i++)
          if (memcmp(buf_a + i * rs, buf_b + i * rs, 12) != 0 || buf_a[i * rs + 14] != buf_b[i * rs + 14])
            abort(); /* (3) */
      }
    }
  }
  if (skip == 0 && step == BLOCK && (a.st != b.st || a.done != b.done || a.hash != b.hash)) abort();

  /* (1): b's decoder again on the same chunk gives the same status, records and bytes */
  run c = b;
  start(&c, chunk, len, n);
  int c_ok = c.st == IH_OK;
  for (size_t at = 0; at < n && c_ok; at += BLOCK) {
    size_t k = n - at < BLOCK ? n - at : BLOCK;
    c_ok = next_block(&c, k, step, rs, buf_b);
  }
  if (c.st != b.st || c.done != b.done || c.hash != b.hash) abort();
  return 0;
}
