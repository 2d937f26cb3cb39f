/* src/map/isom.c: isohyp's own ISOM 2017-2 symbol set, ih_symbol_set_isom2017 (omap.h),
 * as OpenOrienteering Mapper XML: 42 symbols in 1:15000 or 1:10000. The cartography
 * stage (src/carto, ih_carto_code) emits 101, 101.1, 102, 103, 109, 110 and 111, the
 * relief stage (src/relief) 201, 202, 204, 205 and 601, the vegetation stage
 * (src/vegetation) 401-410, the building stage (src/buildings) 521, the vector stage
 * (src/vector: the user's roads, paths, railways, power lines, fences, streams, buildings
 * and water) 304-306, 502-511, 516, 521 and 301; the others (103.1,
 * 112, 301, 302) are defined for the base-map stages still to come and for drawing by
 * hand in Mapper.
 *
 * Written here from the International Specification for Orienteering Maps ISOM 2017-2
 * (IOF, 2019): the colours of its colour appendix (CMYK: black 0/0/0/100, brown
 * 0/56/100/18, blue 100/0/0/0, green 76/0/91/0, yellow 0/27/79/0; tints as screens of
 * these) and the dimensions of its symbol figures at 1:15000, in millimetres on paper.
 * At 1:10000 every dimension is 150% (ISOM 2017-2, section on map scale). Mapper's own
 * ISOM 2017-2 symbol-set files are not used (a test compares the two).
 *
 * Dimensions (1:15000):
 *   101 contour: line 0.14. 102 index contour: 0.25.
 *   101.1 / 103.1 slope lines (ISOM's "slope lines may be drawn on the lower side"; the
 *     sub-codes are the convention of Mapper's sets): 0.4 beyond the edge of the line they
 *     hang from, drawn from its centre line, in that line's width (0.14 / 0.10).
 *   103 form line: line 0.10, dashes 2.0, gaps 0.2 (*), minimum length 1.1.
 *   109 small knoll: dot 0.5 diameter (footprint 7.5 m).
 *   110 small elongated knoll: ellipse 0.8 x 0.4 (footprint 12 m x 6 m), rotatable.
 *   111 small depression: semicircle, line 0.18, outside 0.8 x 0.4, opening up (north).
 *   112 pit: open "V", line 0.18, outside 0.7 wide x 0.8 high (footprint 10.5 m x 12 m),
 *     drawn as the filled outline of the stroked V (mitred tip, tops cut horizontally).
 *   111 and 112 are placed, as the specification says, by their centre of gravity (of the
 *     inked shape: half annulus / V polygon).
 *   201 impassable cliff: line 0.35 with tags 0.12 wide reaching 0.4 beyond the line's
 *     edge every 0.5 (*), a tag at each end; tags on the right of the drawing direction.
 *   202 cliff: line 0.25.
 *   204 boulder: dot 0.4 diameter; 205 large boulder: dot 0.6 diameter.
 *   601 magnetic north line: black line 0.10 (Mapper's sets code it 601.1; the test maps
 *     it to that code).
 *   301 uncrossable body of water: blue 100% with a black bank line 0.18.
 *   302 shallow body of water: blue 50% with a solid blue outline 0.10.
 *   401 open land yellow 100%, 403 rough open land yellow 50%, 405 forest white,
 *   406 slow running green 30%, 408 walk green 60%, 410 fight green 100%.
 *   402 / 404: 401 / 403 with white dots 0.4 / 0.5 in a 45° grid 0.7 / 0.8 apart.
 *   407 / 409: green lines 0.12 / 0.14 wide, 0.84 / 0.42 apart, north-oriented.
 *   521 building: black 100%.
 *   304 crossable watercourse: blue line 0.30; 305 small crossable watercourse: 0.18;
 *   306 minor/seasonal water channel: 0.18, dashes 1.25, gaps 0.25.
 *   502 wide road: brown 50% 0.30 between black edge lines 0.14 (minimum width).
 *   503 road: black 0.35. 504 vehicle track: 0.35, dashes 3.0, gaps 0.25.
 *   505 footpath: 0.25, dashes 2.0, gaps 0.25. 506 small footpath: 0.18, dashes 1.0,
 *   gaps 0.25. 507 less distinct small footpath: 0.18, pairs of 1.0 dashes 0.25 apart,
 *   0.8 between pairs. 508 narrow ride: 0.14, dashes 2.0, gaps 0.25.
 *   509 railway: black dashes 1.5 with gaps 1.0 on a white line 0.35 with black edges 0.10.
 *   510 power line: black 0.14, a bar 0.74 x 0.14 across it at each pylon (dash point).
 *   511 major power line: two black lines 0.14, centres 0.4 apart, bars 1.14 x 0.2.
 *   516 fence: black 0.14, ticks 0.5 long at 60 degrees every 2.0 (1.0 from the ends).
 *   Minimum lengths (isolated) as ISOM 2017-2 gives them (two dashes, ...).
 *   101.2 basemap contour (not an ISOM symbol: the thin contours of the thesis's figure
 *     5.10 at the base-map interval, for fieldwork; the code is the one OmapMaker's and
 *     omap-rs's sets give it): brown line 0.07, half a contour's width, marked as Mapper's
 *     helper symbol (is_helper_symbol: never printed nor exported) and hidden
 *     (is_hidden: not drawn until the mapper shows it in the symbol pane).
 * (*) figures that could not be re-read when this was written (no copy of the PDF's
 * drawings at hand); the values are those of the printed specification as remembered and
 * agree with Mapper's set. Bezier arcs use the usual kappa = 4/3 tan(pi/8).
 *
 * Colour order (Mapper draws lower priority numbers on top): black, the railway's white
 * (under its black dashes), blue, brown, the wide road's brown 50%, blue area fills, white forest, greens, yellows.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/ih_base.h"
#include "map/map_internal.h"
#include "map/isom_style.h"

enum { C_BLACK, C_WHITE_RAIL, C_BLUE, C_BROWN, C_BROWN50, C_BLUE_AREA, C_BLUE50, C_WHITE_GREEN, C_GREEN, C_GREEN60,
       C_GREEN30, C_GREEN_UNDER, C_WHITE_YELLOW, C_YELLOW, C_YELLOW50, NCOLORS };

typedef struct color_def {
  const char *name;
  const char *spot;    /* a spot colour of its own (named), or NULL for a screen of base */
  int base;            /* screened colour */
  double factor;       /* screen */
  double c, m, y, k;   /* spot colours only */
  int knockout;
} color_def;

