/* src/lidar/las_internal.h: pieces of the LAS reader shared inside src/lidar/
 * (header parsing on a byte buffer, for the reader, COPC and the fuzz targets). */
#ifndef IH_LIDAR_LAS_INTERNAL_H
#define IH_LIDAR_LAS_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "base/ih_base.h" /* ih_le16/32/64, ih_led */
#include "isohyp/las.h"

/* Parse the header, VLRs and EVLRs of the LAS file whose bytes are file[0..size).
 * name labels error messages. VLR payloads point into `file`. On failure h is left
 * empty (nothing to free). On success free with ih__las_header_free(). */
ih_status ih__las_header_parse(const uint8_t *file, uint64_t size, const char *name,
                               ih_las_header *h, ih_error *err);
void ih__las_header_free(ih_las_header *h);

/* The whole file, read into the reader's image (for the tests); NULL when it cannot be
 * read (it changed or was truncated). */
const uint8_t *ih__las_reader_bytes(const ih_las_reader *r, uint64_t *size);

/* Read file bytes [offset, offset + bytes) into the reader's image, where
 * ih__las_reader_bytes points, before they are looked at: IH_ERR_IO "FILE changed or was
 * truncated while reading" when the file shrank or changed since the open. A no-op on a
 * reader of memory. Release gives the whole pages of a region back (they read as zero
 * until loaded again). */
ih_status ih__las_reader_load(const ih_las_reader *r, uint64_t offset, uint64_t bytes,
                              ih_error *err);
void ih__las_reader_release(const ih_las_reader *r, uint64_t offset, uint64_t bytes);
/* The file's bytes as far as they were loaded (no read). */
const uint8_t *ih__las_reader_image(const ih_las_reader *r, uint64_t *size);

/* For the tests of the memory bound: the most decoded bytes the reader's window may
 * hold (threads × its slice budget), and what the window has allocated now. */
size_t ih__las_reader_window_limit(const ih_las_reader *r);
size_t ih__las_reader_window_capacity(const ih_las_reader *r);
/* For the tests of ih_las_restrict: the COPC chunks its box left unread. */
size_t ih__las_reader_chunks_skipped(const ih_las_reader *r);

#endif
