/* src/lidar/laz/laz_decoder.c: decode the chunks of a LAZ file, one chunk at a time
 * (the ih_laz_decoder of laz.h).
 *
 * Point-wise coding (compressors 1 and 2, items of version 1 and 2), as LASzip 3.4's
 * LASreadPoint::read does it (lasreadpoint.cpp): the chunk's first point is stored
 * raw, item after item; every item model starts from it, and the arithmetic decoder
 * starts on the bytes that follow; every further point decodes its items in order from
 * that one stream. Each chunk restarts every model, so chunks decode independently
 * (on different threads, one decoder each). The item models live in laz_point10.c,
 * laz_gpstime11.c, laz_rgb12.c and laz_byte.c; the layered coding of compressor 3
 * (point formats 6–10) is laz_layered.c's, dispatched to from here.
 *
 * The per-point loop calls one function pointer per item, chosen once when the
 * decoder is created, except for the common layouts of formats 1 and 3 (POINT10 +
 * GPSTIME11 [+ RGB12], version 2), which get a loop with direct calls. No allocation
 * happens per point. A stream that runs past its chunk's bytes (more than the coder's
 * 4-byte look-ahead) is corrupt or truncated: IH_ERR_FORMAT, checked every block of
 * points so a hostile chunk stops early. With chunks from a chunk table (compressor 2)
 * the stream must also end exactly at the chunk's last byte, as LASzip checks ("chunk
 * ... is corrupt"): LASzip's encoder flushes so that the decoder reads exactly the
 * chunk, and a corrupted byte almost always changes how far the decoder reads. The
 * single stream of a point-wise file (compressor 1) may be followed by other bytes.
 */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "lidar/laz/laz.h"
#include "lidar/laz/laz_arith.h"
#include "lidar/laz/laz_items.h"
#include "lidar/laz/laz_layered.h"

#define BLOCK 1024 /* points decoded between two overrun checks */

typedef void (*decode_fn)(void *state, ih_arith_decoder *d, uint8_t *out);
typedef void (*begin_fn)(void *state, const uint8_t *first);

typedef struct slot {
  decode_fn decode;
  begin_fn begin;
  void *state;
  size_t offset; /* of the item in the record */
  uint16_t type, version;
} slot;

enum { LAYOUT_GENERIC, LAYOUT_P10_GPS, LAYOUT_P10_GPS_RGB };

struct ih_laz_decoder {
  ih_laz_layered *layered; /* compressor 3: everything is delegated */
  size_t rec;
  unsigned n_slots;
  slot slots[IH_LAZ_MAX_ITEMS];
  int layout;
  int exact_end; /* chunked: the stream must end exactly at the chunk's end */
  ih_arith_decoder ad;
  const uint8_t *data;
  size_t len;
  uint64_t left;     /* records of the chunk not yet handed out */
  int first_pending; /* the raw first record is still to be handed out */
};

/* Adapters with the slot's signature (calling through a cast pointer would be UB). */
static void p10_v1(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_point10_v1_decode(s, d, o); }
static void p10_v2(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_point10_v2_decode(s, d, o); }
static void p10_begin(void *s, const uint8_t *f) { ih__laz_point10_begin(s, f); }
static void gps_v1(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_gpstime11_v1_decode(s, d, o); }
static void gps_v2(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_gpstime11_v2_decode(s, d, o); }
static void gps_begin(void *s, const uint8_t *f) { ih__laz_gpstime11_begin(s, f); }
static void rgb_v1(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_rgb12_v1_decode(s, d, o); }
static void rgb_v2(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_rgb12_v2_decode(s, d, o); }
static void rgb_begin(void *s, const uint8_t *f) { ih__laz_rgb12_begin(s, f); }
static void byte_v1(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_byte_v1_decode(s, d, o); }
static void byte_v2(void *s, ih_arith_decoder *d, uint8_t *o) { ih__laz_byte_v2_decode(s, d, o); }
static void byte_begin(void *s, const uint8_t *f) { ih__laz_byte_begin(s, f); }

static const char *item_name(unsigned type) {
  static const char *names[] = {"BYTE",      "SHORT",    "INT",          "LONG",
                                "FLOAT",     "DOUBLE",   "POINT10",      "GPSTIME11",
                                "RGB12",     "WAVEPACKET13", "POINT14",  "RGB14",
                                "RGBNIR14",  "WAVEPACKET14", "BYTE14"};
  return type < sizeof names / sizeof *names ? names[type] : "unknown";
}

