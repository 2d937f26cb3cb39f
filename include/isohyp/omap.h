/* isohyp/omap.h: orienteering maps as plain objects, ISOM 2017-2 symbol sets, and the
 * OpenOrienteering Mapper (.omap, XML format version 9) writer.
 *
 * A map (ih_map) is a list of objects. Each object names its symbol by ISOM code ("101",
 * "101.1", "410") and carries geometry in the projected CRS of the ground (metres or feet,
 * whatever the EPSG code of the georeferencing says):
 *   - IH_MAP_POINT: one vertex and a direction (knolls, depressions, slope lines);
 *   - IH_MAP_LINE:  an open path (contours, form lines, cliffs);
 *   - IH_MAP_RING:  one or more closed rings (closed contours; areas, the first ring the
 *                   outer boundary and the following ones holes).
 * Paths are polylines in which a vertex may start a cubic Bezier segment, as Mapper stores
 * them: a vertex with IH_MAP_CURVE_START is followed by the segment's two control points
 * and then its end vertex (which may itself start the next curve).
 *
 * The map knows nothing of contours, DEMs or files: the contour code fills it, and
 * ih_omap_write() turns it into a georeferenced, magnetic-north-up .omap using a symbol
 * set (ih_symbol_set): isohyp's own ISOM 2017-2 definitions at 1:15000 or 1:10000, or the
 * colours and symbols of a user's .omap/.xmap file, copied verbatim.
 *
 * Ownership: ih_map_new / ih_map_free; ih_symbol_set_isom2017 or ih_symbol_set_load /
 * ih_symbol_set_free. The add functions copy their input. Distinct maps and symbol sets
 * may be used from different threads; a symbol set is read-only once made.
 */
#ifndef ISOHYP_OMAP_H
#define ISOHYP_OMAP_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/georef.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- map objects ---- */

#define IH_MAP_CODE_MAX 16 /* symbol codes are shorter than this ("101.1") */

/* Vertex flags. CURVE_START is the caller's; PART_END is set by the add functions on the
 * last vertex of the line and of every ring. The values are Mapper's (MapCoord flags). */
#define IH_MAP_CURVE_START 1u
#define IH_MAP_PART_END 16u
/* Mapper's DashPoint: where a line symbol's dash symbol is drawn (510/511: the pylons). */
#define IH_MAP_DASH_POINT 32u

typedef enum ih_map_geometry { IH_MAP_POINT = 0, IH_MAP_LINE = 1, IH_MAP_RING = 2 } ih_map_geometry;

typedef struct ih_map_vertex {
  double x, y;    /* projected CRS units */
  unsigned flags; /* IH_MAP_CURVE_START (input), IH_MAP_PART_END (set by the map) */
} ih_map_vertex;

typedef struct ih_map_object {
  char code[IH_MAP_CODE_MAX];
  ih_map_geometry geometry;
  /* IH_MAP_POINT: the direction of the symbol's axis, radians counter-clockwise from the
   * projected x axis (grid east). The axis is the one Mapper's ISOM symbols draw pointing
   * up at rotation 0: the downhill direction of a slope line (101.1, 103.1), the long axis
   * of an elongated knoll (110). pi/2 (grid north) leaves the symbol unrotated apart from
   * the grivation. Unused for symbols that do not rotate. */
  double angle;
  /* Line symbols with tags (201 impassable cliff) put them on the right-hand side of the
   * drawing direction: draw cliffs with the downhill side on the right. */
  size_t nvertices;
  ih_map_vertex *vertices; /* owned by the map; rings are stored closed (last == first) */
} ih_map_object;

typedef struct ih_map {
  size_t count;
  size_t capacity;
  ih_map_object *objects;
} ih_map;

ih_status ih_map_new(ih_map **out, ih_error *err);
void ih_map_free(ih_map *map);

/* Add a point object. angle_rad: see ih_map_object.angle. */
ih_status ih_map_add_point(ih_map *map, const char *code, double x, double y, double angle_rad,
                           ih_error *err);

/* Add an open path of n >= 2 vertices. Curves: a CURVE_START vertex needs three more
 * vertices after it; control points carry no flags; the last vertex starts nothing.
 * IH_ERR_ARG (naming the vertex) otherwise, or for a non-finite coordinate. */
ih_status ih_map_add_line(ih_map *map, const char *code, const ih_map_vertex *v, size_t n,
                          ih_error *err);

/* Add a closed ring as a new object: the vertices of one lap, with or without the closing
 * vertex (when the last vertex is not equal to the first, a straight segment back to the
 * first is added; to close with a curve, end the curve on the first vertex). At least
 * three distinct vertices (control points included). */
ih_status ih_map_add_ring(ih_map *map, const char *code, const ih_map_vertex *v, size_t n,
                          ih_error *err);

/* Add a hole (another ring, same rules) to the most recently added ring object.
 * IH_ERR_ARG when the last object is not an IH_MAP_RING. */
ih_status ih_map_add_hole(ih_map *map, const ih_map_vertex *v, size_t n, ih_error *err);

/* ---- symbol sets ---- */

typedef struct ih_symbol_set ih_symbol_set;

/* Mapper's symbol types (the "type" attribute of <symbol>). */
typedef enum ih_symbol_type {
  IH_SYMBOL_POINT = 1,
  IH_SYMBOL_LINE = 2,
  IH_SYMBOL_AREA = 4,
  IH_SYMBOL_TEXT = 8,
  IH_SYMBOL_COMBINED = 16
} ih_symbol_type;

