/* tests/unit/test_omap.c: map objects (src/map/map.c), symbol sets (src/map/isom.c,
 * src/map/symbol_set.c) and the .omap writer (src/map/omap_write.c).
 *
 * As a unit test it checks, reading the written files back with libxml2 (an XML parser
 * independent of the writer's code path):
 *   - validation of objects: curve structure, finite coordinates, closing of rings,
 *     holes only after rings; the part-end flags;
 *   - the written coordinates: every vertex equals the georeferencing transform of its
 *     ground point rounded half up, with Mapper's flags (1 curve start, 16 part end, 18
 *     closing vertex); symbol ids by code; rotations of rotatable points only;
 *   - the built-in ISOM set at 1:10000 is the 1:15000 one with every dimension x1.5;
 *   - a user's set (Mapper's ISOM 2017-2 1:15000 file in ../shared/data/omap): every colour
 *     and symbol element is in the output unchanged (compared node by node after parsing
 *     both files), objects refer to the ids of the user's symbols;
 *   - refusals: unknown code, a point with a line symbol, an open line with an area symbol,
 *     coordinates beyond Mapper's range, missing / malformed symbol files; no output file
 *     (nor temporary file) is left behind after a refused write.
 *
 * With "--samples DIR" it writes the sample maps that tests/map/test_omap_mapper.sh opens in
 * Mapper and tests/map/test_isom_symbols.sh compares with Mapper's symbol sets:
 *   sweref_15000.omap  EPSG:3006, 1:15000, built-in symbols
 *   utm32_10000.omap   EPSG:25832, 1:10000, built-in symbols
 *   paftus_15000.omap  EPSG:2271 (US survey feet), 1:15000, built-in symbols
 *   usersym_15000.omap EPSG:25832, 1:15000, Mapper's ISOM 2017-2 set as the user's set
 * Each uses every symbol of the built-in set at least once: contours with Bezier curves,
 * closed rings with holes, rotated points. */
#define _DEFAULT_SOURCE
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "base/ih_base.h"
#include "check.h"
#include "isohyp/omap.h"

static const double KAPPA = 0.5522847498;

/* ---- the sample content (ground metres times unit, around the centre) ---- */

typedef struct ctx {
  ih_map *m;
  double cx, cy, u; /* centre and CRS units per metre */
  int ok;
} ctx;

static ih_map_vertex V(ctx *c, double x, double y, unsigned f) {
  return (ih_map_vertex){c->cx + x * c->u, c->cy + y * c->u, f};
}

/* A circle of radius r around (x, y) as four Bezier arcs, closed on its first vertex. */
static size_t circle(ctx *c, double x, double y, double r, ih_map_vertex *v) {
  const double k = KAPPA * r;
  const double px[4] = {r, 0, -r, 0}, py[4] = {0, r, 0, -r};
  size_t n = 0;
  for (int i = 0; i < 4; i++) {
    int j = (i + 1) % 4;
    /* tangent at point i is perpendicular to its radius */
    double tx = -py[i] / r, ty = px[i] / r, sx = -py[j] / r, sy = px[j] / r;
    v[n++] = V(c, x + px[i], y + py[i], IH_MAP_CURVE_START);
    v[n++] = V(c, x + px[i] + k * tx, y + py[i] + k * ty, 0);
    v[n++] = V(c, x + px[j] - k * sx, y + py[j] - k * sy, 0);
  }
  v[n++] = V(c, x + r, y, 0);
  return n;
}

static void rect(ctx *c, double x0, double y0, double x1, double y1, ih_map_vertex *v) {
  v[0] = V(c, x0, y0, 0);
  v[1] = V(c, x1, y0, 0);
  v[2] = V(c, x1, y1, 0);
  v[3] = V(c, x0, y1, 0); /* left open: the map closes it */
}

static void ok(ctx *c, ih_status st, const ih_error *err) {
  if (st) {
    fprintf(stderr, "sample: %s\n", err->message);
    c->ok = 0;
  }
}

