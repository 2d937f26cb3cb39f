/* src/server/json.h: a small JSON writer and a small, strict, bounded JSON parser for the
 * server's request bodies (RFC 8259).
 *
 * Why not a library: the server needs ~300 lines of JSON and a parser whose limits
 * (depth, size, number of values) and strictness (no duplicate keys, no comments, no
 * trailing commas, valid UTF-8, no lone surrogates, no NaN/Infinity) are ours to state
 * and fuzz (fuzz/fuzz_json.c). Debian's json-c and jansson accept duplicate keys and
 * have no value-count limit.
 *
 * Writer: json_w appends to a growing buffer it owns; commas and colons are placed by
 * the writer. A non-finite number is refused: it fails the document (w->failed), as NaN
 * and infinities are not JSON and must not pass for a value. Strings must be UTF-8; control
 * characters, '"' and '\' are escaped, and so are U+2028/U+2029 (for JavaScript), and
 * '<' so that the text can sit inside HTML. On allocation failure or misuse (a value
 * where a key is due, too deep) the writer sets w->failed and ignores the rest.
 *
 * Parser: json_parse() reads the whole text into a json_doc (one allocation for the
 * values, one for the strings, freed by json_doc_free). Values are nodes addressed by
 * index; the root is node 0. Object members keep their order; keys are unique.
 */
#ifndef IH_SERVER_JSON_H
#define IH_SERVER_JSON_H

#include <stddef.h>
#include <stdint.h>

/* ---- writer ---- */

#define JSON_W_MAX_DEPTH 64

typedef struct json_w {
  char *buf;    /* NUL-terminated text; owned, free with json_w_free or take with json_w_take */
  size_t len, cap;
  int failed;   /* allocation failure or misuse */
  int depth;
  unsigned char count[JSON_W_MAX_DEPTH]; /* values written at each level (saturating) */
  unsigned char in_object[JSON_W_MAX_DEPTH];
  int after_key; /* a key was written, its value is due */
} json_w;

void json_w_init(json_w *w);
void json_w_free(json_w *w);
/* The text (malloc'd, NUL-terminated), *len its length; NULL if the writer failed or the
 * document is incomplete. The writer is reset. */
char *json_w_take(json_w *w, size_t *len);

void json_w_object(json_w *w);
void json_w_object_end(json_w *w);
void json_w_array(json_w *w);
void json_w_array_end(json_w *w);
void json_w_key(json_w *w, const char *key);
void json_w_string(json_w *w, const char *s);
void json_w_string_n(json_w *w, const char *s, size_t n);
/* Shortest text that reads back as the same double (%.15g, else %.17g). Not finite:
 * nothing is written and w->failed is set (write json_w_null for a missing value). */
void json_w_number(json_w *w, double v);
/* v rounded to `decimals` decimals (trailing zeros removed): coordinates. Not finite: as
 * json_w_number. */
void json_w_fixed(json_w *w, double v, int decimals);
void json_w_int(json_w *w, long long v);
void json_w_bool(json_w *w, int v);
void json_w_null(json_w *w);
/* A value already written as JSON text (not checked). */
void json_w_raw(json_w *w, const char *json, size_t n);

/* Key-value pairs of an object: the key, then the value, as json_w_key followed by the
 * writer of the value's type. */
static inline void json_w_kv_str(json_w *w, const char *key, const char *s) {
  json_w_key(w, key);
  json_w_string(w, s);
}
static inline void json_w_kv_num(json_w *w, const char *key, double v) {
  json_w_key(w, key);
  json_w_number(w, v);
}
static inline void json_w_kv_fixed(json_w *w, const char *key, double v, int decimals) {
  json_w_key(w, key);
  json_w_fixed(w, v, decimals);
}
static inline void json_w_kv_int(json_w *w, const char *key, long long v) {
  json_w_key(w, key);
  json_w_int(w, v);
}
static inline void json_w_kv_bool(json_w *w, const char *key, int v) {
  json_w_key(w, key);
  json_w_bool(w, v);
}
static inline void json_w_kv_null(json_w *w, const char *key) {
  json_w_key(w, key);
  json_w_null(w);
}
/* The value [a, b] (a tile's column and row). */
static inline void json_w_int_pair(json_w *w, long long a, long long b) {
  json_w_array(w);
  json_w_int(w, a);
  json_w_int(w, b);
  json_w_array_end(w);
}

/* ---- parser ---- */

typedef enum json_type {
  JSON_NULL = 0,
  JSON_FALSE,
  JSON_TRUE,
  JSON_NUMBER,
  JSON_STRING,
  JSON_ARRAY,
  JSON_OBJECT
} json_type;

typedef struct json_node {
  json_type type;
  uint32_t count;  /* ARRAY/OBJECT: number of children */
  uint32_t first;  /* ARRAY/OBJECT: index of the first child (0 when none) */
  uint32_t next;   /* index of the next sibling (0 when none) */
  const char *key; /* member of an OBJECT: its key (NUL-terminated), else NULL */
  uint32_t key_len;
  uint32_t len;    /* STRING: length in bytes (the string may hold \u0000) */
  const char *str; /* STRING: the decoded UTF-8, NUL-terminated */
  double num;      /* NUMBER */
} json_node;

typedef struct json_doc {
  json_node *nodes;
  size_t count;
  char *strings_;  /* internal */
} json_doc;

typedef struct json_limits {
  size_t max_bytes;  /* longest text accepted; 0: 1 MiB */
  int max_depth;     /* deepest nesting of arrays/objects; 0: 32 */
  size_t max_values; /* most values in the document; 0: 100000 */
} json_limits;

/* Parse text[0..len). limits may be NULL (the defaults). Returns 0 and fills *doc, or -1
 * with a message ("at byte 17: ...") in errbuf (which may be NULL). */
int json_parse(const char *text, size_t len, const json_limits *limits, json_doc *doc,
               char *errbuf, size_t errsize);
void json_doc_free(json_doc *doc);

static inline const json_node *json_root(const json_doc *d) { return d->count ? &d->nodes[0] : NULL; }
/* The member `key` of an object node, NULL when absent or when obj is not an object. */
const json_node *json_get(const json_doc *d, const json_node *obj, const char *key);
/* Children of an array or object: the first, then json_next; NULL at the end. */
const json_node *json_first(const json_doc *d, const json_node *n);
const json_node *json_next(const json_doc *d, const json_node *n);

#endif
