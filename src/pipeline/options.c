/* src/pipeline/options.c: the one table of map-run parameters (include/isohyp/options.h):
 * names, defaults, ranges, units, parsing from text and numbers, and the `isohyp map`
 * command line that reproduces a set of options. The ranges are those `isohyp map`
 * checks (src/cli/cli_map.c); knoll-min and knoll-max are its --knolls MIN,MAX.
 *
 * Defaults and where they come from:
 *   interval 5 m        the thesis's contour interval (§5.1 "Every sample uses a contour
 *                       interval of 5 meters"), ISOM 2017-2's standard
 *   method smooth       the method the thesis prefers in §5.1
 *   iterations 3        WhiteboxTools' default for the normal-field smoothing (smooth.h)
 *   naive-steps 4,      the method stage's own defaults (src/method/method.c,
 *   optimize-evaluations 60, optimize-seed 1      include/isohyp/method.h)
 *   basemap 0           off; a base map is an extra, denser contour set (figure 5.10)
 *   knoll-min 10 m²,    OmapMaker's dot-knoll filter (include/isohyp/carto.h explains why
 *   knoll-max 160 m²    they fit ISOM 2017-2 at 1:15000)
 *   bezier-error 1 m    appendix A.2 / carto.h
 *   form-lines off      appendix A.1; off as `isohyp map` has always had it (they cost a
 *                       re-interpolation of the whole map)
 *   scale 15000         ISOM 2017-2's standard scale
 *   res auto            from the ground-point density (src/dem/density.c): §3.1's 0.5 m
 *                       (half the smallest mapped feature, Nyquist) for 1 point/m² and
 *                       more, coarser for sparser surveys; a raster keeps its own cells
 *   lambda 0.01         §4 ("A lambda value of 0.01 ... was kept constant")
 *   max-shift 0.25      a quarter interval (issue 15: a contour is a promise about the
 *                       ground's height under it, which mappers bend by a fraction of the
 *                       interval only; docs/quality.md has the curve of S against it). In
 *                       intervals, so that the default follows the interval and needs no
 *                       unit: the bound is vertical (z), like the interval
 *   vegetation on       the base map's vegetation and open land (include/isohyp/vegetation.h)
 *   veg-cell 2 m        fine enough that ISOM's smallest vegetation area, 410's
 *                       0.3 mm² = 67 m² at 1:15000, is 17 cells, coarse enough for
 *                       tens of returns a cell at 10 points/m²
 *   veg-under-min 0.25, veg-under-max 1.2 m   the undergrowth band: above
 *                       ground noise and grass, below a runner's hip
 *   veg-low-min 0.5, veg-low-max 3 m   the low vegetation that blocks sight and running
 *                       (ISOM 406-410 are about runnability at body height)
 *   veg-open-cover 0.25 canopy cover (share of first returns above 3 m) under which
 *                       land is open: a quarter, about where ISOM's "open land with
 *                       scattered trees" stops being forest
 *   veg-rough-share 0.15  share of the returns below 3 m that are not ground, from
 *                       which open land is rough (403): KP's yellowthreshold 0.9 of
 *                       returns near the ground, with 5 % more slack for grass
 *   veg-green-1/2/3 0.12, 0.3, 0.5   low-vegetation share for 406, 408, 410: about the
 *                       share of pulses that stop in dense, medium and light thickets
 *                       (isohyp's choice, checked on the demo's planted stands, not on
 *                       field-checked real maps)
 *   veg-under-1/2 0.15, 0.4   undergrowth share for 407, 409 (the same reasoning)
 *   buildings on        521 from class 6 returns, or from roofs where no input has
 *                       class 6 (include/isohyp/buildings.h, src/buildings/bld_roofs.c)
 *   building-source auto   class 6 where the producer classified buildings (their
 *                       judgement, with walls and edges), roofs only where there is none
 *   building-roof-height 2 m   the "more than 2 m above ground": above cars,
 *                       fences and hedges' noise, below a one-storey shed's eaves
 *   building-roof-rms 0.15 m   a roof face is a plane to the survey's noise: ASPRS
 *                       (2014) QL1-QL2 lidar has 10 cm RMSE on hard surfaces, and its
 *                       relative precision on one roof is better; a tree crown's top
 *                       departs from any plane over 3 m by decimetres to metres
 *   building-roof-single 0.85   a roof stops the pulse (one return; the few split ones
 *                       at its eaves and walls), a crown splits it: of the returns
 *                       above the roof height in a 3 m window, this share single
 *   building-min-area 56.25 m²   ISOM 2017-2's minimum for 521: 0.5 mm x 0.5 mm at
 *                       1:15000 (7.5 m x 7.5 m)
 *   water on            301 from class 9 returns, no contours inside it (water.h)
 *   water-min-area 64 m²   ISOM 2017-2's smallest water area: 0.55 mm x 0.55 mm at
 *                       1:15000 (8 m x 8 m, the full-colour minimum of 302)
 *   The vegetation ranges do not overlap where the stage needs an order (the bands'
 *   lower limits below their upper ones, the green and undergrowth levels rising), so
 *   every value in range works with every other one's.
 *   water-lakes on      lakes without returns (src/water/wat_gaps.c): enclosed, level,
 *                       no return at all; a gap that is not level stays a gap
 *   water-lake-spread 0.3 m   the rim of a lake is its shore, at the water's level
 *                       within a few decimetres over a band of about the point spacing;
 *                       the shared files' data gaps spread metres (water.h)
 *   water-lake-min-area 250 m²   a level hole smaller than about 16 m across is more
 *                       often a dark roof, a car or a dropout than a pond
 *   water-shallow on    302 where emergent returns (reeds, stones, mud) stand among the
 *                       class 9 water's (src/water/wat_shallow.c); open water gives none
 *   water-shallow-share 0.25   the least share of those returns over 2 m either side:
 *                       a reed bed hit by about half the pulses gives 0.5, so its edge
 *                       is where half the window is reed bed; open water's stray
 *                       returns give 0 in nine windows of ten (wat_shallow.c)
 *   intensity off       the thesis's intensity filter (fig. 5.10, include/isohyp/
 *                       intensity.h): off, since intensity is in each sensor's own
 *                       units and no range fits every survey
 *   intensity-min 0, intensity-max 6000   the darkest tenth of a 16-bit scale: wet
 *                       ground and water reflect little in near-infrared
 *   intensity-symbol 301  the thesis maps it to water; OmapMaker's 214 bare rock is not
 *                       in isohyp's symbol set, so the choices are its area symbols
 *   cliffs on           a base map shows its cliffs (ISOM 2017-2 201/202; relief.h)
 *   cliff-small 1.15 m  Karttapullautin's cliff2, the drop over 3 m (beyond what the
 *                       slope around explains) that makes a 202 cliff: above ISOM
 *                       2017-2's 1 m minimum height of 202, with margin for DEM noise
 *   cliff-large 2.0 m   Karttapullautin's cliff3: from here 201, impassable
 *   cliff-min-length 9 m  ISOM 2017-2 201/202: minimum length 0.6 mm, footprint 9 m
 *   boulders on         ISOM 2017-2 204/205 boulders (relief.h)
 *   boulder-min 1 m     ISOM 2017-2 204: a boulder "should be higher than 1 m"
 *   north-lines on      ISOM 2017-2 601: every map has magnetic north lines, 300 m apart
 *   templates on        the mapper's fieldwork wants the rasters the map was made from
 *                       under it (issue 13): hillshade, slope, canopy height and
 *                       vegetation density as GeoTIFFs beside the map, linked as
 *                       georeferenced Mapper templates (src/pipeline/map_templates.c)
 *   basemap 0 (above)   a map run writes it too, as hidden non-printing 101.2 helper
 *                       lines (src/pipeline/map_basemap.c); off unless asked for, as the
 *                       thesis's figure 5.10 is an option of its application
 *   vector none         the user's vector files (include/isohyp/vector.h): none unless given
 *   layers all          a map has every layer; a list regenerates only those of an
 *                       existing map (src/pipeline/map_refresh.c), which is the mapper's
 *                       way to refresh one layer after editing the map in Mapper
 *   map-unit 1000 m     a lidar survey wider or taller than this is mapped as work units
 *                       of this edge, one after the other, and merged (src/pipeline/
 *                       map_units.c), so that the peak memory stays that of one unit
 *                       whatever the area; 1000 m is `isohyp plan`'s unit, where a unit
 *                       computes 1.64 times its core (a 250 m unit 4.2 times; issue 14),
 *                       and the map's peak stays under 256 MiB at 0.5 m cells (236 MiB
 *                       at 2200 m, bench/README.md); none: one in-memory map whatever the area
 */
