/* src/lidar/las_header.c: parse a LAS 1.0–1.4 public header block, its VLRs and EVLRs
 * from the file's bytes. Follows ASPRS LAS 1.4 R15 §2.4–2.6 (and 1.0–1.3 for the
 * shorter headers). Every offset is checked against the file size before it is read;
 * the header's own bounds and counts are recorded, never trusted for memory sizes. */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "lidar/las_internal.h"

static const int format_sizes[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

int ih_las_format_size(int point_format) {
  return (point_format >= 0 && point_format <= 10) ? format_sizes[point_format] : -1;
}

static void copy_text(char *dst, const uint8_t *src, size_t n) {
  memcpy(dst, src, n);
  dst[n] = '\0';
  /* trailing spaces are padding in some writers */
  for (size_t i = strlen(dst); i > 0 && dst[i - 1] == ' '; i--) dst[i - 1] = '\0';
}

void ih__las_header_free(ih_las_header *h) {
  if (!h) return;
  free(h->vlrs);
  memset(h, 0, sizeof *h);
}

static ih_status add_vlr(ih_las_header *h, size_t *cap, const ih_vlr *v, const char *name,
                         ih_error *err) {
  if (h->vlr_count == *cap) {
    size_t ncap = *cap ? *cap * 2 : 8;
    ih_vlr *nv = realloc(h->vlrs, ncap * sizeof *nv);
    if (!nv) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory for VLRs", name);
    h->vlrs = nv;
    *cap = ncap;
  }
  h->vlrs[h->vlr_count++] = *v;
  return IH_OK;
}

ih_status ih__las_header_parse(const uint8_t *f, uint64_t size, const char *name,
                               ih_las_header *h, ih_error *err) {
  memset(h, 0, sizeof *h);
  h->file_size = size;
  if (size < 4 || memcmp(f, "LASF", 4) != 0)
    return ih_fail(err, IH_ERR_FORMAT, "%s: not a LAS file (no 'LASF' signature)", name);
  if (size < 227)
    return ih_fail(err, IH_ERR_FORMAT,
                   "%s: truncated: %" PRIu64 " bytes, a LAS header needs at least 227", name,
                   size);
  h->file_source_id = ih_le16(f + 4);
  h->global_encoding = ih_le16(f + 6);
  memcpy(h->project_guid, f + 8, 16);
  h->version_major = f[24];
  h->version_minor = f[25];
  copy_text(h->system_identifier, f + 26, 32);
  copy_text(h->generating_software, f + 58, 32);
  h->creation_day = ih_le16(f + 90);
  h->creation_year = ih_le16(f + 92);
  h->header_size = ih_le16(f + 94);
  h->offset_to_point_data = ih_le32(f + 96);
  h->vlr_count_declared = ih_le32(f + 100);
  h->point_format_raw = f[104];
  h->point_format = h->point_format_raw & 0x3f;
  h->compressed = (h->point_format_raw & 0xc0) != 0;
  h->record_length = ih_le16(f + 105);
  h->legacy_point_count = ih_le32(f + 107);
  for (int i = 0; i < 5; i++) h->legacy_points_by_return[i] = ih_le32(f + 111 + 4 * i);
  for (int i = 0; i < 3; i++) {
    h->scale[i] = ih_led(f + 131 + 8 * i);
    h->offset[i] = ih_led(f + 155 + 8 * i);
    h->max[i] = ih_led(f + 179 + 16 * i);
    h->min[i] = ih_led(f + 187 + 16 * i);
  }
  if (h->version_major != 1 || h->version_minor > 4)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: LAS version %d.%d is not supported (1.0–1.4)",
                   name, h->version_major, h->version_minor);
  unsigned need = h->version_minor >= 4 ? 375 : h->version_minor == 3 ? 235 : 227;
  if (h->header_size < need)
    return ih_fail(err, IH_ERR_FORMAT, "%s: header size %u is smaller than LAS 1.%d needs (%u)",
                   name, h->header_size, h->version_minor, need);
  if (h->header_size > size)
    return ih_fail(err, IH_ERR_FORMAT, "%s: truncated: header size %u but the file has %" PRIu64
                   " bytes", name, h->header_size, size);
  if (h->offset_to_point_data < h->header_size)
    return ih_fail(err, IH_ERR_FORMAT, "%s: offset to point data %u lies inside the header (%u bytes)",
                   name, h->offset_to_point_data, h->header_size);
  if (h->offset_to_point_data > size)
    return ih_fail(err, IH_ERR_FORMAT, "%s: truncated: point data should start at byte %u but the "
                   "file has %" PRIu64 " bytes", name, h->offset_to_point_data, size);
  if (h->point_format > 10)
    return ih_fail(err, IH_ERR_UNSUPPORTED, "%s: point data format %d is not defined (0–10)", name,
                   h->point_format);
  int base = format_sizes[h->point_format];
  if (h->record_length < base)
    return ih_fail(err, IH_ERR_FORMAT, "%s: point record length %u is shorter than point format %d "
                   "needs (%d bytes)", name, h->record_length, h->point_format, base);
  h->extra_bytes = (uint16_t)(h->record_length - base);
  for (int i = 0; i < 3; i++)
    if (!(h->scale[i] != 0.0) || h->scale[i] != h->scale[i] || h->offset[i] != h->offset[i])
      return ih_fail(err, IH_ERR_FORMAT, "%s: %c scale factor %g / offset %g is unusable", name,
                     "xyz"[i], h->scale[i], h->offset[i]);

  h->point_count = h->legacy_point_count;
  for (int i = 0; i < 5; i++) h->points_by_return[i] = h->legacy_points_by_return[i];
  if (h->version_minor >= 3) h->waveform_offset = ih_le64(f + 227);
  if (h->version_minor >= 4) {
    h->evlr_offset = ih_le64(f + 235);
    h->evlr_count = ih_le32(f + 243);
    uint64_t n64 = ih_le64(f + 247);
    if (n64 != 0 || h->legacy_point_count == 0) h->point_count = n64;
    for (int i = 0; i < 15; i++) h->points_by_return[i] = ih_le64(f + 255 + 8 * i);
  }

  /* VLRs: between the header and the point data. */
  size_t cap = 0;
  uint64_t pos = h->header_size;
  for (uint32_t i = 0; i < h->vlr_count_declared; i++) {
    if (pos + 54 > h->offset_to_point_data) {
            ih_status st = ih_fail(err, IH_ERR_FORMAT, "%s: VLR %u of %u at byte %" PRIu64
                     " runs past the start of the point data (byte %u)", name, i + 1,
                     h->vlr_count_declared, pos, h->offset_to_point_data);
      ih__las_header_free(h); /* after the message: it zeroes h */
      return st;
    }
    ih_vlr v = {0};
    copy_text(v.user_id, f + pos + 2, 16);
    v.record_id = ih_le16(f + pos + 18);
    v.length = ih_le16(f + pos + 20);
    copy_text(v.description, f + pos + 22, 32);
    v.data_offset = pos + 54;
    if (v.data_offset + v.length > h->offset_to_point_data) {
            ih_status st = ih_fail(err, IH_ERR_FORMAT, "%s: VLR '%s'/%u at byte %" PRIu64 " claims %" PRIu64
                     " bytes, past the start of the point data (byte %u)", name, v.user_id,
                     v.record_id, pos, v.length, h->offset_to_point_data);
      ih__las_header_free(h); /* after the message: it zeroes h */
      return st;
    }
    v.data = v.length ? f + v.data_offset : NULL;
    if (add_vlr(h, &cap, &v, name, err)) {
      ih__las_header_free(h);
      return err ? err->code : IH_ERR_NOMEM;
    }
    pos = v.data_offset + v.length;
  }

  /* EVLRs (1.4): after the point data. */
  if (h->evlr_count > 0) {
    pos = h->evlr_offset;
    if (pos < h->offset_to_point_data || pos > size) {
            ih_status st = ih_fail(err, IH_ERR_FORMAT, "%s: EVLRs start at byte %" PRIu64
                     ", outside the file's %" PRIu64 " bytes after the point data", name, pos, size);
      ih__las_header_free(h); /* after the message: it zeroes h */
      return st;
    }
    for (uint32_t i = 0; i < h->evlr_count; i++) {
      if (pos + 60 > size) {
                ih_status st = ih_fail(err, IH_ERR_FORMAT, "%s: truncated: EVLR %u of %u at byte %" PRIu64
                       " runs past the end of the file", name, i + 1, h->evlr_count, pos);
        ih__las_header_free(h); /* after the message: it zeroes h */
        return st;
      }
      ih_vlr v = {0};
      v.extended = 1;
      copy_text(v.user_id, f + pos + 2, 16);
      v.record_id = ih_le16(f + pos + 18);
      v.length = ih_le64(f + pos + 20);
      copy_text(v.description, f + pos + 28, 32);
      v.data_offset = pos + 60;
      if (v.length > size - v.data_offset) {
                ih_status st = ih_fail(err, IH_ERR_FORMAT, "%s: truncated: EVLR '%s'/%u at byte %" PRIu64
                       " claims %" PRIu64 " bytes, past the end of the file", name, v.user_id,
                       v.record_id, pos, v.length);
        ih__las_header_free(h); /* after the message: it zeroes h */
        return st;
      }
      v.data = v.length ? f + v.data_offset : NULL;
      if (add_vlr(h, &cap, &v, name, err)) {
        ih__las_header_free(h);
        return err ? err->code : IH_ERR_NOMEM;
      }
      pos = v.data_offset + v.length;
    }
  }
  if (ih_las_find_vlr(h, "laszip encoded", 22204)) h->compressed = 1;
  return IH_OK;
}

const ih_vlr *ih_las_find_vlr(const ih_las_header *h, const char *user_id, int record_id) {
  for (size_t i = 0; i < h->vlr_count; i++)
    if (h->vlrs[i].record_id == record_id && strcmp(h->vlrs[i].user_id, user_id) == 0)
      return &h->vlrs[i];
  return NULL;
}
