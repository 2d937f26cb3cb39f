/* src/map/isom_style.c: the drawing style of each ISOM 2017-2 symbol for the map's
 * picture (src/map/isom_style.h; drawn by src/pipeline/map_render.c), keyed by code.
 *
 * Follows the International Specification for Orienteering Maps ISOM 2017-2 (IOF, 2019):
 * chapter 4, the symbol definitions (4.1 landforms 101-112, 4.2 rock and boulders
 * 201-205, 4.3 water 301-302, 4.4 vegetation 401-410, 4.5 man-made features 521, 4.6
 * technical symbols 601), and its colour table (CMYK black 0/0/0/100, brown 0/56/100/18,
 * blue 100/0/0/0, green 76/0/91/0, yellow 0/27/79/0; screens as fractions of these). At
 * 1:10000 every dimension is 150% (the section on map scale). The figures are those of
 * isohyp's .omap symbol set (src/map/isom.c, which tests/map/test_isom_symbols.sh checks
 * against Mapper's ISOM 2017-2 set), so that the picture and the map in Mapper agree;
 * tests/unit/test_map_png.c compares this table with that set's XML.
 *
 *   405 white, 406 green 30%, 408 green 60%, 410 green 100%; 401 yellow, 403 yellow 50%;
 *   402 / 404 those with white dots 0.4 / 0.5 mm in a 45 deg grid 0.7 / 0.8 mm apart;
 *   407 / 409 (undergrowth) green lines 0.12 / 0.14 mm, 0.84 / 0.42 mm apart, along
 *   magnetic north, no fill (the white of the paper, as in the .omap);
 *   301 blue with a black bank line 0.18; 302 blue 50% with a blue outline 0.10;
 *   521 black;
 *   101 / 102 brown 0.14 / 0.25; 103 brown 0.10, dashes 2.0, gaps 0.2; 101.1 / 103.1 slope
 *   tags 0.4 beyond the line they hang from; 109 dot 0.5; 110 ellipse 0.4 x 0.8; 111
 *   semicircle 0.8 wide in 0.18; 112 V 0.7 x 0.8 in 0.18;
 *   201 black 0.35 with tags 0.12 wide reaching 0.4 beyond the line's edge every 0.5,
 *   on the downhill side (the cliff stage draws them with the downhill side on the
 *   right); 202 black 0.25 (ISOM: tags "may be drawn"; isohyp's 202 has none, as in the
 *   .omap); 204 / 205 black dots 0.4 / 0.6;
 *   601 black 0.10 (ISOM allows blue in areas with few water features; black as isohyp's
 *   .omap).
 *
 * Written here: a picture of an .omap in these symbols is Mapper's job (its GUI prints
 * and exports), which a library cannot call; the table is small and fixed.
 */
#include <string.h>

#include "map/isom_style.h"

static const ih_isom_ink_def INKS[IH_INKS] = {
    [IH_INK_YELLOW50] = {"Yellow 50%", 0, 0.135, 0.395, 0},
    [IH_INK_YELLOW] = {"Yellow 100%", 0, 0.27, 0.79, 0},
    [IH_INK_WHITE_YELLOW] = {"White over yellow", 0, 0, 0, 0},
    [IH_INK_GREEN_UNDER] = {"Green 100% for undergrowth", 0.76, 0, 0.91, 0},
    [IH_INK_GREEN30] = {"Green 30%", 0.228, 0, 0.273, 0},
    [IH_INK_GREEN60] = {"Green 60%", 0.456, 0, 0.546, 0},
    [IH_INK_GREEN] = {"Green 100%", 0.76, 0, 0.91, 0},
    [IH_INK_WHITE_GREEN] = {"White over green", 0, 0, 0, 0},
    [IH_INK_BLUE50] = {"Blue 50%", 0.5, 0, 0, 0},
    [IH_INK_BLUE_AREA] = {"Blue 100% for area features", 1, 0, 0, 0},
    [IH_INK_BROWN] = {"Brown 100%", 0, 0.56, 1, 0.18},
    [IH_INK_BLUE] = {"Blue 100%", 1, 0, 0, 0},
    [IH_INK_BLACK] = {"Black 100%", 0, 0, 0, 1},
};

