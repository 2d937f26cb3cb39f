/* isohyp/demo.h: a synthetic orienteering terrain and the lidar points a survey of it
 * would give, for the demo and for tests that need a known truth.
 *
 * The terrain is a closed-form height function on a rectangle of a projected CRS (by
 * default 400 m × 400 m of SWEREF99 TM, EPSG:3006, near (500000, 6400000)): a smooth
 * base (a regional slope and five octaves of gradient noise), a winding valley whose
 * floor falls steadily along it with a stream channel cut into it, a ridge, knolls
 * (Gaussian bumps 1–3 m high, 5–15 m across, some elongated), dry depressions, a lake
 * in a basin (a flat water surface) and decimetre micro-relief. Everything follows from
 * the seed: the same seed gives the same terrain and the same points, bit for bit, on
 * any thread count; there is no global state.
 *
 * The points come from simulated laser pulses over jittered 1 m cells (each cell has
 * its own random stream, so any part can be generated alone): trees (a jittered grid
 * of conical and ellipsoidal crowns, 8–25 m tall, where the planted vegetation says,
 * ih_demo_vegetation_truth), low vegetation and undergrowth give first and intermediate
 * returns, classes 3/4/5 by height above
 * ground (< 2 m, 2–5 m, >= 5 m); pulses that get through give a last return on the
 * ground (class 2, with N(0, ground_noise) vertical noise); pulses on the lake give a
 * class 9 return on the water surface or none (no ground under water). Returns carry
 * return numbers, intensities from a reflectance and energy-share model, and the GPS
 * time (adjusted standard) of the pulse along north–south flight lines.
 *
 * Ownership: ih_demo_terrain_new() allocates, ih_demo_terrain_free() frees. A
 * terrain is read-only after creation: any number of threads may use it at once.
 */
#ifndef ISOHYP_DEMO_H
#define ISOHYP_DEMO_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/las.h"
#include "isohyp/las_writer.h"
#include "isohyp/parallel.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ih_demo_terrain_options {
  uint64_t seed;
  double x0, y0;         /* south-west corner (CRS units, metres) */
  double width, height;  /* extent in metres, each 20..20000 */
  double base_z;         /* typical elevation (m) */
  int epsg;              /* the CRS the coordinates are in (only recorded) */
  int vertical_epsg;
} ih_demo_terrain_options;

/* Seed 1, 400 m × 400 m at (500000, 6400000), base 150 m, EPSG:3006 + RH2000 (5613). */
void ih_demo_terrain_options_default(ih_demo_terrain_options *o);

typedef struct ih_demo_terrain ih_demo_terrain;

ih_status ih_demo_terrain_new(const ih_demo_terrain_options *o, ih_demo_terrain **out,
                              ih_error *err);
void ih_demo_terrain_free(ih_demo_terrain *t);
const ih_demo_terrain_options *ih_demo_terrain_get_options(const ih_demo_terrain *t);

/* The true terrain surface at (x, y) in CRS coordinates: the ground, or the water
 * surface on the lake (the surface a DTM from ground and water points shows). Defined
 * everywhere (it continues smoothly outside the extent). */
double ih_demo_terrain_height(const ih_demo_terrain *t, double x, double y);
/* The ground under the water too (the lake bed), for whoever wants it. */
double ih_demo_terrain_ground(const ih_demo_terrain *t, double x, double y);
/* 1 where (x, y) is on the lake, else 0. */
int ih_demo_terrain_is_water(const ih_demo_terrain *t, double x, double y);
/* 1 where (x, y) is on the lake's shallow margin: water less than IH_DEMO_SHALLOW_DEPTH
 * deep (the bed within that of the water level), where reeds grow when the points are
 * made with reed_margin (ISOM 2017-2 302, shallow body of water), else 0. */
#define IH_DEMO_SHALLOW_DEPTH 1.0
int ih_demo_terrain_is_shallow(const ih_demo_terrain *t, double x, double y);

/* The planted vegetation (src/demo/plant_vegetation.c): the ISOM 2017-2 code (401-410)
 * that a map of the point cloud should show at (x, y), 0 on the lake. */
int ih_demo_vegetation_truth(const ih_demo_terrain *t, double x, double y);

/* The planted buildings (src/demo/plant_buildings.c): at (x, y) the building's number
 * (1, 2, ...) or 0. ih_demo_buildings gives their count and, when corners is not NULL,
 * their four corners each (8 doubles a building: x0, y0, ... counter-clockwise). None in
 * a demo under 270 m. */
