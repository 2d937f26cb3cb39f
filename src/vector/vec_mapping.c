/* src/vector/vec_mapping.c: the vector stage's mapping table (include/isohyp/vector.h):
 * data/vector_mapping.tsv, compiled into the library by CMakeLists.txt as the byte array
 * of build/generated/ih_vector_mapping.h, parsed into rules (geometry, key=value terms,
 * ISOM 2017-2 code). Compiled in rather than looked up beside the executable: the library
 * (also used by `isohyp serve` and the tests) knows no executable's location, and the
 * repository's file stays the one place where the table is written. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/vector.h"

#include "ih_vector_mapping.h"

/* one field of a tab-separated line: [*p, tab or end) */
static size_t field(const char **p, const char *end, char *out, size_t size) {
  const char *s = *p;
  while (*p < end && **p != '\t') (*p)++;
  size_t n = (size_t)(*p - s);
  if (*p < end) (*p)++;
  if (n >= size) return (size_t)-1;
  memcpy(out, s, n);
  out[n] = '\0';
  return n;
}

static int valid_code(const char *c) {
  if (!*c) return 0;
  for (; *c; c++)
    if (!((*c >= '0' && *c <= '9') || *c == '.')) return 0;
  return 1;
}

ih_status ih_vec_rules_parse(const char *text, const char *name, ih_vec_rule **rules, size_t *count,
                             ih_error *err) {
  *rules = NULL;
  *count = 0;
  size_t cap = 0, line_no = 0;
  ih_vec_rule *r = NULL;
  for (const char *line = text; *line;) {
    const char *end = strchr(line, '\n');
    if (!end) end = line + strlen(line);
    const char *next = *end ? end + 1 : end;
    line_no++;
    const char *e = end;
    if (e > line && e[-1] == '\r') e--;
    if (e == line || *line == '#') {
      line = next;
      continue;
    }
    char geom[16], tags[512], code[IH_VEC_CODE_MAX];
    const char *p = line;
    if (field(&p, e, geom, sizeof geom) == (size_t)-1 || field(&p, e, tags, sizeof tags) == (size_t)-1 ||
        field(&p, e, code, sizeof code) == (size_t)-1) {
      free(r);
      return ih_fail(err, IH_ERR_FORMAT, "%s line %zu: a field is too long", name, line_no);
    }
    ih_vec_rule rule;
    memset(&rule, 0, sizeof rule);
    if (!strcmp(geom, "line"))
      rule.area = 0;
    else if (!strcmp(geom, "area"))
      rule.area = 1;
    else {
      free(r);
      return ih_fail(err, IH_ERR_FORMAT, "%s line %zu: geometry '%s' is neither line nor area", name,
                     line_no, geom);
    }
    if (!valid_code(code)) {
      free(r);
      return ih_fail(err, IH_ERR_FORMAT, "%s line %zu: '%s' is not an ISOM code", name, line_no, code);
    }
    memcpy(rule.code, code, sizeof rule.code);
    char *save = NULL;
    for (char *t = strtok_r(tags, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
      char *eq = strchr(t, '=');
      if (!eq || eq == t || !eq[1] || rule.nterms == 4 || (size_t)(eq - t) >= sizeof rule.keys[0] ||
          strlen(eq + 1) >= sizeof rule.values[0]) {
        free(r);
        return ih_fail(err, IH_ERR_FORMAT,
                       "%s line %zu: '%s' is not a key=value term (at most 4 a rule)", name, line_no, t);
      }
      memcpy(rule.keys[rule.nterms], t, (size_t)(eq - t));
      strcpy(rule.values[rule.nterms], eq + 1);
      rule.nterms++;
    }
    if (!rule.nterms) {
      free(r);
      return ih_fail(err, IH_ERR_FORMAT, "%s line %zu: a rule without tags", name, line_no);
    }
    if (*count == cap) {
      cap = cap ? 2 * cap : 64;
      ih_vec_rule *nr = realloc(r, cap * sizeof *nr);
      if (!nr) {
        free(r);
        return ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", name);
      }
      r = nr;
    }
    r[(*count)++] = rule;
    line = next;
  }
  *rules = r;
  return IH_OK;
}

static pthread_once_t once = PTHREAD_ONCE_INIT;
static ih_vec_rule *table;
static size_t table_n;
static ih_error table_err;
static ih_status table_st;

static void parse_once(void) {
  table_st = ih_vec_rules_parse((const char *)ih_vector_mapping_tsv, "data/vector_mapping.tsv", &table,
                                &table_n, &table_err);
}

ih_status ih_vec_rules(const ih_vec_rule **rules, size_t *count, ih_error *err) {
  pthread_once(&once, parse_once);
  if (table_st) {
    if (err) *err = table_err;
    return table_st;
  }
  *rules = table;
  *count = table_n;
  return IH_OK;
}
