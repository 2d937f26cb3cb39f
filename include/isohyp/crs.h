/* isohyp/crs.h: the coordinate reference system (CRS) of a point cloud, built with PROJ.
 *
 * Where it comes from (ASPRS LAS 1.4 R15 §2.5 "Coordinate Reference System VLRs", the
 * GeoTIFF 1.0 key set as LAS 1.0–1.3 use it):
 *   - the OGC WKT VLR, user "LASF_Projection" record 2112 (WKT1 or WKT2; PROJ reads both).
 *     liblas wrote its own copy as user "liblas" record 2112: used only as a fallback;
 *   - the GeoTIFF keys: "LASF_Projection" 34735 (GeoKeyDirectoryTag), 34736 (doubles),
 *     34737 (ASCII). Read: GTModelType (1024), GTCitation (1026), GeographicType (2048),
 *     ProjectedCSType (3072), PCSCitation (3073), ProjLinearUnits (3076),
 *     ProjLinearUnitSize (3077), VerticalCSType (4096), VerticalUnits (4099).
 *
 * Precedence when a file carries both:
 *   - LAS 1.4 with global_encoding bit 4 (the "WKT" bit) set: the WKT wins;
 *   - otherwise (LAS 1.0–1.3, and 1.4 without the WKT bit): the GeoTIFF keys win;
 *   - the loser is still read and compared; when the two describe different CRSs
 *     (different EPSG codes, not equivalent definitions, or different units) a warning
 *     says so and which one was used;
 *   - a source that cannot be used (user-defined GeoTIFF projection 32767, an EPSG code
 *     PROJ does not know, unreadable WKT) gives way to the other, with a warning.
 *
 * Units: ProjLinearUnits is honoured even when it contradicts the EPSG code
 * (ProjectedCSType EPSG:32128 is metric, but a file saying ProjLinearUnits = 9003 holds
 * US survey feet): the CRS is then the EPSG one with its axes in the key's unit, identified
 * again (EPSG:32128 in US feet is EPSG:2271), and a warning explains it. The same for
 * VerticalUnits against VerticalCSType. With no vertical information the vertical unit
 * is assumed to be the horizontal one (ih_crs_vertical_unit_known() says 0).
 *
 * EPSG codes: the CRS's own identifier, else proj_identify() against the EPSG database
 * when exactly one EPSG entry is an equivalent definition (confidence >= 70).
 *
 * Warnings are complete sentences naming the file, several separated by '\n'.
 *
 * Ownership and threads: every ih_crs owns its PJ and its own PJ_CONTEXT, built once;
 * all functions taking a const ih_crs * only read it (those that need PROJ make a
 * private context), so one ih_crs may be shared by threads. ih_crs_free() frees it.
 */
#ifndef ISOHYP_CRS_H
#define ISOHYP_CRS_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/las.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_crs ih_crs;

typedef enum ih_crs_source {
  IH_CRS_SOURCE_NONE = 0,
  IH_CRS_SOURCE_WKT,     /* the WKT VLR */
  IH_CRS_SOURCE_GEOTIFF, /* the GeoTIFF keys */
  IH_CRS_SOURCE_USER     /* ih_crs_from_user_string (--crs) */
} ih_crs_source;

typedef enum ih_crs_kind {
  IH_CRS_KIND_UNKNOWN = 0,
  IH_CRS_KIND_PROJECTED,
  IH_CRS_KIND_GEOGRAPHIC,
  IH_CRS_KIND_GEOCENTRIC,
  IH_CRS_KIND_OTHER /* engineering, vertical only, ... */
} ih_crs_kind;

/* The CRS of a LAS file from its header's VLRs/EVLRs. name labels messages (the path).
 * A file without any CRS VLR: IH_OK, *out = NULL and a warning saying so. A CRS that
 * isohyp cannot rebuild (GeoTIFF user-defined projection, no WKT): IH_OK with an ih_crs
 * that has a name and units but no PROJ definition (ih_crs_wkt() is NULL; transforms
 * fail with IH_ERR_CRS). warnings (may be NULL) receives the warnings, '\n'-separated,
 * truncated to warnings_size. Fails only for IH_ERR_NOMEM or a PROJ set-up failure. */
ih_status ih_crs_from_las(const ih_las_header *h, const char *name, ih_crs **out,
                          char *warnings, size_t warnings_size, ih_error *err);