static void sample_content(ctx *c) {
  ih_error err = {0};
  ih_map_vertex v[64];
  size_t n;
  /* vegetation and open land (drawn below everything by colour priority) */
  rect(c, -300, 150, -150, 280, v);
  ok(c, ih_map_add_ring(c->m, "401", v, 4, &err), &err);
  rect(c, -140, 150, 0, 280, v);
  ok(c, ih_map_add_ring(c->m, "403", v, 4, &err), &err);
  rect(c, 10, 150, 150, 280, v);
  ok(c, ih_map_add_ring(c->m, "405", v, 4, &err), &err);
  rect(c, 160, 150, 300, 280, v);
  ok(c, ih_map_add_ring(c->m, "406", v, 4, &err), &err);
  rect(c, 200, 190, 260, 240, v); /* a hole: a clearing */
  ok(c, ih_map_add_hole(c->m, v, 4, &err), &err);
  rect(c, -300, -280, -150, -150, v);
  ok(c, ih_map_add_ring(c->m, "408", v, 4, &err), &err);
  rect(c, -140, -280, 0, -150, v);
  ok(c, ih_map_add_ring(c->m, "410", v, 4, &err), &err);
  /* water: a lake with an island (Bezier island), a shallow pond */
  rect(c, 10, -280, 150, -150, v);
  ok(c, ih_map_add_ring(c->m, "301", v, 4, &err), &err);
  n = circle(c, 80, -215, 30, v);
  ok(c, ih_map_add_hole(c->m, v, n, &err), &err);
  n = circle(c, 230, -215, 50, v);
  ok(c, ih_map_add_ring(c->m, "302", v, n, &err), &err);

  /* a knoll: closed contour rings as Bezier circles, an index contour */
  n = circle(c, 0, 0, 60, v);
  ok(c, ih_map_add_ring(c->m, "101", v, n, &err), &err);
  n = circle(c, 0, 0, 100, v);
  ok(c, ih_map_add_ring(c->m, "102", v, n, &err), &err);
  /* an open contour: polyline with a Bezier stretch in the middle */
  ih_map_vertex line[] = {V(c, -290, -120, 0),  V(c, -240, -100, IH_MAP_CURVE_START),
                          V(c, -200, -60, 0),   V(c, -160, -140, 0),
                          V(c, -120, -110, 0),  V(c, -60, -130, 0)};
  ok(c, ih_map_add_line(c->m, "101", line, 6, &err), &err);
  /* a form line: one Bezier arc */
  ih_map_vertex form[] = {V(c, 120, 30, IH_MAP_CURVE_START), V(c, 140, 80, 0), V(c, 200, 90, 0),
                          V(c, 240, 40, 0)};
  ok(c, ih_map_add_line(c->m, "103", form, 4, &err), &err);
  /* slope lines pointing downhill: outwards from the knoll (east), and south off the
   * form line */
  ok(c, ih_map_add_point(c->m, "101.1", c->cx + 60 * c->u, c->cy, 0.0, &err), &err);
  ok(c, ih_map_add_point(c->m, "101.1", c->cx, c->cy - 60 * c->u, -IH_PI / 2, &err), &err);
  ok(c, ih_map_add_point(c->m, "103.1", c->cx + 240 * c->u, c->cy + 40 * c->u, -IH_PI / 2, &err), &err);
  /* point features */
  ok(c, ih_map_add_point(c->m, "109", c->cx, c->cy, 0, &err), &err);
  ok(c, ih_map_add_point(c->m, "110", c->cx + 200 * c->u, c->cy - 60 * c->u, IH_PI / 6, &err), &err);
  ok(c, ih_map_add_point(c->m, "110", c->cx + 230 * c->u, c->cy - 60 * c->u, IH_PI / 2, &err), &err);
  ok(c, ih_map_add_point(c->m, "111", c->cx - 200 * c->u, c->cy + 40 * c->u, 0, &err), &err);
  ok(c, ih_map_add_point(c->m, "112", c->cx - 160 * c->u, c->cy + 40 * c->u, 0, &err), &err);
  /* cliffs */
  ih_map_vertex cl[] = {V(c, 150, -40, 0), V(c, 220, -20, 0), V(c, 280, -60, 0)};
  ok(c, ih_map_add_line(c->m, "201", cl, 3, &err), &err);
  ih_map_vertex cl2[] = {V(c, 150, 120, 0), V(c, 280, 110, 0)};
  ok(c, ih_map_add_line(c->m, "202", cl2, 2, &err), &err);
}