#include "isohyp/options.h"

#include "isohyp/dem.h"
#include "isohyp/mapmaker.h"
#include "isohyp/omap.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *const method_names[] = {"raw", "smooth", "naive", "optimize", NULL};
static const int method_values[] = {IH_METHOD_RAW, IH_METHOD_SMOOTH, IH_METHOD_NAIVE,
                                    IH_METHOD_OPTIMIZE};
static const char *const scale_names[] = {"15000", "10000", NULL};
static const char *const isym_names[] = {"301", "302", "401", "403", NULL};
static const int isym_values[] = {301, 302, 401, 403};
static const int scale_values[] = {15000, 10000};
static const char *const bld_source_names[] = {"auto", "class6", "roofs", NULL};
static const int bld_source_values[] = {IH_BLD_AUTO, IH_BLD_CLASS6, IH_BLD_ROOFS};

#define OFF(f) offsetof(ih_params, f), NULL
/* an option whose 0 is the word z (ih_param_desc.zero_name) */
#define OFF_ZERO(f, z) offsetof(ih_params, f), z

static const ih_param_desc table[] = {
    {"interval", IH_PARAM_NUMBER, 5, 0.1, 1000, "m", NULL, NULL, "Contour interval",
     "vertical distance between contours", OFF(interval)},
    {"method", IH_PARAM_CHOICE, IH_METHOD_SMOOTH, 0, 0, "", method_names, method_values,
     "Method",
     "raw marching squares, normal-field smoothing, the naive interpolation correction, or "
     "the score optimiser",
     OFF(method)},
    {"iterations", IH_PARAM_INT, 3, 0, 100, "", NULL, NULL, "Smoothing iterations",
     "passes of the normal-field smoothing (method smooth, and the start of naive and "
     "optimize)",
     OFF(iterations)},
    {"naive-steps", IH_PARAM_INT, 4, 0, 100, "", NULL, NULL, "Naive steps",
     "update steps of the naive interpolation correction (method naive)", OFF(naive_steps)},
    {"optimize-evaluations", IH_PARAM_INT, 60, 1, 100000, "", NULL, NULL,
     "Optimizer evaluations",
     "budget of the score optimiser (method optimize) in whole-tile score evaluations: more is slower "
     "and better",
     OFF(optimize_evaluations)},
    {"optimize-seed", IH_PARAM_INT, 1, 0, 2147483647, "", NULL, NULL, "Optimizer seed",
     "seed of the optimiser's random moves and tie order (method optimize)",
     OFF(optimize_seed)},
    {"basemap", IH_PARAM_NUMBER, 0, 0, 10, "m", NULL, NULL, "Base map interval",
     "interval of a dense base map of raw contours shown underneath; 0 for none",
     OFF(basemap)},
    {"knoll-min", IH_PARAM_NUMBER, 10, 0, 1e6, "m²", NULL, NULL, "Knoll minimum area",
     "closed contour loops smaller than this are dropped", OFF(knoll_min)},
    {"knoll-max", IH_PARAM_NUMBER, 160, 0, 1e6, "m²", NULL, NULL, "Knoll maximum area",
     "loops between the minimum and this become dot knolls or depressions", OFF(knoll_max)},
    {"bezier-error", IH_PARAM_NUMBER, 1, 0, 100, "m", NULL, NULL, "Bézier error",
     "largest distance of the fitted Bézier curves from the contour; 0 keeps polylines",
     OFF(bezier_error)},
    {"form-lines", IH_PARAM_BOOL, 0, 0, 1, "", NULL, NULL, "Form lines",
     "half-interval form lines where they reduce the interpolation error most",
     OFF(form_lines)},
    {"scale", IH_PARAM_CHOICE, 15000, 0, 0, "", scale_names, scale_values, "Scale 1:",
     "map scale (ISOM 2017-2 symbol set)", OFF(scale)},
    {"res", IH_PARAM_NUMBER, IH_DEM_RES_AUTO, 0.01, 100, "m", NULL, NULL, "DEM resolution",
     "cell size of the DEM built from lidar; auto: from the ground-point density",
     OFF_ZERO(res, "auto")},
    {"lambda", IH_PARAM_NUMBER, 0.01, 0, 10, "", NULL, NULL, "λ (score weight)",
     "weight of the contour energy against the interpolation error in the score S_λ",
     OFF(lambda)},
    {"max-shift", IH_PARAM_LIMIT, 0.25, 0, 10, "intervals", NULL, NULL, "Max. height change",
     "largest change of the DEM's heights by the method (smooth, naive, optimize), in contour "
     "intervals, or none; no contour then lies further than this from the ground's height",
     OFF(max_shift)},
    {"vegetation", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Vegetation",
     "vegetation and open land (ISOM 401-410) from the returns above the ground", OFF(vegetation)},
    {"veg-cell", IH_PARAM_NUMBER, 2, 0.25, 20, "m", NULL, NULL, "Vegetation cell",
     "cell size of the vegetation rasters", OFF(veg_cell)},
    {"veg-under-min", IH_PARAM_NUMBER, 0.25, 0.05, 0.5, "m", NULL, NULL, "Undergrowth from",
     "lower limit of the undergrowth band (407/409), height above ground", OFF(veg_under_min)},
    {"veg-under-max", IH_PARAM_NUMBER, 1.2, 0.6, 3, "m", NULL, NULL, "Undergrowth to",
     "upper limit of the undergrowth band", OFF(veg_under_max)},
    {"veg-low-min", IH_PARAM_NUMBER, 0.5, 0.1, 1.4, "m", NULL, NULL, "Low vegetation from",
     "lower limit of the low-vegetation band (406/408/410)", OFF(veg_low_min)},
    {"veg-low-max", IH_PARAM_NUMBER, 3, 1.5, 10, "m", NULL, NULL, "Low vegetation to",
     "upper limit of the low-vegetation band; first returns above it are canopy", OFF(veg_low_max)},
    {"veg-open-cover", IH_PARAM_NUMBER, 0.25, 0, 1, "", NULL, NULL, "Open below cover",
     "canopy cover (share of first returns in the canopy) under which land is open (401-404)",
     OFF(veg_open_cover)},
    {"veg-rough-share", IH_PARAM_NUMBER, 0.15, 0, 1, "", NULL, NULL, "Rough from share",
     "share of low returns above the ground from which open land is rough (403/404)",
     OFF(veg_rough_share)},
    {"veg-green-1", IH_PARAM_NUMBER, 0.12, 0, 0.3, "", NULL, NULL, "Green 406 from",
     "low-vegetation share from which forest is slow running (406)", OFF(veg_green_1)},
    {"veg-green-2", IH_PARAM_NUMBER, 0.3, 0.3, 0.5, "", NULL, NULL, "Green 408 from",
     "low-vegetation share from which forest is walk (408)", OFF(veg_green_2)},
    {"veg-green-3", IH_PARAM_NUMBER, 0.5, 0.5, 1, "", NULL, NULL, "Green 410 from",
     "low-vegetation share from which forest is fight (410)", OFF(veg_green_3)},
    {"veg-under-1", IH_PARAM_NUMBER, 0.15, 0, 0.4, "", NULL, NULL, "Undergrowth 407 from",
     "undergrowth share from which forest is slow running, good visibility (407)", OFF(veg_under_1)},
    {"veg-under-2", IH_PARAM_NUMBER, 0.4, 0.4, 1, "", NULL, NULL, "Undergrowth 409 from",
     "undergrowth share from which forest is walk, good visibility (409)", OFF(veg_under_2)},
    {"buildings", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Buildings",
     "buildings (ISOM 521) from the returns classified 6, squared", OFF(buildings)},
    {"building-min-area", IH_PARAM_NUMBER, 56.25, 0, 10000, "m²", NULL, NULL, "Building minimum area",
     "smaller buildings are left out", OFF(building_min_area)},
    {"building-source", IH_PARAM_CHOICE, IH_BLD_AUTO, 0, 0, "", bld_source_names, bld_source_values,
     "Buildings from", "auto: class 6 where any input has it, else flat roofs; class6 or roofs only",
     OFF(building_source)},
    {"building-roof-height", IH_PARAM_NUMBER, 2, 0.5, 50, "m", NULL, NULL, "Roof height",
     "without class 6: roofs are single returns at least this high above the ground",
     OFF(building_roof_height)},
    {"building-roof-rms", IH_PARAM_NUMBER, 0.15, 0.01, 2, "m", NULL, NULL, "Roof flatness",
     "without class 6: a roof's returns lie on a plane within this RMS over 3 x 3 m",
     OFF(building_roof_rms)},
    {"building-roof-single", IH_PARAM_NUMBER, 0.85, 0, 1, "", NULL, NULL, "Roof single returns",
     "without class 6: the share of single returns among those above the roof height",
     OFF(building_roof_single)},
    {"water", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Water",
     "water (ISOM 301) from the returns classified 9; no contours inside it", OFF(water)},
    {"water-min-area", IH_PARAM_NUMBER, 64, 0, 100000, "m²", NULL, NULL, "Water minimum area",
     "smaller water areas and islands are merged away", OFF(water_min_area)},
    {"water-lakes", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Lakes without returns",
     "water also where an area enclosed by returns has none and its rim is level", OFF(water_lakes)},
    {"water-lake-spread", IH_PARAM_NUMBER, 0.3, 0.02, 5, "m", NULL, NULL, "Lake rim spread",
     "the most a lake's rim heights may spread (10th to 90th percentile)", OFF(water_lake_spread)},
    {"water-lake-min-area", IH_PARAM_NUMBER, 250, 0, 1000000, "m²", NULL, NULL, "Lake minimum area",
     "smaller areas without returns are not taken for lakes", OFF(water_lake_min_area)},
    {"water-shallow", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Shallow water",
     "shallow water (ISOM 302) where reeds or stones return among the water's returns", OFF(water_shallow)},
    {"water-shallow-share", IH_PARAM_NUMBER, 0.25, 0.01, 1, "", NULL, NULL, "Shallow water share",
     "the least share of returns other than the water's that makes water shallow", OFF(water_shallow_share)},
    {"intensity", IH_PARAM_BOOL, 0, 0, 1, "", NULL, NULL, "Intensity filter",
     "single ground returns with intensity in [intensity-min, intensity-max] as an area symbol",
     OFF(intensity)},
    {"intensity-min", IH_PARAM_NUMBER, 0, 0, 65535, "", NULL, NULL, "Intensity from",
     "lowest intensity picked (the file's own units)", OFF(intensity_min)},
    {"intensity-max", IH_PARAM_NUMBER, 6000, 0, 65535, "", NULL, NULL, "Intensity to",
     "highest intensity picked", OFF(intensity_max)},
    {"intensity-symbol", IH_PARAM_CHOICE, 301, 0, 0, "", isym_names, isym_values, "Intensity symbol",
     "the area symbol of the picked areas", OFF(intensity_symbol)},
    {"cliffs", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Cliffs",
     "cliff lines (201 impassable, 202) where the ground drops over a short distance", OFF(cliffs)},
    {"cliff-small", IH_PARAM_NUMBER, 1.15, 0.1, 100, "m", NULL, NULL, "Cliff height",
     "drop over 3 m, beyond the slope around, that makes a cliff (202)", OFF(cliff_small)},
    {"cliff-large", IH_PARAM_NUMBER, 2.0, 0.1, 100, "m", NULL, NULL, "Impassable cliff height",
     "drop from which a cliff is impassable (201)", OFF(cliff_large)},
    {"cliff-min-length", IH_PARAM_NUMBER, 9, 0, 1000, "m", NULL, NULL, "Cliff minimum length",
     "cliff lines shorter than this are dropped", OFF(cliff_min_length)},
    {"boulders", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Boulders",
     "boulders (204, 205 from 2 m) at small, steep, isolated bumps", OFF(boulders)},
    {"boulder-min", IH_PARAM_NUMBER, 1, 0.1, 100, "m", NULL, NULL, "Boulder height",
     "height above the ground around that makes a boulder", OFF(boulder_min)},
    {"north-lines", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "North lines",
     "magnetic north lines (601) 300 m apart", OFF(north_lines)},
    {"templates", IH_PARAM_BOOL, 1, 0, 1, "", NULL, NULL, "Templates",
     "hillshade, slope, canopy height and vegetation density GeoTIFFs beside the map, linked as its "
     "georeferenced templates", OFF(templates)},
    {"vector", IH_PARAM_FILES, 0, 0, IH_PARAM_FILES_MAX, "", NULL, NULL, "Vector data",
     "roads, paths, railways, power lines, fences, streams, buildings and water from a vector "
     "file (OSM .osm/.pbf, GeoPackage, Shapefile) by data/vector_mapping.tsv, over the lidar's; "
     "repeatable", OFF(vector)},
    {"layers", IH_PARAM_NAMES, IH_MAP_LAYERS_ALL, 1, IH_MAP_LAYERS_ALL, "", ih_map_layer_names, NULL,
     "Layers", "the map's layers to make, comma-separated; on an existing map only these are "
     "regenerated and every other object (hand-drawn ones too) is kept", OFF(layers)},
    {"map-unit", IH_PARAM_LIMIT, 1000, 100, 100000, "m", NULL, NULL, "Map unit",
     "a lidar survey wider or taller than this is mapped in work units of this edge, one after "
     "the other, and merged, so that memory stays that of one unit; none: one map in memory",
     OFF(map_unit)},
};

