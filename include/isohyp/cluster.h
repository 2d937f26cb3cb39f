/* isohyp/cluster.h: whole regions as work units (issue 14; the contract is docs/cluster.md):
 *   - a plan (ih_plan_build) from the inputs' LAS/LAZ headers alone: a grid of square
 *     units fixed to the CRS (unit (i, j) core = [i·unit, (i+1)·unit) × [j·unit, (j+1)·unit),
 *     independent of how the survey is cut into files), each unit's extent (its core grown
 *     by the overlap on every side), the input files whose header bounds meet the extent,
 *     its 8-neighbours and its wave ((i mod 2) + 2 (j mod 2), a 4-colouring of the
 *     8-neighbour grid); written and read as PLAN.json (ih_plan_write, ih_plan_read);
 *   - one unit's run (ih_unit_run): the map pipeline (mapmaker.h) on the unit's inputs
 *     limited to its extent, lines cut at its core box, written into the unit folder
 *     atomically (a temporary sibling folder renamed into place, unit.json last), so a
 *     unit is complete or absent, and a unit killed at any moment and run again gives
 *     the same bytes.
 * Why here: Slurm, GNU parallel and xargs only start processes; the plan and the unit
 * folder are what make them resumable and seamless, and no library does that for maps.
 */
#ifndef ISOHYP_CLUSTER_H
#define ISOHYP_CLUSTER_H

#include <stddef.h>
#include <stdint.h>

#include "isohyp/error.h"
#include "isohyp/mapmaker.h"