static int write_sample(const char *dir, const char *name, int epsg, double cx, double cy,
                        double unit, double h, unsigned scale, const ih_symbol_set *set,
                        const ih_wmm_model *wmm) {
  ih_error err = {0};
  ih_georef g;
  ih_georef_params p = {.scale = scale, .epsg = epsg, .center_x = cx, .center_y = cy,
                        .height_m = h, .decimal_year = 2026.5, .wmm = wmm};
  if (ih_georef_compute(&p, &g, &err)) {
    fprintf(stderr, "%s: %s\n", name, err.message);
    return 0;
  }
  ctx c = {NULL, cx, cy, unit, 1};
  if (ih_map_new(&c.m, &err)) return 0;
  sample_content(&c);
  char path[2048];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  ih_omap_options opt = {.georef = &g, .symbols = set, .notes = "isohyp test map: every ISOM symbol isohyp emits"};
  int good = c.ok;
  if (good && ih_omap_write(path, c.m, &opt, &err)) {
    fprintf(stderr, "%s: %s\n", path, err.message);
    good = 0;
  }
  if (good)
    printf("%s EPSG:%d 1:%u grivation %.2f combined %.6f convergence %.6f\n", path, epsg, scale,
           g.grivation, g.combined_scale_factor, g.convergence);
  ih_map_free(c.m);
  return good;
}

static int samples(const char *dir) {
  const char *shared = check_shared();
  char path[1024];
  snprintf(path, sizeof path, "%s/data/wmm/WMM2025.COF", shared);
  ih_error err = {0};
  ih_wmm_model *wmm = NULL;
  ih_symbol_set *s15 = NULL, *s10 = NULL, *user = NULL;
  int good = ih_wmm_load(path, &wmm, &err) == IH_OK;
  good = good && ih_symbol_set_isom2017(15000, &s15, &err) == IH_OK;
  good = good && ih_symbol_set_isom2017(10000, &s10, &err) == IH_OK;
  snprintf(path, sizeof path, "%s/data/omap/mapper_ISOM_2017-2_15000.omap", shared);
  good = good && ih_symbol_set_load(path, &user, &err) == IH_OK;
  if (!good) fprintf(stderr, "samples: %s\n", err.message);
  const double ftus = 3937.0 / 1200.0;
  good = good && write_sample(dir, "sweref_15000.omap", 3006, 674000, 6580000, 1, 35, 15000, s15, wmm);
  good = good && write_sample(dir, "utm32_10000.omap", 25832, 696713.26, 5347482.34, 1, 500, 10000, s10, wmm);
  good = good && write_sample(dir, "paftus_15000.omap", 2271, 2420000, 265000, ftus, 300, 15000, s15, wmm);
  good = good && write_sample(dir, "usersym_15000.omap", 25832, 696713.26, 5347482.34, 1, 500, 15000, user, wmm);
  ih_symbol_set_free(s15);
  ih_symbol_set_free(s10);
  ih_symbol_set_free(user);
  ih_wmm_free(wmm);
  return good ? 0 : 1;
}

/* ---- reading back ---- */

static xmlNode *find_elem(xmlNode *n, const char *name) {
  for (; n; n = n->next) {
    if (n->type == XML_ELEMENT_NODE && !strcmp((const char *)n->name, name)) return n;
    xmlNode *c = find_elem(n->children, name);
    if (c) return c;
  }
  return NULL;
}

static int count_children(xmlNode *parent, const char *name) {
  int k = 0;
  for (xmlNode *n = parent ? parent->children : NULL; n; n = n->next)
    k += n->type == XML_ELEMENT_NODE && !strcmp((const char *)n->name, name);
  return k;
}

static char *prop(xmlNode *n, const char *name) { return (char *)xmlGetProp(n, (const xmlChar *)name); }

typedef struct rcoord {
  long x, y;
  unsigned f;
} rcoord;

/* Parse "x y f;x y;..." */
static size_t parse_coords(const char *t, rcoord *out, size_t max) {
  size_t n = 0;
  while (t && *t && n < max) {
    char *e;
    long x = strtol(t, &e, 10);
    if (e == t) break;
    long y = strtol(e, &e, 10);
    unsigned f = 0;
    while (*e == ' ') e++;
    if (*e != ';') f = (unsigned)strtoul(e, &e, 10);
    if (*e != ';') break;
    out[n++] = (rcoord){x, y, f};
    t = e + 1;
  }
  return n;
}