#define NOPT (sizeof table / sizeof *table)

size_t ih_param_count(void) { return NOPT; }

const ih_param_desc *ih_param_at(size_t i) { return i < NOPT ? &table[i] : NULL; }

/* The groups, by the option's name: the first entry whose prefix the name starts with. */
const char *ih_param_group(const ih_param_desc *d) {
  static const struct {
    const char *prefix, *group;
  } groups[] = {{"veg", "vegetation"},   {"building", "buildings"}, {"water", "water"},
                {"cliff", "cliffs"},     {"boulder", "boulders"},   {"north-lines", "north-lines"},
                {"vector", "vector"},    {"scale", "map"},          {"res", "map"},
                {"templates", "map"},
                {"map-unit", "map"}};
  for (size_t k = 0; d && k < sizeof groups / sizeof *groups; k++)
    if (!strncmp(d->name, groups[k].prefix, strlen(groups[k].prefix))) return groups[k].group;
  return "contours";
}

const ih_param_desc *ih_param_find(const char *name) {
  if (!name) return NULL;
  for (size_t i = 0; i < NOPT; i++)
    if (!strcmp(table[i].name, name)) return &table[i];
  return NULL;
}

/* The field of o that d describes: a double for NUMBER and LIMIT, an int for the others
 * (the enum ih_method is int-sized: checked below). */
