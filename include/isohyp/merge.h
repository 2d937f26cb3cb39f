/* isohyp/merge.h: `isohyp merge`: the work units of a plan (issue 14, docs/cluster.md)
 * joined into one map: an .omap (or one per map sheet) or a GeoPackage or GeoJSON of
 * every layer (the layout of isohyp map --geojson).
 *
 * Each unit's folder holds objects.gpkg (layer "map": code, level, angle_deg; the plan's
 * CRS) whose lines are cut at the unit's core box and whose areas are cut at the core.
 * The merge:
 *   - refuses (IH_ERR_EMPTY, naming them) when a unit is missing or incomplete (its
 *     folder has no unit.json): nothing is written;
 *   - joins lines that meet at a core edge: same ISOM code and level, an end point of one
 *     within join_tol (1 mm) of an end point of another, both on a core edge of their
 *     units; chains through any number of units, and a chain that closes becomes a ring
 *     (src/cluster/merge_join.c); cliffs (201, 202) join end to start only, at any level;
 *   - dissolves areas cut at core edges: the same-code polygons that reach a core edge
 *     are united (OGR_G_UnionCascaded, which is GEOS's cascaded union);
 *   - drops the units' north lines (601), which run through each unit's own reference
 *     point, and draws them again through the reference point of each output map;
 *   - clips everything to `polygon` when given;
 *   - georeferences each map at its centre: the merged area (the inputs' bounds within
 *     the units' cores, within the polygon's bounds) or each sheet; declination by the
 *     WMM there, as `isohyp map` does (include/isohyp/georef.h);
 *   - mosaics the units' rasters (src/cluster/merge_rasters.c, through GDAL, streamed):
 *     the template GeoTIFFs, over the merged area (or each sheet, within the area: the
 *     cells that meet it), linked in the map; on request the DEM and the surface.
 * Outputs are written atomically, all of them or none (src/base/output_set.c).
 */
#ifndef ISOHYP_MERGE_H
#define ISOHYP_MERGE_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/wmm.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_merge_unit {
  const char *name;  /* "12_-3": for messages */
  const char *dir;   /* the unit's folder (as a path usable from here) */
  double core[4];    /* minx, miny, maxx, maxy */
} ih_merge_unit;

typedef struct ih_merge_options {
  const ih_merge_unit *units;
  size_t nunits;
  int epsg;                   /* the plan's CRS (required: the georeferencing needs it) */
  const char *crs_wkt;        /* written to a GeoPackage / GeoJSON; may be NULL (then from epsg) */
  const double *input_bounds; /* ninputs boxes minx, miny, maxx, maxy: the data's extent */
  size_t ninputs;
  const char *out;            /* .omap, .gpkg or .geojson (.json); with sheets: OUT_r_c.omap */
  const char *polygon;        /* NULL or an OGR-readable polygon file: clip to it */
  double sheet_w, sheet_h;    /* > 0: one .omap per sheet of this size, metres on the ground */
  unsigned scale;             /* 15000 or 10000 (the plan's "scale") */
  const char *symbols;        /* NULL: isohyp's ISOM 2017-2 set, else a Mapper file's symbols */
  int north_lines;            /* draw 601 north lines (the plan's "north-lines") */
  double decimal_year;        /* the map date, for the WMM */
  const ih_wmm_model *wmm;    /* NULL: declination_deg as given */
  double declination_deg;
  double join_tol;            /* metres; 0: 0.001 */
  int templates;              /* default 1: with an .omap output, each template GeoTIFF the
                                 units hold (units/NAME/hillshade.tif, slope.tif, canopy.tif,
                                 vegdensity.tif, cut at their cores) mosaicked into
                                 OUT.KIND.tif beside each map (a sheet's cut to its sheet)
                                 and linked in it as isohyp map links its own; 0: none */
  const char *out_dem;        /* NULL or a GeoTIFF: the units' dem.tif (the true DEM, float32)
                                 mosaicked over their cores */
  const char *out_surface;    /* NULL or a GeoTIFF: the units' surface.tif mosaicked */
} ih_merge_options;

typedef struct ih_merge_summary {
  size_t units, features_in;  /* units read, features in their objects.gpkg */
  size_t line_pieces, joins, lines_out, rings_closed;
  size_t areas_in, areas_cut, areas_out;
  size_t objects;             /* objects written (all sheets) */
  size_t sheets;              /* files written */
  double area[4];             /* the merged area */
  double center_x, center_y;  /* reference point of the (whole-area) map */
  double declination, grivation;
  double height_m;            /* mean surface height used for the elevation factor */
  size_t templates;           /* template GeoTIFFs written and linked (all sheets) */
  /* the merged objects by ISOM code (after the polygon's clip, the north lines apart), in
   * the order of the codes (strcmp); codes past the 64th are not counted */
  struct {
    char code[16]; /* IH_MAP_CODE_MAX */
    size_t n;
  } codes[64];
  size_t ncodes;
} ih_merge_summary;

/* s's objects by code as text, "101 412, 102 80, 201 3" (ISOM code, count), into buf
 * (truncated at size); "" when there are none. */
void ih_merge_codes_text(const ih_merge_summary *s, char *buf, size_t size);

/* Defaults: scale 15000, north lines on, join_tol 0.001, templates on; the rest zero/NULL. */
void ih_merge_options_default(ih_merge_options *o);

/* The file of sheet (row r from the north, column c from the west) of out: OUT_r_c.omap
 * (the extension of out kept). Returns the length snprintf would. */
int ih_merge_sheet_path(const char *out, int r, int c, char *buf, size_t size);

/* Merge. IH_ERR_EMPTY naming every missing unit (up to the message's length) when a
 * unit.json is missing; IH_ERR_IO / IH_ERR_FORMAT naming the file for unreadable units or
 * polygon; IH_ERR_ARG for bad options. Nothing is written on failure. */
ih_status ih_merge_run(const ih_merge_options *o, ih_merge_summary *s, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