static const color_def COLORS[NCOLORS] = {
    [C_BLACK] = {"Black 100%", "BLACK", 0, 1, 0, 0, 0, 1, 0},
    [C_WHITE_RAIL] = {"White for railway", NULL, C_BLACK, 0, 0, 0, 0, 0, 1},
    [C_BLUE] = {"Blue 100%", "BLUE", 0, 1, 1, 0, 0, 0, 0},
    [C_BROWN] = {"Brown 100%", "BROWN", 0, 1, 0, 0.56, 1, 0.18, 0},
    [C_BROWN50] = {"Brown 50% for roads", NULL, C_BROWN, 0.5, 0, 0, 0, 0, 1},
    [C_BLUE_AREA] = {"Blue 100% for area features", NULL, C_BLUE, 1, 0, 0, 0, 0, 1},
    [C_BLUE50] = {"Blue 50%", NULL, C_BLUE, 0.5, 0, 0, 0, 0, 1},
    [C_WHITE_GREEN] = {"White over green", NULL, C_GREEN, 0, 0, 0, 0, 0, 1},
    [C_GREEN] = {"Green 100%", "GREEN", 0, 1, 0.76, 0, 0.91, 0, 0},
    [C_GREEN60] = {"Green 60%", NULL, C_GREEN, 0.6, 0, 0, 0, 0, 1},
    [C_GREEN30] = {"Green 30%", NULL, C_GREEN, 0.3, 0, 0, 0, 0, 1},
    [C_GREEN_UNDER] = {"Green 100% for undergrowth", NULL, C_GREEN, 1, 0, 0, 0, 0, 1},
    [C_WHITE_YELLOW] = {"White over yellow", NULL, C_YELLOW, 0, 0, 0, 0, 0, 1},
    [C_YELLOW] = {"Yellow 100%", "YELLOW", 0, 1, 0, 0.27, 0.79, 0, 1},
    [C_YELLOW50] = {"Yellow 50%", NULL, C_YELLOW, 0.5, 0, 0, 0, 0, 1},
};

static char *color_xml(int i) {
  const color_def *d = &COLORS[i];
  double c = d->c, m = d->m, y = d->y, k = d->k;
  if (!d->spot) {
    const color_def *b = &COLORS[d->base];
    c = b->c * d->factor;
    m = b->m * d->factor;
    y = b->y * d->factor;
    k = b->k * d->factor;
  }
  char fc[64], fm[64], fy[64], fk[64], r[64], g[64], bl[64], fac[64];
  ih__format_fixed(c, 3, fc);
  ih__format_fixed(m, 3, fm);
  ih__format_fixed(y, 3, fy);
  ih__format_fixed(k, 3, fk);
  /* RGB as Mapper derives it: a spot colour's from its CMYK, a screen's as the base's RGB
   * screened over white (the same for bases without black; brown has k 0.18) */
  double R = (1 - c) * (1 - k), G = (1 - m) * (1 - k), B = (1 - y) * (1 - k);
  if (!d->spot) {
    const color_def *bd = &COLORS[d->base];
    R = 1 - d->factor * (1 - (1 - bd->c) * (1 - bd->k));
    G = 1 - d->factor * (1 - (1 - bd->m) * (1 - bd->k));
    B = 1 - d->factor * (1 - (1 - bd->y) * (1 - bd->k));
  }
  ih__format_fixed(R, 3, r);
  ih__format_fixed(G, 3, g);
  ih__format_fixed(B, 3, bl);
  ih__format_fixed(d->factor, 6, fac);
  ih_sbuf b = {0};
  ih__sbuf_addf(&b, "<color priority=\"%d\" name=\"%s\" c=\"%s\" m=\"%s\" y=\"%s\" k=\"%s\" opacity=\"1\">",
                i, d->name, fc, fm, fy, fk);
  ih__sbuf_add(&b, d->knockout ? "<spotcolors knockout=\"true\">" : "<spotcolors>");
  if (d->spot)
    ih__sbuf_addf(&b, "<namedcolor>%s</namedcolor></spotcolors><cmyk method=\"custom\"/>"
                     "<rgb method=\"cmyk\" r=\"%s\" g=\"%s\" b=\"%s\"/></color>",
                 d->spot, r, g, bl);
  else
    ih__sbuf_addf(&b, "<component factor=\"%s\" spotcolor=\"%d\"/></spotcolors>"
                     "<cmyk method=\"spotcolor\"/><rgb method=\"spotcolor\" r=\"%s\" g=\"%s\" b=\"%s\"/></color>",
                 fac, d->base, r, g, bl);
  return ih__sbuf_take(&b);
}

