/* src/map/map_internal.h: what the map writer's files share: the symbol set as XML text
 * fragments (one per <color> and per <symbol>, ready to be written verbatim), and a small
 * growable string used to build them. */
#ifndef IH_MAP_INTERNAL_H
#define IH_MAP_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>

#include "isohyp/omap.h"

typedef struct ih_sbuf {
  char *s;
  size_t len, cap;
  int failed; /* an allocation failed: s is incomplete */
} ih_sbuf;

void ih__sbuf_free(ih_sbuf *b);
void ih__sbuf_add(ih_sbuf *b, const char *text);
void ih__sbuf_addf(ih_sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Take the string out of b (the caller frees it); NULL when an allocation failed. */
char *ih__sbuf_take(ih_sbuf *b);

/* A number as Mapper writes it with a given precision: %.*f with trailing zeros (and a
 * trailing point) removed; "-0" becomes "0". out must hold 64 bytes. */
void ih__format_fixed(double v, int precision, char *out);

typedef struct ih_symbol_entry {
  char *code, *name;
  ih_symbol_type type;
  int id;
  int rotatable;
  char *xml; /* the complete <symbol> element */
} ih_symbol_entry;

struct ih_symbol_set {
  char *name;
  char *set_id; /* the <symbols id="..."> attribute, or NULL */
  unsigned scale;
  size_t ncolors;
  char **colors; /* complete <color> elements */
  size_t nsymbols;
  ih_symbol_entry *symbols;
};

/* An empty set to be filled (name copied); NULL when out of memory. */
ih_symbol_set *ih__symbol_set_new(const char *name, const char *set_id, unsigned scale);
/* Append a colour / symbol; the set takes ownership of xml (freed on failure too). */
ih_status ih__symbol_set_add_color(ih_symbol_set *set, char *xml, ih_error *err);
ih_status ih__symbol_set_add_symbol(ih_symbol_set *set, const char *code, const char *name,
                                    ih_symbol_type type, int id, int rotatable, char *xml,
                                    ih_error *err);

#endif