#ifdef __cplusplus
extern "C" {
#endif

#define IH_PLAN_VERSION 1

typedef struct ih_plan_input {
  char *path;        /* as stored in PLAN.json (absolute, or relative to the plan's folder) */
  double bounds[4];  /* minx, miny, maxx, maxy from the header */
  uint64_t points;
  int epsg;          /* 0: none (the plan's --crs) */
} ih_plan_input;

typedef struct ih_plan_unit {
  size_t id;
  int32_t i, j;
  char name[32];     /* "i_j" */
  char dir[48];      /* "units/i_j", relative to the plan's folder */
  double core[4], extent[4];
  size_t *inputs, n_inputs;         /* indices into ih_plan.inputs */
  size_t *neighbours, n_neighbours; /* unit ids of the 8-neighbours that exist */
  int wave;
  double points_est; /* the points expected in the core ("points_est" in PLAN.json; < 0:
                        unknown): a COPC file's hierarchy nodes each spread their count
                        evenly over their square within the file's bounds, another file its
                        header's count over its bounds (ih_plan_build) */
} ih_plan_unit;

typedef struct ih_plan_option {
  char *name, *value; /* an options-table name (options.h) or a map run option ("base") */
} ih_plan_option;

typedef struct ih_plan {
  int version;
  int epsg;
  char *crs_wkt;
  double unit, overlap, grid_origin[2];
  ih_plan_option *options;
  size_t n_options;
  ih_plan_input *inputs;
  size_t n_inputs;
  ih_plan_unit *units;
  size_t n_units;
  int waves;
  double res;        /* ih_plan_build: the DEM cell the overlap was computed for (metres) */
} ih_plan;

typedef struct ih_plan_options {
  double unit;       /* unit edge, metres (CRS units); default 1000 */
  const ih_mapmaker_options *map; /* the map options: the overlap (ih_plan_overlap) */
  double res;        /* DEM cell, metres; 0 (auto): from the headers' point density,
                        ih_dem_res_for_density(points / bounds area) of all returns (the
                        headers do not count ground points), set in ih_plan.res */
  const char *crs;   /* the CRS of every input ("EPSG:26910"); NULL: from the headers */
  const char *plan_path; /* where PLAN.json will be: relative inputs are stored relative to its folder */
} ih_plan_options;

/* The overlap a unit needs on each side, metres, for these map options at DEM cell res_m:
 * ih_plan_whole_ring(o) (the exact part of the overlap, which holds every closed contour
 * kept whole), plus the contour method's reach: smooth (and the smooth start of naive and
 * optimize) ih_smooth_radius() cells, naive and optimize one mosaic window (256 cells,
 * their result in a cell depends on its whole window), plus 2 cells for the marching
 * squares and the cut; rounded up to a whole number of cells. */
double ih_plan_overlap(const ih_mapmaker_options *o, double res_m);
/* The size below which a closed contour is kept whole by the unit whose core holds its
 * centre (not cut): the larger of the DEM's overlap and point margin (dem.overlap +
 * dem.margin) and 4 sqrt(knoll-max), so that the loops the cartography turns into knolls,
 * elongated knolls and depressions by their area (up to an aspect of 16) are decided on
 * the whole loop. Metres. */
double ih_plan_whole_ring(const ih_mapmaker_options *o);

/* Read the headers of paths[0..n) (LAS/LAZ/COPC; no points are read) and lay out the
 * units. Refused (IH_ERR_ARG / IH_ERR_CRS / IH_ERR_IO, the message names the file): an
 * unreadable header, a file without CRS unless po->crs, files of different CRSs, a
 * geographic CRS or one whose coordinates are not metres (feet: the overlaps are metres),
 * no input, empty bounds. */
ih_status ih_plan_build(const char *const *paths, size_t n, const ih_plan_options *po,
                        ih_plan *out, ih_error *err);
/* Add a map option (name, value), copied; a name already there is replaced. */
ih_status ih_plan_set_option(ih_plan *p, const char *name, const char *value, ih_error *err);
const char *ih_plan_get_option(const ih_plan *p, const char *name);
void ih_plan_free(ih_plan *p);

/* PLAN.json (docs/cluster.md), written under a temporary name and renamed. */
ih_status ih_plan_write(const ih_plan *p, const char *path, ih_error *err);
ih_status ih_plan_read(const char *path, ih_plan *out, ih_error *err);

/* The k-th unit (by id) of wave w, or (size_t)-1 when there is none. */
size_t ih_plan_wave_unit(const ih_plan *p, int w, size_t k);
size_t ih_plan_wave_count(const ih_plan *p, int w);

/* ---- cutting at the core box (before simplification) ---- */

/* Cut the lines of a contour set at box (minx, miny, maxx, maxy; a point on the max edges
 * is outside, as the core is half-open): what lies inside is kept, a line leaving the box
 * ends on its edge at the crossing, computed from the segment's two ends taken in a fixed
 * order so that the neighbour, cutting the same segment, gets the same point. A closed ring
 * whose bounding box is smaller than `whole` on both sides is not cut: it is kept whole by
 * the unit whose core holds the centre of its bounding box and left out by the others. */
struct ih_contour_set;
ih_status ih_contours_cut_box(struct ih_contour_set *set, const double box[4], double whole,
                              ih_error *err);

/* ---- one unit ---- */

typedef struct ih_unit_result {
  int skipped;        /* 1: the unit was done already */
  double wall_s, cpu_s;
  long peak_rss_kib;
  size_t objects;
  /* what the unit's map run said (its summary's DEM warnings, one per line, and why it has
   * no vegetation), for the caller to pass on: `isohyp map` in units (map_units.c) */
  char warnings[2048];
  char veg_note[512];
} ih_unit_result;

/* Run unit `id` of plan p (read from the file plan_path): mo are the map options (the
 * plan's, parsed by the caller; outputs and area are set here), log the unit.log text
 * stream or NULL. Writes plan_dir/units/NAME/{objects.gpkg, surface.tif, unit.log,
 * unit.json} through units/.NAME.tmp-PID. A done unit (unit.json present) is skipped. */
ih_status ih_unit_run(const ih_plan *p, const char *plan_path, size_t id,
                      const ih_mapmaker_options *mo, int freeze, ih_unit_result *res,
                      ih_error *err);

/* The frozen overlaps of a unit (src/cluster/unit_pin.c says which cells and why), as
 * ih_mapmaker_options.pin with user an ih_unit_pin_ctx: naive and optimize take, near the
 * cores of their earlier-wave neighbours, those neighbours' surface.tif values, so they
 * join across unit edges. ih_unit_run installs it when `freeze` is set (isohyp run does,
 * unless --no-freeze). Fails when a neighbour of an earlier wave is not done
 * (IH_ERR_IO) or its surface is not on the unit's grid. */
typedef struct ih_unit_pin_ctx {
  const ih_plan *plan;
  size_t id;
  const char *plan_dir; /* the plan's folder */
  double depth;         /* the band kept at weight 1 beyond a neighbour's core, CRS units
                         * (plus 2 cells): core_whole */
  double blend_cells;   /* then the smooth step, in cells */
} ih_unit_pin_ctx;
ih_status ih_unit_pin(void *user, const struct ih_raster *dem, float *value, float *weight,
                      ih_error *err);

#ifdef __cplusplus
}
#endif
#endif