static int is_double(const ih_param_desc *d) {
  return d->type == IH_PARAM_NUMBER || d->type == IH_PARAM_LIMIT;
}
static double *fd(ih_params *o, const ih_param_desc *d) {
  return (double *)(void *)((char *)o + d->offset_);
}
static int *fi(ih_params *o, const ih_param_desc *d) {
  return (int *)(void *)((char *)o + d->offset_);
}
_Static_assert(sizeof(ih_method) == sizeof(int), "ih_method is stored as an int");

static ih_param_files *ff(ih_params *o, const ih_param_desc *d) {
  return (ih_param_files *)(void *)((char *)o + d->offset_);
}

static void store(ih_params *o, const ih_param_desc *d, double v) {
  if (d->type == IH_PARAM_FILES) return; /* names come as text only */
  if (is_double(d))
    *fd(o, d) = v;
  else
    *fi(o, d) = (int)v;
}

void ih_params_default(ih_params *o) {
  memset(o, 0, sizeof *o);
  for (size_t i = 0; i < NOPT; i++) store(o, &table[i], table[i].def);
}

double ih_param_get_number(const ih_params *o, const ih_param_desc *d) {
  ih_params *m = (ih_params *)o;
  if (d->type == IH_PARAM_FILES) return ff(m, d)->n;
  return is_double(d) ? *fd(m, d) : (double)*fi(m, d);
}