/* ---- symbol pieces; lengths in mm at 1:15000, scaled by f and written in micrometres ---- */

typedef struct gen {
  double f; /* 1.0 at 1:15000, 1.5 at 1:10000 */
} gen;

static long um(const gen *g, double mm) { return (long)floor(mm * 1000.0 * g->f + 0.5); }

enum { JOIN_BEVEL = 0, JOIN_MITER = 1, JOIN_ROUND = 2 };
enum { CAP_FLAT = 0, CAP_ROUND = 1 };

typedef struct line_def {
  int color;
  double width, min_length;
  int join, cap;
  int dashed;
  double dash, gap;              /* dashed lines */
  double spacing, end_length;    /* mid symbols */
  int show_one;                  /* show_at_least_one_symbol */
  const char *start, *mid, *end; /* point <symbol> elements, or NULL */
  int group;                     /* dashes in a group (507: 2); 0 or 1: single dashes */
  double in_group_gap;           /* the gap inside a group */
  const char *dash_sym;          /* point <symbol> drawn at each dash point (510, 511) */
  int border_color;              /* borders: on both sides when border_width > 0 */
  double border_width, border_shift;
} line_def;

/* <line_symbol .../> (dash/segment defaults as Mapper writes unused values) */
static void line_symbol(ih_sbuf *b, const gen *g, const line_def *d) {
  ih__sbuf_addf(b, "<line_symbol color=\"%d\" line_width=\"%ld\" minimum_length=\"%ld\" join_style=\"%d\" "
                  "cap_style=\"%d\" start_offset=\"0\" end_offset=\"0\"",
               d->color, um(g, d->width), um(g, d->min_length), d->join, d->cap);
  if (d->dashed) ih__sbuf_add(b, " dashed=\"true\"");
  ih__sbuf_addf(b, " segment_length=\"%ld\" end_length=\"%ld\"", d->mid ? um(g, d->spacing) : 4000L,
                d->mid ? um(g, d->end_length) : 0L);
  if (d->show_one) ih__sbuf_add(b, " show_at_least_one_symbol=\"true\"");
  ih__sbuf_addf(b, " minimum_mid_symbol_count=\"0\" minimum_mid_symbol_count_when_closed=\"0\" "
                  "dash_length=\"%ld\" break_length=\"%ld\" dashes_in_group=\"%d\" in_group_break_length=\"%ld\" "
                  "mid_symbols_per_spot=\"1\" mid_symbol_distance=\"0\"",
               d->dashed ? um(g, d->dash) : 4000L, d->dashed ? um(g, d->gap) : 1000L,
               d->group > 1 ? d->group : 1, d->group > 1 ? um(g, d->in_group_gap) : 500L);
  if (!d->start && !d->mid && !d->end && !d->dash_sym && !(d->border_width > 0)) {
    ih__sbuf_add(b, "/>");
    return;
  }
  ih__sbuf_add(b, ">");
  if (d->start) ih__sbuf_addf(b, "<start_symbol>%s</start_symbol>", d->start);
  if (d->mid) ih__sbuf_addf(b, "<mid_symbol>%s</mid_symbol>", d->mid);
  if (d->end) ih__sbuf_addf(b, "<end_symbol>%s</end_symbol>", d->end);
  if (d->dash_sym) ih__sbuf_addf(b, "<dash_symbol>%s</dash_symbol>", d->dash_sym);
  if (d->border_width > 0)
    ih__sbuf_addf(b, "<borders><border color=\"%d\" width=\"%ld\" shift=\"%ld\"/></borders>",
                  d->border_color, um(g, d->border_width), um(g, d->border_shift));
  ih__sbuf_add(b, "</line_symbol>");
}

typedef struct pt {
  double x, y; /* mm, y down */
  unsigned flags;
} pt;

static void coords(ih_sbuf *b, const gen *g, const pt *p, size_t n) {
  ih__sbuf_addf(b, "<coords count=\"%zu\">", n);
  for (size_t i = 0; i < n; i++) {
    ih__sbuf_addf(b, "%ld %ld", um(g, p[i].x), um(g, p[i].y));
    if (p[i].flags) ih__sbuf_addf(b, " %u", p[i].flags);
    ih__sbuf_add(b, ";");
  }
  ih__sbuf_add(b, "</coords>");
}

/* A point-symbol element: a nameless line or area symbol and the path it draws. */
static void element_line(ih_sbuf *b, const gen *g, const line_def *d, const pt *p, size_t n) {
  ih__sbuf_add(b, "<element><symbol type=\"2\" code=\"\">");
  line_symbol(b, g, d);
  ih__sbuf_add(b, "</symbol><object type=\"1\">");
  coords(b, g, p, n);
  ih__sbuf_add(b, "<pattern rotation=\"0\"><coord x=\"0\" y=\"0\"/></pattern></object></element>");
}