void ih__laz_decoder_free(ih_laz_decoder *d) {
  if (!d) return;
  ih__laz_layered_free(d->layered);
  for (unsigned i = 0; i < d->n_slots; i++) {
    slot *s = &d->slots[i];
    if (!s->state) continue;
    switch (s->type) {
      case IH_LAZ_ITEM_POINT10: ih__laz_point10_free(s->state); break;
      case IH_LAZ_ITEM_GPSTIME11: ih__laz_gpstime11_free(s->state); break;
      case IH_LAZ_ITEM_RGB12: ih__laz_rgb12_free(s->state); break;
      case IH_LAZ_ITEM_BYTE: ih__laz_byte_free(s->state); break;
      default: break;
    }
    free(s->state);
  }
  free(d);
}

/* Set up slot s for item `it`; returns IH_OK or fills err. */
static ih_status slot_init(slot *s, const ih_laz_item *it, unsigned index, ih_error *err) {
  s->type = it->type;
  s->version = it->version;
  int v = it->version, bad = 0;
  if (v != 1 && v != 2)
    return ih_fail(err, IH_ERR_UNSUPPORTED,
                   "LAZ item %u (%s) has version %d; point-wise compressed items are versions 1 and 2",
                   index, item_name(it->type), v);
  switch (it->type) {
    case IH_LAZ_ITEM_POINT10: {
      ih_laz_point10 *p = malloc(sizeof *p);
      if (!p || ih__laz_point10_init(p, v)) {
        free(p);
        bad = 1;
        break;
      }
      s->state = p;
      s->decode = v == 1 ? p10_v1 : p10_v2;
      s->begin = p10_begin;
      break;
    }
    case IH_LAZ_ITEM_GPSTIME11: {
      ih_laz_gpstime11 *g = malloc(sizeof *g);
      if (!g || ih__laz_gpstime11_init(g, v)) {
        free(g);
        bad = 1;
        break;
      }
      s->state = g;
      s->decode = v == 1 ? gps_v1 : gps_v2;
      s->begin = gps_begin;
      break;
    }
    case IH_LAZ_ITEM_RGB12: {
      ih_laz_rgb12 *c = malloc(sizeof *c);
      if (!c || ih__laz_rgb12_init(c, v)) {
        free(c);
        bad = 1;
        break;
      }
      s->state = c;
      s->decode = v == 1 ? rgb_v1 : rgb_v2;
      s->begin = rgb_begin;
      break;
    }
    case IH_LAZ_ITEM_BYTE: {
      ih_laz_byte *b = malloc(sizeof *b);
      if (!b || ih__laz_byte_init(b, v, it->size)) {
        free(b);
        bad = 1;
        break;
      }
      s->state = b;
      s->decode = v == 1 ? byte_v1 : byte_v2;
      s->begin = byte_begin;
      break;
    }
    case IH_LAZ_ITEM_WAVEPACKET13:
      return ih_fail(err, IH_ERR_UNSUPPORTED,
                     "LAZ item %u is WAVEPACKET13 (waveform packets, point formats 4 and 5): "
                     "its decompression is not implemented",
                     index);
    default:
      return ih_fail(err, IH_ERR_UNSUPPORTED,
                     "LAZ item %u (%s, version %d) cannot appear in point-wise compressed data "
                     "(compressor 1 or 2)",
                     index, item_name(it->type), v);
  }
  if (bad) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the LAZ models");
  return IH_OK;
}

ih_status ih__laz_decoder_new(const ih_laz_vlr *v, unsigned skip, ih_laz_decoder **out,
                              ih_error *err) {
  *out = NULL;
  ih_laz_decoder *d = calloc(1, sizeof *d);
  if (!d) return ih_fail(err, IH_ERR_NOMEM, "out of memory for a LAZ decoder");
  d->rec = ih__laz_record_size(v);
  if (v->compressor == IH_LAZ_COMPRESSOR_LAYERED_CHUNKED) {
    ih_status st = ih__laz_layered_new(v, skip, &d->layered, err);
    if (st) {
      ih__laz_decoder_free(d);
      return st;
    }
    *out = d;
    return IH_OK;
  }
  if (v->compressor != IH_LAZ_COMPRESSOR_POINTWISE &&
      v->compressor != IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED) {
    ih__laz_decoder_free(d);
    return ih_fail(err, IH_ERR_UNSUPPORTED, "laszip compressor %u is unknown", v->compressor);
  }
  if (v->num_items == 0 || v->num_items > IH_LAZ_MAX_ITEMS) {
    ih__laz_decoder_free(d);
    return ih_fail(err, IH_ERR_FORMAT, "laszip VLR lists %u items", v->num_items);
  }
  size_t off = 0;
  for (unsigned i = 0; i < v->num_items; i++) {
    slot *s = &d->slots[i];
    d->n_slots = i + 1;
    s->offset = off;
    off += v->items[i].size;
    ih_status st = slot_init(s, &v->items[i], i, err);
    if (st) {
      ih__laz_decoder_free(d);
      return st;
    }
  }
  d->exact_end = v->compressor == IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED;
  d->layout = LAYOUT_GENERIC;
  if (d->n_slots >= 2 && d->slots[0].decode == p10_v2 && d->slots[1].decode == gps_v2) {
    if (d->n_slots == 2) d->layout = LAYOUT_P10_GPS;
    else if (d->n_slots == 3 && d->slots[2].decode == rgb_v2) d->layout = LAYOUT_P10_GPS_RGB;
  }
  *out = d;
  return IH_OK;
}

