/* src/lidar/laz/laz_vlr.c: parse the "laszip encoded" VLR (record 22204), as LASzip's
 * LASzip::unpack() reads it: u16 compressor, u16 coder, u8 version major, u8 minor,
 * u16 revision, u32 options, u32 chunk size, i64 number and offset of special EVLRs,
 * u16 item count, then (u16 type, u16 size, u16 version) per item. */
#include "lidar/laz/laz.h"
#include "lidar/las_internal.h"

static int item_known(const ih_laz_item *it) {
  switch (it->type) {
    case IH_LAZ_ITEM_BYTE: return it->version <= 2 && it->size >= 1;
    case IH_LAZ_ITEM_POINT10: return it->size == 20 && it->version <= 2;
    case IH_LAZ_ITEM_GPSTIME11: return it->size == 8 && it->version <= 2;
    case IH_LAZ_ITEM_RGB12: return it->size == 6 && it->version <= 2;
    case IH_LAZ_ITEM_WAVEPACKET13: return it->size == 29 && it->version <= 1;
    case IH_LAZ_ITEM_POINT14: return it->size == 30 && (it->version == 3 || it->version == 4);
    case IH_LAZ_ITEM_RGB14: return it->size == 6 && (it->version == 3 || it->version == 4);
    case IH_LAZ_ITEM_RGBNIR14: return it->size == 8 && (it->version == 3 || it->version == 4);
    case IH_LAZ_ITEM_WAVEPACKET14: return it->size == 29 && (it->version == 3 || it->version == 4);
    case IH_LAZ_ITEM_BYTE14: return it->size >= 1 && (it->version == 3 || it->version == 4);
    default: return 0;
  }
}

ih_status ih__laz_vlr_parse(const uint8_t *d, size_t len, ih_laz_vlr *v, ih_error *err) {
  if (len < 34) return ih_fail(err, IH_ERR_FORMAT, "laszip VLR is %zu bytes, too short (34+)", len);
  v->compressor = ih_le16(d);
  v->coder = ih_le16(d + 2);
  v->version_major = d[4];
  v->version_minor = d[5];
  v->version_revision = ih_le16(d + 6);
  v->options = ih_le32(d + 8);
  v->chunk_size = ih_le32(d + 12);
  v->num_special_evlrs = (int64_t)ih_le64(d + 16);
  v->offset_special_evlrs = (int64_t)ih_le64(d + 24);
  v->num_items = ih_le16(d + 32);
  if (v->num_items == 0 || v->num_items > IH_LAZ_MAX_ITEMS)
    return ih_fail(err, IH_ERR_FORMAT, "laszip VLR lists %u items (1–%d expected)", v->num_items,
                   IH_LAZ_MAX_ITEMS);
  if (len < 34 + 6u * v->num_items)
    return ih_fail(err, IH_ERR_FORMAT, "laszip VLR is %zu bytes, too short for %u items", len,
                   v->num_items);
  if (v->coder != 0) return ih_fail(err, IH_ERR_UNSUPPORTED, "laszip coder %u is unknown (0 = arithmetic)", v->coder);
  if (v->compressor < 1 || v->compressor > 3)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "laszip compressor %u is unknown", v->compressor);
  for (unsigned i = 0; i < v->num_items; i++) {
    const uint8_t *p = d + 34 + 6 * i;
    ih_laz_item *it = &v->items[i];
    it->type = ih_le16(p);
    it->size = ih_le16(p + 2);
    it->version = ih_le16(p + 4);
    if (!item_known(it))
      return ih_fail(err, IH_ERR_UNSUPPORTED, "laszip item %u (type %u, size %u, version %u) is not supported",
                     i, it->type, it->size, it->version);
  }
  if (v->compressor == IH_LAZ_COMPRESSOR_POINTWISE && v->chunk_size == 0) v->chunk_size = 0;
  return IH_OK;
}

size_t ih__laz_record_size(const ih_laz_vlr *v) {
  size_t s = 0;
  for (unsigned i = 0; i < v->num_items; i++) s += v->items[i].size;
  return s;
}
