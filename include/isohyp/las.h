/* isohyp/las.h: reading LAS 1.0–1.4 point clouds, plain or LAZ-compressed, and COPC.
 *
 * Follows the ASPRS LAS specifications 1.0–1.4 R15. The header is parsed in full
 * (1.4's 64-bit counts, the legacy count 0, EVLRs); the header's bounds are reported
 * but never trusted: ih_las_scan() computes the real ones.
 *
 * Reading is streaming: ih_las_read_records() hands out raw point records (the
 * uncompressed byte layout of the point format, `record_length` bytes each) in file
 * order, however large the file; LAZ chunks are decoded on several threads, a bounded
 * window of chunks at a time (at most threads × 8 MiB of decoded records, whatever the
 * chunk table claims; bigger chunks are decoded in slices), and the pages of the file
 * already read are released, so memory does not grow with the file
 * (tests/unit/test_memory_bound.c measures it).
 * ih_las_point_decode() turns a raw record into coordinates and attributes.
 *
 * Ownership: ih_las_open() allocates the reader, ih_las_close() frees it and
 * everything reachable from its header. Errors name the file and the byte offset.
 */
#ifndef ISOHYP_LAS_H
#define ISOHYP_LAS_H

#include <stdint.h>
#include <stddef.h>

#include "isohyp/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One variable-length record (VLR) or extended VLR (EVLR), payload loaded. */
typedef struct ih_vlr {
  char user_id[17];      /* NUL-terminated */
  uint16_t record_id;
  char description[33];  /* NUL-terminated */
  uint64_t length;       /* payload bytes */
  uint64_t data_offset;  /* where the payload starts in the file */
  int extended;          /* 1 for an EVLR */
  const uint8_t *data;   /* payload, inside the reader's image of the file: valid until close */
} ih_vlr;

typedef struct ih_las_header {
  uint16_t file_source_id;
  uint16_t global_encoding;
  uint8_t project_guid[16];
  uint8_t version_major, version_minor;
  char system_identifier[33];
  char generating_software[33];
  uint16_t creation_day, creation_year;
  uint16_t header_size;
  uint32_t offset_to_point_data;
  uint32_t vlr_count_declared;
  uint8_t point_format;      /* 0..10, the compression bits (0x80, 0x40) removed */
  uint8_t point_format_raw;  /* as stored */
  int compressed;            /* LAZ: compression bit set, or a laszip VLR present */
  uint16_t record_length;    /* bytes per point record, extra bytes included */
  uint16_t extra_bytes;      /* record_length minus the format's base size */
  uint32_t legacy_point_count;
  uint32_t legacy_points_by_return[5];
  uint64_t point_count;      /* the 1.4 64-bit count when present and non-zero, else legacy */
  uint64_t points_by_return[15];
  double scale[3], offset[3];
  double max[3], min[3];     /* as the header states them: not trusted */
  uint64_t waveform_offset;
  uint64_t evlr_offset;
  uint32_t evlr_count;
  ih_vlr *vlrs;              /* VLRs then EVLRs */
  size_t vlr_count;          /* total in vlrs[] */
  uint64_t file_size;
} ih_las_header;

/* Base record size of a point format (0..10): 20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67. */
int ih_las_format_size(int point_format);

/* Find a VLR or EVLR by user id and record id; NULL if absent. */
const ih_vlr *ih_las_find_vlr(const ih_las_header *h, const char *user_id, int record_id);

/* A point decoded from a raw record. X, Y, Z are the stored integers, x, y, z the
 * coordinates X*scale + offset in double. */
typedef struct ih_point {
  int32_t X, Y, Z;
  double x, y, z;
  uint16_t intensity;
  uint8_t return_number;     /* 3 bits for formats 0–5, 4 bits for 6–10 */
  uint8_t number_of_returns;
  uint8_t classification;    /* low 5 bits for formats 0–5, the whole byte for 6–10 */
  uint8_t flags;             /* synthetic/key-point/withheld(/overlap for 6–10) bits */
  double gps_time;           /* 0 when the format has none */
} ih_point;

void ih_las_point_decode(const ih_las_header *h, const uint8_t *record, ih_point *p);

typedef struct ih_las_reader ih_las_reader;

/* Fields a caller may not need: LAZ layered (v3) files then skip decoding those
 * layers, and the fields read as 0. XYZ and returns are always decoded. */
enum {
  IH_SKIP_INTENSITY = 1u << 0,
  IH_SKIP_CLASSIFICATION = 1u << 1, /* classification byte and classification flags */
  IH_SKIP_SCAN_ANGLE = 1u << 2,
  IH_SKIP_USER_DATA = 1u << 3,
  IH_SKIP_POINT_SOURCE = 1u << 4,
  IH_SKIP_GPS_TIME = 1u << 5,
  IH_SKIP_RGB = 1u << 6,
  IH_SKIP_NIR = 1u << 7,
  IH_SKIP_EXTRA_BYTES = 1u << 8,
  IH_SKIP_WAVEPACKET = 1u << 9
};