int ih_demo_building_truth(const ih_demo_terrain *t, double x, double y);
size_t ih_demo_buildings(const ih_demo_terrain *t, double *corners);

/* The features laid out on the terrain, so later stages can look for them. */
typedef enum ih_demo_feature_kind {
  IH_DEMO_KNOLL,      /* (x, y) top, amplitude > 0, sigma_a/sigma_b along/across angle */
  IH_DEMO_DEPRESSION, /* (x, y) bottom, amplitude < 0 */
  IH_DEMO_LAKE,       /* (x, y) basin centre, amplitude = water level (m), sigma_a/sigma_b
                         the half axes of the ellipse the water lies within, angle its
                         major axis */
  IH_DEMO_RIDGE,      /* (x, y) centre of the crest line, amplitude height, sigma_a half
                         length, sigma_b cross-section sigma, angle its direction */
  IH_DEMO_VALLEY      /* (x, y) centre of the axis, amplitude depth, sigma_b cross-section
                         sigma, angle the axis direction (radians from east) */
} ih_demo_feature_kind;

typedef struct ih_demo_feature {
  ih_demo_feature_kind kind;
  double x, y;
  double amplitude;
  double sigma_a, sigma_b;
  double angle;
} ih_demo_feature;

/* The features (owned by t). */
size_t ih_demo_terrain_features(const ih_demo_terrain *t, const ih_demo_feature **out);

/* Planted rock features (src/demo/plant_relief.c), the truth of the relief stage. A cliff:
 * its face from (x0, y0) to (x1, y1), drawn so that the downhill side is on the right,
 * over the length where the planted step is at least 1 m; height the full step. A
 * boulder: its centre, height and radius. Owned by t. */
typedef struct ih_demo_cliff {
  double x0, y0, x1, y1, height;
} ih_demo_cliff;
typedef struct ih_demo_boulder {
  double x, y, height, radius;
} ih_demo_boulder;
size_t ih_demo_terrain_cliffs(const ih_demo_terrain *t, const ih_demo_cliff **out);
size_t ih_demo_terrain_boulders(const ih_demo_terrain *t, const ih_demo_boulder **out);

typedef struct ih_demo_points_options {
  double density;       /* points per m² over the whole extent, all returns (default 10;
                           0.01..100) */
  double ground_noise;  /* sigma of the ground returns' vertical noise, m (default 0.03) */
  int lake_no_returns;  /* 1: the lake gives no return at all (a dark or calm water surface
                           the laser does not come back from; issue 13's "lake with no
                           returns"); 0 (default): 60 % of its pulses give a class 9 return */
  int unclassified_roofs; /* 1: the planted buildings' roof returns are class 1
                             (unclassified) instead of 6, as in a survey without a building
                             class (default 0); the points are the same otherwise */
  int reed_margin;      /* 1: reeds stand in the lake's shallow margin (ih_demo_terrain_is_
                           shallow): 45 % of the pulses there return from a stem or leaf
                           0.3-2 m above the water (class 3, low vegetation), the others
                           as the rest of the lake; 0 (default): the margin is open water,
                           as the demo has always been */
  ih_progress progress; /* rows done / rows; may be {0} */
} ih_demo_points_options;

void ih_demo_points_options_default(ih_demo_points_options *o);

/* Receives the points in batches (one row of 1 m cells, south to north); a non-OK
 * return stops the generation and is passed back. */
typedef ih_status (*ih_demo_point_fn)(void *user, const ih_point *pts, size_t n, ih_error *err);

/* Generate the points of the whole extent (x, y, z and attributes set; X, Y, Z 0) and
 * hand them to fn. opts may be NULL. */
ih_status ih_demo_generate(const ih_demo_terrain *t, const ih_demo_points_options *opts,
                           ih_demo_point_fn fn, void *user, ih_error *err);

/* Generate the points into a LAS file at path (temporary file + rename: nothing is
 * left on failure). wopts NULL: point format 1, scale 0.01, offsets the corner rounded
 * down to 1 km and 0, the terrain's EPSG codes. *written (may be NULL) gets the count. */
ih_status ih_demo_write_las(const ih_demo_terrain *t, const char *path,
                            const ih_demo_points_options *popts,
                            const ih_las_writer_options *wopts, uint64_t *written,
                            ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
