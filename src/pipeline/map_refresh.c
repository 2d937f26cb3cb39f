/* src/pipeline/map_refresh.c: `isohyp map --layers LIST` on an existing map: the objects
 * of the named layers are regenerated, every other object of the map is kept as it is,
 * node for node (src/pipeline/map_refresh.h). The point is the mapper's workflow: open the
 * map in OpenOrienteering Mapper, edit it (move a contour, draw a path by hand), then
 * refresh one layer (the vegetation with other thresholds) without losing the edits.
 *
 * Which layer a symbol is in is the one table of src/map/isom_layers.c (by ISOM code, so a
 * map re-saved by Mapper, whose symbol ids are its own, is read the same). An object of a
 * symbol in no layer (drawn by hand with a symbol no stage writes) or in a layer not named
 * is kept. The map's georeferencing must be the run's (scale, CRS, reference point): a
 * refresh from other data would put the new objects elsewhere, and is refused (the
 * message says which of them differs; nothing is written). Reprojecting the kept objects
 * to another CRS or scale is not done: ISOM's symbols are sized for one scale, and a
 * mapper's hand-drawn objects would move under their feet.
 *
 * The side outputs follow the objects: the run writes the templates of the refreshed
 * layers again (src/pipeline/map_templates.c) and the merge links any the map does not
 * link yet; --geojson merges the same way (src/pipeline/map_refresh_geojson.c).
 *
 * Mapper's XML format (version 9, as src/map/omap_write.c writes it) is edited as a
 * libxml2 tree: the new objects are the ones ih_omap_write wrote for the same map, copied
 * with their symbol attribute changed to the map's id of their code. For the picture
 * (--png) the merged map's objects are read back to ground coordinates (the inverse of
 * src/geo/georef.c's transform, as src/contour/contour_read.c reads contours). Written
 * here: no library edits Mapper files; libxml2 does the XML. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/tree.h>
#include <libxml/xmlsave.h>

#include "isohyp/omap.h"
#include "map/omap_read.h"
#include "pipeline/map_refresh.h"

typedef struct sym {
  long id;
  char code[IH_MAP_CODE_MAX];
} sym;

typedef struct symtab {
  sym *s;
  size_t n;
} symtab;

static ih_status read_symbols(xmlNodePtr root, const char *path, symtab *t, ih_error *err) {
  xmlNodePtr syms = ih__xml_find(root->children, "symbols");
  t->s = NULL;
  t->n = 0;
  if (!syms) return ih_fail(err, IH_ERR_FORMAT, "%s: the map has no <symbols>", path);
  size_t cap = 0;
  for (xmlNodePtr n = syms->children; n; n = n->next) {
    if (!ih__xml_is(n, "symbol")) continue;
    if (t->n == cap) {
      cap = cap ? 2 * cap : 64;
      sym *ns = realloc(t->s, cap * sizeof *ns);
      if (!ns) {
        free(t->s);
        t->s = NULL;
        return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
      }
      t->s = ns;
    }
    sym *e = &t->s[t->n];
    e->id = ih__xml_attr_l(n, "id", 0, 1L << 30, -1);
    if (!ih__xml_attr_text(n, "code", e->code, sizeof e->code)) e->code[0] = '\0';
    if (e->id >= 0) t->n++;
  }
  return IH_OK;
}

static const char *code_of(const symtab *t, long id) {
  for (size_t k = 0; k < t->n; k++)
    if (t->s[k].id == id) return t->s[k].code;
  return NULL;
}

static long id_of(const symtab *t, const char *code) {
  for (size_t k = 0; k < t->n; k++)
    if (!strcmp(t->s[k].code, code)) return t->s[k].id;
  return -1;
}

/* The <objects> element of a <part>. */
static xmlNodePtr part_objects(xmlNodePtr part) {
  for (xmlNodePtr n = part->children; n; n = n->next)
    if (ih__xml_is(n, "objects")) return n;
  return NULL;
}

static xmlNodePtr map_parts(xmlDocPtr doc) {
  xmlNodePtr root = xmlDocGetRootElement(doc);
  return root ? ih__xml_find(root->children, "parts") : NULL;
}

