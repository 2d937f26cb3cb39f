/* src/lidar/copc_internal.h: COPC hierarchy parsing on a file's bytes (for
 * ih_copc_open, the unit tests and fuzz targets, which parse headers without a reader). */
#ifndef IH_LIDAR_COPC_INTERNAL_H
#define IH_LIDAR_COPC_INTERNAL_H

#include <stdint.h>

#include "isohyp/copc.h"

/* Parse the COPC info VLR and the hierarchy of the file file[0..size) whose header h
 * was parsed from those bytes. file and h must outlive *out; name labels messages. */
ih_status ih__copc_parse(const uint8_t *file, uint64_t size, const ih_las_header *h,
                         const char *name, ih_copc **out, ih_error *err);

#endif
