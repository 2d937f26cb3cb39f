/* src/server/json.c: JSON writer and strict bounded parser (RFC 8259), see json.h.
 *
 * The parser is recursive descent, its recursion bounded by max_depth. Every value takes
 * one node; the node array grows by doubling up to max_values (and never beyond
 * len/1 + 1 nodes, as each value takes at least one byte). Decoded strings never grow
 * (an escape is at least as long as what it decodes to), so one pool of len + 1 bytes per
 * string byte, allocated up front, holds all of them; keys included.
 */
#include "server/json.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ================= writer ================= */

void json_w_init(json_w *w) { memset(w, 0, sizeof *w); }

void json_w_free(json_w *w) {
  free(w->buf);
  json_w_init(w);
}

char *json_w_take(json_w *w, size_t *len) {
  char *b = NULL;
  if (!w->failed && w->depth == 0 && !w->after_key && w->buf) {
    b = w->buf;
    if (len) *len = w->len;
    w->buf = NULL;
  }
  json_w_free(w);
  return b;
}

static void put(json_w *w, const char *s, size_t n) {
  if (w->failed) return;
  if (w->len + n + 1 > w->cap) {
    size_t cap = w->cap ? w->cap : 256;
    while (cap < w->len + n + 1) {
      if (cap > ((size_t)1 << 40)) {
        w->failed = 1;
        return;
      }
      cap *= 2;
    }
    char *nb = realloc(w->buf, cap);
    if (!nb) {
      w->failed = 1;
      return;
    }
    w->buf = nb;
    w->cap = cap;
  }
  memcpy(w->buf + w->len, s, n);
  w->len += n;
  w->buf[w->len] = '\0';
}

/* Before any value: the comma, and checks that a value may come here. */
static int before_value(json_w *w) {
  if (w->failed) return 0;
  if (w->depth > 0 && w->in_object[w->depth - 1]) {
    if (!w->after_key) { /* a value in an object needs its key first */
      w->failed = 1;
      return 0;
    }
    w->after_key = 0;
    return 1;
  }
  if (w->depth == 0 && w->len > 0) { /* a second top-level value */
    w->failed = 1;
    return 0;
  }
  if (w->depth > 0) {
    if (w->count[w->depth - 1]) put(w, ",", 1);
    if (w->count[w->depth - 1] < 255) w->count[w->depth - 1]++;
  }
  return 1;
}

static void open_c(json_w *w, int object) {
  if (!before_value(w)) return;
  if (w->depth >= JSON_W_MAX_DEPTH) {
    w->failed = 1;
    return;
  }
  put(w, object ? "{" : "[", 1);
  w->in_object[w->depth] = (unsigned char)object;
  w->count[w->depth] = 0;
  w->depth++;
}

static void close_c(json_w *w, int object) {
  if (w->failed) return;
  if (w->depth == 0 || w->in_object[w->depth - 1] != object || w->after_key) {
    w->failed = 1;
    return;
  }
  w->depth--;
  put(w, object ? "}" : "]", 1);
}

void json_w_object(json_w *w) { open_c(w, 1); }
void json_w_object_end(json_w *w) { close_c(w, 1); }
void json_w_array(json_w *w) { open_c(w, 0); }
void json_w_array_end(json_w *w) { close_c(w, 0); }

static void put_string(json_w *w, const char *s, size_t n) {
  static const char hex[] = "0123456789abcdef";
  put(w, "\"", 1);
  size_t run = 0; /* bytes copied as they are */
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)s[i];
    char esc[8];
    size_t elen = 0;
    if (c == '"' || c == '\\') {
      esc[0] = '\\', esc[1] = (char)c, elen = 2;
    } else if (c < 0x20 || c == '<' || c == 0x7f) {
      const char *named = c == '\n' ? "\\n" : c == '\t' ? "\\t" : c == '\r' ? "\\r" : NULL;
      if (named) {
        memcpy(esc, named, 2), elen = 2;
      } else {
        memcpy(esc, "\\u00", 4);
        esc[4] = hex[c >> 4], esc[5] = hex[c & 15], elen = 6;
      }
    } else if (c == 0xe2 && i + 2 < n && (unsigned char)s[i + 1] == 0x80 &&
               ((unsigned char)s[i + 2] == 0xa8 || (unsigned char)s[i + 2] == 0xa9)) {
      memcpy(esc, (unsigned char)s[i + 2] == 0xa8 ? "\\u2028" : "\\u2029", 6), elen = 6;
      put(w, s + i - run, run);
      run = 0;
      put(w, esc, elen);
      i += 2;
      continue;
    }
    if (elen) {
      put(w, s + i - run, run);
      run = 0;
      put(w, esc, elen);
    } else {
      run++;
    }
  }
  put(w, s + n - run, run);
  put(w, "\"", 1);
}