const ih_isom_ink_def *ih__isom_ink(ih_isom_ink ink) { return &INKS[ink]; }

void ih__isom_ink_rgb(ih_isom_ink ink, double rgb[3]) {
  const ih_isom_ink_def *d = &INKS[ink];
  rgb[0] = (1 - d->c) * (1 - d->k);
  rgb[1] = (1 - d->m) * (1 - d->k);
  rgb[2] = (1 - d->y) * (1 - d->k);
}

#define FILL(i) {IH_PART_FILL, i, 0, 0, 0, 0, 0, 0, 0}
#define LINE(i, w) {IH_PART_LINE, i, w, 0, 0, 0, 0, 0, 0}

static const ih_isom_style STYLES[] = {
    {"101", 1, {LINE(IH_INK_BROWN, 0.14)}},
    {"102", 1, {LINE(IH_INK_BROWN, 0.25)}},
    {"103", 1, {{IH_PART_LINE, IH_INK_BROWN, 0.10, 0, 0, 0, 2.0, 0.2, 0}}},
    {"101.2", 0, {{0}}}, /* the base map's helper contours: non-printing (is_helper_symbol) */
    {"101.1", 1, {{IH_PART_SLOPE, IH_INK_BROWN, 0.14, 0.4 + 0.07, 0, 0, 0, 0, 0}}},
    {"103.1", 1, {{IH_PART_SLOPE, IH_INK_BROWN, 0.10, 0.4 + 0.05, 0, 0, 0, 0, 0}}},
    {"109", 1, {{IH_PART_DOT, IH_INK_BROWN, 0, 0.5, 0, 0, 0, 0, 0}}},
    {"110", 1, {{IH_PART_ELLIPSE, IH_INK_BROWN, 0, 0.4, 0.8, 0, 0, 0, 0}}},
    {"111", 1, {{IH_PART_U, IH_INK_BROWN, 0.18, 0.8, 0, 0, 0, 0, 0}}},
    {"112", 1, {{IH_PART_V, IH_INK_BROWN, 0.18, 0.7, 0.8, 0, 0, 0, 0}}},
    {"201", 2, {LINE(IH_INK_BLACK, 0.35), {IH_PART_TAGS, IH_INK_BLACK, 0.12, 0.4, 0, 0.5, 0, 0, 0.35}}},
    {"202", 1, {LINE(IH_INK_BLACK, 0.25)}},
    {"204", 1, {{IH_PART_DOT, IH_INK_BLACK, 0, 0.4, 0, 0, 0, 0, 0}}},
    {"205", 1, {{IH_PART_DOT, IH_INK_BLACK, 0, 0.6, 0, 0, 0, 0, 0}}},
    {"301", 2, {FILL(IH_INK_BLUE_AREA), LINE(IH_INK_BLACK, 0.18)}},
    {"302", 2, {FILL(IH_INK_BLUE50), LINE(IH_INK_BLUE, 0.10)}},
    {"401", 1, {FILL(IH_INK_YELLOW)}},
    {"402", 2, {FILL(IH_INK_YELLOW), {IH_PART_DOTS, IH_INK_WHITE_YELLOW, 0, 0.4, 0, 0.7, 0, 0, 0}}},
    {"403", 1, {FILL(IH_INK_YELLOW50)}},
    {"404", 2, {FILL(IH_INK_YELLOW50), {IH_PART_DOTS, IH_INK_WHITE_YELLOW, 0, 0.5, 0, 0.8, 0, 0, 0}}},
    {"405", 1, {FILL(IH_INK_WHITE_GREEN)}},
    {"406", 1, {FILL(IH_INK_GREEN30)}},
    {"407", 1, {{IH_PART_STRIPES, IH_INK_GREEN_UNDER, 0.12, 0, 0, 0.84, 0, 0, 0}}},
    {"408", 1, {FILL(IH_INK_GREEN60)}},
    {"409", 1, {{IH_PART_STRIPES, IH_INK_GREEN_UNDER, 0.14, 0, 0, 0.42, 0, 0, 0}}},
    {"410", 1, {FILL(IH_INK_GREEN)}},
    /* the vector stage's lines (src/vector; ISOM 2017-2 4.3 water, 4.5 man-made features):
     * 502 and 511 drawn as their overall width in black (no brown 50% / white ink here:
     * the picture shows the road's and the power line's extent, Mapper the detail), 509
     * the railway as its 0.55 black outline with the 1.5 / 1.0 dashes */
    {"304", 1, {LINE(IH_INK_BLUE, 0.30)}},
    {"305", 1, {LINE(IH_INK_BLUE, 0.18)}},
    {"306", 1, {{IH_PART_LINE, IH_INK_BLUE, 0.18, 0, 0, 0, 1.25, 0.25, 0}}},
    {"502", 1, {LINE(IH_INK_BLACK, 0.58)}},
    {"503", 1, {LINE(IH_INK_BLACK, 0.35)}},
    {"504", 1, {{IH_PART_LINE, IH_INK_BLACK, 0.35, 0, 0, 0, 3.0, 0.25, 0}}},
    {"505", 1, {{IH_PART_LINE, IH_INK_BLACK, 0.25, 0, 0, 0, 2.0, 0.25, 0}}},
    {"506", 1, {{IH_PART_LINE, IH_INK_BLACK, 0.18, 0, 0, 0, 1.0, 0.25, 0}}},
    {"507", 1, {{IH_PART_LINE, IH_INK_BLACK, 0.18, 0, 0, 0, 1.0, 0.8, 0}}},
    {"508", 1, {{IH_PART_LINE, IH_INK_BLACK, 0.14, 0, 0, 0, 2.0, 0.25, 0}}},
    {"509", 1, {{IH_PART_LINE, IH_INK_BLACK, 0.55, 0, 0, 0, 1.5, 1.0, 0}}},
    {"510", 1, {LINE(IH_INK_BLACK, 0.14)}},
    {"511", 1, {LINE(IH_INK_BLACK, 0.54)}},
    {"516", 1, {LINE(IH_INK_BLACK, 0.14)}},
    {"521", 1, {FILL(IH_INK_BLACK)}},
    {"601", 1, {LINE(IH_INK_BLACK, 0.10)}},
};