/* %.15g: short for the values people type, and enough for any value they type. */
static void fmt_number(double v, char *buf, size_t size) { snprintf(buf, size, "%.15g", v); }

static void format_value(const ih_param_desc *d, double v, char *buf, size_t size) {
  switch (d->type) {
    case IH_PARAM_BOOL: snprintf(buf, size, "%s", v != 0 ? "on" : "off"); return;
    case IH_PARAM_CHOICE:
      for (size_t k = 0; d->choices[k]; k++)
        if (d->choice_values[k] == (int)v) {
          snprintf(buf, size, "%s", d->choices[k]);
          return;
        }
      snprintf(buf, size, "?");
      return;
    case IH_PARAM_INT: snprintf(buf, size, "%d", (int)v); return;
    case IH_PARAM_NAMES: {
      if ((int)v == (int)d->max) {
        snprintf(buf, size, "all");
        return;
      }
      size_t len = 0;
      if (size) buf[0] = '\0';
      for (size_t k = 0; d->choices[k] && len < size; k++)
        if ((int)v & (1 << k)) len += (size_t)snprintf(buf + len, size - len, "%s%s", len ? "," : "", d->choices[k]);
      return;
    }
    case IH_PARAM_LIMIT:
      if (isinf(v) && v > 0) {
        snprintf(buf, size, "none");
        return;
      }
      fmt_number(v, buf, size);
      return;
    default:
      if (d->zero_name && v == 0) snprintf(buf, size, "%s", d->zero_name);
      else fmt_number(v, buf, size);
      return;
  }
}