static ih_georef test_georef(unsigned scale) {
  ih_georef g = {0};
  g.scale = scale;
  g.epsg = 3006;
  g.ref_x = 674000;
  g.ref_y = 6580000;
  g.ref_lat = 59.3;
  g.ref_lon = 18.1;
  g.grivation = 4.21;
  g.declination = 6.5;
  g.combined_scale_factor = 0.999731;
  g.auxiliary_scale_factor = 0.999994;
  return g;
}

static void test_objects(void) {
  ih_map *m;
  ih_error err = {0};
  CHECK(ih_map_new(&m, &err) == IH_OK);
  ih_map_vertex bad1[] = {{0, 0, IH_MAP_CURVE_START}, {1, 0, 0}, {2, 0, 0}};
  CHECK(ih_map_add_line(m, "101", bad1, 3, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "curve") != NULL);
  ih_map_vertex bad2[] = {{0, 0, IH_MAP_CURVE_START}, {1, 0, IH_MAP_CURVE_START}, {2, 0, 0}, {3, 0, 0}};
  CHECK(ih_map_add_line(m, "101", bad2, 4, &err) == IH_ERR_ARG);
  ih_map_vertex bad3[] = {{0, 0, 0}, {NAN, 0, 0}};
  CHECK(ih_map_add_line(m, "101", bad3, 2, &err) == IH_ERR_ARG);
  ih_map_vertex one[] = {{0, 0, 0}};
  CHECK(ih_map_add_line(m, "101", one, 1, &err) == IH_ERR_ARG);
  ih_map_vertex flat[] = {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}};
  CHECK(ih_map_add_ring(m, "401", flat, 3, &err) == IH_ERR_ARG);
  CHECK(ih_map_add_hole(m, flat, 3, &err) == IH_ERR_ARG); /* no ring yet */
  CHECK(ih_map_add_point(m, "", 0, 0, 0, &err) == IH_ERR_ARG);
  CHECK(ih_map_add_point(m, "0123456789abcdef", 0, 0, 0, &err) == IH_ERR_ARG);
  CHECK(m->count == 0);

  /* a curve followed by a straight segment; part end on the last vertex */
  ih_map_vertex good[] = {{0, 0, IH_MAP_CURVE_START}, {1, 1, 0}, {2, 1, 0}, {3, 0, 0}, {4, 0, 0}};
  CHECK(ih_map_add_line(m, "101", good, 5, &err) == IH_OK);
  CHECK(m->count == 1 && m->objects[0].nvertices == 5);
  CHECK(m->objects[0].vertices[0].flags == IH_MAP_CURVE_START);
  CHECK(m->objects[0].vertices[3].flags == 0);
  CHECK(m->objects[0].vertices[4].flags == IH_MAP_PART_END);
  /* a ring gets its closing vertex; an already closed one does not */
  ih_map_vertex sq[] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  CHECK(ih_map_add_ring(m, "401", sq, 4, &err) == IH_OK);
  CHECK(m->objects[1].nvertices == 5);
  CHECK(m->objects[1].vertices[4].x == 0 && m->objects[1].vertices[4].y == 0);
  CHECK(m->objects[1].vertices[4].flags == IH_MAP_PART_END);
  ih_map_vertex hole[] = {{2, 2, 0}, {4, 2, 0}, {4, 4, 0}, {2, 2, 0}};
  CHECK(ih_map_add_hole(m, hole, 4, &err) == IH_OK);
  CHECK(m->objects[1].nvertices == 9);
  CHECK(m->objects[1].vertices[8].flags == IH_MAP_PART_END);
  CHECK(ih_map_add_point(m, "109", 5, 5, 0, &err) == IH_OK);
  CHECK(ih_map_add_hole(m, hole, 4, &err) == IH_ERR_ARG); /* last object is a point */
  CHECK(m->count == 3);
  ih_map_free(m);
}