typedef struct ih_las_open_options {
  int threads;        /* LAZ decoding threads; <= 0: all cores */
  unsigned skip;      /* IH_SKIP_* bits; 0 decodes everything */
  /* 1: hand out only the points with bbox[0] <= x <= bbox[2] and bbox[1] <= y <= bbox[3]
   * (x, y as ih_las_point_decode computes them), as ih_las_restrict does */
  int has_bbox;
  double bbox[4];     /* xmin, ymin, xmax, ymax in the file's CRS */
} ih_las_open_options;

/* Open and parse the header and all (E)VLRs. opts may be NULL. */
ih_status ih_las_open(const char *path, const ih_las_open_options *opts, ih_las_reader **out,
                      ih_error *err);
/* The same on a file already in memory (data[0..size), kept alive by the caller until
 * ih_las_close); name labels messages. For uploads, tests and fuzzing. */
ih_status ih_las_open_memory(const uint8_t *data, size_t size, const char *name,
                             const ih_las_open_options *opts, ih_las_reader **out,
                             ih_error *err);
void ih_las_close(ih_las_reader *r);
const ih_las_header *ih_las_get_header(const ih_las_reader *r);
const char *ih_las_path(const ih_las_reader *r);

/* Copy up to max_records raw records, in file order, into buf (max_records *
 * record_length bytes). *got is 0 at the end of the points. On an error (a corrupt
 * chunk: the message names the first corrupt one in file order), the *got records
 * before it are still valid, and the next call fails again. */
ih_status ih_las_read_records(ih_las_reader *r, uint8_t *buf, size_t max_records, size_t *got,
                              ih_error *err);

/* One pass over the points of the file at path: each point, decoded, is given to fn in
 * file order; the points are never held. Fails as ih_las_open and ih_las_read_records do
 * (after a corrupt chunk fn has seen the points before it). */
typedef void (*ih_las_point_fn)(void *user, const ih_point *p);
ih_status ih_las_each_point(const char *path, const ih_las_open_options *opts,
                            ih_las_point_fn fn, void *user, ih_error *err);

/* Set opts's box (has_bbox, bbox) to a grid of nx x ny square cells of `cell` whose
 * top-left corner is (x0, y0), widened by one cell on every side: the points that a pass
 * filling that grid can place. */
void ih_las_box_of_grid(ih_las_open_options *opts, double x0, double y0, double cell, size_t nx,
                        size_t ny);

/* From now on hand out only the points with box[0] <= x <= box[2] and box[1] <= y <=
 * box[3] (box NULL: all again), in file order, and start again from the first point:
 * exactly the records a caller would keep testing each decoded point itself. The points
 * outside are dropped right after they are read or decoded, before they are copied out.
 * Plain LAS: every record is still read (the file has no spatial order). LAZ: a chunk is
 * decoded and filtered. COPC: only the chunks of the hierarchy nodes whose cube touches
 * the box are decoded (ih_copc_query), the others are never read. */
ih_status ih_las_restrict(ih_las_reader *r, const double *box, ih_error *err);

/* Start reading again from the first point. */
ih_status ih_las_rewind(ih_las_reader *r, ih_error *err);

/* What a full pass over the points finds. */
typedef struct ih_las_stats {
  uint64_t points;
  uint64_t class_count[256];
  uint64_t return_count[16];
  double min[3], max[3];
} ih_las_stats;

/* Read every point once (from the start) and fill stats. */
ih_status ih_las_scan(ih_las_reader *r, ih_las_stats *stats, ih_error *err);

/* Describe the compression: "none", "LAZ chunked (v2 items)", "LAZ layered (v3 items)",
 * "LAZ pointwise (v1)", ... into buf. */
void ih_las_compression_name(const ih_las_reader *r, char *buf, size_t size);

/* Mark in g (nx x ny, 0/1, row 0 north, north-west corner x0, y0, square cells of `cell`
 * CRS units) the cells holding a return of class cls that is not withheld, streaming the
 * file; *seen counts them (src/lidar/las_class_grid.c). Errors name the file. */
ih_status ih_las_class_grid(const char *path, int threads, int cls, uint8_t *g, size_t nx,
                            size_t ny, double x0, double y0, double cell, size_t *seen,
                            ih_error *err);
/* One 3 x 3 dilation (dilate 1) or erosion (0) of a 0/1 grid into out; outside is 0. */
void ih_grid_morph3(const uint8_t *in, uint8_t *out, size_t nx, size_t ny, int dilate);

#ifdef __cplusplus
}
#endif
#endif