void ih_param_format(const ih_params *o, const ih_param_desc *d, char *buf, size_t size) {
  if (d->type == IH_PARAM_FILES) {
    const ih_param_files *f = ff((ih_params *)o, d);
    size_t len = 0;
    if (size) buf[0] = '\0';
    for (int k = 0; k < f->n && len < size; k++)
      len += (size_t)snprintf(buf + len, size - len, "%s%s", k ? ", " : "", f->path[k]);
    if (!f->n) snprintf(buf, size, "none");
    return;
  }
  format_value(d, ih_param_get_number(o, d), buf, size);
}

void ih_param_format_default(const ih_param_desc *d, char *buf, size_t size) {
  if (d->type == IH_PARAM_FILES) {
    snprintf(buf, size, "none");
    return;
  }
  format_value(d, d->def, buf, size);
}

static void choice_list(const ih_param_desc *d, char *buf, size_t size) {
  size_t len = 0;
  buf[0] = '\0';
  for (size_t k = 0; d->choices[k] && len < size; k++)
    len += (size_t)snprintf(buf + len, size - len, "%s%s", k ? ", " : "", d->choices[k]);
}

static ih_status range_error(const ih_param_desc *d, const char *what, ih_error *err) {
  char lo[32], hi[32];
  fmt_number(d->min, lo, sizeof lo);
  fmt_number(d->max, hi, sizeof hi);
  return ih_fail(err, IH_ERR_ARG, "option %s: %s wants %s from %s to %s%s%s%s%s%s", d->name, what,
                 d->type == IH_PARAM_INT ? "an integer" : "a number", lo, hi, *d->unit ? " " : "",
                 d->unit, d->zero_name ? " or " : "", d->zero_name ? d->zero_name : "",
                 d->type == IH_PARAM_LIMIT ? ", or none" : "");
}

ih_status ih_param_set_number(ih_params *o, const char *name, double v, ih_error *err) {
  const ih_param_desc *d = ih_param_find(name);
  if (!d) return ih_fail(err, IH_ERR_ARG, "unknown option '%s'", name ? name : "(null)");
  char shown[32];
  fmt_number(v, shown, sizeof shown);
  switch (d->type) {
    case IH_PARAM_NUMBER:
      if (d->zero_name && v == 0) break;
      if (!isfinite(v) || v < d->min || v > d->max) return range_error(d, shown, err);
      break;
    case IH_PARAM_LIMIT:
      if (!(isinf(v) && v > 0) && (!isfinite(v) || v < d->min || v > d->max))
        return range_error(d, shown, err);
      break;
    case IH_PARAM_INT:
      if (!isfinite(v) || v != floor(v) || v < d->min || v > d->max)
        return range_error(d, shown, err);
      break;
    case IH_PARAM_BOOL:
      if (v != 0 && v != 1)
        return ih_fail(err, IH_ERR_ARG, "option %s: %s wants on or off", d->name, shown);
      break;
    case IH_PARAM_FILES:
      return ih_fail(err, IH_ERR_ARG, "option %s wants file names", d->name);
    case IH_PARAM_NAMES:
      if (!isfinite(v) || v != floor(v) || v < d->min || v > d->max) {
        char list[160];
        choice_list(d, list, sizeof list);
        return ih_fail(err, IH_ERR_ARG, "option %s: %s wants a list of %s, or all", d->name, shown, list);
      }
      break;
    case IH_PARAM_CHOICE: {
      size_t k = 0;
      while (d->choices[k] && !(isfinite(v) && d->choice_values[k] == v)) k++;
      if (!d->choices[k]) {
        char list[128];
        choice_list(d, list, sizeof list);
        return ih_fail(err, IH_ERR_ARG, "option %s: %s wants one of %s", d->name, shown, list);
      }
      break;
    }
  }
  store(o, d, v);
  return IH_OK;
}

static int parse_number(const char *s, double *out) {
  if (!s || !*s || strlen(s) > 64) return -1;
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (*end || errno || !isfinite(v)) return -1;
  /* strtod also reads hexadecimal and "inf"/"nan": not what a person types */
  for (const char *p = s; *p; p++)
    if (!strchr("0123456789+-.eE", *p)) return -1;
  *out = v;
  return 0;
}

