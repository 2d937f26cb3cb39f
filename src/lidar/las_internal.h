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
 * empty (nothing to free). On success free with ih_las_header_free(). */
ih_status ih_las_header_parse(const uint8_t *file, uint64_t size, const char *name,
                              ih_las_header *h, ih_error *err);
void ih_las_header_free(ih_las_header *h);

/* The whole file as the reader mapped it. */
const uint8_t *ih_las_reader_bytes(const ih_las_reader *r, uint64_t *size);

/* For the tests of the memory bound: the most decoded bytes the reader's window may
 * hold (threads × its slice budget), and what the window has allocated now. */
size_t ih_las_reader_window_limit(const ih_las_reader *r);
size_t ih_las_reader_window_capacity(const ih_las_reader *r);

#endif