/* A CRS a user names: "EPSG:2154", "2154", "EPSG:2154+5720" (compound), WKT, PROJJSON or
 * a "+proj=... +type=crs" string. IH_ERR_CRS when PROJ does not know it or it is no CRS. */
ih_status ih_crs_from_user_string(const char *definition, ih_crs **out, ih_error *err);

void ih_crs_free(ih_crs *c);

/* EPSG code of the horizontal CRS (projected, geographic or geocentric), 0 if none. */
int ih_crs_epsg(const ih_crs *c);
/* The EPSG code the file states (ProjectedCSType/GeographicType or the WKT's root or
 * horizontal AUTHORITY), 0 if none; differs from ih_crs_epsg() when a units key
 * changed the CRS. */
int ih_crs_declared_epsg(const ih_crs *c);
/* EPSG code of the vertical CRS, 0 if none. */
int ih_crs_vertical_epsg(const ih_crs *c);
/* Human-readable name ("RGF93 / Lambert-93"); never NULL. */
const char *ih_crs_name(const ih_crs *c);
ih_crs_kind ih_crs_get_kind(const ih_crs *c);
int ih_crs_is_geographic(const ih_crs *c);
ih_crs_source ih_crs_get_source(const ih_crs *c);
/* "wkt", "geotiff", "user", "none". */
const char *ih_crs_source_name(ih_crs_source s);

/* Horizontal unit: "metre", "foot", "US survey foot", "degree", ...; and its size in
 * metres (0 for an angular unit). */
const char *ih_crs_unit_name(const ih_crs *c);
double ih_crs_unit_to_metre(const ih_crs *c);
/* Vertical unit, its size in metres, and whether the file says it (0: assumed equal
 * to the horizontal unit, or metre for a geographic CRS). */
const char *ih_crs_vertical_unit_name(const ih_crs *c);
double ih_crs_vertical_unit_to_metre(const ih_crs *c);
int ih_crs_vertical_unit_known(const ih_crs *c);

/* WKT2:2019 of the whole CRS, owned by c; NULL when there is no PROJ definition. */
const char *ih_crs_wkt(const ih_crs *c);
/* The warnings found while building c ('\n'-separated, "" if none), owned by c. */
const char *ih_crs_warnings(const ih_crs *c);
/* One line: "EPSG:2154 RGF93 / Lambert-93 (projected, metre; vertical metre assumed)". */
void ih_crs_describe(const ih_crs *c, char *buf, size_t size);

/* 1 when a and b describe the same horizontal CRS with the same horizontal and vertical
 * units (equal EPSG codes, or PROJ finds the definitions equivalent); two NULLs are
 * equivalent, NULL and a CRS are not. */
int ih_crs_equivalent(const ih_crs *a, const ih_crs *b);

/* Plausibility of a file's bounds (min/max x, y, z, in the CRS's units) for c: a
 * geographic CRS wants longitudes/latitudes, a geocentric one points near the Earth's
 * surface, a projected one points inside (or near) the CRS's area of use. Appends
 * warnings naming `name` to warnings (existing text kept). Returns the number of
 * warnings added. */
int ih_crs_check_bounds(const ih_crs *c, const double min[3], const double max[3],
                        const char *name, char *warnings, size_t warnings_size);

/* Horizontal transformation from src to dst, in GIS axis order (x = easting or
 * longitude, y = northing or latitude, both ends: proj_normalize_for_visualization).
 * z values are not changed (vertical transformations are not done yet). Owns its own
 * PJ_CONTEXT: one thread at a time per transformer. */
typedef struct ih_crs_transformer ih_crs_transformer;
ih_status ih_crs_transformer_new(const ih_crs *src, const ih_crs *dst,
                                 ih_crs_transformer **out, ih_error *err);
/* Transform n points in place. A point PROJ cannot transform gets HUGE_VAL and the
 * call fails with IH_ERR_CRS after doing the others. */
ih_status ih_crs_transformer_apply(ih_crs_transformer *t, double *x, double *y, size_t n,
                                   ih_error *err);
void ih_crs_transformer_free(ih_crs_transformer *t);

/* One-off: transform n points in place from src to the CRS named by dst_definition
 * (as ih_crs_from_user_string reads it, e.g. "EPSG:4326" gives lon/lat, "EPSG:3857"). */
ih_status ih_crs_transform_to(const ih_crs *src, const char *dst_definition, double *x, double *y,
                              size_t n, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
