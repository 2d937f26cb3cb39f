/* src/lidar/laz/laz_layered.c: chunk framing of LASzip's layered compression (see
 * laz_layered.h for the format): validates the first point, the count and the layer
 * table against the chunk's bytes, slices the layers out and hands them to the item
 * decoders (laz_point14.c, laz_rgb14.c, laz_byte14.c, laz_wave14.c).
 *
 * Decoding runs item by item over blocks of up to IH_LZ_BLOCK points: POINT14 first
 * (it decides each point's context), then each other item on the same block. Layers
 * are independent streams, so this order gives LASzip's results while keeping each
 * item's models hot in cache. Written here because no Debian package ships a LAZ
 * decoder for C.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lidar/las_internal.h"
#include "lidar/laz/laz_layered.h"
#include "lidar/laz/laz_layered_items.h"

#define IH_LZ_BLOCK 256

typedef struct {
  uint16_t type, size, version;
  size_t offset;        /* in the record */
  unsigned n_layers;
  unsigned first_layer; /* index into the layer table */
  void *dec;            /* the item decoder */
} lz_item;

struct ih_laz_layered {
  unsigned skip;
  size_t record_size;
  unsigned n_items, n_layers;
  lz_item items[IH_LAZ_MAX_ITEMS];
  ih_lz_layer *layers; /* [n_layers], this chunk's */
  uint8_t *first_out;  /* the chunk's first record as output */
  uint64_t n_points, done;
  int ready;           /* begin() succeeded */
};

static const char *item_name(unsigned type) {
  switch (type) {
    case IH_LAZ_ITEM_POINT14: return "POINT14";
    case IH_LAZ_ITEM_RGB14: return "RGB14";
    case IH_LAZ_ITEM_RGBNIR14: return "RGBNIR14";
    case IH_LAZ_ITEM_WAVEPACKET14: return "WAVEPACKET14";
    case IH_LAZ_ITEM_BYTE14: return "BYTE14";
    default: return "unknown";
  }
}

/* The name of layer j of item it, for messages. */
static void layer_name(const lz_item *it, unsigned j, char *buf, size_t size) {
  switch (it->type) {
    case IH_LAZ_ITEM_POINT14: snprintf(buf, size, "%s", ih__lz_point14_layer_name(j)); break;
    case IH_LAZ_ITEM_RGB14: snprintf(buf, size, "RGB"); break;
    case IH_LAZ_ITEM_RGBNIR14: snprintf(buf, size, "%s", j ? "NIR" : "RGB"); break;
    case IH_LAZ_ITEM_WAVEPACKET14: snprintf(buf, size, "wave packet"); break;
    default: snprintf(buf, size, "extra byte %u", j); break;
  }
}

void ih__laz_layered_free(ih_laz_layered *l) {
  if (!l) return;
  for (unsigned i = 0; i < l->n_items; i++) {
    lz_item *it = &l->items[i];
    switch (it->type) {
      case IH_LAZ_ITEM_POINT14: ih__lz_point14_free(it->dec); break;
      case IH_LAZ_ITEM_RGB14:
      case IH_LAZ_ITEM_RGBNIR14: ih__lz_rgb14_free(it->dec); break;
      case IH_LAZ_ITEM_WAVEPACKET14: ih__lz_wave14_free(it->dec); break;
      case IH_LAZ_ITEM_BYTE14: ih__lz_byte14_free(it->dec); break;
      default: break;
    }
  }
  free(l->layers);
  free(l->first_out);
  free(l);
}

