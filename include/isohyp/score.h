/* isohyp/score.h: the contour-quality score S_λ of the thesis (eq. 3.1),
 *
 *     S_λ(A|T) = ||T − I(C(A))||² / N² + λ · Σ_contours F(contour),
 *
 * and its parts: the re-interpolation I (§3.3: Sibson's Z1 over the contour vertices),
 * the contour energy F (§2.6 eq. 2.12, §3.4.1) and C = marching squares + topology-
 * preserving RDP (contour.h, ε 0.1 m). T is the true DEM, A the DEM whose isolines are
 * the contour set (A = T: the raw isolines of T).
 *
 * Re-interpolation I (what the thesis leaves open is decided here, see src/score/):
 *   - Sites: every vertex of every line (a ring's repeated closing vertex once), value =
 *     the line's level, plus four GHOST points at the centres of T's corner pixels with
 *     T's values there (the nearest valid sample when a corner is missing) and gradient
 *     zero (they pin the corners and carry no slope information).
 *   - Coordinates: the vertices are mapped to integers of 1/500 pixel (1 mm at the
 *     thesis's 0.5 m pixels; pixel centres at multiples of 500) for the exact Delaunay
 *     triangulation of tin.h. Lines are clipped to the rectangle of T's pixel centres,
 *     so the convex hull is that rectangle and every cell centre is inside or on it.
 *   - Gradient at a contour vertex: direction perpendicular to the line (normal of the
 *     bisector of its two segment directions; one segment at an open end), pointing to
 *     the line's RIGHT (uphill, contour.h's convention); magnitude by eq. 3.3: the largest
 *     directional slope (z_k − z_i) (u_ki · ĝ) / |u_ki|² towards the Delaunay neighbours
 *     k, clamped below by min_slope. When no neighbour rises along ĝ but one does along
 *     −ĝ, the neighbours turn the direction round (−ĝ, magnitude the largest slope along
 *     −ĝ, clamped alike): a line's direction matters only where its neighbours cannot
 *     tell its higher side, so a line read backwards scores alike (src/score/sites.c).
 *   - Z1 (eq. 2.9) with Sibson's coordinates λ_i, d_i = |q − p_i|: at a site it is the
 *     site's value; on the hull (the border rows and columns) the coordinates are the
 *     linear ones along the hull edge (as CGAL and tin.h define them there).
 *   - min_slope default (ih_score_options.min_slope = NAN): interval / 50 m, i.e. a lone
 *     contour is read as ground that changes by one interval within 50 m (at 5 m, slope
 *     0.1; at 2.5 m, 0.05), see IH_SCORE_FLAT_SPACING for why.
 * Two evaluations of the same I: EXACT (ih_tin_natural_neighbors at every cell centre,
 * exact predicates) and FAST (the default: a row sweep over the circumcircles, where the
 * Bowyer–Watson cavity, hence the natural neighbours, changes only where a circle's
 * interval on the row starts or ends; precomputed circumcircles, floating-point tests,
 * the exact query for any cell whose test is too close to call; src/score/interp.c).
 * Both give the same natural neighbours and the same value up to rounding
 * (test_score_z1.c and test_score_dem.c check 1e-9, test_score_cgal.c both against CGAL's
 * sibson_c1_interpolation). Not the discrete Sibson method: see interp.c for why.
 *
 * Energy F of one line (eq. 2.12, discretised as §3.4.1): with θ_i the turning angle at
 * vertex i (the angle between the directions of its two segments) and m_i the mean of the
 * lengths of those two segments, κ_i = θ_i / m_i, ∫κ² ds ≈ Σ κ_i² m_i = Σ θ_i² / m_i, and
 *     F = Σ_i θ_i² / m_i  /  Σ_segments length.
 * Interior vertices only on open lines (the ends have no curvature term), every vertex on
 * rings. Zero-length segments are skipped (a repeated vertex counts once). Units 1/m².
 * A circle of radius r sampled by n equal chords gives F = (π/n)² / (r sin(π/n))² → 1/r².
 *
 * Normal form of a scored set (docs/design.md): every contour set is scored as (1) clipped
 * to the rectangle of T's pixel centres (ih_contours_read for files; T's own isolines lie
 * inside it), (2) simplified by topology-preserving RDP at ε = opt->simplify (0.1 m), which
 * also removes the mm stubs a clip leaves, (3) without the lines whose extent (the
 * diagonal of their bounding box) is under ε: a ring smaller than ε is a point, not a
 * contour (marching squares' 1e-5 m rings around cells a hair above a level carried
 * F ≈ 6e9 and made S ≈ 1e8). (2) and (3) are ih_contours_simplify; ih_score_dem and the
 * scorer apply them, ih_score_contours scores the set given (the caller's: `isohyp score`
 * reads, clips and simplifies a file's lines first). ε = 0: the set as it is.
 *
 * Direction of a file's lines (issue 16): the gradient at a vertex points to the line's
 * right, so `isohyp score` must know which way a file's lines run. A file that declares
 * it (contour.h: a text field "higher", "right" or "left", on each line) is taken at its
 * word: isohyp's own contour files (`isohyp contours`: GeoJSON, GeoPackage, Shapefile)
 * say "right" on every line, their direction being that of the method's surface A, the
 * one optimize's objective scored. Lines without the field (Karttapullautin's DXF,
 * gdal_contour's, hand-made sets, .omap files, whose lines Mapper lets a user redraw or
 * reverse) are oriented by T, the DEM's majority along the line (ih_contours_read). The
 * independent checker (tests/cgal/score_reference.cpp) honours the same field
 * (tests/score/test_score_declared.sh: a declared backwards line is kept, an undeclared
 * one turned, both scorers alike).
 *
 * Dots (issue 16, item 5): a ring that encloses at most knoll_area (default 160 m², the
 * map's --knoll-max) is drawn on the map as a dot knoll, an elongated knoll or a
 * depression symbol, or dropped under --knoll-min (carto.h), not as a contour line: its
 * bending is not on the map. The score counts such a ring as a point for the energy: its
 * F is not in Σ F (energy 0), while its vertices stay interpolation sites at its level
 * (the dot marks the knoll or hollow where the ring is; within 160 m² the ring is at
 * most 14 m across, 1 mm at 1:15000). Applied after the normal form (a ring cut by the
 * clip is open pieces and bends), by ih_score_contours, ih_score_dem and the scorer
 * alike, so that `isohyp score`, the preview and optimize's objective use one
 * convention; `isohyp score --lines` lists a dot with F = 0. knoll_area = 0: every ring
 * bends (the convention before).
 *
 * MSE: over the cells where T is valid (N² = their number); I is defined everywhere.
 * All functions are thread-safe on distinct objects; the library never prints.
 */
