/* tests/unit/test_vector_mapping.c: the vector stage's mapping table (data/vector_mapping.tsv,
 * compiled in; src/vector/vec_mapping.c):
 *   - it parses, and every code it maps to is one of ISOM 2017-2's that issue 13 item 6
 *     names (301, 304-306, 502-511, 516, 521) and a symbol of isohyp's own ISOM set
 *     (src/map/isom.c), so that no mapped feature is dropped for want of a symbol;
 *   - no rule is unreachable: none comes after a rule of the same geometry whose terms are
 *     a subset of its own (the first match wins, so the narrower rule must come first);
 *   - malformed tables are refused, naming the line. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/omap.h"
#include "isohyp/vector.h"

static int term_in(const ih_vec_rule *r, const char *k, const char *v) {
  for (size_t t = 0; t < r->nterms; t++)
    if (!strcmp(r->keys[t], k) && !strcmp(r->values[t], v)) return 1;
  return 0;
}

/* every term of a holds in any feature that b matches (a's terms a subset of b's; a value *
 * of a is implied by any value of b but "no") */
static int implied(const ih_vec_rule *a, const ih_vec_rule *b) {
  for (size_t t = 0; t < a->nterms; t++) {
    int ok = term_in(b, a->keys[t], a->values[t]);
    if (!ok && !strcmp(a->values[t], "*"))
      for (size_t u = 0; u < b->nterms; u++)
        if (!strcmp(b->keys[u], a->keys[t]) && strcmp(b->values[u], "no")) ok = 1;
    if (!ok) return 0;
  }
  return 1;
}

int main(void) {
  ih_error err = {0};
  const ih_vec_rule *rules = NULL;
  size_t n = 0;
  CHECK(ih_vec_rules(&rules, &n, &err) == IH_OK);
  CHECK(n >= 40);
  static const char *const allowed[] = {"301", "304", "305", "306", "502", "503", "504", "505", "506",
                                        "507", "508", "509", "510", "511", "516", "521", NULL};
  ih_symbol_set *set = NULL;
  CHECK(ih_symbol_set_isom2017(15000, &set, &err) == IH_OK);
  int seen[16] = {0};
  for (size_t k = 0; k < n; k++) {
    size_t a = 0;
    while (allowed[a] && strcmp(allowed[a], rules[k].code)) a++;
    if (!allowed[a]) fprintf(stderr, "  rule %zu maps to %s\n", k, rules[k].code);
    CHECK(allowed[a] != NULL);
    if (allowed[a]) seen[a] = 1;
    ih_symbol_info si;
    ih_error e2 = {0};
    CHECK(ih_symbol_set_find(set, rules[k].code, &si, &e2) == IH_OK);
    /* areas are 301 and 521, the rest lines */
    int area_code = !strcmp(rules[k].code, "301") || !strcmp(rules[k].code, "521");
    CHECK(rules[k].area == area_code);
    for (size_t j = 0; j < k; j++)
      if (rules[j].area == rules[k].area && implied(&rules[j], &rules[k])) {
        fprintf(stderr, "  rule %zu (%s=%s ...) is shadowed by rule %zu\n", k, rules[k].keys[0],
                rules[k].values[0], j);
        CHECK(0);
      }
  }
  for (size_t a = 0; allowed[a]; a++) {
    if (!seen[a]) fprintf(stderr, "  no rule maps to %s\n", allowed[a]);
    CHECK(seen[a]);
  }
  ih_symbol_set_free(set);

  /* the narrower path rule before the plain one: 507 first */
  size_t bad_path = n, plain_path = n;
  for (size_t k = 0; k < n; k++) {
    if (rules[k].nterms == 2 && !strcmp(rules[k].values[0], "path") && bad_path == n) bad_path = k;
    if (rules[k].nterms == 1 && !strcmp(rules[k].values[0], "path")) plain_path = k;
  }
  CHECK(bad_path < plain_path && plain_path < n);

  /* malformed tables */
  ih_vec_rule *r = NULL;
  size_t c = 0;
  CHECK(ih_vec_rules_parse("# ok\nline\thighway=track\t504\n", "t", &r, &c, &err) == IH_OK && c == 1);
  CHECK(c == 1 && !strcmp(r[0].code, "504") && !strcmp(r[0].keys[0], "highway") && !strcmp(r[0].values[0], "track"));
  free(r);
  CHECK(ih_vec_rules_parse("line\thighway\t504\n", "t", &r, &c, &err) == IH_ERR_FORMAT);
  CHECK(strstr(err.message, "t line 1") != NULL);
  CHECK(ih_vec_rules_parse("\n\npoint\ta=b\t504\n", "t", &r, &c, &err) == IH_ERR_FORMAT);
  CHECK(strstr(err.message, "line 3") != NULL);
  CHECK(ih_vec_rules_parse("area\tbuilding=*\tabc\n", "t", &r, &c, &err) == IH_ERR_FORMAT);
  CHECK(ih_vec_rules_parse("area\t\t521\n", "t", &r, &c, &err) == IH_ERR_FORMAT);
  CHECK(ih_vec_rules_parse("line\ta=1,b=2,c=3,d=4,e=5\t504\n", "t", &r, &c, &err) == IH_ERR_FORMAT);
  return check_summary();
}