void json_w_key(json_w *w, const char *key) {
  if (w->failed) return;
  if (w->depth == 0 || !w->in_object[w->depth - 1] || w->after_key) {
    w->failed = 1;
    return;
  }
  if (w->count[w->depth - 1]) put(w, ",", 1);
  if (w->count[w->depth - 1] < 255) w->count[w->depth - 1]++;
  put_string(w, key, strlen(key));
  put(w, ":", 1);
  w->after_key = 1;
}

void json_w_string_n(json_w *w, const char *s, size_t n) {
  if (!before_value(w)) return;
  put_string(w, s ? s : "", s ? n : 0);
}

void json_w_string(json_w *w, const char *s) {
  if (!s) {
    json_w_null(w);
    return;
  }
  json_w_string_n(w, s, strlen(s));
}

void json_w_number(json_w *w, double v) {
  if (!isfinite(v)) { /* not JSON: refused, the document fails */
    w->failed = 1;
    return;
  }
  if (!before_value(w)) return;
  char b[40];
  int n = snprintf(b, sizeof b, "%.15g", v);
  if (strtod(b, NULL) != v) n = snprintf(b, sizeof b, "%.17g", v);
  put(w, b, (size_t)n);
}

void json_w_fixed(json_w *w, double v, int decimals) {
  if (!isfinite(v)) { /* not JSON: refused, the document fails */
    w->failed = 1;
    return;
  }
  if (!before_value(w)) return;
  if (decimals < 0) decimals = 0;
  if (decimals > 17) decimals = 17;
  char b[400];
  int n = snprintf(b, sizeof b, "%.*f", decimals, v);
  if (n < 0 || (size_t)n >= sizeof b) { /* absurdly large: the general form */
    n = snprintf(b, sizeof b, "%.17g", v);
  } else if (decimals > 0) {
    while (n > 0 && b[n - 1] == '0') n--;
    if (n > 0 && b[n - 1] == '.') n--;
  }
  b[n] = '\0';
  if (!strcmp(b, "-0")) n = 1, b[0] = '0';
  put(w, b, (size_t)n);
}

void json_w_int(json_w *w, long long v) {
  if (!before_value(w)) return;
  char b[32];
  int n = snprintf(b, sizeof b, "%lld", v);
  put(w, b, (size_t)n);
}

void json_w_bool(json_w *w, int v) {
  if (!before_value(w)) return;
  if (v)
    put(w, "true", 4);
  else
    put(w, "false", 5);
}

void json_w_null(json_w *w) {
  if (!before_value(w)) return;
  put(w, "null", 4);
}

void json_w_raw(json_w *w, const char *json, size_t n) {
  if (!before_value(w)) return;
  put(w, json, n);
}

/* ================= parser ================= */

typedef struct parser {
  const unsigned char *s;
  size_t len, pos;
  int depth, max_depth;
  size_t max_values;
  json_node *nodes;
  size_t count, cap;
  char *pool;
  size_t pool_len;
  char *errbuf;
  size_t errsize;
  int failed;
} parser;

static int perr(parser *p, const char *msg) {
  if (!p->failed && p->errbuf && p->errsize)
    snprintf(p->errbuf, p->errsize, "at byte %zu: %s", p->pos, msg);
  p->failed = 1;
  return -1;
}

static void skip_ws(parser *p) {
  while (p->pos < p->len) {
    unsigned char c = p->s[p->pos];
    if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
    p->pos++;
  }
}

static long new_node(parser *p, json_type t) {
  if (p->count >= p->max_values) return perr(p, "too many values");
  if (p->count == p->cap) {
    size_t cap = p->cap ? p->cap * 2 : 16;
    if (cap > p->max_values) cap = p->max_values;
    json_node *nn = realloc(p->nodes, cap * sizeof *nn);
    if (!nn) return perr(p, "out of memory");
    p->nodes = nn;
    p->cap = cap;
  }
  json_node *n = &p->nodes[p->count];
  memset(n, 0, sizeof *n);
  n->type = t;
  return (long)p->count++;
}