ih_status ih_param_set_text(ih_params *o, const char *name, const char *text, ih_error *err) {
  const ih_param_desc *d = ih_param_find(name);
  if (!d) return ih_fail(err, IH_ERR_ARG, "unknown option '%s'", name ? name : "(null)");
  if (!text) text = "";
  double v;
  switch (d->type) {
    case IH_PARAM_FILES: {
      ih_param_files *f = ff(o, d);
      if (!*text) return ih_fail(err, IH_ERR_ARG, "option %s wants a file name", d->name);
      if (!strcmp(text, "none")) { /* the default's text: no files (a file so named: ./none) */
        f->n = 0;
        return IH_OK;
      }
      if (f->n >= IH_PARAM_FILES_MAX)
        return ih_fail(err, IH_ERR_ARG, "option %s: at most %d files", d->name, IH_PARAM_FILES_MAX);
      f->path[f->n++] = text;
      return IH_OK;
    }
    case IH_PARAM_BOOL: {
      static const char *const yes[] = {"on", "true", "yes", "1"}, *const no[] = {"off", "false",
                                                                               "no", "0"};
      for (int k = 0; k < 4; k++) {
        if (!strcasecmp(text, yes[k])) return ih_param_set_number(o, name, 1, err);
        if (!strcasecmp(text, no[k])) return ih_param_set_number(o, name, 0, err);
      }
      return ih_fail(err, IH_ERR_ARG, "option %s: '%.40s' wants on or off", d->name, text);
    }
    case IH_PARAM_NAMES: {
      if (!strcmp(text, "all")) return ih_param_set_number(o, name, d->max, err);
      int set = 0;
      for (const char *p = text;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p), k = 0;
        while (d->choices[k] && !(strlen(d->choices[k]) == len && !strncmp(p, d->choices[k], len))) k++;
        if (!d->choices[k]) {
          char list[160];
          choice_list(d, list, sizeof list);
          return ih_fail(err, IH_ERR_ARG, "option %s: '%.*s' is not one of %s (a comma-separated list, or all)",
                         d->name, (int)(len > 40 ? 40 : len), p, list);
        }
        set |= 1 << k;
        if (!e) break;
        p = e + 1;
      }
      return ih_param_set_number(o, name, set, err);
    }
    case IH_PARAM_CHOICE:
      for (size_t k = 0; d->choices[k]; k++)
        if (!strcmp(text, d->choices[k])) {
          store(o, d, d->choice_values[k]);
          return IH_OK;
        }
      {
        char list[128];
        choice_list(d, list, sizeof list);
        return ih_fail(err, IH_ERR_ARG, "option %s: '%.40s' wants one of %s", d->name, text, list);
      }
    case IH_PARAM_LIMIT:
      if (!strcmp(text, "none")) return ih_param_set_number(o, name, INFINITY, err);
      if (parse_number(text, &v))
        return ih_fail(err, IH_ERR_ARG, "option %s: '%.40s' is neither a number nor none",
                       d->name, text);
      return ih_param_set_number(o, name, v, err);
    default:
      if (d->zero_name && !strcasecmp(text, d->zero_name)) {
        store(o, d, 0);
        return IH_OK;
      }
      if (parse_number(text, &v))
        return ih_fail(err, IH_ERR_ARG, "option %s: '%.40s' is not a number", d->name, text);
      return ih_param_set_number(o, name, v, err);
  }
}

ih_status ih_params_check(const ih_params *o, ih_error *err) {
  ih_params tmp = *o;
  for (size_t i = 0; i < NOPT; i++) {
    if (table[i].type == IH_PARAM_FILES) continue; /* any names; their files are read by the run */
    ih_status s = ih_param_set_number(&tmp, table[i].name, ih_param_get_number(o, &table[i]), err);
    if (s) return s;
  }
  if (o->knoll_min > o->knoll_max)
    return ih_fail(err, IH_ERR_ARG, "option knoll-min (%g m²) is larger than knoll-max (%g m²)",
                   o->knoll_min, o->knoll_max);
  return IH_OK;
}

/* Appends to a bounded buffer, counting what the whole text needs. */
typedef struct sbuf {
  char *buf;
  size_t size, len;
} sbuf;

static void sb_put(sbuf *b, const char *s, size_t n) {
  if (b->len < b->size) {
    size_t room = b->size - 1 - b->len, k = n < room ? n : room;
    memcpy(b->buf + b->len, s, k);
    b->buf[b->len + k] = '\0';
  }
  b->len += n;
}

static void sb_str(sbuf *b, const char *s) { sb_put(b, s, strlen(s)); }

/* A word for a POSIX shell: as is when it holds only safe characters, else in single
 * quotes with each ' written '\''. */