const ih_isom_style *ih__isom_style(const char *code) {
  for (size_t k = 0; k < sizeof STYLES / sizeof STYLES[0]; k++)
    if (!strcmp(STYLES[k].code, code)) return &STYLES[k];
  return NULL;
}

const ih_isom_style *ih__isom_style_fallback(int point) {
  static const ih_isom_style line = {"", 1, {LINE(IH_INK_BLACK, 0.10)}};
  static const ih_isom_style dot = {"", 1, {{IH_PART_DOT, IH_INK_BLACK, 0, 0.3, 0, 0, 0, 0, 0}}};
  return point ? &dot : &line;
}

size_t ih__isom_styles(const ih_isom_style **out) {
  *out = STYLES;
  return sizeof STYLES / sizeof STYLES[0];
}

/* ISOM 2017-2, "map scale": 1:15000, and 1:10000 with every dimension at 150 %. */
static const ih_isom_scale SCALES[] = {{15000, 1.0}, {10000, 1.5}};

size_t ih__isom_scales(const ih_isom_scale **out) {
  *out = SCALES;
  return sizeof SCALES / sizeof SCALES[0];
}

double ih__isom_symbol_factor(unsigned scale) {
  for (size_t k = 0; k < sizeof SCALES / sizeof SCALES[0]; k++)
    if (SCALES[k].scale == scale) return SCALES[k].factor;
  return 0;
}

double ih__isom_pattern_turn_deg(ih_isom_part_kind kind) { return kind == IH_PART_DOTS ? 45.0 : 0.0; }