static int hex4(parser *p, unsigned *out) {
  if (p->len - p->pos < 4) return perr(p, "short \\u escape");
  unsigned v = 0;
  for (int k = 0; k < 4; k++) {
    unsigned char c = p->s[p->pos + (size_t)k];
    unsigned d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else return perr(p, "bad \\u escape");
    v = v * 16 + d;
  }
  p->pos += 4;
  *out = v;
  return 0;
}

static void put_utf8(parser *p, unsigned cp) {
  char *o = p->pool + p->pool_len;
  if (cp < 0x80) {
    o[0] = (char)cp, p->pool_len += 1;
  } else if (cp < 0x800) {
    o[0] = (char)(0xc0 | (cp >> 6)), o[1] = (char)(0x80 | (cp & 63)), p->pool_len += 2;
  } else if (cp < 0x10000) {
    o[0] = (char)(0xe0 | (cp >> 12)), o[1] = (char)(0x80 | ((cp >> 6) & 63));
    o[2] = (char)(0x80 | (cp & 63)), p->pool_len += 3;
  } else {
    o[0] = (char)(0xf0 | (cp >> 18)), o[1] = (char)(0x80 | ((cp >> 12) & 63));
    o[2] = (char)(0x80 | ((cp >> 6) & 63)), o[3] = (char)(0x80 | (cp & 63)), p->pool_len += 4;
  }
}

/* Length of the valid UTF-8 sequence at s[0..avail), 0 if invalid (RFC 3629: no overlong
 * forms, no surrogates, nothing above U+10FFFF). */
static size_t utf8_len(const unsigned char *s, size_t avail) {
  unsigned char c = s[0];
  if (c < 0x80) return 1;
  size_t n;
  unsigned lo = 0x80, hi = 0xbf;
  if (c >= 0xc2 && c <= 0xdf) n = 2;
  else if (c == 0xe0) n = 3, lo = 0xa0;
  else if (c >= 0xe1 && c <= 0xec) n = 3;
  else if (c == 0xed) n = 3, hi = 0x9f;
  else if (c >= 0xee && c <= 0xef) n = 3;
  else if (c == 0xf0) n = 4, lo = 0x90;
  else if (c >= 0xf1 && c <= 0xf3) n = 4;
  else if (c == 0xf4) n = 4, hi = 0x8f;
  else return 0;
  if (avail < n) return 0;
  if (s[1] < lo || s[1] > hi) return 0;
  for (size_t k = 2; k < n; k++)
    if (s[k] < 0x80 || s[k] > 0xbf) return 0;
  return n;
}

/* A string at p->pos (the opening quote): decoded into the pool. */
static int parse_string(parser *p, const char **out, uint32_t *out_len) {
  p->pos++; /* " */
  size_t start = p->pool_len;
  for (;;) {
    if (p->pos >= p->len) return perr(p, "unterminated string");
    unsigned char c = p->s[p->pos];
    if (c == '"') {
      p->pos++;
      break;
    }
    if (c < 0x20) return perr(p, "control character in a string");
    if (c == '\\') {
      if (p->pos + 1 >= p->len) return perr(p, "unterminated string");
      unsigned char e = p->s[p->pos + 1];
      p->pos += 2;
      char simple = 0;
      switch (e) {
        case '"': simple = '"'; break;
        case '\\': simple = '\\'; break;
        case '/': simple = '/'; break;
        case 'b': simple = '\b'; break;
        case 'f': simple = '\f'; break;
        case 'n': simple = '\n'; break;
        case 'r': simple = '\r'; break;
        case 't': simple = '\t'; break;
        case 'u': {
          unsigned cp;
          if (hex4(p, &cp)) return -1;
          if (cp >= 0xdc00 && cp <= 0xdfff) return perr(p, "lone low surrogate");
          if (cp >= 0xd800 && cp <= 0xdbff) {
            unsigned lo;
            if (p->len - p->pos < 2 || p->s[p->pos] != '\\' || p->s[p->pos + 1] != 'u')
              return perr(p, "lone high surrogate");
            p->pos += 2;
            if (hex4(p, &lo)) return -1;
            if (lo < 0xdc00 || lo > 0xdfff) return perr(p, "bad surrogate pair");
            cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
          }
          put_utf8(p, cp);
          continue;
        }
        default: p->pos -= 1; return perr(p, "bad escape");
      }
      p->pool[p->pool_len++] = simple;
      continue;
    }
    size_t n = utf8_len(p->s + p->pos, p->len - p->pos);
    if (!n) return perr(p, "invalid UTF-8");
    memcpy(p->pool + p->pool_len, p->s + p->pos, n);
    p->pool_len += n;
    p->pos += n;
  }
  if (p->pool_len - start > UINT32_MAX) return perr(p, "string too long");
  p->pool[p->pool_len++] = '\0';
  *out = p->pool + start;
  *out_len = (uint32_t)(p->pool_len - 1 - start);
  return 0;
}