static void element_area(ih_sbuf *b, const gen *g, int color, const pt *p, size_t n) {
  ih__sbuf_addf(b, "<element><symbol type=\"4\" code=\"\"><area_symbol inner_color=\"%d\" min_area=\"0\" "
                  "patterns=\"0\"/></symbol><object type=\"1\">",
               color);
  coords(b, g, p, n);
  ih__sbuf_add(b, "<pattern rotation=\"0\"><coord x=\"0\" y=\"0\"/></pattern></object></element>");
}

/* <point_symbol ...> opening; elements follow; close with "</point_symbol>". */
static void point_open(ih_sbuf *b, const gen *g, int rotatable, double radius, int color, int elements) {
  ih__sbuf_addf(b, "<point_symbol%s inner_radius=\"%ld\" inner_color=\"%d\" outer_width=\"0\" "
                  "outer_color=\"-1\" elements=\"%d\">",
               rotatable ? " rotatable=\"true\"" : "", um(g, radius), color, elements);
}

static void symbol_open(ih_sbuf *b, int type, int id, const char *code, const char *name) {
  ih__sbuf_addf(b, "<symbol type=\"%d\" id=\"%d\" code=\"%s\" name=\"%s\">", type, id, code, name);
}

/* A non-printing, hidden helper line (Mapper's symbol.cpp: is_helper_symbol, is_hidden;
 * written only when true, as Mapper writes them). */
static char *helper_line(const gen *g, int id, const char *code, const char *name, const line_def *d) {
  ih_sbuf b = {0};
  ih__sbuf_addf(&b, "<symbol type=\"2\" id=\"%d\" code=\"%s\" name=\"%s\" is_helper_symbol=\"true\" "
                   "is_hidden=\"true\">", id, code, name);
  line_symbol(&b, g, d);
  ih__sbuf_add(&b, "</symbol>");
  return ih__sbuf_take(&b);
}

static const double KAPPA = 0.55228474983079339840; /* 4/3 tan(pi/8) */

