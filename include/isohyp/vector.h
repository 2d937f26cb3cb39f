/* isohyp/vector.h: the user's own vector data as ISOM 2017-2 objects (issue 13 item 6):
 * `isohyp map --vector FILE` reads OpenStreetMap (.osm, .pbf), GeoPackage, Shapefile or
 * any other vector format GDAL's OGR opens, maps each feature's attributes (OSM tags) to a
 * symbol through the mapping table data/vector_mapping.tsv (compiled into the library;
 * src/vector/vec_mapping.c reads it), reprojects the geometry to the map's CRS (OGR with
 * PROJ, traditional GIS axis order: x east, y north) and clips it to the map's area
 * (OGR_G_Intersection, GEOS).
 *
 * Such features take precedence over the lidar's features of the same kind: the map run
 * (src/pipeline/map_run.c) drops a lidar building (521) that overlaps a vector building
 * and a lidar water area (301) that overlaps vector water (ih_vec_overlaps), and draws no
 * contours inside vector water (ih_vec_blank, src/vector/vec_mask.c).
 *
 * A file that OGR cannot open is an error naming it (IH_ERR_IO); so is a layer without a
 * CRS (its coordinates cannot be placed). A file that opens but holds nothing the table
 * maps gives no objects and is counted (ih_vec_set.unmapped). A file that stops with a
 * read error part way is an error too (IH_ERR_FORMAT): no map from part of a file.
 * The map's area is the extent of the DEM's cells with data (the map run passes it). */
#ifndef ISOHYP_VECTOR_H
#define ISOHYP_VECTOR_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

#define IH_VEC_CODE_MAX 8
#define IH_VEC_FILES_MAX 16 /* vector files a map run takes */

typedef struct ih_vec_feature {
  char code[IH_VEC_CODE_MAX]; /* ISOM 2017-2 code, "504" */
  int area;                   /* 1: a polygon (rings: outer, then holes), 0: a line */
  size_t rings;               /* areas: 1 + holes; lines: 1 */
  size_t *ring_n;             /* vertices of each ring (areas: closed, last == first) */
  double *xy;                 /* all rings' x, y one after the other, map CRS units */
  double box[4];              /* xmin, ymin, xmax, ymax */
} ih_vec_feature;

typedef struct ih_vec_set {
  size_t count;
  ih_vec_feature *items;
  size_t read;     /* features read from the files */
  size_t unmapped; /* of those, taken by no rule (or points) */
  size_t outside;  /* mapped, but wholly outside the map's area */
  size_t invalid;  /* mapped, but a geometry PROJ cannot reproject to the map's CRS or GEOS
                      cannot clip even once made valid: left out */
} ih_vec_set;

void ih_vec_set_free(ih_vec_set *s);

/* One rule of the mapping table. */
typedef struct ih_vec_rule {
  int area;                  /* geometry: 1 area, 0 line */
  char code[IH_VEC_CODE_MAX];
  size_t nterms;
  char keys[4][32], values[4][64]; /* value "*": any value but "no" */
} ih_vec_rule;

/* The compiled-in table (data/vector_mapping.tsv), parsed once; thread-safe. IH_ERR_FORMAT
 * naming the line when the table is malformed (a build with a broken table fails its
 * tests). */
ih_status ih_vec_rules(const ih_vec_rule **rules, size_t *count, ih_error *err);

/* Parse a table in the format of data/vector_mapping.tsv (for tests and for the compiled-in
 * copy); *rules is malloc'd. `name` names the text in messages. */
ih_status ih_vec_rules_parse(const char *text, const char *name, ih_vec_rule **rules, size_t *count,
                             ih_error *err);

/* Open each file and close it again: IH_ERR_IO naming the first one OGR cannot open as
 * vector data, before a map run does any work. */
ih_status ih_vec_check(const char *const *paths, size_t n, ih_error *err);

/* Read every feature of the files, map, reproject to map_crs (WKT, PROJ string or
 * EPSG:nnnn) and clip to box = {xmin, ymin, xmax, ymax} in map_crs units. */
ih_status ih_vec_read(const char *const *paths, size_t n, const char *map_crs, const double box[4],
                      ih_vec_set *out, ih_error *err);

/* Whether the polygon (rings as in ih_vec_feature: ring_n, xy) overlaps, with a positive
 * area, any area feature of v whose code is `code`. */
int ih_vec_overlaps(const ih_vec_set *v, const char *code, const size_t *ring_n, size_t rings,
                    const double *xy);

/* Set to NaN every cell of r whose centre lies inside an area feature of v with `code`
 * (holes excluded); *cells (may be NULL) gets how many were not NaN before. The map run
 * blanks the vector water (301) in the contour method's surface: no contours in water. */
ih_status ih_vec_blank(const ih_vec_set *v, const char *code, ih_raster *r, size_t *cells, ih_error *err);

/* Set mask[k] = 1 (r's grid, nx x ny) for every cell of r whose centre lies inside the
 * polygon (rings: the outline and its holes, even-odd rule, each closed; ring_n, xy as in
 * ih_vec_feature); r's z is not read. The fill under ih_vec_blank, and the intensity
 * filter's water areas (src/intensity/int_blank.c). */
ih_status ih_rings_mark(const size_t *ring_n, size_t rings, const double *xy, const ih_raster *r,
                        uint8_t *mask, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