static int parse_number(parser *p, double *out) {
  size_t st = p->pos;
  const unsigned char *s = p->s;
  size_t i = p->pos;
#define DIG(k) ((k) < p->len && s[k] >= '0' && s[k] <= '9')
  if (i < p->len && s[i] == '-') i++;
  if (!DIG(i)) return perr(p, "bad number");
  if (s[i] == '0') {
    i++;
    if (DIG(i)) return perr(p, "leading zero in a number");
  } else {
    while (DIG(i)) i++;
  }
  if (i < p->len && s[i] == '.') {
    i++;
    if (!DIG(i)) p->pos = i;
    if (!DIG(i)) return perr(p, "digit expected after '.'");
    while (DIG(i)) i++;
  }
  if (i < p->len && (s[i] == 'e' || s[i] == 'E')) {
    i++;
    if (i < p->len && (s[i] == '+' || s[i] == '-')) i++;
    if (!DIG(i)) p->pos = i;
    if (!DIG(i)) return perr(p, "digit expected in the exponent");
    while (DIG(i)) i++;
  }
#undef DIG
  size_t n = i - st;
  char stackbuf[64], *b = n < sizeof stackbuf ? stackbuf : malloc(n + 1);
  if (!b) return perr(p, "out of memory");
  memcpy(b, s + st, n);
  b[n] = '\0';
  double v = strtod(b, NULL); /* the grammar above is a subset of strtod's (C locale) */
  if (b != stackbuf) free(b);
  if (!isfinite(v)) return perr(p, "number out of range");
  *out = v;
  p->pos = i;
  return 0;
}

static int match(parser *p, const char *word) {
  size_t n = strlen(word);
  if (p->len - p->pos < n || memcmp(p->s + p->pos, word, n)) return perr(p, "unexpected text");
  p->pos += n;
  return 0;
}

static long parse_value(parser *p);

/* Keys of an object must be unique. Checked once the object is complete: by sorting its
 * members' keys (O(n log n): a body of 100000 members must not cost n² comparisons). */
static int key_cmp(const void *a, const void *b) {
  const json_node *x = *(const json_node *const *)a, *y = *(const json_node *const *)b;
  uint32_t n = x->key_len < y->key_len ? x->key_len : y->key_len;
  int c = memcmp(x->key, y->key, n);
  if (c) return c;
  return x->key_len < y->key_len ? -1 : x->key_len > y->key_len;
}

static int check_keys(parser *p, size_t obj) {
  uint32_t n = p->nodes[obj].count;
  if (n < 2) return 0;
  if (n <= 16) {
    for (uint32_t a = p->nodes[obj].first; a; a = p->nodes[a].next)
      for (uint32_t b = p->nodes[a].next; b; b = p->nodes[b].next)
        if (p->nodes[a].key_len == p->nodes[b].key_len &&
            !memcmp(p->nodes[a].key, p->nodes[b].key, p->nodes[a].key_len))
          return perr(p, "duplicate key");
    return 0;
  }
  const json_node **v = malloc(n * sizeof *v);
  if (!v) return perr(p, "out of memory");
  uint32_t k = 0;
  for (uint32_t a = p->nodes[obj].first; a; a = p->nodes[a].next) v[k++] = &p->nodes[a];
  qsort(v, n, sizeof *v, key_cmp);
  int dup = 0;
  for (uint32_t i = 1; i < n && !dup; i++) dup = key_cmp(&v[i - 1], &v[i]) == 0;
  free(v);
  return dup ? perr(p, "duplicate key") : 0;
}