ih_status ih__map_refresh_open(const char *path, ih__map_refresh *r, ih_error *err) {
  memset(r, 0, sizeof *r);
  r->path = path;
  ih_status st = ih__omap_parse(path, NULL, 0, &r->doc, err);
  if (st) return ih_error_prefix(err, "--layers: the existing map: ");
  xmlNodePtr root = xmlDocGetRootElement(r->doc);
  if (!ih__xml_is(root, "map")) {
    st = ih_fail(err, IH_ERR_FORMAT, "--layers: the existing map %s is not an OpenOrienteering Mapper "
                 "map (its root element is not <map>)", path);
    goto fail;
  }
  if ((st = ih__omap_georef(r->doc, path, &r->g, err))) goto fail;
  if (r->g.epsg <= 0) {
    st = ih_fail(err, IH_ERR_FORMAT, "--layers: the existing map %s has no EPSG code in its "
                 "georeferencing, so the new layers cannot be placed in it", path);
    goto fail;
  }
  symtab t;
  if ((st = read_symbols(root, path, &t, err))) goto fail;
  free(t.s);
  xmlNodePtr parts = map_parts(r->doc);
  int any = 0;
  for (xmlNodePtr p = parts ? parts->children : NULL; p; p = p->next) any |= ih__xml_is(p, "part") && part_objects(p);
  if (!any) {
    st = ih_fail(err, IH_ERR_FORMAT, "--layers: the existing map %s has no <parts> with <objects>", path);
    goto fail;
  }
  return IH_OK;
fail:
  ih__map_refresh_close(r);
  return st;
}

void ih__map_refresh_close(ih__map_refresh *r) {
  if (r && r->doc) xmlFreeDoc(r->doc);
  if (r) r->doc = NULL;
}

ih_status ih__map_refresh_georef(const ih__map_refresh *r, ih_georef *g, ih_error *err) {
  const ih_georef *e = &r->g;
  /* the reference point: written with 6 decimals; a millimetre is far below any change
   * of data that would move it (the map's centre) */
  if (e->scale != g->scale || e->epsg != g->epsg || fabs(e->ref_x - g->ref_x) > 1e-3 ||
      fabs(e->ref_y - g->ref_y) > 1e-3 || fabs(e->combined_scale_factor - g->combined_scale_factor) > 1.5e-6)
    return ih_fail(err, IH_ERR_ARG,
                   "--layers: the existing map %s is georeferenced otherwise than this run (%s; map: 1:%u, "
                   "EPSG:%d, reference point %.3f %.3f, scale factor %.6f; run: 1:%u, EPSG:%d, %.3f %.3f, "
                   "%.6f): the same inputs, area, CRS and scale are needed to refresh its layers; "
                   "nothing was written", r->path,
                   e->scale != g->scale   ? "another scale: a refresh does not rescale a map"
                   : e->epsg != g->epsg   ? "another CRS: a refresh does not reproject a map"
                                          : "another reference point or scale factor: other inputs or area",
                   e->scale, e->epsg, e->ref_x, e->ref_y,
                   e->combined_scale_factor, g->scale, g->epsg, g->ref_x, g->ref_y, g->combined_scale_factor);
  g->declination = e->declination;
  g->grivation = e->grivation;
  return IH_OK;
}

static int blank(xmlNodePtr n) {
  if (!n || n->type != XML_TEXT_NODE) return 0;
  for (const xmlChar *c = n->content; c && *c; c++)
    if (*c != ' ' && *c != '\n' && *c != '\t' && *c != '\r') return 0;
  return 1;
}

/* Every element of a copied subtree in the map's namespace (the copy would otherwise
 * declare it again on each object). */
static void adopt_ns(xmlNodePtr n, xmlNsPtr ns) {
  for (; n; n = n->next) {
    if (n->type != XML_ELEMENT_NODE) continue;
    n->ns = ns;
    if (n->nsDef) {
      xmlFreeNsList(n->nsDef);
      n->nsDef = NULL;
    }
    adopt_ns(n->children, ns);
  }
}

static void recount(xmlNodePtr parts) {
  for (xmlNodePtr p = parts->children; p; p = p->next) {
    xmlNodePtr objs = ih__xml_is(p, "part") ? part_objects(p) : NULL;
    if (!objs) continue;
    size_t n = 0;
    for (xmlNodePtr o = objs->children; o; o = o->next) n += ih__xml_is(o, "object");
    char num[32];
    snprintf(num, sizeof num, "%zu", n);
    xmlSetProp(objs, (const xmlChar *)"count", (const xmlChar *)num);
  }
}

