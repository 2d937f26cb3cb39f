/* isohyp/las_writer.h: writing plain (uncompressed) LAS files.
 *
 * Follows ASPRS LAS 1.2 (point formats 0–3) and LAS 1.4 R15 (point format 6). The CRS
 * is stored the way each version asks: LAS 1.2 gets a GeoTIFF GeoKeyDirectoryTag VLR
 * (LASF_Projection/34735: GTModelType projected, ProjectedCSType = the EPSG code,
 * ProjLinearUnits = the CRS's own unit, optionally VerticalCSType/VerticalUnits);
 * LAS 1.4 with format 6 gets the OGC WKT VLR (LASF_Projection/2112) and the WKT bit of
 * the global encoding, as R15 requires for formats 6–10. The EPSG codes are checked
 * and described with PROJ.
 *
 * Streaming: the header and VLRs go out at open, points as they come (buffered), and
 * at close the header is patched with the point count, the points-by-return counts and
 * the bounds, all computed from the points actually written (the bounds are those of
 * the stored integers times scale plus offset, so a reader finds exactly them). The
 * file is written under a temporary name in the target's folder and renamed onto the
 * target only by ih_las_writer_close(): a failed or aborted write leaves nothing.
 *
 * Ownership: ih_las_writer_open() allocates the writer; ih_las_writer_close() and
 * ih_las_writer_abort() both free it (whatever close returns). One writer must not be
 * used from two threads at once; distinct writers are independent.
 */
#ifndef ISOHYP_LAS_WRITER_H
#define ISOHYP_LAS_WRITER_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/las.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_las_writer_options {
  int point_format;       /* 0, 1, 2, 3 (LAS 1.2) or 6 (LAS 1.4); default 1 */
  double scale[3];        /* default 0.01 each; must be > 0 */
  double offset[3];       /* default 0 */
  int raw_xyz;            /* 1: write each point's X, Y, Z integers as they are (points
                             copied from a file with the same scale/offset); 0 (default):
                             quantize x, y, z: X = round((x - offset) / scale) */
  int epsg;               /* projected CRS (e.g. 3006 SWEREF99 TM); 0: no CRS record */
  int vertical_epsg;      /* vertical CRS (e.g. 5613 RH2000); 0: none */
  int adjusted_gps_time;  /* global encoding bit 0: GPS times are standard GPS time
                             minus 1e9 (default 1); 0: GPS week seconds */
  uint16_t file_source_id;
  uint16_t creation_day;  /* day of year 1..366; with creation_year 0: today (UTC) */
  uint16_t creation_year;
  const char *system_identifier;   /* NULL: "OTHER" (at most 32 bytes are kept) */
  const char *generating_software; /* NULL: "isohyp VERSION" */
} ih_las_writer_options;

/* Fill o with the defaults above. */
void ih_las_writer_options_default(ih_las_writer_options *o);

typedef struct ih_las_writer ih_las_writer;

/* Create the temporary file next to path and write the header and VLRs. opts NULL means
 * the defaults. Fails with IH_ERR_ARG for a bad option, IH_ERR_CRS for an EPSG code
 * PROJ does not know as a projected (or vertical) CRS, IH_ERR_IO when the folder
 * cannot be written. */
ih_status ih_las_writer_open(const char *path, const ih_las_writer_options *opts,
                             ih_las_writer **out, ih_error *err);

/* Append n points. Written per the format: X, Y, Z, intensity, return number and
 * number of returns, classification, flags (synthetic/key-point/withheld, and overlap
 * for format 6), GPS time (formats 1, 3, 6). Fields ih_point lacks are written as 0:
 * scan direction/edge flags, scan angle, user data, point source ID, RGB (formats 2,
 * 3). Fails with IH_ERR_ARG (nothing of the batch after the bad point is written) for
 * a coordinate outside the int32 range of the scale/offset, a classification above 31
 * or a return number above 7 in formats 0–3, a return number above 15 in format 6,
 * more than 2^32 - 1 points in LAS 1.2. After a failure the writer only refuses:
 * ih_las_writer_close() then removes the temporary file and fails, as abort does.
 * Points-by-return counts returns 1–5 (formats 0–3) or 1–15 (format 6). */
ih_status ih_las_writer_add(ih_las_writer *w, const ih_point *pts, size_t n, ih_error *err);

/* Points written so far. */
uint64_t ih_las_writer_count(const ih_las_writer *w);

/* Patch the header, flush, sync and rename onto the target path; frees w. On failure
 * the temporary file is removed and the target is left as it was. */
ih_status ih_las_writer_close(ih_las_writer *w, ih_error *err);

/* Remove the temporary file and free w (NULL is allowed). */
void ih_las_writer_abort(ih_las_writer *w);

#ifdef __cplusplus
}
#endif
#endif