#ifndef ISOHYP_SCORE_H
#define ISOHYP_SCORE_H

#include <stddef.h>

#include "isohyp/contour.h"
#include "isohyp/error.h"
#include "isohyp/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The default min_slope is interval / IH_SCORE_FLAT_SPACING (map units, metres). 50 m is
 * 3.3 mm at 1:15000, about the spacing beyond which a map reader takes the ground between
 * two contours as flat rather than sloping. On the shared 1 m DTM resampled to 0.5 m
 * (49 tiles of 256 x 256, raw isolines) the mean mse with this rule is within 5% of that
 * of the best constant min_slope for each of the intervals 1, 2.5 and 5 m (best near
 * 0.05, 0.03 and 0.1; the rule gives 0.02, 0.05 and 0.1), while s = 0 is 8% worse at 1 m
 * and 20% worse at 5 m, and s = 0.3 is 2.5 to 3.4 times worse (bench_score --sweep). */
#define IH_SCORE_FLAT_SPACING 50.0

typedef struct ih_score_options {
  double interval;  /* contour interval, > 0 (default 5) */
  double base;      /* levels are base + k*interval (default 0) */
  ih_saddle saddle; /* marching-squares saddle rule (default IH_SADDLE_MEAN) */
  double simplify;  /* RDP tolerance in map units, >= 0 (default 0.1) */
  double lambda;    /* λ, >= 0 (default 0.01) */
  double min_slope; /* s of eq. 3.3 in z per map unit, >= 0; NAN: interval / 50 (default) */
  int exact;        /* 1: natural neighbours per cell with exact predicates (slow) */
  double knoll_area; /* rings enclosing at most this area (map units², >= 0) carry no
                      * energy: the map draws them as dots (see "Dots" above; default
                      * IH_SCORE_KNOLL_AREA, the map's --knoll-max; 0: every ring bends) */
} ih_score_options;

void ih_score_options_default(ih_score_options *o);
/* min_slope as used: o->min_slope, or the default for o->interval when it is NAN. */
double ih_score_min_slope(const ih_score_options *o);