static void test_builtin_sets(void) {
  ih_symbol_set *s15, *s10, *bad = NULL;
  ih_error err = {0};
  CHECK(ih_symbol_set_isom2017(15000, &s15, &err) == IH_OK);
  CHECK(ih_symbol_set_isom2017(10000, &s10, &err) == IH_OK);
  CHECK(ih_symbol_set_isom2017(4000, &bad, &err) == IH_ERR_UNSUPPORTED);
  CHECK(bad == NULL);
  const char *codes[] = {"101", "101.1", "102", "103", "103.1", "109", "110", "111", "112", "201",
                         "202", "301", "302", "401", "403", "405", "406", "408", "410", "402",
                         "404", "407", "409", "521", "204", "205", "601", "304", "305", "306",
                         "502", "503", "504", "505", "506", "507", "508", "509", "510", "511", "516", "101.2"};
  CHECK(ih_symbol_set_count(s15) == sizeof codes / sizeof codes[0]);
  for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++) {
    ih_symbol_info a, b;
    CHECK_MSG(ih_symbol_set_find(s15, codes[i], &a, &err) == IH_OK, "%s", codes[i]);
    CHECK(ih_symbol_set_find(s10, codes[i], &b, &err) == IH_OK);
    CHECK(a.id == (int)i && b.id == (int)i && a.type == b.type);
  }
  ih_symbol_info x;
  CHECK(ih_symbol_set_find(s15, "999", &x, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "999") != NULL);
  CHECK(ih_symbol_set_scale(s15) == 15000 && ih_symbol_set_scale(s10) == 10000);
  ih_symbol_set_free(s15);
  ih_symbol_set_free(s10);
}

/* Collect every integer attribute value in document order under the <symbols> element
 * (line widths, radii, lengths) and the coordinates of elements, to compare the sets. */
static void collect_dims(xmlNode *n, long *out, size_t *k, size_t max) {
  static const char *const DIMS[] = {"line_width", "minimum_length", "segment_length", "end_length",
                                     "dash_length", "break_length", "inner_radius", NULL};
  for (; n; n = n->next) {
    if (n->type != XML_ELEMENT_NODE) continue;
    for (int i = 0; DIMS[i]; i++) {
      char *v = prop(n, DIMS[i]);
      if (v && *k < max) out[(*k)++] = strtol(v, NULL, 10);
      xmlFree(v);
    }
    if (!strcmp((const char *)n->name, "coords")) {
      xmlChar *t = xmlNodeGetContent(n);
      rcoord c[64];
      size_t nc = parse_coords((const char *)t, c, 64);
      for (size_t i = 0; i < nc && *k + 2 <= max; i++) {
        out[(*k)++] = c[i].x;
        out[(*k)++] = c[i].y;
      }
      xmlFree(t);
    }
    collect_dims(n->children, out, k, max);
  }
}

