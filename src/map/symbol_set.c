/* src/map/symbol_set.c: symbol sets (see include/isohyp/omap.h) and reading a user's set
 * from an OpenOrienteering Mapper file.
 *
 * A set is kept as the XML text of each <color> and <symbol> element. For a user's file
 * these are the elements exactly as libxml2 serialises them from the parsed file (the
 * brief is "copy verbatim"): the whole colour table and the whole symbol list, because
 * Mapper's symbols refer to colours by their position and combined symbols refer to other
 * symbols by id, so a subset would need renumbering; keeping everything also hands the
 * mapper the complete set for further work. The file is parsed with libxml2 (Debian's
 * libxml2), without network access and without expanding entities.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "map/map_internal.h"

/* ---- strings ---- */

void ih__sbuf_free(ih_sbuf *b) {
  free(b->s);
  *b = (ih_sbuf){0};
}

static int sbuf_reserve(ih_sbuf *b, size_t more) {
  if (b->failed) return 0;
  if (b->len + more + 1 <= b->cap) return 1;
  size_t cap = b->cap ? b->cap : 256;
  while (cap < b->len + more + 1) cap *= 2;
  char *s = realloc(b->s, cap);
  if (!s) {
    b->failed = 1;
    return 0;
  }
  b->s = s;
  b->cap = cap;
  return 1;
}

void ih__sbuf_add(ih_sbuf *b, const char *text) {
  size_t n = strlen(text);
  if (!sbuf_reserve(b, n)) return;
  memcpy(b->s + b->len, text, n + 1);
  b->len += n;
}

void ih__sbuf_addf(ih_sbuf *b, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (n < 0 || !sbuf_reserve(b, (size_t)n)) {
    b->failed = 1;
    return;
  }
  va_start(ap, fmt);
  vsnprintf(b->s + b->len, (size_t)n + 1, fmt, ap);
  va_end(ap);
  b->len += (size_t)n;
}

char *ih__sbuf_take(ih_sbuf *b) {
  if (b->failed || !b->s) {
    ih__sbuf_free(b);
    return NULL;
  }
  char *s = b->s;
  *b = (ih_sbuf){0};
  return s;
}

void ih__format_fixed(double v, int precision, char *out) {
  snprintf(out, 64, "%.*f", precision, v);
  char *dot = strchr(out, '.');
  if (dot) {
    char *end = out + strlen(out) - 1;
    while (end > dot && *end == '0') *end-- = '\0';
    if (end == dot) *end = '\0';
  }
  if (!strcmp(out, "-0")) strcpy(out, "0");
}

/* ---- the set ---- */

