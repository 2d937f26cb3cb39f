/* src/lidar/laz/laz.h: the LAZ (LASzip) decoder as the LAS reader and COPC use it.
 * Internal to the library.
 *
 * Format: the LASzip compressed LAS format (Isenburg 2013, "LASzip: lossless
 * compression of LiDAR data"), as LASzip 3.4, laz-perf and laz-rs write it:
 *   - the "laszip encoded" VLR (user id "laszip encoded", record 22204) lists the
 *     compressor (1 pointwise, 2 pointwise-chunked, 3 layered-chunked), the chunk size
 *     (0xFFFFFFFF = variable) and the items (type, size, version) that make a record;
 *   - chunked files start the point data with an int64 offset to the chunk table;
 *     the table (version, count, then arithmetic-coded per-chunk byte counts and, for
 *     variable chunks, point counts) gives where each chunk starts;
 *   - each chunk restarts every model: v1/v2 items (formats 0–5) share one arithmetic
 *     stream; v3 items (formats 6–10) keep one stream per layer.
 *
 * All decoding reads only from the (data, len) buffer it is given: a corrupt or
 * truncated stream yields IH_ERR_FORMAT, never a read past the end.
 */
#ifndef IH_LIDAR_LAZ_H
#define IH_LIDAR_LAZ_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/las.h"

enum {
  IH_LAZ_ITEM_BYTE = 0,
  IH_LAZ_ITEM_SHORT = 1,
  IH_LAZ_ITEM_INT = 2,
  IH_LAZ_ITEM_LONG = 3,
  IH_LAZ_ITEM_FLOAT = 4,
  IH_LAZ_ITEM_DOUBLE = 5,
  IH_LAZ_ITEM_POINT10 = 6,
  IH_LAZ_ITEM_GPSTIME11 = 7,
  IH_LAZ_ITEM_RGB12 = 8,
  IH_LAZ_ITEM_WAVEPACKET13 = 9,
  IH_LAZ_ITEM_POINT14 = 10,
  IH_LAZ_ITEM_RGB14 = 11,
  IH_LAZ_ITEM_RGBNIR14 = 12,
  IH_LAZ_ITEM_WAVEPACKET14 = 13,
  IH_LAZ_ITEM_BYTE14 = 14
};

enum {
  IH_LAZ_COMPRESSOR_NONE = 0,
  IH_LAZ_COMPRESSOR_POINTWISE = 1,
  IH_LAZ_COMPRESSOR_POINTWISE_CHUNKED = 2,
  IH_LAZ_COMPRESSOR_LAYERED_CHUNKED = 3
};

#define IH_LAZ_MAX_ITEMS 16
#define IH_LAZ_VARIABLE_CHUNK 0xFFFFFFFFu

typedef struct ih_laz_item {
  uint16_t type, size, version;
} ih_laz_item;

typedef struct ih_laz_vlr {
  uint16_t compressor;
  uint16_t coder;
  uint8_t version_major, version_minor;
  uint16_t version_revision;
  uint32_t options;
  uint32_t chunk_size;
  int64_t num_special_evlrs, offset_special_evlrs;
  uint16_t num_items;
  ih_laz_item items[IH_LAZ_MAX_ITEMS];
} ih_laz_vlr;

/* Parse the laszip VLR payload; checks item types, sizes and versions are known. */
ih_status ih__laz_vlr_parse(const uint8_t *data, size_t len, ih_laz_vlr *out, ih_error *err);

/* Sum of item sizes = bytes of one decoded record. */
size_t ih__laz_record_size(const ih_laz_vlr *v);

/* One chunk of compressed points: [offset, offset + bytes) in the file. */
typedef struct ih_laz_chunk {
  uint64_t offset;
  uint64_t bytes;
  uint64_t points;
} ih_laz_chunk;

/* The chunks of a LAZ file whose bytes are `file[0..file_size)` (the whole file, as the reader reads it in).
 * Chunked files: from the chunk table (a missing table, as a writer that died leaves
 * it, is an error). Pointwise files (compressor 1): one chunk with every point.
 * Every chunk lies inside the point data; the counts add up to h->point_count.
 * *chunks is malloc'ed; the caller frees it. */
ih_status ih__laz_chunks_read(const uint8_t *file, uint64_t file_size, const ih_las_header *h,
                              const ih_laz_vlr *v, ih_laz_chunk **chunks, size_t *n_chunks,
                              ih_error *err);

/* A decoder for one chunk at a time; one per thread. */
typedef struct ih_laz_decoder ih_laz_decoder;

/* skip: IH_SKIP_* bits (layered files leave those layers undecoded). */
ih_status ih__laz_decoder_new(const ih_laz_vlr *v, unsigned skip, ih_laz_decoder **out,
                              ih_error *err);
void ih__laz_decoder_free(ih_laz_decoder *d);

/* Start decoding a chunk of n_points points stored in data[0..len). */
ih_status ih__laz_decoder_begin(ih_laz_decoder *d, const uint8_t *data, size_t len,
                                uint64_t n_points, ih_error *err);

/* Decode the next n records of the current chunk into out (n * record size bytes). */
ih_status ih__laz_decoder_decode(ih_laz_decoder *d, uint8_t *out, size_t n, ih_error *err);

#endif