/* The file a <template> links: its name attribute, else the last part of its path. */
static int template_name(xmlNodePtr t, char *buf, size_t size) {
  char p[4096];
  if (ih__xml_attr_text(t, "name", buf, size) && *buf) return 1;
  if (!ih__xml_attr_text(t, "path", p, sizeof p)) return 0;
  const char *slash = strrchr(p, '/');
  snprintf(buf, size, "%s", slash ? slash + 1 : p);
  return 1;
}

/* The templates of the fresh map (the ones this run wrote) that the map does not link yet
 * (by file name: a map re-saved by Mapper has its own paths), linked at the end of its
 * template list, with a reference in its view as the fresh map has it. A map with no
 * <templates> at all (none that Mapper wrote) is left as it is. */
static ih_status link_templates(xmlDocPtr doc, xmlDocPtr fresh, size_t *linked, ih_error *err) {
  xmlNodePtr froot = xmlDocGetRootElement(fresh), root = xmlDocGetRootElement(doc);
  xmlNodePtr ft = froot ? ih__xml_find(froot->children, "templates") : NULL;
  xmlNodePtr mt = root ? ih__xml_find(root->children, "templates") : NULL;
  if (!ft || !mt) return IH_OK;
  xmlNodePtr fview = ih__xml_find(froot->children, "map_view"), view = ih__xml_find(root->children, "map_view");
  xmlNodePtr frefs = fview ? ih__xml_find(fview->children, "templates") : NULL;
  xmlNodePtr refs = view ? ih__xml_find(view->children, "templates") : NULL;
  size_t n = 0, fk = 0;
  xmlNodePtr defaults = NULL;
  for (xmlNodePtr t = mt->children; t; t = t->next) {
    n += ih__xml_is(t, "template");
    if (!defaults && ih__xml_is(t, "defaults")) defaults = t;
  }
  for (xmlNodePtr f = ft->children; f; f = f->next) {
    if (!ih__xml_is(f, "template")) continue;
    size_t this_k = fk++;
    char name[4096], other[4096];
    if (!template_name(f, name, sizeof name)) continue;
    int have = 0;
    for (xmlNodePtr t = mt->children; t && !have; t = t->next)
      have = ih__xml_is(t, "template") && template_name(t, other, sizeof other) && !strcmp(name, other);
    if (have) continue;
    xmlNodePtr copy = xmlDocCopyNode(f, doc, 1), nl = xmlNewDocText(doc, (const xmlChar *)"\n");
    if (!copy || !nl) {
      xmlFreeNode(copy);
      xmlFreeNode(nl);
      return ih_fail(err, IH_ERR_NOMEM, "out of memory");
    }
    adopt_ns(copy, mt->ns);
    if (defaults) {
      xmlAddPrevSibling(defaults, copy);
      xmlAddPrevSibling(defaults, nl);
    } else {
      xmlAddChild(mt, nl);
      xmlAddChild(mt, copy);
    }
    char num[32];
    snprintf(num, sizeof num, "%zu", n);
    if (refs) { /* its view as the fresh map's: the k-th reference there */
      xmlNodePtr fref = NULL;
      size_t q = 0;
      for (xmlNodePtr e = frefs ? frefs->children : NULL; e && !fref; e = e->next)
        if (ih__xml_is(e, "ref") && q++ == this_k) fref = e;
      xmlNodePtr ref = fref ? xmlDocCopyNode(fref, doc, 1) : xmlNewDocNode(doc, NULL, (const xmlChar *)"ref", NULL);
      if (!ref) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
      adopt_ns(ref, refs->ns);
      xmlSetProp(ref, (const xmlChar *)"template", (const xmlChar *)num);
      xmlAddChild(refs, ref);
    }
    n++;
    ++*linked;
  }
  char num[32];
  snprintf(num, sizeof num, "%zu", n);
  xmlSetProp(mt, (const xmlChar *)"count", (const xmlChar *)num);
  if (refs) {
    size_t nr = 0;
    for (xmlNodePtr e = refs->children; e; e = e->next) nr += ih__xml_is(e, "ref");
    snprintf(num, sizeof num, "%zu", nr);
    xmlSetProp(refs, (const xmlChar *)"count", (const xmlChar *)num);
  }
  return IH_OK;
}