static long parse_container(parser *p, int object) {
  if (++p->depth > p->max_depth) return perr(p, "nested too deeply");
  long self = new_node(p, object ? JSON_OBJECT : JSON_ARRAY);
  if (self < 0) return -1;
  p->pos++; /* [ or { */
  skip_ws(p);
  char close = object ? '}' : ']';
  uint32_t last = 0;
  if (p->pos < p->len && p->s[p->pos] == close) {
    p->pos++;
    p->depth--;
    return self;
  }
  for (;;) {
    const char *key = NULL;
    uint32_t klen = 0;
    if (object) {
      skip_ws(p);
      if (p->pos >= p->len || p->s[p->pos] != '"') return perr(p, "object key expected");
      if (parse_string(p, &key, &klen)) return -1;
      skip_ws(p);
      if (p->pos >= p->len || p->s[p->pos] != ':') return perr(p, "':' expected");
      p->pos++;
    }
    long child = parse_value(p);
    if (child < 0) return -1;
    p->nodes[child].key = key;
    p->nodes[child].key_len = klen;
    if (last)
      p->nodes[last].next = (uint32_t)child;
    else
      p->nodes[self].first = (uint32_t)child;
    last = (uint32_t)child;
    p->nodes[self].count++;
    skip_ws(p);
    if (p->pos >= p->len) return perr(p, object ? "'}' expected" : "']' expected");
    if (p->s[p->pos] == ',') {
      p->pos++;
      continue;
    }
    if (p->s[p->pos] == close) {
      p->pos++;
      break;
    }
    return perr(p, object ? "',' or '}' expected" : "',' or ']' expected");
  }
  if (object && check_keys(p, (size_t)self)) return -1;
  p->depth--;
  return self;
}

static long parse_value(parser *p) {
  skip_ws(p);
  if (p->pos >= p->len) return perr(p, "value expected");
  unsigned char c = p->s[p->pos];
  long n;
  switch (c) {
    case '{': return parse_container(p, 1);
    case '[': return parse_container(p, 0);
    case '"': {
      n = new_node(p, JSON_STRING);
      if (n < 0) return -1;
      const char *s;
      uint32_t len;
      if (parse_string(p, &s, &len)) return -1;
      p->nodes[n].str = s;
      p->nodes[n].len = len;
      return n;
    }
    case 't':
      if (match(p, "true")) return -1;
      return new_node(p, JSON_TRUE);
    case 'f':
      if (match(p, "false")) return -1;
      return new_node(p, JSON_FALSE);
    case 'n':
      if (match(p, "null")) return -1;
      return new_node(p, JSON_NULL);
    default: {
      if (c != '-' && (c < '0' || c > '9')) return perr(p, "value expected");
      double v = 0;
      if (parse_number(p, &v)) return -1;
      n = new_node(p, JSON_NUMBER);
      if (n < 0) return -1;
      p->nodes[n].num = v;
      return n;
    }
  }
}

int json_parse(const char *text, size_t len, const json_limits *limits, json_doc *doc,
               char *errbuf, size_t errsize) {
  memset(doc, 0, sizeof *doc);
  if (errbuf && errsize) errbuf[0] = '\0';
  parser p = {0};
  p.s = (const unsigned char *)text;
  p.len = len;
  p.errbuf = errbuf;
  p.errsize = errsize;
  size_t max_bytes = limits && limits->max_bytes ? limits->max_bytes : (size_t)1 << 20;
  p.max_depth = limits && limits->max_depth > 0 ? limits->max_depth : 32;
  p.max_values = limits && limits->max_values ? limits->max_values : 100000;
  if (p.max_values > len + 1) p.max_values = len + 1;
  if (p.max_values > UINT32_MAX) p.max_values = UINT32_MAX;
  if (!text && len) return perr(&p, "no text");
  if (len > max_bytes) return perr(&p, "text too long");
  p.pool = malloc(len + 1);
  if (!p.pool) return perr(&p, "out of memory");
  long root = parse_value(&p);
  if (root >= 0) {
    skip_ws(&p);
    if (p.pos != p.len) root = perr(&p, "text after the value");
  }
  if (root < 0) {
    free(p.nodes);
    free(p.pool);
    return -1;
  }
  doc->nodes = p.nodes;
  doc->count = p.count;
  doc->strings_ = p.pool;
  return 0;
}

void json_doc_free(json_doc *doc) {
  if (!doc) return;
  free(doc->nodes);
  free(doc->strings_);
  memset(doc, 0, sizeof *doc);
}

const json_node *json_first(const json_doc *d, const json_node *n) {
  if (!n || (n->type != JSON_ARRAY && n->type != JSON_OBJECT) || !n->count) return NULL;
  return &d->nodes[n->first];
}

const json_node *json_next(const json_doc *d, const json_node *n) {
  return n && n->next ? &d->nodes[n->next] : NULL;
}

const json_node *json_get(const json_doc *d, const json_node *obj, const char *key) {
  if (!obj || obj->type != JSON_OBJECT) return NULL;
  size_t klen = strlen(key);
  for (const json_node *c = json_first(d, obj); c; c = json_next(d, c))
    if (c->key_len == klen && !memcmp(c->key, key, klen)) return c;
  return NULL;
}