static char *dup_str(const char *s) {
  if (!s) s = "";
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

ih_symbol_set *ih__symbol_set_new(const char *name, const char *set_id, unsigned scale) {
  ih_symbol_set *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->name = dup_str(name);
  s->set_id = set_id ? dup_str(set_id) : NULL;
  s->scale = scale;
  if (!s->name || (set_id && !s->set_id)) {
    ih_symbol_set_free(s);
    return NULL;
  }
  return s;
}

void ih_symbol_set_free(ih_symbol_set *set) {
  if (!set) return;
  for (size_t i = 0; i < set->ncolors; i++) free(set->colors[i]);
  for (size_t i = 0; i < set->nsymbols; i++) {
    free(set->symbols[i].code);
    free(set->symbols[i].name);
    free(set->symbols[i].xml);
  }
  free(set->colors);
  free(set->symbols);
  free(set->name);
  free(set->set_id);
  free(set);
}

ih_status ih__symbol_set_add_color(ih_symbol_set *set, char *xml, ih_error *err) {
  char **c = xml ? realloc(set->colors, (set->ncolors + 1) * sizeof *c) : NULL;
  if (!c) {
    free(xml);
    return ih_fail(err, IH_ERR_NOMEM, "symbol set %s: out of memory", set->name);
  }
  set->colors = c;
  c[set->ncolors++] = xml;
  return IH_OK;
}

ih_status ih__symbol_set_add_symbol(ih_symbol_set *set, const char *code, const char *name,
                                    ih_symbol_type type, int id, int rotatable, char *xml,
                                    ih_error *err) {
  ih_symbol_entry e = {dup_str(code), dup_str(name), type, id, rotatable, xml};
  ih_symbol_entry *s = NULL;
  if (e.code && e.name && xml) s = realloc(set->symbols, (set->nsymbols + 1) * sizeof *s);
  if (!s) {
    free(e.code);
    free(e.name);
    free(xml);
    return ih_fail(err, IH_ERR_NOMEM, "symbol set %s: out of memory", set->name);
  }
  set->symbols = s;
  s[set->nsymbols++] = e;
  return IH_OK;
}

const char *ih_symbol_set_name(const ih_symbol_set *set) { return set->name; }
unsigned ih_symbol_set_scale(const ih_symbol_set *set) { return set->scale; }
size_t ih_symbol_set_count(const ih_symbol_set *set) { return set->nsymbols; }

static ih_symbol_info info_of(const ih_symbol_entry *e) {
  return (ih_symbol_info){e->code, e->name, e->type, e->id, e->rotatable};
}

ih_symbol_info ih_symbol_set_symbol(const ih_symbol_set *set, size_t i) {
  return info_of(&set->symbols[i]);
}

ih_status ih_symbol_set_find(const ih_symbol_set *set, const char *code, ih_symbol_info *out,
                             ih_error *err) {
  for (size_t i = 0; i < set->nsymbols; i++)
    if (!strcmp(set->symbols[i].code, code)) {
      *out = info_of(&set->symbols[i]);
      return IH_OK;
    }
  return ih_fail(err, IH_ERR_ARG, "symbol set %s has no symbol with code %s", set->name, code);
}

/* ---- loading a Mapper file ---- */

static const char *MAPPER_NS = "http://openorienteering.org/apps/mapper/xml/v2";

static int is_elem(const xmlNode *n, const char *name) {
  return n->type == XML_ELEMENT_NODE && !strcmp((const char *)n->name, name) && n->ns &&
         n->ns->href && !strcmp((const char *)n->ns->href, MAPPER_NS);
}

/* First child element called name (direct child only). */
static xmlNode *child(xmlNode *parent, const char *name) {
  for (xmlNode *n = parent ? parent->children : NULL; n; n = n->next)
    if (is_elem(n, name)) return n;
  return NULL;
}

/* The element serialised as libxml2 writes it; NULL when out of memory. */
static char *dump(xmlDoc *doc, xmlNode *node) {
  xmlBuffer *buf = xmlBufferCreate();
  if (!buf) return NULL;
  char *s = NULL;
  if (xmlNodeDump(buf, doc, node, 0, 0) >= 0) s = dup_str((const char *)xmlBufferContent(buf));
  xmlBufferFree(buf);
  return s;
}

static int attr_int(xmlNode *n, const char *name, int *out) {
  xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
  if (!v) return 0;
  char *end;
  long x = strtol((const char *)v, &end, 10);
  int ok = end != (char *)v && *end == '\0' && x >= -2147483647L && x <= 2147483647L;
  if (ok) *out = (int)x;
  xmlFree(v);
  return ok;
}

static ih_status load_doc(const char *path, xmlDoc *doc, ih_symbol_set **out, ih_error *err) {
  xmlNode *root = xmlDocGetRootElement(doc);
  if (!root || !is_elem(root, "map"))
    return ih_fail(err, IH_ERR_FORMAT, "%s: not an OpenOrienteering Mapper file (root is not <map> in %s)",
                   path, MAPPER_NS);
  unsigned scale = 0;
  xmlNode *georef = child(root, "georeferencing");
  int sc;
  if (georef && attr_int(georef, "scale", &sc) && sc > 0) scale = (unsigned)sc;
  xmlNode *colors = child(root, "colors");
  /* symbols may sit inside a <barrier> (format 6 and later) */
  xmlNode *symbols = child(root, "symbols");
  for (xmlNode *n = root->children; n && !symbols; n = n->next)
    if (is_elem(n, "barrier")) symbols = child(n, "symbols");
  if (!colors || !symbols)
    return ih_fail(err, IH_ERR_FORMAT, "%s: no <%s> element", path, colors ? "symbols" : "colors");

  const char *base = strrchr(path, '/');
  base = base ? base + 1 : path;
  xmlChar *set_id = xmlGetProp(symbols, (const xmlChar *)"id");
  ih_symbol_set *set = ih__symbol_set_new(base, (const char *)set_id, scale);
  xmlFree(set_id);
  if (!set) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);

  ih_status st = IH_OK;
  for (xmlNode *n = colors->children; n && !st; n = n->next)
    if (is_elem(n, "color")) st = ih__symbol_set_add_color(set, dump(doc, n), err);
  for (xmlNode *n = symbols->children; n && !st; n = n->next) {
    if (!is_elem(n, "symbol")) continue;
    int type, id;
    if (!attr_int(n, "type", &type) || !attr_int(n, "id", &id)) {
      st = ih_fail(err, IH_ERR_FORMAT, "%s:%ld: <symbol> without a numeric type and id", path,
                   (long)xmlGetLineNo(n));
      break;
    }
    xmlChar *code = xmlGetProp(n, (const xmlChar *)"code");
    xmlChar *name = xmlGetProp(n, (const xmlChar *)"name");
    int rot = 0;
    xmlNode *ps = child(n, "point_symbol");
    if (ps) {
      xmlChar *r = xmlGetProp(ps, (const xmlChar *)"rotatable");
      rot = r && !strcmp((const char *)r, "true");
      xmlFree(r);
    }
    st = ih__symbol_set_add_symbol(set, code ? (const char *)code : "", name ? (const char *)name : "",
                                   (ih_symbol_type)type, id, rot, dump(doc, n), err);
    xmlFree(code);
    xmlFree(name);
  }
  if (!st && (set->ncolors == 0 || set->nsymbols == 0))
    st = ih_fail(err, IH_ERR_FORMAT, "%s: no %s", path, set->ncolors ? "symbols" : "colours");
  if (st) {
    if (st == IH_ERR_NOMEM) ih_error_prefix(err, "%s: ", path);
    ih_symbol_set_free(set);
    return st;
  }
  *out = set;
  return IH_OK;
}

ih_status ih_symbol_set_load(const char *path, ih_symbol_set **out, ih_error *err) {
  xmlInitParser();
  FILE *f = fopen(path, "rb");
  if (!f) return ih_fail(err, IH_ERR_IO, "%s: cannot open", path);
  fclose(f);
  xmlParserCtxt *ctxt = xmlNewParserCtxt();
  if (!ctxt) return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  xmlDoc *doc = xmlCtxtReadFile(ctxt, path, NULL, XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  ih_status st;
  if (!doc) {
    const xmlError *e = xmlCtxtGetLastError(ctxt);
    st = ih_fail(err, IH_ERR_FORMAT, "%s:%d: not well-formed XML: %s", path, e ? e->line : 0,
                 e && e->message ? e->message : "parse error");
    /* libxml2's messages end with a newline */
    if (err) {
      size_t n = strlen(err->message);
      if (n && err->message[n - 1] == '\n') err->message[n - 1] = '\0';
    }
  } else {
    st = load_doc(path, doc, out, err);
    xmlFreeDoc(doc);
  }
  xmlFreeParserCtxt(ctxt);
  return st;
}