typedef struct ih_score {
  double S;          /* mse + lambda * energy */
  double mse;        /* ||T − I||² / N² */
  double energy;     /* Σ F over the lines (not multiplied by λ) */
  double lambda;     /* the λ used */
  size_t cells;      /* N²: cells where T is valid */
  size_t lines;      /* lines of the contour set */
  size_t sites;      /* interpolation sites: distinct vertices + 4 ghosts */
  size_t fallbacks;  /* fast path: cells handed to the exact query (diagnostic) */
} ih_score;

/* The default knoll_area: the map's default --knoll-max (carto.h, knoll_max_area), m². */
#define IH_SCORE_KNOLL_AREA 160.0

/* F of one line (see above); 0 for lines with fewer than 3 distinct vertices. */
double ih_polyline_energy(const ih_polyline *line);
/* The length of the line (the sum of its segments; a ring's closing segment included). */
double ih_polyline_length(const ih_polyline *line);
/* Σ F over the set (every line, dots included). */
double ih_contour_set_energy(const ih_contour_set *set);
/* The area a ring encloses (shoelace, absolute; map units²); 0 for an open line. */
double ih_polyline_area(const ih_polyline *line);
/* 1 when the line is a dot of the score (see "Dots" above): a ring enclosing at most
 * o->knoll_area. */
int ih_score_is_dot(const ih_polyline *line, const ih_score_options *o);
/* The line's energy term as the score counts it: 0 for a dot, else F. */
double ih_score_line_energy(const ih_polyline *line, const ih_score_options *o);
/* Σ of ih_score_line_energy over the set: the score's energy. */
double ih_score_set_energy(const ih_contour_set *set, const ih_score_options *o);

/* I(C) on T's grid: out[j*nx + i] (nx*ny floats, caller's) is Z1 at the centre of
 * pixel (i, j) of T. T supplies the grid and the ghost values only. Only the level,
 * geometry and direction of the lines are used (C is not modified; lines are clipped
 * to T's pixel-centre rectangle). opt: interval (for the default min_slope), min_slope,
 * exact; NULL = defaults. Fails with IH_ERR_ARG (T smaller than 2x2, non-square pixels,
 * a non-finite vertex or level), IH_ERR_EMPTY (T has no valid sample), IH_ERR_NOMEM. */
ih_status ih_score_interpolate(const ih_raster *T, const ih_contour_set *C,
                               const ih_score_options *opt, float *out, ih_error *err);

/* S of a given contour set against T (C is used as it is: not simplified here).
 * interp (NULL or nx*ny floats) receives I. A result that is not finite (a level such as
 * 1e308 overflows the squared error) fails with IH_ERR_ARG: *out is never NaN or inf on
 * success. */
ih_status ih_score_contours(const ih_raster *T, const ih_contour_set *C,
                            const ih_score_options *opt, ih_score *out, float *interp,
                            ih_error *err);

/* C(A) as ih_score_dem scores it: ih_contours_extract(A, interval, base, saddle) then
 * ih_contours_simplify(opt->simplify) (which drops the lines under the tolerance), into
 * *C (freed with ih_contour_set_free). A as for ih_score_dem. */
ih_status ih_score_dem_contours(const ih_raster *T, const float *A, const ih_score_options *opt,
                                ih_contour_set *C, ih_error *err);

/* S_λ(A|T): ih_score_contours of ih_score_dem_contours(T, A, opt). A is nx*ny floats on T's
 * grid (NaN = missing), or NULL for A = T (the raw isolines of T). */
ih_status ih_score_dem(const ih_raster *T, const float *A, const ih_score_options *opt,
                       ih_score *out, float *interp, ih_error *err);

/* ---- Honesty: how far the contours stray from the ground -----------------------------
 * Beside S_λ (issue 15): at every vertex of every line of C, at level L, the error
 * |T − L|, with T the true DEM under the vertex, BILINEAR between the four pixel centres
 * around it (weights renormalised over those that are valid; a vertex with none of weight
 * > 0 valid is "unchecked"; vertices outside the rectangle of the centres are taken at its
 * nearest point). Each distinct vertex once (a ring's repeated closing vertex is not
 * counted twice). The vertices are those of the set given: `isohyp score`, the preview and
 * bench_quality pass the normal form the score uses (clipped, RDP at ε, lines under ε
 * dropped; see "Normal form" above), so honesty and S_λ see the same lines. Marching
 * squares puts the vertices of C(A) on cell edges, where bilinear is linear: raw
 * isolines (A = T) have |T − L| = 0 up to rounding, and a method's A within T ± M gives
 * |T − L| <= M at every vertex (method.h's vertical bound). */
