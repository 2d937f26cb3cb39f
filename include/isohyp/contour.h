/* isohyp/contour.h: contour lines of a DEM (marching squares), their topology-preserving
 * simplification (Ramer-Douglas-Peucker), writing them with OGR and reading other tools'
 * contour files (OGR, .omap) back onto a DEM.
 *
 * Thesis §2.3 and §3.2. What the lines are:
 *   - The DEM (raster.h) is read as samples at the pixel CENTRES and linearly
 *     interpolated along the edges between neighbouring samples (GDAL's reading too).
 *     A cell is the square between 4 neighbouring samples; a cell with a missing
 *     corner is not contoured.
 *   - Levels are base + k*interval for every integer k. A sample exactly at a level
 *     counts as ABOVE it. So that no contour passes exactly through a sample (which
 *     would make two contours touch), the crossing of such a level is computed with the
 *     sample raised by eta = min(1e-6, interval/1024) (the same 1e-6 as gdal_contour).
 *   - Direction: walking along a line, HIGHER ground is on the RIGHT (map coordinates,
 *     x east, y north): closed lines around hills run clockwise, around hollows
 *     anticlockwise. gdal_contour's lines run the same way.
 *   - Saddle cells (two opposite corners above, two below): IH_SADDLE_MEAN joins the
 *     corners above when the mean of the 4 corners is at or above the level, else the
 *     corners below; IH_SADDLE_FIXED always cuts off the north-east and south-west
 *     corners (gdal_contour's and the thesis's choice). Either rule gives one decision
 *     per cell for all levels together, so lines never cross or touch.
 *   - Lines are closed rings when they close inside the data; otherwise they are open
 *     and both ends lie on the boundary of the contoured area: on the line through the
 *     outermost pixel centres (the tile border) or on an edge of a cell next to missing
 *     data. Lines are never extended beyond the outermost sample (gdal_contour extends
 *     them half a pixel to the raster edge; isohyp does not).
 *   - Distinct lines share no point; no line touches itself.
 */
#ifndef ISOHYP_CONTOUR_H
#define ISOHYP_CONTOUR_H

#include <stddef.h>

#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ih_saddle {
  IH_SADDLE_MEAN = 0, /* by the mean of the 4 corners (default) */
  IH_SADDLE_FIXED = 1 /* always cut off the NE and SW corners (gdal_contour, thesis §3.2) */
} ih_saddle;

typedef struct ih_contour_options {
  double interval; /* level spacing, > 0 */
  double base;     /* levels are base + k*interval */
  ih_saddle saddle;
} ih_contour_options;

/* interval 5, base 0, IH_SADDLE_MEAN. */
void ih_contour_options_default(ih_contour_options *o);

typedef struct ih_polyline {
  double level; /* base + k*interval */
  int closed;   /* 1: a ring, xy[n-1] repeats xy[0] (n >= 4); 0: open (n >= 2) */
  size_t n;     /* number of vertices */
  double *xy;   /* 2n doubles: x0 y0 x1 y1 ..., map coordinates; owned by the set */
} ih_polyline;

typedef struct ih_contour_set {
  size_t count;        /* number of lines */
  ih_polyline *lines;  /* sorted by ascending level */
  double interval, base;
  double *pool_;       /* internal: the storage every lines[i].xy points into */
} ih_contour_set;

/* Extract the contours of `dem` at the levels of `opt` (NULL: defaults) into *out, which
 * the caller frees with ih_contour_set_free. The lines are raw marching-squares output:
 * one vertex on every crossed edge. A DEM smaller than 2x2 or without crossings gives
 * an empty set (not an error). Fails with IH_ERR_ARG on a bad interval or when the
 * levels would be too many to track (more than 2^20 levels or 2^28 level x column
 * pairs). */
ih_status ih_contours_extract(const ih_raster *dem, const ih_contour_options *opt,
                              ih_contour_set *out, ih_error *err);

typedef struct ih_simplify_stats {
  size_t vertices_in, vertices_out;
  size_t topology_splits; /* shortcuts refused because they would cross or enclose a line */
  size_t lines_dropped;   /* lines under epsilon after RDP, left out of the set */
} ih_simplify_stats;

/* Simplify every line in place with Ramer-Douglas-Peucker at tolerance epsilon (map
 * units; 0.1 m in the thesis): every removed vertex lies within epsilon of the segment
 * that replaces it, the ends of open lines stay, and closed lines keep at least 3
 * distinct vertices. Topology is kept: a shortcut is refused (the line is split at its
 * farthest vertex instead) when it would cross or touch any segment of any line, or
 * when the region between it and the part it replaces would contain a vertex of any
 * other part of the drawing. So simplified lines never cross, touch, or change sides.
 * Then every line whose extent (the diagonal of its bounding box) is under epsilon is
 * dropped from the set: a ring smaller than the tolerance is a point, not a contour
 * (marching squares makes such rings of 1e-5 m around cells a hair above a level, and
 * clipping a line to a box can leave such stubs). Every front end (maps, previews,
 * `contours`, the score) simplifies through here, so none draws or scores them.
 * stats may be NULL. epsilon <= 0 leaves the set unchanged. */
