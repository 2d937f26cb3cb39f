/* src/map/isom_style.h: how each ISOM 2017-2 symbol is drawn on a picture (the PNG of
 * `isohyp map --png`, src/pipeline/map_render.c): its inks in ISOM's colour order and the
 * parts (fills, lines, patterns, point shapes) drawn in each, in millimetres of paper at
 * 1:15000 (x1.5 at 1:10000). The table is src/map/isom_style.c. */
#ifndef IH_MAP_ISOM_STYLE_H
#define IH_MAP_ISOM_STYLE_H

#include <stddef.h>

/* The inks, bottom first: a picture is drawn ink by ink in this order (ISOM 2017-2's
 * colour order, the reverse of Mapper's colour priority in src/map/isom.c). */
typedef enum ih_isom_ink {
  IH_INK_YELLOW50,
  IH_INK_YELLOW,
  IH_INK_WHITE_YELLOW, /* white dots over yellow (402, 404) */
  IH_INK_GREEN_UNDER,  /* green undergrowth stripes (407, 409) */
  IH_INK_GREEN30,
  IH_INK_GREEN60,
  IH_INK_GREEN,
  IH_INK_WHITE_GREEN,  /* the forest's white (405) */
  IH_INK_BLUE50,
  IH_INK_BLUE_AREA,
  IH_INK_BROWN,
  IH_INK_BLUE,
  IH_INK_BLACK,
  IH_INKS
} ih_isom_ink;

typedef struct ih_isom_ink_def {
  const char *name;  /* Mapper's colour name in src/map/isom.c */
  double c, m, y, k; /* CMYK, 0..1, screens applied */
} ih_isom_ink_def;

const ih_isom_ink_def *ih__isom_ink(ih_isom_ink ink);
/* RGB of an ink (0..1): r = (1 - c)(1 - k), g = (1 - m)(1 - k), b = (1 - y)(1 - k), the
 * conversion Mapper writes beside the CMYK (src/map/isom.c). */
void ih__isom_ink_rgb(ih_isom_ink ink, double rgb[3]);

typedef enum ih_isom_part_kind {
  IH_PART_FILL,      /* area: filled, holes left out (even-odd) */
  IH_PART_LINE,      /* line or area outline: width; dash/gap when dash > 0 */
  IH_PART_STRIPES,   /* area: lines of width, spacing apart (centre to centre), along
                        magnetic north (ISOM: "north-oriented") */
  IH_PART_DOTS,      /* area: dots of diameter size in a grid of spacing, turned 45 deg */
  IH_PART_TAGS,      /* line: tags of width, from the centre line to size beyond the
                        line's edge (line_width the line's), every spacing, one at each
                        end, on the right of the drawing direction */
  IH_PART_DOT,       /* point: a filled disc of diameter size */
  IH_PART_ELLIPSE,   /* point: a filled ellipse size x size2 (across x along the axis) */
  IH_PART_U,         /* point: a semicircle of outer width size, line width, opening up */
  IH_PART_V,         /* point: an open V of width size, height size2, line width */
  IH_PART_SLOPE      /* point: a line of width from the origin size along the axis */
} ih_isom_part_kind;

typedef struct ih_isom_part {
  ih_isom_part_kind kind;
  ih_isom_ink ink;
  double width;       /* line width, mm */
  double size, size2; /* see the kinds, mm */
  double spacing;     /* mm */
  double dash, gap;   /* dashed lines, mm */
  double line_width;  /* IH_PART_TAGS: the width of the line the tags hang from */
} ih_isom_part;

#define IH_ISOM_PARTS_MAX 3

typedef struct ih_isom_style {
  const char *code;
  size_t nparts;
  ih_isom_part parts[IH_ISOM_PARTS_MAX];
} ih_isom_style;

/* The style of an ISOM code, or NULL when the table has none. */
const ih_isom_style *ih__isom_style(const char *code);
/* What a code the table lacks is drawn with (a symbol of a user's set, a layer added
 * later): black 0.10 mm lines and outlines, point: a black dot 0.3 mm, so that nothing of
 * the map is left out of the picture. */
const ih_isom_style *ih__isom_style_fallback(int point);
/* The whole table (for tests, and the page's /api/styles). */
size_t ih__isom_styles(const ih_isom_style **out);

/* The scales ISOM 2017-2 defines and the factor of the symbols' millimetres at each: 1 at
 * 1:15000, 1.5 at 1:10000 (every dimension 150 %). The one place of that factor: the
 * .omap symbol set (src/map/isom.c), the picture (src/pipeline/map_render.c) and the
 * page (/api/styles "scales", web/app.js) take it from here. */
typedef struct ih_isom_scale {
  unsigned scale;
  double factor;
} ih_isom_scale;
size_t ih__isom_scales(const ih_isom_scale **out);
/* The factor at a scale (above), 0 when ISOM defines no such scale. */
double ih__isom_symbol_factor(unsigned scale);
/* The turn of an area pattern from magnetic north, degrees clockwise: 45 for the dot grid
 * (IH_PART_DOTS), 0 for the stripes (along magnetic north) and everything else. The
 * picture and the page (/api/styles "turn_deg" of a pattern part) both draw with it. */
double ih__isom_pattern_turn_deg(ih_isom_part_kind kind);

#endif