/* A slope line hanging 0.4 mm beyond the edge of a line of width w, pointing up. */
static char *slope_line(const gen *g, int id, const char *code, const char *name, double w) {
  ih_sbuf b = {0};
  symbol_open(&b, 1, id, code, name);
  point_open(&b, g, 1, 0, -1, 1);
  line_def d = {.color = C_BROWN, .width = w, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  pt p[2] = {{0, 0, 0}, {0, -(0.4 + w / 2), IH_MAP_PART_END}};
  element_line(&b, g, &d, p, 2);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

static char *plain_line(const gen *g, int id, const char *code, const char *name, const line_def *d) {
  ih_sbuf b = {0};
  symbol_open(&b, 2, id, code, name);
  line_symbol(&b, g, d);
  ih__sbuf_add(&b, "</symbol>");
  return ih__sbuf_take(&b);
}

static char *plain_area(int id, const char *code, const char *name, int color) {
  ih_sbuf b = {0};
  symbol_open(&b, 4, id, code, name);
  ih__sbuf_addf(&b, "<area_symbol inner_color=\"%d\" min_area=\"0\" patterns=\"0\"/></symbol>", color);
  return ih__sbuf_take(&b);
}

/* 402 / 404: a yellow fill with a north-oriented 45° grid of white dots (ISOM 2017-2:
 * dots 0.4 / 0.5 mm across, 0.7 / 0.8 mm apart). */
static char *dotted_area(const gen *g, int id, const char *code, const char *name, int fill,
                         double spacing, double radius) {
  ih_sbuf b = {0};
  symbol_open(&b, 4, id, code, name);
  ih__sbuf_addf(&b, "<area_symbol inner_color=\"%d\" min_area=\"0\" patterns=\"1\"><pattern type=\"2\" "
                   "angle=\"0.785398\" line_spacing=\"%ld\" line_offset=\"0\" offset_along_line=\"0\" "
                   "point_distance=\"%ld\"><symbol type=\"1\" code=\"\" name=\"Pattern fill 1\">",
                fill, um(g, spacing), um(g, spacing));
  point_open(&b, g, 1, radius, C_WHITE_YELLOW, 0);
  ih__sbuf_add(&b, "</point_symbol></symbol></pattern></area_symbol></symbol>");
  return ih__sbuf_take(&b);
}

/* 407 / 409: north-south green stripes (ISOM 2017-2: 0.12 mm lines 0.84 mm apart, 0.14 mm
 * lines 0.42 mm apart, centre to centre), no fill. */
static char *striped_area(const gen *g, int id, const char *code, const char *name,
                          double spacing, double width) {
  ih_sbuf b = {0};
  symbol_open(&b, 4, id, code, name);
  ih__sbuf_addf(&b, "<area_symbol inner_color=\"-1\" min_area=\"0\" patterns=\"1\"><pattern type=\"1\" "
                   "angle=\"1.5708\" line_spacing=\"%ld\" line_offset=\"0\" offset_along_line=\"0\" "
                   "color=\"%d\" line_width=\"%ld\"/></area_symbol></symbol>",
                um(g, spacing), C_GREEN_UNDER, um(g, width));
  return ih__sbuf_take(&b);
}

static char *small_knoll(const gen *g, int id) {
  ih_sbuf b = {0};
  symbol_open(&b, 1, id, "109", "Small knoll");
  point_open(&b, g, 0, 0.25, C_BROWN, 0);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

/* A filled black dot of radius rad (204, 205). */
static char *dot(const gen *g, int id, const char *code, const char *name, double rad) {
  ih_sbuf b = {0};
  symbol_open(&b, 1, id, code, name);
  point_open(&b, g, 0, rad, C_BLACK, 0);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

static char *elongated_knoll(const gen *g, int id) {
  const double rx = 0.2, ry = 0.4, kx = KAPPA * rx, ky = KAPPA * ry;
  const unsigned C = IH_MAP_CURVE_START;
  pt p[13] = {{0, -ry, C},  {kx, -ry, 0}, {rx, -ky, 0}, {rx, 0, C},  {rx, ky, 0},
              {kx, ry, 0},  {0, ry, C},   {-kx, ry, 0}, {-rx, ky, 0}, {-rx, 0, C},
              {-rx, -ky, 0}, {-kx, -ry, 0}, {0, -ry, 2 | IH_MAP_PART_END}};
  ih_sbuf b = {0};
  symbol_open(&b, 1, id, "110", "Small elongated knoll");
  point_open(&b, g, 1, 0, -1, 1);
  element_area(&b, g, C_BROWN, p, 13);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

static char *small_depression(const gen *g, int id) {
  const double w = 0.18, width = 0.8;
  const double r = (width - w) / 2, ro = r + w / 2, ri = r - w / 2;
  /* centroid of the inked half annulus lies 4(ro^3-ri^3)/(3 pi (ro^2-ri^2)) below the
   * diameter: put it at the origin */
  const double yc = -4 * (ro * ro * ro - ri * ri * ri) / (3 * IH_PI * (ro * ro - ri * ri));
  const double k = KAPPA * r;
  const unsigned C = IH_MAP_CURVE_START;
  pt p[7] = {{r, yc, C},      {r, yc + k, 0},  {k, yc + r, 0}, {0, yc + r, C},
             {-k, yc + r, 0}, {-r, yc + k, 0}, {-r, yc, IH_MAP_PART_END}};
  line_def d = {.color = C_BROWN, .width = w, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  ih_sbuf b = {0};
  symbol_open(&b, 1, id, "111", "Small depression");
  point_open(&b, g, 0, 0, -1, 1);
  element_line(&b, g, &d, p, 7);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

static char *pit(const gen *g, int id) {
  const double w = 0.18, width = 0.7, height = 0.8, hw = width / 2;
  /* outer edges from (+-hw, 0) to the tip (0, height); the inner edges are the outer ones
   * moved inwards by w perpendicular to them */
  const double len = sqrt(hw * hw + height * height);
  const double xi = hw - w * len / height;   /* inner edge at the top */
  const double yi = height * xi / hw;        /* inner apex */
  /* centroid of outer triangle minus inner triangle (from the top edge, y down) */
  const double a1 = hw * height, a2 = xi * yi;
  const double cy = (a1 * height / 3 - a2 * yi / 3) / (a1 - a2);
  pt p[7] = {{xi, -cy, 0},       {hw, -cy, 0}, {0, height - cy, 0}, {-hw, -cy, 0},
             {-xi, -cy, 0},      {0, yi - cy, 0}, {xi, -cy, 2 | IH_MAP_PART_END}};
  ih_sbuf b = {0};
  symbol_open(&b, 1, id, "112", "Pit");
  point_open(&b, g, 0, 0, -1, 1);
  element_area(&b, g, C_BROWN, p, 7);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

/* One cliff tag as a rotatable point symbol for a line's start/mid/end: a line of width
 * tw from the line's centre line to 0.4 mm beyond its edge, at offset dx along the line. */
static char *cliff_tag(const gen *g, const char *name, double dx, double line_w, double tw) {
  ih_sbuf b = {0};
  ih__sbuf_addf(&b, "<symbol type=\"1\" code=\"\" name=\"%s\">", name);
  point_open(&b, g, 1, 0, -1, 1);
  line_def d = {.color = C_BLACK, .width = tw, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  pt p[2] = {{dx, 0, 0}, {dx, line_w / 2 + 0.4, IH_MAP_PART_END}};
  element_line(&b, g, &d, p, 2);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

static char *impassable_cliff(const gen *g, int id) {
  const double w = 0.35, tw = 0.12, spacing = 0.5;
  char *start = cliff_tag(g, "Start symbol", tw / 2, w, tw);
  char *mid = cliff_tag(g, "Mid symbol", 0, w, tw);
  char *end = cliff_tag(g, "End symbol", -tw / 2, w, tw);
  char *s = NULL;
  if (start && mid && end) {
    line_def d = {.color = C_BLACK, .width = w, .join = JOIN_MITER, .cap = CAP_FLAT,
                  .spacing = spacing, .end_length = spacing + tw / 2,
                  .start = start, .mid = mid, .end = end};
    s = plain_line(g, id, "201", "Impassable cliff", &d);
  }
  free(start);
  free(mid);
  free(end);
  return s;
}

/* A combined symbol of a private area and a private outline. */
static char *water(const gen *g, int id, const char *code, const char *name, int fill,
                   const line_def *outline) {
  ih_sbuf b = {0};
  symbol_open(&b, 16, id, code, name);
  ih__sbuf_addf(&b, "<combined_symbol parts=\"2\"><part private=\"true\"><symbol type=\"4\" code=\"\">"
                   "<area_symbol inner_color=\"%d\" min_area=\"0\" patterns=\"0\"/></symbol></part>"
                   "<part private=\"true\"><symbol type=\"2\" code=\"\">",
               fill);
  line_symbol(&b, g, outline);
  ih__sbuf_add(&b, "</symbol></part></combined_symbol></symbol>");
  return ih__sbuf_take(&b);
}

/* A rotatable point symbol of one straight black line from (x0, y0) to (x1, y1), width w:
 * a fence tick (mid symbol) or a pylon bar (dash symbol; y across the line). */
static char *bar_symbol(const gen *g, const char *name, double w, double x0, double y0, double x1,
                        double y1) {
  ih_sbuf b = {0};
  ih__sbuf_addf(&b, "<symbol type=\"1\" code=\"\" name=\"%s\">", name);
  point_open(&b, g, 1, 0, -1, 1);
  line_def d = {.color = C_BLACK, .width = w, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  pt p[2] = {{x0, y0, 0}, {x1, y1, IH_MAP_PART_END}};
  element_line(&b, g, &d, p, 2);
  ih__sbuf_add(&b, "</point_symbol></symbol>");
  return ih__sbuf_take(&b);
}

/* 510 / 511: a line (511: two lines, as the borders of an invisible 0.4 mm core) with a
 * bar across it at each dash point, which the vector stage sets on the pylons. */
static char *power_line(const gen *g, int id, const char *code, const char *name, int major) {
  char *bar = major ? bar_symbol(g, "Dash symbol", 0.2, 0, -0.57, 0, 0.57)
                    : bar_symbol(g, "Dash symbol", 0.14, 0, -0.37, 0, 0.37);
  if (!bar) return NULL;
  line_def d = {.color = major ? -1 : C_BLACK, .width = major ? 0.4 : 0.14,
                .min_length = major ? 0 : 5.0, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1,
                .dash_sym = bar};
  if (major) {
    d.border_color = C_BLACK;
    d.border_width = 0.14;
  }
  char *s = plain_line(g, id, code, name, &d);
  free(bar);
  return s;
}

/* 516: a line 0.14 with ticks 0.5 mm long at 60 degrees every 2 mm (1 mm from the ends). */
static char *fence(const gen *g, int id) {
  char *tick = bar_symbol(g, "Mid symbol", 0.14, 0, 0, 0.25, 0.433);
  if (!tick) return NULL;
  line_def d = {.color = C_BLACK, .width = 0.14, .min_length = 1.5, .join = JOIN_MITER,
                .cap = CAP_FLAT, .show_one = 1, .spacing = 2.0, .end_length = 1.0, .mid = tick};
  char *s = plain_line(g, id, "516", "Fence", &d);
  free(tick);
  return s;
}

/* 509: black dashes 1.5 mm long, 1.0 mm apart, on a white line 0.35 mm with black edges
 * 0.10 mm (a combined symbol of two private lines). */
static char *railway(const gen *g, int id) {
  const line_def dashes = {.color = C_BLACK, .width = 0.35, .min_length = 4.0, .join = JOIN_MITER,
                           .cap = CAP_FLAT, .dashed = 1, .dash = 1.5, .gap = 1.0, .show_one = 1};
  const line_def core = {.color = C_WHITE_RAIL, .width = 0.35, .min_length = 4.0, .join = JOIN_MITER,
                         .cap = CAP_FLAT, .show_one = 1, .border_color = C_BLACK,
                         .border_width = 0.10};
  ih_sbuf b = {0};
  symbol_open(&b, 16, id, "509", "Railway");
  ih__sbuf_add(&b, "<combined_symbol parts=\"2\"><part private=\"true\"><symbol type=\"2\" code=\"\">");
  line_symbol(&b, g, &dashes);
  ih__sbuf_add(&b, "</symbol></part><part private=\"true\"><symbol type=\"2\" code=\"\">");
  line_symbol(&b, g, &core);
  ih__sbuf_add(&b, "</symbol></part></combined_symbol></symbol>");
  return ih__sbuf_take(&b);
}

ih_status ih_symbol_set_isom2017(unsigned scale, ih_symbol_set **out, ih_error *err) {
  gen g;
  g.f = ih__isom_symbol_factor(scale); /* src/map/isom_style.h: 1 at 1:15000, 1.5 at 1:10000 */
  if (!(g.f > 0))
    return ih_fail(err, IH_ERR_UNSUPPORTED,
                   "ISOM 2017-2 symbols are defined for 1:15000 and 1:10000, not 1:%u", scale);
  char name[48];
  snprintf(name, sizeof name, "ISOM 2017-2 1:%u (isohyp)", scale);
  ih_symbol_set *set = ih__symbol_set_new(name, "ISOM 2017-2", scale);
  if (!set) return ih_fail(err, IH_ERR_NOMEM, "ISOM symbol set: out of memory");
  ih_status st = IH_OK;
  for (int i = 0; i < NCOLORS && !st; i++) st = ih__symbol_set_add_color(set, color_xml(i), err);

  const line_def contour = {.color = C_BROWN, .width = 0.14, .join = JOIN_ROUND, .cap = CAP_ROUND, .show_one = 1};
  const line_def index = {.color = C_BROWN, .width = 0.25, .join = JOIN_ROUND, .cap = CAP_ROUND, .show_one = 1};
  const line_def form = {.color = C_BROWN, .width = 0.10, .min_length = 1.1, .join = JOIN_ROUND,
                         .cap = CAP_FLAT, .dashed = 1, .dash = 2.0, .gap = 0.2, .show_one = 1};
  const line_def cliff = {.color = C_BLACK, .width = 0.25, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  const line_def bank = {.color = C_BLACK, .width = 0.18, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  const line_def north = {.color = C_BLACK, .width = 0.10, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  const line_def basemap = {.color = C_BROWN, .width = 0.07, .join = JOIN_ROUND, .cap = CAP_ROUND, .show_one = 1};
  const line_def shallow = {.color = C_BLUE, .width = 0.10, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  /* the vector stage's lines (src/vector): watercourses, roads, tracks and paths */
  const line_def stream = {.color = C_BLUE, .width = 0.30, .min_length = 1.0, .join = JOIN_ROUND,
                           .cap = CAP_FLAT, .show_one = 1};
  const line_def small_stream = {.color = C_BLUE, .width = 0.18, .min_length = 1.0, .join = JOIN_ROUND,
                                 .cap = CAP_FLAT, .show_one = 1};
  const line_def channel = {.color = C_BLUE, .width = 0.18, .min_length = 2.75, .join = JOIN_ROUND,
                            .cap = CAP_FLAT, .dashed = 1, .dash = 1.25, .gap = 0.25, .show_one = 1};
  const line_def wide_road = {.color = C_BROWN50, .width = 0.30, .join = JOIN_MITER, .cap = CAP_FLAT,
                              .show_one = 1, .border_color = C_BLACK, .border_width = 0.14,
                              .border_shift = 0.07};
  const line_def road = {.color = C_BLACK, .width = 0.35, .join = JOIN_MITER, .cap = CAP_FLAT, .show_one = 1};
  const line_def track = {.color = C_BLACK, .width = 0.35, .min_length = 6.25, .join = JOIN_MITER,
                          .cap = CAP_FLAT, .dashed = 1, .dash = 3.0, .gap = 0.25, .show_one = 1};
  const line_def footpath = {.color = C_BLACK, .width = 0.25, .min_length = 4.25, .join = JOIN_MITER,
                             .cap = CAP_FLAT, .dashed = 1, .dash = 2.0, .gap = 0.25, .show_one = 1};
  const line_def small_path = {.color = C_BLACK, .width = 0.18, .min_length = 2.25, .join = JOIN_MITER,
                               .cap = CAP_FLAT, .dashed = 1, .dash = 1.0, .gap = 0.25, .show_one = 1};
  const line_def faint_path = {.color = C_BLACK, .width = 0.18, .min_length = 5.3, .join = JOIN_MITER,
                               .cap = CAP_FLAT, .dashed = 1, .dash = 1.0, .gap = 0.8, .group = 2,
                               .in_group_gap = 0.25, .show_one = 1};
  const line_def ride = {.color = C_BLACK, .width = 0.14, .min_length = 3.25, .join = JOIN_MITER,
                         .cap = CAP_FLAT, .dashed = 1, .dash = 2.0, .gap = 0.25, .show_one = 1};

  struct {
    const char *code, *name;
    ih_symbol_type type;
    int rotatable;
  } const table[] = {
      {"101", "Contour", IH_SYMBOL_LINE, 0},
      {"101.1", "Slope line, contour", IH_SYMBOL_POINT, 1},
      {"102", "Index contour", IH_SYMBOL_LINE, 0},
      {"103", "Form line", IH_SYMBOL_LINE, 0},
      {"103.1", "Slope line, form line", IH_SYMBOL_POINT, 1},
      {"109", "Small knoll", IH_SYMBOL_POINT, 0},
      {"110", "Small elongated knoll", IH_SYMBOL_POINT, 1},
      {"111", "Small depression", IH_SYMBOL_POINT, 0},
      {"112", "Pit", IH_SYMBOL_POINT, 0},
      {"201", "Impassable cliff", IH_SYMBOL_LINE, 0},
      {"202", "Cliff", IH_SYMBOL_LINE, 0},
      {"301", "Uncrossable body of water, with bank line", IH_SYMBOL_COMBINED, 0},
      {"302", "Shallow body of water, with solid outline", IH_SYMBOL_COMBINED, 0},
      {"401", "Open land", IH_SYMBOL_AREA, 0},
      {"403", "Rough open land", IH_SYMBOL_AREA, 0},
      {"405", "Forest", IH_SYMBOL_AREA, 0},
      {"406", "Vegetation: slow running", IH_SYMBOL_AREA, 0},
      {"408", "Vegetation: walk", IH_SYMBOL_AREA, 0},
      {"410", "Vegetation: fight", IH_SYMBOL_AREA, 0},
      {"402", "Open land with scattered trees", IH_SYMBOL_AREA, 0},
      {"404", "Rough open land with scattered trees", IH_SYMBOL_AREA, 0},
      {"407", "Vegetation: slow running, good visibility", IH_SYMBOL_AREA, 0},
      {"409", "Vegetation: walk, good visibility", IH_SYMBOL_AREA, 0},
      {"521", "Building", IH_SYMBOL_AREA, 0},
      {"204", "Boulder", IH_SYMBOL_POINT, 0},
      {"205", "Large boulder", IH_SYMBOL_POINT, 0},
      {"601", "Magnetic north line", IH_SYMBOL_LINE, 0},
      {"304", "Crossable watercourse", IH_SYMBOL_LINE, 0},
      {"305", "Small crossable watercourse", IH_SYMBOL_LINE, 0},
      {"306", "Minor/seasonal water channel", IH_SYMBOL_LINE, 0},
      {"502", "Wide road, minimum width", IH_SYMBOL_LINE, 0},
      {"503", "Road", IH_SYMBOL_LINE, 0},
      {"504", "Vehicle track", IH_SYMBOL_LINE, 0},
      {"505", "Footpath", IH_SYMBOL_LINE, 0},
      {"506", "Small footpath", IH_SYMBOL_LINE, 0},
      {"507", "Less distinct small footpath", IH_SYMBOL_LINE, 0},
      {"508", "Narrow ride", IH_SYMBOL_LINE, 0},
      {"509", "Railway", IH_SYMBOL_COMBINED, 0},
      {"510", "Power line, cableway or skilift", IH_SYMBOL_LINE, 0},
      {"511", "Major power line, minimum width", IH_SYMBOL_LINE, 0},
      {"516", "Fence", IH_SYMBOL_LINE, 0},
      {"101.2", "Basemap contour", IH_SYMBOL_LINE, 0},
  };
  const int n = (int)(sizeof table / sizeof table[0]);
  for (int id = 0; id < n && !st; id++) {
    const char *code = table[id].code, *nm = table[id].name;
    char *x = NULL;
    switch (id) {
      case 0: x = plain_line(&g, id, code, nm, &contour); break;
      case 1: x = slope_line(&g, id, code, nm, contour.width); break;
      case 2: x = plain_line(&g, id, code, nm, &index); break;
      case 3: x = plain_line(&g, id, code, nm, &form); break;
      case 4: x = slope_line(&g, id, code, nm, form.width); break;
      case 5: x = small_knoll(&g, id); break;
      case 6: x = elongated_knoll(&g, id); break;
      case 7: x = small_depression(&g, id); break;
      case 8: x = pit(&g, id); break;
      case 9: x = impassable_cliff(&g, id); break;
      case 10: x = plain_line(&g, id, code, nm, &cliff); break;
      case 11: x = water(&g, id, code, nm, C_BLUE_AREA, &bank); break;
      case 12: x = water(&g, id, code, nm, C_BLUE50, &shallow); break;
      case 13: x = plain_area(id, code, nm, C_YELLOW); break;
      case 14: x = plain_area(id, code, nm, C_YELLOW50); break;
      case 15: x = plain_area(id, code, nm, C_WHITE_GREEN); break;
      case 16: x = plain_area(id, code, nm, C_GREEN30); break;
      case 17: x = plain_area(id, code, nm, C_GREEN60); break;
      case 18: x = plain_area(id, code, nm, C_GREEN); break;
      case 19: x = dotted_area(&g, id, code, nm, C_YELLOW, 0.7, 0.2); break;
      case 20: x = dotted_area(&g, id, code, nm, C_YELLOW50, 0.8, 0.25); break;
      case 21: x = striped_area(&g, id, code, nm, 0.84, 0.12); break;
      case 22: x = striped_area(&g, id, code, nm, 0.42, 0.14); break;
      case 23: x = plain_area(id, code, nm, C_BLACK); break;
      case 24: x = dot(&g, id, code, nm, 0.2); break;
      case 25: x = dot(&g, id, code, nm, 0.3); break;
      case 26: x = plain_line(&g, id, code, nm, &north); break;
      case 27: x = plain_line(&g, id, code, nm, &stream); break;
      case 28: x = plain_line(&g, id, code, nm, &small_stream); break;
      case 29: x = plain_line(&g, id, code, nm, &channel); break;
      case 30: x = plain_line(&g, id, code, nm, &wide_road); break;
      case 31: x = plain_line(&g, id, code, nm, &road); break;
      case 32: x = plain_line(&g, id, code, nm, &track); break;
      case 33: x = plain_line(&g, id, code, nm, &footpath); break;
      case 34: x = plain_line(&g, id, code, nm, &small_path); break;
      case 35: x = plain_line(&g, id, code, nm, &faint_path); break;
      case 36: x = plain_line(&g, id, code, nm, &ride); break;
      case 37: x = railway(&g, id); break;
      case 38: x = power_line(&g, id, code, nm, 0); break;
      case 39: x = power_line(&g, id, code, nm, 1); break;
      case 40: x = fence(&g, id); break;
      case 41: x = helper_line(&g, id, code, nm, &basemap); break;
    }
    st = ih__symbol_set_add_symbol(set, code, nm, table[id].type, id, table[id].rotatable, x, err);
  }
  if (st) {
    ih_symbol_set_free(set);
    return st;
  }
  *out = set;
  return IH_OK;
}