ih_status ih__laz_layered_new(const ih_laz_vlr *v, unsigned skip, ih_laz_layered **out,
                              ih_error *err) {
  *out = NULL;
  if (v->compressor != IH_LAZ_COMPRESSOR_LAYERED_CHUNKED)
    return ih_fail(err, IH_ERR_ARG, "laszip compressor %u is not the layered one (3)", v->compressor);
  if (v->num_items == 0 || v->num_items > IH_LAZ_MAX_ITEMS)
    return ih_fail(err, IH_ERR_FORMAT, "laszip VLR lists %u items", v->num_items);
  if (v->items[0].type != IH_LAZ_ITEM_POINT14)
    return ih_fail(err, IH_ERR_UNSUPPORTED,
                   "layered LAZ whose first item is type %u, not POINT14, is not supported",
                   v->items[0].type);
  /* Check the whole list before allocating anything. */
  for (unsigned i = 0; i < v->num_items; i++) {
    const ih_laz_item *it = &v->items[i];
    int ok;
    switch (it->type) {
      case IH_LAZ_ITEM_POINT14: ok = i == 0 && it->size == 30; break;
      case IH_LAZ_ITEM_RGB14: ok = i > 0 && it->size == 6; break;
      case IH_LAZ_ITEM_RGBNIR14: ok = i > 0 && it->size == 8; break;
      case IH_LAZ_ITEM_WAVEPACKET14: ok = i > 0 && it->size == 29; break;
      case IH_LAZ_ITEM_BYTE14: ok = i > 0 && it->size >= 1; break;
      default: ok = 0; break;
    }
    if (!ok || (it->version != 3 && it->version != 4))
      return ih_fail(err, IH_ERR_UNSUPPORTED,
                     "layered LAZ item %u (%s, type %u, %u bytes, version %u) is not supported "
                     "(POINT14 first, then RGB14, RGBNIR14, WAVEPACKET14, BYTE14; versions 3, 4)",
                     i, item_name(it->type), it->type, it->size, it->version);
  }
  ih_laz_layered *l = calloc(1, sizeof *l);
  if (!l) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the layered LAZ decoder");
  l->skip = skip;
  size_t offset = 0;
  for (unsigned i = 0; i < v->num_items; i++) {
    const ih_laz_item *vi = &v->items[i];
    lz_item *it = &l->items[i];
    it->type = vi->type;
    it->size = vi->size;
    it->version = vi->version;
    it->offset = offset;
    it->first_layer = l->n_layers;
    switch (vi->type) {
      case IH_LAZ_ITEM_POINT14:
        it->n_layers = IH_LZ_P14_LAYERS;
        it->dec = ih__lz_point14_new(vi->version, skip);
        break;
      case IH_LAZ_ITEM_RGB14:
      case IH_LAZ_ITEM_RGBNIR14:
        it->n_layers = vi->type == IH_LAZ_ITEM_RGBNIR14 ? 2 : 1;
        it->dec = ih__lz_rgb14_new(vi->type == IH_LAZ_ITEM_RGBNIR14, vi->version, skip);
        break;
      case IH_LAZ_ITEM_WAVEPACKET14:
        it->n_layers = 1;
        it->dec = ih__lz_wave14_new(vi->version, skip);
        break;
      default:
        it->n_layers = vi->size;
        it->dec = ih__lz_byte14_new(vi->size, vi->version, skip);
        break;
    }
    l->n_items = i + 1; /* so that free() sees this item */
    if (!it->dec) {
      ih__laz_layered_free(l);
      return ih_fail(err, IH_ERR_NOMEM, "out of memory for the layered LAZ decoder");
    }
    offset += vi->size;
    l->n_layers += it->n_layers;
  }
  l->record_size = offset;
  l->layers = calloc(l->n_layers, sizeof *l->layers);
  l->first_out = malloc(l->record_size);
  if (!l->layers || !l->first_out) {
    ih__laz_layered_free(l);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory for the layered LAZ decoder");
  }
  *out = l;
  return IH_OK;
}

