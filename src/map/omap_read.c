/* src/map/omap_read.c: an OpenOrienteering Mapper file (XML format, as src/map/omap_write.c
 * writes it and Mapper 0.9 saves it) parsed into a libxml2 tree, with the helpers its two
 * readers share (src/map/omap_read.h): the scorer's contours (src/contour/contour_read.c)
 * and the layer refresh of `isohyp map --layers` (src/pipeline/map_refresh.c). libxml2
 * does the XML; what is here is the safe parse and the georeferencing as Mapper writes it
 * (the <georeferencing> element of xml_file_format.cpp / georeferencing.cpp, read for the
 * format). */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/globals.h>
#include <libxml/parser.h>
#include <libxml/xmlerror.h>

#include "map/omap_read.h"

int ih__xml_attr_text(xmlNodePtr n, const char *name, char *buf, size_t size) {
  xmlAttrPtr a = xmlHasProp(n, (const xmlChar *)name);
  size_t len = 0;
  buf[0] = '\0';
  if (!a || a->type != XML_ATTRIBUTE_NODE) return 0;
  for (xmlNodePtr t = a->children; t; t = t->next) {
    if (t->type != XML_TEXT_NODE || !t->content) continue;
    size_t k = strlen((const char *)t->content);
    if (k > size - 1 - len) k = size - 1 - len;
    memcpy(buf + len, t->content, k);
    len += k;
  }
  buf[len] = '\0';
  return 1;
}

double ih__xml_attr_d(xmlNodePtr n, const char *name, double fallback) {
  char v[128];
  return ih__xml_attr_text(n, name, v, sizeof v) ? strtod(v, NULL) : fallback;
}

long ih__xml_attr_l(xmlNodePtr n, const char *name, long lo, long hi, long fallback) {
  double d = ih__xml_attr_d(n, name, NAN);
  return d >= (double)lo && d <= (double)hi ? (long)d : fallback;
}

int ih__xml_is(xmlNodePtr n, const char *name) {
  return n && n->type == XML_ELEMENT_NODE && !strcmp((const char *)n->name, name);
}

xmlNodePtr ih__xml_find(xmlNodePtr first, const char *name) {
  if (!first) return NULL;
  xmlNodePtr top = first->parent, n = first;
  while (n) {
    if (n->type == XML_ELEMENT_NODE) {
      if (!strcmp((const char *)n->name, name)) return n;
      if (n->children) {
        n = n->children;
        continue;
      }
    }
    while (!n->next) {
      n = n->parent;
      if (!n || n == top) return NULL;
    }
    n = n->next;
  }
  return NULL;
}

char *ih__xml_text(xmlNodePtr n) {
  size_t len = 0;
  for (xmlNodePtr t = n->children; t; t = t->next)
    if ((t->type == XML_TEXT_NODE || t->type == XML_CDATA_SECTION_NODE) && t->content)
      len += strlen((const char *)t->content);
  char *s = malloc(len + 1), *p = s;
  if (!s) return NULL;
  for (xmlNodePtr t = n->children; t; t = t->next)
    if ((t->type == XML_TEXT_NODE || t->type == XML_CDATA_SECTION_NODE) && t->content) {
      size_t k = strlen((const char *)t->content);
      memcpy(p, t->content, k);
      p += k;
    }
  *p = '\0';
  return s;
}

static void silent(void *ctx, const char *fmt, ...) {
  (void)ctx;
  (void)fmt;
}

ih_status ih__omap_parse(const char *path, const char *data, size_t size, xmlDocPtr *out, ih_error *err) {
  const int options = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING;
  *out = NULL;
  if (data && size > INT_MAX)
    return ih_fail(err, IH_ERR_FORMAT, "%s: too large for an .omap file (%zu bytes)", path, size);
  /* encoding and I/O errors go to the generic handler whatever the options: silenced for
   * this parse (the handler is per thread) */
  xmlGenericErrorFunc saved = xmlGenericError;
  void *saved_ctx = xmlGenericErrorContext;
  xmlSetGenericErrorFunc(NULL, silent);
  xmlResetLastError();
  xmlDocPtr doc = data ? xmlReadMemory(data, (int)size, path, NULL, options) : xmlReadFile(path, NULL, options);
  xmlSetGenericErrorFunc(saved_ctx, saved);
  if (!doc) {
    const xmlError *e = xmlGetLastError();
    size_t k = e && e->message ? strlen(e->message) : 0;
    while (k > 0 && e->message[k - 1] == '\n') k--;
    return ih_fail(err, IH_ERR_FORMAT, "%s: not a readable .omap (XML) file%s%.*s", path, k ? ": " : "",
                   (int)(k > 200 ? 200 : k), k ? e->message : "");
  }
  *out = doc;
  return IH_OK;
}

ih_status ih__omap_georef(xmlDocPtr doc, const char *path, ih_georef *g, ih_error *err) {
  xmlNodePtr root = xmlDocGetRootElement(doc);
  xmlNodePtr geo = ih__xml_find(root, "georeferencing");
  xmlNodePtr ref = geo ? ih__xml_find(geo->children, "ref_point") : NULL;
  memset(g, 0, sizeof *g);
  if (!geo || !ref) return ih_fail(err, IH_ERR_FORMAT, "%s: the map has no projected georeferencing", path);
  g->scale = (unsigned)ih__xml_attr_l(geo, "scale", 1, 100000000, 15000);
  g->combined_scale_factor = ih__xml_attr_d(geo, "grid_scale_factor", 1.0);
  g->auxiliary_scale_factor = ih__xml_attr_d(geo, "auxiliary_scale_factor", 1.0);
  g->declination = ih__xml_attr_d(geo, "declination", 0.0);
  g->grivation = ih__xml_attr_d(geo, "grivation", 0.0);
  g->ref_x = ih__xml_attr_d(ref, "x", 0);
  g->ref_y = ih__xml_attr_d(ref, "y", 0);
  xmlNodePtr crs = ih__xml_find(geo->children, "projected_crs");
  char id[32];
  if (crs && ih__xml_attr_text(crs, "id", id, sizeof id) && !strcmp(id, "EPSG")) {
    xmlNodePtr par = ih__xml_find(crs->children, "parameter");
    char *t = par ? ih__xml_text(par) : NULL;
    if (t) {
      char *end;
      long v = strtol(t, &end, 10);
      if (end != t && v > 0 && v < INT_MAX) g->epsg = (int)v;
    }
    free(t);
  }
  return IH_OK;
}

size_t ih__omap_coords(const char *text, ih_map_vertex **v, size_t *cap) {
  size_t n = 0;
  const char *p = text;
  while (*p) {
    char *end;
    double x = strtod(p, &end);
    if (end == p) break;
    p = end;
    double y = strtod(p, &end);
    if (end == p) break;
    p = end;
    long f = 0;
    while (*p == ' ') p++;
    if (*p != ';' && *p) f = strtol(p, &end, 10), p = end;
    while (*p && *p != ';') p++;
    if (*p == ';') p++;
    if (n == *cap) {
      size_t nc = *cap ? 2 * *cap : 256;
      ih_map_vertex *nv = realloc(*v, nc * sizeof *nv);
      if (!nv) return (size_t)-1;
      *v = nv;
      *cap = nc;
    }
    (*v)[n++] = (ih_map_vertex){x, y, (unsigned)f};
  }
  return n;
}