static void test_write(const char *dir, const char *shared) {
  ih_error err = {0};
  ih_symbol_set *s15, *s10;
  CHECK(ih_symbol_set_isom2017(15000, &s15, &err) == IH_OK);
  CHECK(ih_symbol_set_isom2017(10000, &s10, &err) == IH_OK);
  ih_georef g = test_georef(15000);
  ih_map *m;
  CHECK(ih_map_new(&m, &err) == IH_OK);
  ih_map_vertex line[] = {{674010.1, 6580020.2, IH_MAP_CURVE_START},
                          {674030.7, 6580041.9, 0},
                          {674050.3, 6580012.4, 0},
                          {674070.0, 6580000.0, 0},
                          {674090.5, 6579990.5, 0}};
  CHECK(ih_map_add_line(m, "101", line, 5, &err) == IH_OK);
  ih_map_vertex sq[] = {{673900, 6579900, 0}, {673950, 6579900, 0}, {673950, 6579950, 0}};
  CHECK(ih_map_add_ring(m, "406", sq, 3, &err) == IH_OK);
  CHECK(ih_map_add_point(m, "110", 674000, 6580000, 0.3, &err) == IH_OK);
  CHECK(ih_map_add_point(m, "109", 674001, 6580001, 0.3, &err) == IH_OK); /* not rotatable */
  char path[1024];
  snprintf(path, sizeof path, "%s/unit.omap", dir);
  ih_omap_options opt = {.georef = &g, .symbols = s15, .notes = "notes <&> \"quoted\""};
  CHECK_MSG(ih_omap_write(path, m, &opt, &err) == IH_OK, "%s", err.message);

  xmlDoc *doc = xmlReadFile(path, NULL, XML_PARSE_NONET);
  CHECK(doc != NULL);
  if (doc) {
    xmlNode *root = xmlDocGetRootElement(doc);
    CHECK(!strcmp((const char *)root->name, "map"));
    CHECK(root->ns && !strcmp((const char *)root->ns->href, "http://openorienteering.org/apps/mapper/xml/v2"));
    char *ver = prop(root, "version");
    CHECK(ver && !strcmp(ver, "9"));
    xmlFree(ver);
    xmlChar *notes = xmlNodeGetContent(find_elem(root->children, "notes"));
    CHECK(notes && !strcmp((const char *)notes, "notes <&> \"quoted\""));
    xmlFree(notes);
    xmlNode *geo = find_elem(root->children, "georeferencing");
    char *a = prop(geo, "grivation"), *b = prop(geo, "grid_scale_factor"), *sc = prop(geo, "scale");
    CHECK(a && !strcmp(a, "4.21"));
    CHECK(b && !strcmp(b, "0.999731"));
    CHECK(sc && !strcmp(sc, "15000"));
    xmlFree(a);
    xmlFree(b);
    xmlFree(sc);
    xmlNode *spec = find_elem(find_elem(root->children, "projected_crs"), "spec");
    xmlChar *st = xmlNodeGetContent(spec);
    CHECK(st && !strcmp((const char *)st, "+init=epsg:3006"));
    xmlFree(st);
    CHECK(count_children(find_elem(root->children, "colors"), "color") == 15);
    CHECK(count_children(find_elem(root->children, "symbols"), "symbol") == 42);
    xmlNode *objs = find_elem(root->children, "objects");
    CHECK(count_children(objs, "object") == 4);
    int k = 0;
    for (xmlNode *o = objs ? objs->children : NULL; o; o = o->next) {
      if (o->type != XML_ELEMENT_NODE) continue;
      const ih_map_object *mo = &m->objects[k];
      char *type = prop(o, "type"), *sym = prop(o, "symbol"), *rot = prop(o, "rotation");
      ih_symbol_info si;
      CHECK(ih_symbol_set_find(s15, mo->code, &si, NULL) == IH_OK);
      CHECK(type && atoi(type) == (mo->geometry == IH_MAP_POINT ? 0 : 1));
      CHECK(sym && atoi(sym) == si.id);
      if (!strcmp(mo->code, "110")) {
        char want[32];
        snprintf(want, sizeof want, "%.6g", 0.3 + 4.21 * IH_PI / 180 - IH_PI / 2);
        CHECK_MSG(rot && !strcmp(rot, want), "rotation %s, want %s", rot ? rot : "(none)", want);
      } else {
        CHECK(rot == NULL);
      }
      xmlNode *co = find_elem(o->children, "coords");
      xmlChar *t = xmlNodeGetContent(co);
      rcoord c[16];
      size_t nc = parse_coords((const char *)t, c, 16);
      CHECK(nc == mo->nvertices);
      char *cnt = prop(co, "count");
      CHECK(cnt && (size_t)atoi(cnt) == nc);
      for (size_t i = 0; i < nc && i < mo->nvertices; i++) {
        double px, py;
        ih_georef_to_paper(&g, mo->vertices[i].x, mo->vertices[i].y, &px, &py);
        CHECK(c[i].x == (long)floor(px + 0.5) && c[i].y == (long)floor(py + 0.5));
        unsigned want = 0;
        if (mo->geometry == IH_MAP_LINE) want = i == 0 ? 1u : i == nc - 1 ? 16u : 0u;
        if (mo->geometry == IH_MAP_RING) want = i == nc - 1 ? 18u : 0u;
        CHECK_MSG(c[i].f == want, "object %d vertex %zu flags %u want %u", k, i, c[i].f, want);
      }
      xmlFree(t);
      xmlFree(cnt);
      xmlFree(type);
      xmlFree(sym);
      xmlFree(rot);
      k++;
    }
    xmlFreeDoc(doc);
  }

  /* 1:10000: every dimension of every symbol is 1.5 times that at 1:15000 */
  ih_georef g10 = test_georef(10000);
  char path10[1024];
  snprintf(path10, sizeof path10, "%s/unit10.omap", dir);
  ih_omap_options opt10 = {.georef = &g10, .symbols = s10};
  CHECK(ih_omap_write(path10, m, &opt10, &err) == IH_OK);
  xmlDoc *d15 = xmlReadFile(path, NULL, XML_PARSE_NONET), *d10 = xmlReadFile(path10, NULL, XML_PARSE_NONET);
  CHECK(d15 && d10);
  if (d15 && d10) {
    long a[4096], b[4096];
    size_t na = 0, nb = 0;
    collect_dims(find_elem(xmlDocGetRootElement(d15)->children, "symbols")->children, a, &na, 4096);
    collect_dims(find_elem(xmlDocGetRootElement(d10)->children, "symbols")->children, b, &nb, 4096);
    CHECK(na == nb && na > 100);
    int bad = 0, scaled = 0;
    for (size_t i = 0; i < na && i < nb; i++) {
      /* the unused defaults (4000, 1000) stay; dimensions scale, within the rounding of
       * both values to whole micrometres */
      if (a[i] == b[i] && (a[i] == 4000 || a[i] == 1000 || a[i] == 0)) continue;
      scaled++;
      if (labs(b[i] * 2 - a[i] * 3) > 3) bad++;
    }
    CHECK_MSG(bad == 0, "%d of %d dimensions are not scaled by 1.5", bad, scaled);
    CHECK_MSG(scaled > 60, "%d scaled dimensions", scaled);
    /* spot checks: the contour is 0.14 / 0.21 mm, the index contour 0.25 / 0.375 mm */
    CHECK(a[0] == 140 && b[0] == 210);
  }
  xmlFreeDoc(d15);
  xmlFreeDoc(d10);

  /* refusals leave nothing behind */
  snprintf(path, sizeof path, "%s/refused.omap", dir);
  CHECK(ih_map_add_point(m, "999", 674000, 6580000, 0, &err) == IH_OK);
  CHECK(ih_omap_write(path, m, &opt, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "999") != NULL && strstr(err.message, "object 4") != NULL);
  m->count--;
  free(m->objects[m->count].vertices);
  CHECK(ih_map_add_point(m, "101", 674000, 6580000, 0, &err) == IH_OK); /* point, line symbol */
  CHECK(ih_omap_write(path, m, &opt, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "point") != NULL);
  m->count--;
  free(m->objects[m->count].vertices);
  CHECK(ih_map_add_line(m, "401", line, 5, &err) == IH_OK); /* open line, area symbol */
  CHECK(ih_omap_write(path, m, &opt, &err) == IH_ERR_ARG);
  m->count--;
  free(m->objects[m->count].vertices);
  CHECK(ih_map_add_point(m, "109", 674000 + 4e7, 6580000, 0, &err) == IH_OK); /* 2667 m of paper */
  CHECK(ih_omap_write(path, m, &opt, &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "range") != NULL);
  CHECK(access(path, F_OK) != 0);
  DIR *dd = opendir(dir);
  int tmp_left = 0;
  for (struct dirent *e; dd && (e = readdir(dd));) tmp_left += strstr(e->d_name, ".tmp.") != NULL;
  if (dd) closedir(dd);
  CHECK(tmp_left == 0);
  snprintf(path, sizeof path, "%s/no/such/dir/x.omap", dir);
  m->count--;
  free(m->objects[m->count].vertices);
  CHECK(ih_omap_write(path, m, &opt, &err) == IH_ERR_IO);

  /* a user's set: colours and symbols verbatim */
  char user[1024];
  snprintf(user, sizeof user, "%s/data/omap/mapper_ISOM_2017-2_15000.omap", shared);
  ih_symbol_set *us = NULL;
  CHECK_MSG(ih_symbol_set_load(user, &us, &err) == IH_OK, "%s", err.message);
  if (us) {
    CHECK(ih_symbol_set_scale(us) == 15000);
    CHECK(ih_symbol_set_count(us) == 191);
    ih_symbol_info si;
    CHECK(ih_symbol_set_find(us, "410", &si, &err) == IH_OK && si.id == 93 && si.type == IH_SYMBOL_AREA);
    CHECK(ih_symbol_set_find(us, "110", &si, &err) == IH_OK && si.rotatable);
    snprintf(path, sizeof path, "%s/user.omap", dir);
    ih_omap_options uo = {.georef = &g, .symbols = us, .notes = NULL};
    CHECK_MSG(ih_omap_write(path, m, &uo, &err) == IH_OK, "%s", err.message);
    xmlDoc *in = xmlReadFile(user, NULL, XML_PARSE_NONET), *out = xmlReadFile(path, NULL, XML_PARSE_NONET);
    CHECK(in && out);
    if (in && out) {
      const char *blocks[] = {"colors", "symbols"};
      for (int bi = 0; bi < 2; bi++) {
        xmlNode *a = find_elem(xmlDocGetRootElement(in)->children, blocks[bi]);
        xmlNode *b = find_elem(xmlDocGetRootElement(out)->children, blocks[bi]);
        int same = 1, count = 0;
        xmlNode *x = a->children, *y = b->children;
        for (;;) {
          while (x && x->type != XML_ELEMENT_NODE) x = x->next;
          while (y && y->type != XML_ELEMENT_NODE) y = y->next;
          if (!x || !y) {
            same = same && !x && !y;
            break;
          }
          xmlBuffer *bx = xmlBufferCreate(), *by = xmlBufferCreate();
          xmlNodeDump(bx, in, x, 0, 0);
          xmlNodeDump(by, out, y, 0, 0);
          same = same && !strcmp((const char *)xmlBufferContent(bx), (const char *)xmlBufferContent(by));
          xmlBufferFree(bx);
          xmlBufferFree(by);
          count++;
          x = x->next;
          y = y->next;
        }
        CHECK_MSG(same && count > 30, "%s: differ (%d compared)", blocks[bi], count);
      }
      /* the objects refer to the user's ids: 101 -> 0, 406 -> 86, 110 -> 16, 109 -> 15 */
      xmlNode *objs = find_elem(xmlDocGetRootElement(out)->children, "objects");
      const int want[] = {0, 86, 16, 15};
      int k = 0;
      for (xmlNode *o = objs->children; o; o = o->next) {
        if (o->type != XML_ELEMENT_NODE) continue;
        char *sym = prop(o, "symbol");
        CHECK(k < 4 && sym && atoi(sym) == want[k]);
        xmlFree(sym);
        k++;
      }
    }
    xmlFreeDoc(in);
    xmlFreeDoc(out);
    ih_symbol_set_free(us);
  }
  /* broken symbol files */
  ih_symbol_set *none = NULL;
  snprintf(path, sizeof path, "%s/missing.omap", dir);
  CHECK(ih_symbol_set_load(path, &none, &err) == IH_ERR_IO);
  CHECK(strstr(err.message, "missing.omap") != NULL);
  snprintf(path, sizeof path, "%s/garbage.omap", dir);
  FILE *f = fopen(path, "w");
  fputs("<map xmlns=\"http://openorienteering.org/apps/mapper/xml/v2\"><colors>", f);
  fclose(f);
  CHECK(ih_symbol_set_load(path, &none, &err) == IH_ERR_FORMAT);
  CHECK(strstr(err.message, "garbage.omap") != NULL);
  f = fopen(path, "w");
  fputs("<svg xmlns=\"http://www.w3.org/2000/svg\"/>", f);
  fclose(f);
  CHECK(ih_symbol_set_load(path, &none, &err) == IH_ERR_FORMAT);
  f = fopen(path, "w");
  fputs("<map xmlns=\"http://openorienteering.org/apps/mapper/xml/v2\"><colors count=\"0\"/>"
        "<symbols count=\"0\"/></map>", f);
  fclose(f);
  CHECK(ih_symbol_set_load(path, &none, &err) == IH_ERR_FORMAT);
  CHECK(none == NULL);

  ih_map_free(m);
  ih_symbol_set_free(s15);
  ih_symbol_set_free(s10);
}

static void remove_tree(const char *dir) {
  DIR *d = opendir(dir);
  char p[2048];
  for (struct dirent *e; d && (e = readdir(d));) {
    if (e->d_name[0] == '.') continue;
    snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
    unlink(p);
  }
  if (d) closedir(d);
  rmdir(dir);
}

int main(int argc, char **argv) {
  if (argc == 3 && !strcmp(argv[1], "--samples")) return samples(argv[2]);
  const char *shared = check_shared();
  char dir[] = "/tmp/ih_test_omap.XXXXXX";
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    return 1;
  }
  test_objects();
  test_builtin_sets();
  test_write(dir, shared);
  remove_tree(dir);
  return check_summary();
}