ih_status ih_contours_simplify(ih_contour_set *set, double epsilon, ih_simplify_stats *stats,
                               ih_error *err);

/* The declared direction of a contour file (issue 16): a text field (a GeoJSON property)
 * named IH_CONTOUR_HIGHER_FIELD on each line feature, holding IH_CONTOUR_HIGHER_RIGHT when
 * the line runs with HIGHER ground on its RIGHT (the convention above) or "left" when
 * the other way round. isohyp's contour files say "right" on every line; ih_contours_read
 * honours the field and orients by the DEM only the lines without it (other tools'
 * sets: Karttapullautin's DXF, gdal_contour's, hand-made ones). Why: a method's lines
 * are isolines of its own surface A, and the side where A is higher is the side the
 * optimiser scored (score.h); the true DEM T can say otherwise along a line that lies
 * off T's isoline, and reorienting it then scores a set the method never made. */
#define IH_CONTOUR_HIGHER_FIELD "higher"
#define IH_CONTOUR_HIGHER_RIGHT "right"

/* Write the set, the format picked by the extension of `path`: .geojson/.json GeoJSON
 * (isohyp's own streaming writer, 15 significant digits like OGR's, the CRS as a "crs"
 * member naming its EPSG code, none when it has no EPSG code), .gpkg GeoPackage, .shp
 * ESRI Shapefile, .dxf DXF (these three through OGR). One LineString feature per line,
 * layer "contours", fields "level" (real), "closed" (0/1) and "higher" ("right": the
 * declared direction above). DXF cannot carry fields: its lines are 3D with z = level
 * and declare no direction. crs_wkt (may be NULL) becomes the layer's CRS. The output is written under a temporary name (a temporary folder for shapefiles)
 * in the same folder and renamed into place when complete. */
ih_status ih_contours_write(const ih_contour_set *set, const char *path, const char *crs_wkt,
                            ih_error *err);

/* The total number of vertices of the set. */
size_t ih_contour_set_vertices(const ih_contour_set *set);

/* Free what the set owns and zero it; NULL allowed. */
void ih_contour_set_free(ih_contour_set *set);

/* ---- Contours from files -------------------------------------------------------------- */

typedef struct ih_contour_read_stats {
  size_t features;      /* line features read (multi-lines count their parts) */
  size_t level_field;   /* lines whose level came from an attribute */
  size_t level_z;       /* ... from the Z coordinate */
  size_t level_dem;     /* ... from the DEM sampled along the line, snapped to the interval */
  size_t reversed;      /* lines reversed so that the higher side is on their right (by
                         * the DEM, or declared "left") */
  size_t declared;      /* lines whose direction the file declared (IH_CONTOUR_HIGHER_FIELD)
                         * and that were not oriented by the DEM */
  size_t skipped;       /* features without a line or without a usable level */
} ih_contour_read_stats;

/* Read every line of every layer of a vector file OGR opens (GeoJSON, DXF, Shapefile,
 * GPKG, ...) into *out (freed with ih_contour_set_free), for scoring against `dem`
 * (score.h). The file's CRS is not transformed: the lines must be in the DEM's map
 * coordinates. Per line
 * (the parts of multi-lines and collections, polygon rings, linearised curves):
 *   - level: a numeric (or numeric-text) field named level, elev, elevation or z, in any
 *     case; else the mean Z of a 3D line whose Z are not all 0 (DXF as Karttapullautin and
 *     GDAL write it); else the median of the DEM at the line's vertices, rounded to the
 *     nearest base + k*interval;
 *   - direction: as declared by a field IH_CONTOUR_HIGHER_FIELD (above): "right" kept,
 *     "left" reversed, the DEM not asked; .omap files and lines without the field:
 *     reversed when the DEM 0.2 pixel to either side of its vertices says that
 *     the ground above the level is on the left (each side sample votes by its sign
 *     against the level; higher ground on the right, as contour.h); on a ring less than
 *     0.8 pixel wide or high, a quarter of the smaller of the two instead of 0.2 pixel;
 *   - clipped to the rectangle of the DEM's pixel centres; a cut ring becomes open pieces.
 * Repeated consecutive vertices are dropped; a line whose first and last vertices are
 * equal (4 or more) is a ring. Lines come out sorted by level. stats may be NULL. */
ih_status ih_contours_read(const char *path, const ih_raster *dem, double interval, double base,
                           ih_contour_set *out, ih_contour_read_stats *stats, ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