ih_status ih__map_refresh_merge(ih__map_refresh *r, const char *fresh_path, unsigned layers,
                                const char *out_path, ih__map_refresh_stats *stats, ih_error *err) {
  ih__map_refresh_stats zs = {0};
  if (!stats) stats = &zs;
  memset(stats, 0, sizeof *stats);
  xmlDocPtr fresh = NULL;
  symtab ts = {0}, fs = {0};
  xmlNodePtr marker[IH_MAP_LAYER_COUNT] = {0};
  ih_status st;
  xmlNodePtr root = xmlDocGetRootElement(r->doc);
  if ((st = read_symbols(root, r->path, &ts, err))) goto out;
  if ((st = ih__omap_parse(fresh_path, NULL, 0, &fresh, err))) goto out;
  if ((st = read_symbols(xmlDocGetRootElement(fresh), fresh_path, &fs, err))) goto out;
  /* the named layers' objects out; the first of each replaced by a marker */
  xmlNodePtr parts = map_parts(r->doc), first_objs = NULL;
  for (xmlNodePtr p = parts->children; p; p = p->next) {
    xmlNodePtr objs = ih__xml_is(p, "part") ? part_objects(p) : NULL;
    if (!objs) continue;
    if (!first_objs) first_objs = objs;
    xmlNodePtr next;
    for (xmlNodePtr ob = objs->children; ob; ob = next) {
      next = ob->next;
      if (!ih__xml_is(ob, "object")) continue;
      const char *code = code_of(&ts, ih__xml_attr_l(ob, "symbol", -1, 1L << 30, -2));
      int layer = code ? ih_map_layer_of(code) : -1;
      if (layer < 0 || !(layers & (1u << layer))) {
        stats->kept++;
        continue;
      }
      if (blank(next)) { /* the line break after it goes with it */
        xmlNodePtr ws = next;
        next = ws->next;
        xmlUnlinkNode(ws);
        xmlFreeNode(ws);
      }
      if (!marker[layer]) {
        marker[layer] = xmlNewDocNode(r->doc, NULL, (const xmlChar *)"isohyp-marker", NULL);
        if (!marker[layer]) {
          st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
          goto out;
        }
        xmlReplaceNode(ob, marker[layer]);
      } else {
        xmlUnlinkNode(ob);
      }
      xmlFreeNode(ob);
      stats->removed++;
    }
  }
  /* the new objects in */
  xmlNodePtr fparts = map_parts(fresh);
  for (xmlNodePtr p = fparts ? fparts->children : NULL; p; p = p->next) {
    xmlNodePtr objs = ih__xml_is(p, "part") ? part_objects(p) : NULL;
    for (xmlNodePtr ob = objs ? objs->children : NULL; ob; ob = ob->next) {
      if (!ih__xml_is(ob, "object")) continue;
      const char *code = code_of(&fs, ih__xml_attr_l(ob, "symbol", -1, 1L << 30, -2));
      int layer = code ? ih_map_layer_of(code) : -1;
      if (layer < 0 || !(layers & (1u << layer))) continue;
      long id = id_of(&ts, code);
      if (id < 0) {
        st = ih_fail(err, IH_ERR_FORMAT, "--layers: the existing map %s has no symbol %s, which its "
                     "%s layer needs: add it in Mapper (Symbols > Import) or make the map anew",
                     r->path, code, ih_map_layer_name(layer));
        goto out;
      }
      xmlNodePtr copy = xmlDocCopyNode(ob, r->doc, 1);
      xmlNodePtr nl = xmlNewDocText(r->doc, (const xmlChar *)"\n");
      if (!copy || !nl) {
        xmlFreeNode(copy);
        xmlFreeNode(nl);
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
        goto out;
      }
      adopt_ns(copy, first_objs->ns);
      char num[32];
      snprintf(num, sizeof num, "%ld", id);
      xmlSetProp(copy, (const xmlChar *)"symbol", (const xmlChar *)num);
      if (marker[layer]) {
        xmlAddPrevSibling(marker[layer], copy);
        xmlAddPrevSibling(marker[layer], nl);
      } else {
        xmlAddChild(first_objs, copy);
        xmlAddChild(first_objs, nl);
      }
      stats->added++;
    }
  }
  recount(parts);
  if ((st = link_templates(r->doc, fresh, &stats->templates_linked, err))) goto out;
  xmlFreeDoc(fresh);
  fresh = NULL;
  /* write: the markers out first (the tree stays the map's) */
  for (int k = 0; k < IH_MAP_LAYER_COUNT; k++)
    if (marker[k]) {
      xmlUnlinkNode(marker[k]);
      xmlFreeNode(marker[k]);
      marker[k] = NULL;
    }
  if (xmlSaveFileEnc(out_path, r->doc, "UTF-8") < 0)
    st = ih_fail(err, IH_ERR_IO, "%s: writing the refreshed map failed", out_path);
out: /* after an error the markers are still in the tree, and go with it */
  if (fresh) xmlFreeDoc(fresh);
  free(ts.s);
  free(fs.s);
  return st;
}