typedef struct ih_honesty {
  size_t vertices;     /* vertices checked */
  size_t unchecked;    /* vertices without valid T around them */
  size_t over_quarter; /* vertices with |T − L| > interval / 4 (+ 1e-4 interval: the
                        * rounding of heights stored as floats, 3e-5 m at 450 m, so that a
                        * vertex exactly on a bound of a quarter interval is not above it) */
  size_t over_half;    /* vertices with |T − L| > interval / 2 (+ the same) */
  double share_quarter, share_half; /* over_quarter, over_half / vertices (0 when none) */
  double median;       /* of |T − L| over the checked vertices (z units; 0 when none) */
  double max;          /* the largest |T − L| */
  double interval;     /* the interval used */
} ih_honesty;

/* The honesty of C against T for contour interval `interval` (z units). IH_ERR_ARG for a
 * bad raster or interval, IH_ERR_NOMEM. */
ih_status ih_score_honesty(const ih_raster *T, const ih_contour_set *C, double interval,
                           ih_honesty *out, ih_error *err);

/* ---- Repeated scoring for an optimiser ----------------------------------------------
 * An ih_scorer keeps T, the last A, its contours (raw and simplified), its triangulation,
 * I and the squared errors, so that after a change of A inside a window only what the
 * change can reach is recomputed: the contour lines through the changed cells are
 * re-traced and re-simplified (the whole tile when that could differ from C(A): lines
 * closer than 2 epsilon, see src/score/scorer_lines.c), the triangulation is rebuilt, and
 * Z1 is re-evaluated only inside the circumcircles of the triangles that changed (every
 * other cell has the same natural neighbours with the same values and gradients). The
 * contours are exactly C(A) and the score is ih_score_dem's on the new A up to rounding
 * (test_score_scorer.c checks both). One scorer serves one thread at a time; it always
 * uses the fast evaluation. */
typedef struct ih_scorer ih_scorer;

/* T is copied. Fails with IH_ERR_ARG (bad options or raster, see above), IH_ERR_NOMEM. */
ih_status ih_scorer_new(const ih_raster *T, const ih_score_options *opt, ih_scorer **out,
                        ih_error *err);
void ih_scorer_free(ih_scorer *s);

/* Score A (nx*ny floats on T's grid) from scratch; A is copied. */
ih_status ih_scorer_score(ih_scorer *s, const float *A, ih_score *out, ih_error *err);

/* Score A, which differs from the A of the previous call only inside the window of
 * columns [col0, col0+cols) and rows [row0, row0+rows) (only that window of A is read;
 * the rest is taken from the scorer's copy). Without a previous call: as
 * ih_scorer_score. */
ih_status ih_scorer_rescore(ih_scorer *s, const float *A, size_t col0, size_t row0, size_t cols,
                            size_t rows, ih_score *out, ih_error *err);

/* Back to the state before the last ih_scorer_rescore (A, contours, I, score), for an
 * optimiser that rejects the change: much cheaper than re-scoring the old A. Only the
 * last re-score can be undone, once; after ih_scorer_score, an undo, or a re-score that
 * changed no sample there is nothing to undo (IH_ERR_ARG). out (may be NULL) receives the
 * restored score. */
ih_status ih_scorer_undo(ih_scorer *s, ih_score *out, ih_error *err);

/* The current I (nx*ny doubles, owned by the scorer, valid until its next call), and the
 * contour set of the current A (owned by the scorer). */
const double *ih_scorer_interpolation(const ih_scorer *s);
const ih_contour_set *ih_scorer_contours(const ih_scorer *s);
/* Cells re-evaluated by the last call (all cells after ih_scorer_score). */
size_t ih_scorer_cells_updated(const ih_scorer *s);
/* 1 when the last re-score re-contoured only around the change, 0 when it re-contoured
 * the whole tile (first score, or a change the local update cannot prove exact). */
int ih_scorer_last_local(const ih_scorer *s);

/* Contours from files for scoring (ih_contours_read, ih_contour_read_stats): contour.h,
 * which this header includes. */

/* A PNG of T − I over a hillshade of T: diverging ramp (blue: I above T, red: I below T,
 * white: 0), saturated at ±clip (clip <= 0: the 99th percentile of |T − I|), multiplied
 * onto the hillshade (sun from the north-west, 45°). Missing T cells are grey. Written
 * with GDAL's PNG driver under a temporary name, then renamed. */
ih_status ih_score_error_png(const char *path, const ih_raster *T, const float *interp, double clip,
                             ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