typedef struct ih_symbol_info {
  const char *code;  /* as in the set */
  const char *name;  /* may be "" */
  ih_symbol_type type;
  int id;            /* the id objects refer to */
  int rotatable;     /* point symbols: whether Mapper rotates it */
} ih_symbol_info;

/* isohyp's own ISOM 2017-2 set, written from the specification's dimensions, for scale
 * 15000 or 10000 (at 1:10000 every dimension is 150%, as ISOM 2017-2 prescribes).
 * Codes: 101 101.1 102 103 103.1 109 110 111 112 201 202 204 205 301 302 401 402 403 404
 * 405 406 407 408 409 410 521 601, and the helper 101.2 (base-map contours: Mapper's
 * is_helper_symbol, not printed, and hidden). Other scales: IH_ERR_UNSUPPORTED. */
ih_status ih_symbol_set_isom2017(unsigned scale, ih_symbol_set **out, ih_error *err);

/* The colours and symbols of a Mapper file (.omap or .xmap, XML format): every <color>
 * and every <symbol> element is kept verbatim and written as it is, so the output map
 * carries the user's whole symbol set; objects refer to the first symbol with their code.
 * Errors (IH_ERR_IO, IH_ERR_FORMAT) name the file. */
ih_status ih_symbol_set_load(const char *path, ih_symbol_set **out, ih_error *err);

void ih_symbol_set_free(ih_symbol_set *set);

const char *ih_symbol_set_name(const ih_symbol_set *set); /* "ISOM 2017-2" or the file name */
/* The scale the set was made for: 15000/10000 for the built-in sets, the <georeferencing
 * scale> of a loaded file. Writing a map at another scale is allowed (symbols keep their
 * size on paper); callers may want to warn. */
unsigned ih_symbol_set_scale(const ih_symbol_set *set);
size_t ih_symbol_set_count(const ih_symbol_set *set);
/* i-th symbol (0 <= i < count), in file order. */
ih_symbol_info ih_symbol_set_symbol(const ih_symbol_set *set, size_t i);
/* The first symbol with this code; IH_ERR_ARG naming the set when there is none. */
ih_status ih_symbol_set_find(const ih_symbol_set *set, const char *code, ih_symbol_info *out,
                             ih_error *err);

/* ---- layers ---- */

/* The layers of an isohyp map, as `isohyp map --layers` names them (the options table's
 * "layers"): each ISOM code belongs to at most one (src/map/isom_layers.c, the one
 * table); a code of none (a symbol only drawn by hand) is never regenerated. */
enum {
  IH_MAP_LAYER_CONTOURS = 0, /* 101 101.1 102 103 103.1 109 110 111 */
  IH_MAP_LAYER_VEGETATION,   /* 401-410 */
  IH_MAP_LAYER_WATER,        /* 301 (the lidar's and the vector data's) */
  IH_MAP_LAYER_CLIFFS,       /* 201 202 */
  IH_MAP_LAYER_BUILDINGS,    /* 521 (the lidar's and the vector data's) */
  IH_MAP_LAYER_BOULDERS,     /* 204 205 */
  IH_MAP_LAYER_VECTOR,       /* 304-306 502-511 516: the vector data's lines */
  IH_MAP_LAYER_NORTH,        /* 601 */
  IH_MAP_LAYER_BASEMAP,      /* 101.2 */
  IH_MAP_LAYER_COUNT
};
#define IH_MAP_LAYERS_ALL ((1u << IH_MAP_LAYER_COUNT) - 1u)
/* "contours", "vegetation", ..., in the order of the enum, NULL-terminated. */
extern const char *const ih_map_layer_names[IH_MAP_LAYER_COUNT + 1];
/* The layer of a symbol code, or -1 when no isohyp stage writes it. */
int ih_map_layer_of(const char *code);
/* The name of a layer; NULL outside 0..IH_MAP_LAYER_COUNT-1. */
const char *ih_map_layer_name(int layer);

/* ---- writing ---- */

/* A georeferenced raster template (Mapper's <template type="GdalTemplate" georef="true">):
 * an 8-bit GeoTIFF (gray, or gray and alpha) in the map's projected CRS, which Mapper
 * places by the file's own geotransform. */
typedef struct ih_omap_template {
  const char *relpath; /* the file relative to the map's folder ("MAP.hillshade.tif"):
                          where Mapper looks first */
  const char *path;    /* its absolute path (Mapper's own "path": where Mapper looks when
                          the map was copied elsewhere without it); NULL: relpath */
  int visible;         /* shown in the map's view when the map is opened */
} ih_omap_template;

typedef struct ih_omap_options {
  const ih_georef *georef;       /* required: scale, CRS, reference point, grivation */
  const ih_symbol_set *symbols;  /* required */
  const char *notes;             /* optional text for the map's notes */
  const ih_omap_template *templates; /* optional, drawn under the map (first at the bottom) */
  size_t ntemplates;
} ih_omap_options;

/* Write the map to path (via a temporary file in the same folder, then rename).
 * Ground coordinates go to paper micrometres through the georeferencing (rotated to
 * magnetic north, y down, rounded half up); point directions become Mapper rotations
 * (ih_georef_paper_rotation). IH_ERR_ARG when an object's code is not in the set, its
 * geometry does not fit the symbol type (points need point symbols, paths line, area or
 * combined symbols, open lines no area symbol) or a coordinate lies beyond the 32-bit
 * range of Mapper's paper coordinates (about +-2147 m of paper); the message names the
 * object. IH_ERR_IO names the file. */
ih_status ih_omap_write(const char *path, const ih_map *map, const ih_omap_options *opt,
                        ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
