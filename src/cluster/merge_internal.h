/* src/cluster/merge_internal.h: what the files of the merge (src/cluster/merge*.c) share:
 * the line pieces of the units and their joining (merge_join.c). Library-private. */
#ifndef IH_MERGE_INTERNAL_H
#define IH_MERGE_INTERNAL_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/merge.h"
#include "isohyp/omap.h"

/* One line piece as a unit wrote it. */
typedef struct ih__mline {
  char code[IH_MAP_CODE_MAX];
  double level;
  size_t unit;   /* index into the cores */
  size_t n;      /* vertices, >= 2 */
  double *xy;    /* 2n values; owned by the caller */
  int higher;    /* 1: a contour whose unit declared its direction (contour.h, "higher"),
                    read as "right" (a "left" piece is reversed when read); 0: none */
} ih__mline;

/* A joined line: a chain of pieces, closed (last vertex == first) when the chain closes. */
typedef struct ih__mjoined {
  char code[IH_MAP_CODE_MAX];
  double level;
  int closed;
  int higher;    /* its pieces' (they join only when they agree): higher ground on the right */
  size_t n;
  double *xy;    /* malloc'd, 2n values */
} ih__mjoined;

typedef struct ih__mjoin_stats {
  size_t cut_ends;  /* piece ends on a core edge */
  size_t joins;     /* pairs of ends joined */
  size_t closed;    /* chains that closed into rings */
} ih__mjoin_stats;

/* Join the pieces: an end of one and an end of another (or the other end of the same
 * piece), same code, levels equal within 1e-9 (cliffs, 201 and 202: any level, and only
 * an end to a start, so that the downhill side stays on the right; contours with a
 * declared direction, higher == 1: only an end to a start of another such piece, so that
 * the higher side stays on the right and the joined line keeps the declaration), both within tol of a core edge of their
 * unit's core (cores[unit]: minx, miny, maxx, maxy), within tol of each other. Each end
 * joins at most once: the nearest partner first, a partner of another unit before one of
 * the same unit, ties by index (deterministic). Pieces are walked in index order; a piece
 * entered at its end is reversed. *out: *nout joined lines (free with ih__mjoined_free). */
ih_status ih__merge_join(const ih__mline *in, size_t n, const double (*cores)[4], double tol,
                         ih__mjoined **out, size_t *nout, ih__mjoin_stats *stats, ih_error *err);
void ih__mjoined_free(ih__mjoined *j, size_t n);

/* 1 when (x, y) lies within tol of an edge of core (on the edge's line and its span). */
int ih__on_core_edge(const double core[4], double x, double y, double tol);

#endif

/* ---- the objects between reading and writing (merge_read.c, merge.c, merge_write.c) ---- */

#include <gdal.h>
#include <ogr_api.h>

typedef enum ih__mkind { IH__MK_POINT = 0, IH__MK_LINE, IH__MK_RING, IH__MK_AREA } ih__mkind;

typedef struct ih__mobj {
  char code[IH_MAP_CODE_MAX];
  double level, angle_rad;
  ih__mkind kind;
  int higher;       /* LINE, RING: a contour with higher ground on its right, declared as
                       such by the writers (contour.h, IH_CONTOUR_HIGHER_FIELD); 0: not */
  OGRGeometryH g;   /* owned: Point, LineString (closed for RING) or Polygon */
} ih__mobj;

typedef struct ih__mobjs {
  ih__mobj *v;
  size_t n, cap;
} ih__mobjs;

ih_status ih__mobjs_push(ih__mobjs *s, const char *code, double level, double angle_rad,
                         ih__mkind kind, OGRGeometryH g, ih_error *err); /* takes g */
void ih__mobjs_free(ih__mobjs *s);

/* What the units hold, read (merge_read.c). */
typedef struct ih__munits {
  ih__mline *pieces;        /* open lines cut at the cores (xy owned here) */
  size_t npieces, cappieces;
  ih__mobjs whole;          /* points, closed lines and areas that reach no core edge */
  ih__mobjs cut_areas;      /* areas that reach a core edge of their unit */
  size_t features;
  double zsum;              /* surface.tif cells within the cores */
  double zn;
  double level_sum, level_n;  /* contour levels (the height when no unit has a surface) */
} ih__munits;

struct ih_symbol_set;
/* Read every unit's objects.gpkg (units/NAME/objects.gpkg) and surface.tif (optional)
 * into u. Codes are looked up in symbols for the kind of a polygon (area symbol: area;
 * line symbol: a closed line). 601 (north lines) is dropped. */
ih_status ih__merge_read_units(const ih_merge_options *o, const struct ih_symbol_set *symbols,
                               ih__munits *u, ih_error *err);
void ih__munits_free(ih__munits *u);

/* Write the objects as an .omap georeferenced at (cx, cy) (merge_write.c), or as a
 * GeoPackage or GeoJSON of every object (layer "map": code, level, angle_deg, higher, as
 * isohyp map --geojson writes it). */
struct ih_georef;
ih_status ih__merge_write_omap(const char *path, const ih__mobjs *objs,
                               const struct ih_symbol_set *symbols, const struct ih_georef *g,
                               const char *notes, const ih_omap_template *templates,
                               size_t ntemplates, size_t *written, ih_error *err);
ih_status ih__merge_write_gpkg(const char *path, const ih__mobjs *objs, int epsg,
                               const char *crs_wkt, size_t *written, ih_error *err);
ih_status ih__merge_write_geojson(const char *path, const ih__mobjs *objs, int epsg,
                                  const char *crs_wkt, size_t *written, ih_error *err);

/* ---- the units' rasters as one mosaic (merge_rasters.c) ---- */

typedef struct ih__mmosaic {
  char *vrt;             /* the VRT's XML text; NULL: no unit has the file */
  size_t tiles;          /* units in it */
  double x0, y0, dx, dy; /* its grid: north-west corner, cell */
  size_t nx, ny;
  int bytes;             /* gray + alpha bytes (a template); else one float32 band */
} ih__mmosaic;

/* The mosaic of the units' `file` (units/NAME/FILE: "hillshade.tif", "surface.tif", ...),
 * each cut at its core (ih__grid_window), on the first unit's grid. m->vrt NULL when no
 * unit has it. IH_ERR_FORMAT naming the file when a unit's file is not a north-up raster
 * like the first unit's (bands, type, cell). */
ih_status ih__merge_mosaic_open(const ih_merge_options *o, const char *file, ih__mmosaic *m, ih_error *err);
/* The window win (columns win[0]..win[2), rows win[1]..win[3) of m's grid) of the mosaic,
 * streamed into a GeoTIFF at tmp (final: the name for messages). */
ih_status ih__merge_mosaic_write(const ih__mmosaic *m, const size_t win[4], const char *tmp, const char *final,
                                 ih_error *err);
void ih__merge_mosaic_free(ih__mmosaic *m);
