/* src/lidar/laz/laz_layered.h: decoder for the chunks of LASzip's layered compression
 * (compressor 3, "LAZ 1.4"), the item versions 3 and 4 of point formats 6–10:
 * POINT14 (30 bytes), then optionally RGB14 (6) or RGBNIR14 (8), WAVEPACKET14 (29)
 * and BYTE14 (the extra bytes). Internal to the library; the LAZ decoder
 * (ih__laz_decoder_*) hands the chunks of compressor-3 files to it.
 *
 * Format, as LASzip 3.4 writes and reads it (laswritepoint.cpp / lasreadpoint.cpp,
 * lasreaditemcompressed_v3.cpp / _v4.cpp), laz-rs and laz-perf likewise. A chunk is:
 *   1. the first point raw: the record's bytes (all items, record size bytes);
 *   2. u32 count of points in the chunk, the first point included (LASzip writes it;
 *      laz-rs ignores it on reading; here it must equal n_points);
 *   3. per item, in item order, its layers' byte counts (u32 each):
 *        POINT14: 9 (channel/returns/XY, Z, classification, flags, intensity,
 *                 scan angle, user data, point source, GPS time);
 *        RGB14: 1; RGBNIR14: 2 (RGB, NIR); WAVEPACKET14: 1; BYTE14: one per byte;
 *   4. the layers' bytes, in that same order. Every layer is an arithmetic-coded
 *      stream of its own. A layer whose field never changes within the chunk has 0
 *      bytes: the field keeps its value from the first point.
 * (The count and sizes come in this order for every chunk, a one-point chunk too.)
 * The POINT14 item keeps 4 "contexts", one per scanner channel, each with its own
 * models and last values; the other items follow its context. Version 4 differs from
 * version 3 only in that (a) in version 3 the other items see context 0 except at
 * points where the scanner channel just changed, and (b) version 3's other items keep
 * predicting from the previous context's last value when they switch to a context
 * already in use; both behaviours are reproduced exactly.
 *
 * skip (IH_SKIP_* bits of isohyp/las.h): a skipped layer is never initialised nor
 * decoded and its output bytes are 0. XYZ, the returns and the scanner channel (the
 * channel/returns/XY and Z layers) are always decoded. IH_SKIP_CLASSIFICATION skips
 * both the classification and the flags layers (the flags layer holds the
 * classification flags together with the scan direction and edge-of-flight-line
 * bits, which then read 0 too). IH_SKIP_EXTRA_BYTES skips every BYTE14 layer.
 *
 * Errors (IH_ERR_FORMAT): a chunk too short for its first point and layer table, a
 * layer that claims more bytes than the chunk has left, a count field that is not
 * n_points, an arithmetic stream read more than 4 bytes past its layer's end, an
 * impossible GPS-time sequence switch. Nothing is read outside [data, data + len).
 * The data must stay valid until the chunk is decoded.
 *
 * Thread safety: one ih_laz_layered per thread; distinct objects are independent.
 * Memory: models are allocated when a scanner-channel context first needs them and
 * kept for the next chunks; decoding itself does not allocate.
 */
#ifndef IH_LIDAR_LAZ_LAYERED_H
#define IH_LIDAR_LAZ_LAYERED_H

#include "lidar/laz/laz.h"

typedef struct ih_laz_layered ih_laz_layered;

/* v: a compressor-3 laszip VLR whose first item is POINT14 and whose other items are
 * RGB14, RGBNIR14, WAVEPACKET14 or BYTE14, versions 3 or 4. *out: free with
 * ih__laz_layered_free(). IH_ERR_UNSUPPORTED for any other item list. */
ih_status ih__laz_layered_new(const ih_laz_vlr *v, unsigned skip, ih_laz_layered **out,
                              ih_error *err);
void ih__laz_layered_free(ih_laz_layered *l);

/* Start decoding the chunk data[0..len) of n_points points (layout above). */
ih_status ih__laz_layered_begin(ih_laz_layered *l, const uint8_t *data, size_t len,
                                uint64_t n_points, ih_error *err);

/* Decode the next n records of the chunk into out (n × record size bytes); n may
 * not exceed the points left in the chunk. */
ih_status ih__laz_layered_decode(ih_laz_layered *l, uint8_t *out, size_t n, ih_error *err);

#endif