ih_status ih__map_refresh_objects(const ih__map_refresh *r, ih_map **out, size_t *skipped, ih_error *err) {
  *out = NULL;
  *skipped = 0;
  symtab t;
  ih_status st = read_symbols(xmlDocGetRootElement(r->doc), r->path, &t, err);
  if (st) return st;
  ih_map *map = NULL;
  if ((st = ih_map_new(&map, err))) {
    free(t.s);
    return st;
  }
  const double DEG = 3.14159265358979323846 / 180.0;
  ih_map_vertex *v = NULL;
  size_t cap = 0;
  xmlNodePtr parts = map_parts(r->doc);
  for (xmlNodePtr p = parts ? parts->children : NULL; p && !st; p = p->next) {
    xmlNodePtr objs = ih__xml_is(p, "part") ? part_objects(p) : NULL;
    for (xmlNodePtr ob = objs ? objs->children : NULL; ob && !st; ob = ob->next) {
      if (!ih__xml_is(ob, "object")) continue;
      long type = ih__xml_attr_l(ob, "type", 0, 16, -1);
      const char *code = code_of(&t, ih__xml_attr_l(ob, "symbol", -1, 1L << 30, -2));
      xmlNodePtr coords = NULL;
      for (xmlNodePtr c = ob->children; c && !coords; c = c->next)
        if (ih__xml_is(c, "coords")) coords = c;
      if ((type != 0 && type != 1) || !code || !*code || !coords) {
        ++*skipped;
        continue;
      }
      char *text = ih__xml_text(coords);
      size_t n = text ? ih__omap_coords(text, &v, &cap) : (size_t)-1;
      free(text);
      if (n == (size_t)-1) {
        st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
        break;
      }
      for (size_t k = 0; k < n; k++) {
        double gx, gy;
        ih_georef_to_ground(&r->g, v[k].x, v[k].y, &gx, &gy);
        v[k].x = gx;
        v[k].y = gy;
      }
      ih_error e2 = {0};
      int bad = 0;
      if (type == 0) {
        double rot = ih__xml_attr_d(ob, "rotation", 0.0); /* ih_georef_paper_rotation, inverted */
        bad = n < 1 || ih_map_add_point(map, code, v[0].x, v[0].y, rot - r->g.grivation * DEG + 1.5707963267948966, &e2);
      } else {
        size_t a = 0, part = 0;
        int ring = 0;
        while (a < n && !bad) {
          size_t b = a;
          while (b < n && !(v[b].flags & IH_MAP_PART_END)) b++;
          if (b == n) b = n - 1;
          int closed = (v[b].flags & 2u) != 0; /* Mapper's ClosePoint */
          for (size_t k = a; k <= b; k++) v[k].flags &= IH_MAP_CURVE_START | IH_MAP_DASH_POINT;
          v[b].flags &= ~IH_MAP_CURVE_START;
          if (part == 0) ring = closed;
          ih_status s2 = part > 0 && ring && closed ? ih_map_add_hole(map, v + a, b - a + 1, &e2)
                         : closed                  ? ih_map_add_ring(map, code, v + a, b - a + 1, &e2)
                                                   : ih_map_add_line(map, code, v + a, b - a + 1, &e2);
          bad = s2 != IH_OK;
          if (s2 == IH_ERR_NOMEM) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
          a = b + 1;
          part++;
        }
      }
      if (bad) ++*skipped;
    }
  }
  free(v);
  free(t.s);
  if (st) {
    ih_map_free(map);
    return st;
  }
  *out = map;
  return IH_OK;
}