static void sb_word(sbuf *b, const char *s) {
  int safe = *s != '\0';
  for (const char *p = s; *p; p++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./:,+=@%", *p))
      safe = 0;
  if (safe) {
    sb_str(b, s);
    return;
  }
  sb_put(b, "'", 1);
  for (const char *p = s; *p; p++) {
    if (*p == '\'')
      sb_str(b, "'\\''");
    else
      sb_put(b, p, 1);
  }
  sb_put(b, "'", 1);
}

size_t ih_params_command(const ih_params *o, const char *const *inputs, size_t ninputs,
                              const char *out, int all, char *buf, size_t size) {
  sbuf b = {buf, size, 0};
  if (size) buf[0] = '\0';
  sb_str(&b, "isohyp map");
  for (size_t i = 0; i < ninputs; i++) {
    sb_str(&b, " ");
    /* a name starting with '-' would read as an option */
    if (inputs[i][0] == '-') sb_str(&b, "./");
    sb_word(&b, inputs[i]);
  }
  if (out) {
    sb_str(&b, " -o ");
    if (out[0] == '-') sb_str(&b, "./");
    sb_word(&b, out);
  }
  for (size_t i = 0; i < NOPT; i++) {
    const ih_param_desc *d = &table[i];
    int knolls = !strcmp(d->name, "knoll-min") || !strcmp(d->name, "knoll-max");
    if (knolls) { /* the command line takes both as --knolls MIN,MAX */
      if (strcmp(d->name, "knoll-min") ||
          (!all && o->knoll_min == table[i].def && o->knoll_max == table[i + 1].def))
        continue;
      char v[80];
      snprintf(v, sizeof v, "%.15g,%.15g", o->knoll_min, o->knoll_max);
      sb_str(&b, " --knolls ");
      sb_word(&b, v);
      continue;
    }
    if (d->type == IH_PARAM_FILES) { /* repeatable: --NAME FILE for each */
      const ih_param_files *f = ff((ih_params *)o, d);
      for (int k = 0; k < f->n; k++) {
        sb_str(&b, " --");
        sb_str(&b, d->name);
        sb_str(&b, " ");
        if (f->path[k][0] == '-') sb_str(&b, "./");
        sb_word(&b, f->path[k]);
      }
      continue;
    }
    if (!all && ih_param_get_number(o, d) == d->def) continue;
    if (d->type == IH_PARAM_BOOL) { /* a flag: --NAME, or --NAME=off */
      sb_str(&b, " --");
      sb_str(&b, d->name);
      if (ih_param_get_number(o, d) == 0) sb_str(&b, "=off");
      continue;
    }
    char v[64];
    ih_param_format(o, d, v, sizeof v);
    sb_str(&b, " --");
    sb_str(&b, d->name);
    sb_str(&b, " ");
    sb_word(&b, v);
  }
  return b.len;
}

void ih_params_method_options(const ih_params *p, ih_method_options *mo) {
  mo->method = p->method;
  mo->score.interval = p->interval;
  mo->score.lambda = p->lambda;
  mo->score.knoll_area = p->knoll_max; /* the map's dots carry no energy (score.h) */
  mo->smooth.iterations = p->iterations;
  mo->naive.steps = p->naive_steps;
  mo->optimize.max_evaluations = p->optimize_evaluations;
  mo->optimize.seed = (uint64_t)p->optimize_seed;
  mo->max_shift = p->max_shift;
}

ih_status ih_params_apply(const ih_params *p, struct ih_mapmaker_options *o, ih_error *err) {
  ih_status st = ih_params_check(p, err);
  if (st) return st;
  ih_params_method_options(p, &o->method);
  o->form_lines = p->form_lines;
  o->carto.knoll_min_area = p->knoll_min;
  o->carto.knoll_max_area = p->knoll_max;
  o->carto.bezier_error = p->bezier_error;
  o->scale = (unsigned)p->scale;
  o->relief.cliffs = p->cliffs;
  o->relief.cliff_small = p->cliff_small;
  o->relief.cliff_large = p->cliff_large;
  o->relief.cliff_min_length = p->cliff_min_length;
  o->relief.boulders = p->boulders;
  o->relief.boulder_min = p->boulder_min;
  o->relief.north_lines = p->north_lines;
  o->templates = p->templates;
  o->basemap = p->basemap;
  o->dem.res = p->res;
  if (p->res != IH_DEM_RES_AUTO) o->dem.resample = 1;
  o->vegetation = p->vegetation;
  o->veg.cell = p->veg_cell;
  o->veg.under_lo = p->veg_under_min;
  o->veg.under_hi = p->veg_under_max;
  o->veg.low_lo = p->veg_low_min;
  o->veg.low_hi = p->veg_low_max;
  o->veg.canopy_min = p->veg_low_max;
  o->veg.open_cover = p->veg_open_cover;
  o->veg.rough_share = p->veg_rough_share;
  o->veg.green_1 = p->veg_green_1;
  o->veg.green_2 = p->veg_green_2;
  o->veg.green_3 = p->veg_green_3;
  o->veg.under_1 = p->veg_under_1;
  o->veg.under_2 = p->veg_under_2;
  o->veg.scale = (unsigned)p->scale;
  o->buildings = p->buildings;
  o->bld.min_area = p->building_min_area;
  o->bld.source = (ih_bld_source)p->building_source;
  o->bld.roof_height = p->building_roof_height;
  o->bld.roof_rms = p->building_roof_rms;
  o->bld.roof_single = p->building_roof_single;
  o->water = p->water;
  o->wat.min_area = p->water_min_area;
  o->wat.lakes = p->water_lakes;
  o->wat.lake_level_spread = p->water_lake_spread;
  o->wat.lake_min_area = p->water_lake_min_area;
  o->wat.shallow = p->water_shallow;
  o->wat.shallow_share = p->water_shallow_share;
  o->intensity = p->intensity;
  o->inten.lo = p->intensity_min;
  o->inten.hi = p->intensity_max;
  if (o->inten.hi < o->inten.lo)
    return ih_fail(err, IH_ERR_ARG, "intensity-max %g is below intensity-min %g", p->intensity_max, p->intensity_min);
  snprintf(o->intensity_symbol, sizeof o->intensity_symbol, "%d", p->intensity_symbol);
  _Static_assert(IH_PARAM_FILES_MAX == IH_VEC_FILES_MAX, "the table's and the run's file limits");
  for (int k = 0; k < p->vector.n; k++) o->vector[k] = p->vector.path[k]; /* borrowed names */
  o->n_vector = (size_t)p->vector.n;
  o->layers = (unsigned)p->layers;
  o->refresh = p->layers != IH_MAP_LAYERS_ALL; /* the CLI also when --layers all is given */
  o->map_unit = p->map_unit;
  return ih_veg_options_check(&o->veg, err);
}