ih_status ih__laz_layered_begin(ih_laz_layered *l, const uint8_t *data, size_t len,
                                uint64_t n_points, ih_error *err) {
  l->ready = 0;
  l->n_points = n_points;
  l->done = 0;
  if (n_points == 0) {
    l->ready = 1;
    return IH_OK; /* nothing to decode; the chunk's bytes are not looked at */
  }
  size_t table = 4 + 4 * (size_t)l->n_layers;
  if (len < l->record_size || len - l->record_size < table)
    return ih_fail(err, IH_ERR_FORMAT,
                   "layered LAZ chunk of %zu bytes is too short for its first point (%zu bytes) "
                   "and its layer table (%zu bytes)", len, l->record_size, table);
  const uint8_t *p = data + l->record_size;
  uint32_t count = ih_le32(p);
  if (count != n_points)
    return ih_fail(err, IH_ERR_FORMAT,
                   "layered LAZ chunk says it holds %" PRIu32 " points, the chunk table %" PRIu64,
                   count, n_points);
  p += 4;
  size_t left = len - l->record_size - table;
  const uint8_t *bytes = data + l->record_size + table;
  for (unsigned i = 0; i < l->n_items; i++) {
    const lz_item *it = &l->items[i];
    for (unsigned j = 0; j < it->n_layers; j++) {
      uint32_t n = ih_le32(p + 4 * (size_t)(it->first_layer + j));
      if (n > left) {
        char name[32];
        layer_name(it, j, name, sizeof name);
        return ih_fail(err, IH_ERR_FORMAT,
                       "layer '%s' of item %u (%s) claims %" PRIu32 " bytes, only %zu left in the chunk",
                       name, i, item_name(it->type), n, left);
      }
      l->layers[it->first_layer + j].data = bytes;
      l->layers[it->first_layer + j].len = n;
      bytes += n;
      left -= n;
    }
  }
  /* Bytes after the last layer are tolerated (the chunk table is the authority). */
  unsigned ctx = 0;
  int bad = 0;
  for (unsigned i = 0; i < l->n_items && !bad; i++) {
    lz_item *it = &l->items[i];
    const uint8_t *first = data + it->offset;
    const ih_lz_layer *lay = &l->layers[it->first_layer];
    uint8_t *fo = l->first_out + it->offset;
    switch (it->type) {
      case IH_LAZ_ITEM_POINT14: {
        uint8_t c8 = 0;
        bad = ih__lz_point14_begin(it->dec, first, lay, fo, &c8);
        ctx = c8;
        break;
      }
      case IH_LAZ_ITEM_RGB14:
      case IH_LAZ_ITEM_RGBNIR14: bad = ih__lz_rgb14_begin(it->dec, first, lay, fo, ctx); break;
      case IH_LAZ_ITEM_WAVEPACKET14: bad = ih__lz_wave14_begin(it->dec, first, lay, fo, ctx); break;
      default: bad = ih__lz_byte14_begin(it->dec, first, lay, fo, ctx); break;
    }
  }
  if (bad) return ih_fail(err, IH_ERR_NOMEM, "out of memory for the layered LAZ models");
  l->ready = 1;
  return IH_OK;
}

static ih_status check_items(ih_laz_layered *l, ih_error *err) {
  for (unsigned i = 0; i < l->n_items; i++) {
    lz_item *it = &l->items[i];
    ih_status st;
    switch (it->type) {
      case IH_LAZ_ITEM_POINT14: st = ih__lz_point14_check(it->dec, err); break;
      case IH_LAZ_ITEM_RGB14:
      case IH_LAZ_ITEM_RGBNIR14: st = ih__lz_rgb14_check(it->dec, err); break;
      case IH_LAZ_ITEM_WAVEPACKET14: st = ih__lz_wave14_check(it->dec, err); break;
      default: st = ih__lz_byte14_check(it->dec, err); break;
    }
    if (st) {
      l->ready = 0; /* the chunk is corrupt: no more points from it */
      return st;
    }
  }
  return IH_OK;
}

ih_status ih__laz_layered_decode(ih_laz_layered *l, uint8_t *out, size_t n, ih_error *err) {
  if (!l->ready)
    return ih_fail(err, IH_ERR_ARG, "layered LAZ decode without a successful begin, or after the chunk was found corrupt");
  if (n > l->n_points - l->done)
    return ih_fail(err, IH_ERR_ARG, "asked for %zu points, only %" PRIu64 " left in the chunk", n,
                   l->n_points - l->done);
  const size_t rs = l->record_size;
  if (n && l->done == 0) {
    memcpy(out, l->first_out, rs);
    out += rs;
    n--;
    l->done++;
  }
  uint8_t ctx[IH_LZ_BLOCK];
  while (n) {
    size_t b = n < IH_LZ_BLOCK ? n : IH_LZ_BLOCK;
    for (unsigned i = 0; i < l->n_items; i++) {
      lz_item *it = &l->items[i];
      uint8_t *o = out + it->offset;
      switch (it->type) {
        case IH_LAZ_ITEM_POINT14: ih__lz_point14_decode(it->dec, o, rs, b, ctx); break;
        case IH_LAZ_ITEM_RGB14:
        case IH_LAZ_ITEM_RGBNIR14: ih__lz_rgb14_decode(it->dec, o, rs, b, ctx); break;
        case IH_LAZ_ITEM_WAVEPACKET14: ih__lz_wave14_decode(it->dec, o, rs, b, ctx); break;
        default: ih__lz_byte14_decode(it->dec, o, rs, b, ctx); break;
      }
    }
    out += b * rs;
    n -= b;
    l->done += b;
    /* after every block: a corrupt chunk stops within a block, however many points
     * it claims and the caller asks for at once */
    ih_status st = check_items(l, err);
    if (st) return st;
  }
  return check_items(l, err);
}