ih_status ih__laz_decoder_begin(ih_laz_decoder *d, const uint8_t *data, size_t len,
                                uint64_t n_points, ih_error *err) {
  if (d->layered) return ih__laz_layered_begin(d->layered, data, len, n_points, err);
  d->data = data;
  d->len = len;
  d->left = n_points;
  d->first_pending = 0;
  if (n_points == 0) return IH_OK;
  if (len < d->rec)
    return ih_fail(err, IH_ERR_FORMAT,
                   "corrupt or truncated compressed data: a chunk of %zu bytes cannot hold its "
                   "first %zu-byte point",
                   len, d->rec);
  for (unsigned i = 0; i < d->n_slots; i++) d->slots[i].begin(d->slots[i].state, data + d->slots[i].offset);
  d->first_pending = 1;
  ih__arith_init(&d->ad, data + d->rec, len - d->rec);
  return IH_OK;
}

static void decode_generic(ih_laz_decoder *d, uint8_t *out, size_t n) {
  const slot *s = d->slots;
  unsigned ns = d->n_slots;
  size_t rec = d->rec;
  for (size_t i = 0; i < n; i++, out += rec)
    for (unsigned k = 0; k < ns; k++) s[k].decode(s[k].state, &d->ad, out + s[k].offset);
}

static void decode_p10_gps(ih_laz_decoder *d, uint8_t *out, size_t n) {
  ih_laz_point10 *p = d->slots[0].state;
  ih_laz_gpstime11 *g = d->slots[1].state;
  for (size_t i = 0; i < n; i++, out += 28) {
    ih__laz_point10_v2_decode(p, &d->ad, out);
    ih__laz_gpstime11_v2_decode(g, &d->ad, out + 20);
  }
}

static void decode_p10_gps_rgb(ih_laz_decoder *d, uint8_t *out, size_t n) {
  ih_laz_point10 *p = d->slots[0].state;
  ih_laz_gpstime11 *g = d->slots[1].state;
  ih_laz_rgb12 *c = d->slots[2].state;
  for (size_t i = 0; i < n; i++, out += 34) {
    ih__laz_point10_v2_decode(p, &d->ad, out);
    ih__laz_gpstime11_v2_decode(g, &d->ad, out + 20);
    ih__laz_rgb12_v2_decode(c, &d->ad, out + 28);
  }
}

static int any_nomem(const ih_laz_decoder *d) {
  for (unsigned i = 0; i < d->n_slots; i++)
    if (d->slots[i].type == IH_LAZ_ITEM_POINT10 && ((const ih_laz_point10 *)d->slots[i].state)->nomem)
      return 1;
  return 0;
}

ih_status ih__laz_decoder_decode(ih_laz_decoder *d, uint8_t *out, size_t n, ih_error *err) {
  if (d->layered) return ih__laz_layered_decode(d->layered, out, n, err);
  if (n > d->left)
    return ih_fail(err, IH_ERR_ARG, "asked for %zu records but the chunk has %" PRIu64 " left", n,
                   d->left);
  if (n == 0) return IH_OK;
  if (d->first_pending) {
    memcpy(out, d->data, d->rec);
    out += d->rec;
    n--;
    d->left--;
    d->first_pending = 0;
  }
  while (n > 0) {
    size_t b = n < BLOCK ? n : BLOCK;
    switch (d->layout) {
      case LAYOUT_P10_GPS: decode_p10_gps(d, out, b); break;
      case LAYOUT_P10_GPS_RGB: decode_p10_gps_rgb(d, out, b); break;
      default: decode_generic(d, out, b); break;
    }
    out += b * d->rec;
    n -= b;
    d->left -= b;
    if (d->ad.overrun > 4)
      return ih_fail(err, IH_ERR_FORMAT,
                     "corrupt or truncated compressed data: the stream ran %u bytes past its "
                     "chunk's %zu bytes",
                     d->ad.overrun - 4, d->len);
  }
  if (any_nomem(d)) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the LAZ models");
  /* As LASzip checks: a chunk's stream ends exactly where the next chunk starts. */
  size_t used = (size_t)(d->ad.p - d->data) + d->ad.overrun; /* bytes the coder wanted */
  if (d->left == 0 && d->exact_end && used != d->len)
    return ih_fail(err, IH_ERR_FORMAT,
                   "corrupt compressed data: the chunk's stream ended after %zu of its %zu bytes",
                   used, d->len);
  return IH_OK;
}
