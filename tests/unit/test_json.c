/* tests/unit/test_json.c: the server's JSON writer and strict parser (src/server/json.c).
 * Writer output is compared with hand-written JSON and read back by Python's json module
 * (an independent parser); the parser with RFC 8259's grammar: documents it must accept
 * (values checked) and reject (the cases of Seriot's "Parsing JSON is a Minefield" test
 * families, written here by hand), and its limits. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "server/json.h"

static int parses(const char *s) {
  json_doc d;
  char e[128];
  int ok = json_parse(s, strlen(s), NULL, &d, e, sizeof e) == 0;
  json_doc_free(&d);
  return ok;
}

static void writer(void) {
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_key(&w, "a");
  json_w_int(&w, -3);
  json_w_key(&w, "b");
  json_w_array(&w);
  json_w_number(&w, 0.1);
  json_w_number(&w, 1e300);
  json_w_fixed(&w, -67.6123456789, 7);
  json_w_fixed(&w, 2.5, 7);
  json_w_fixed(&w, -0.00000001, 7);
  json_w_bool(&w, 1);
  json_w_null(&w);
  json_w_array_end(&w);
  json_w_key(&w, "s");
  json_w_string(&w, "q\"b\\n\n\t\x01<\xe2\x80\xa8\xc3\xa9");
  json_w_key(&w, "e");
  json_w_object(&w);
  json_w_object_end(&w);
  json_w_object_end(&w);
  size_t len;
  char *t = json_w_take(&w, &len);
  const char *want = "{\"a\":-3,\"b\":[0.1,1e+300,-67.6123457,2.5,0,true,null],"
                     "\"s\":\"q\\\"b\\\\n\\n\\t\\u0001\\u003c\\u2028\xc3\xa9\",\"e\":{}}";
  CHECK_MSG(t && strcmp(t, want) == 0, "%s", t ? t : "(null)");
  CHECK(t && len == strlen(t));
  /* Python reads the same string back */
  if (t) {
    char path[] = "/tmp/ih_json_XXXXXX";
    int fd = mkstemp(path);
    FILE *f = fdopen(fd, "w");
    fputs(t, f);
    fclose(f);
    char cmd[512];
    snprintf(cmd, sizeof cmd,
             "python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); "
             "sys.exit(0 if d[\"s\"]==\"q\\\"b\\\\n\\n\\t\\x01<\\u2028\\xe9\" and d[\"b\"][0]==0.1 "
             "and d[\"b\"][2]==-67.6123457 else 1)' %s",
             path);
    CHECK_MSG(system(cmd) == 0, "python3 json disagrees: %s", t);
    remove(path);
  }
  free(t);
  /* misuse fails the writer */
  json_w_init(&w);
  json_w_object(&w);
  json_w_int(&w, 1); /* value without a key */
  CHECK(w.failed);
  CHECK(json_w_take(&w, NULL) == NULL);
  json_w_init(&w);
  json_w_array(&w);
  CHECK(json_w_take(&w, NULL) == NULL); /* incomplete */
  json_w_init(&w);
  for (int i = 0; i < JSON_W_MAX_DEPTH + 1; i++) json_w_array(&w);
  CHECK(w.failed);
  json_w_free(&w);
  /* shortest round trip */
  double vals[] = {1.0 / 3, 5, 0.5, 1e-7, 123456789.123, -2.2250738585072014e-308};
  for (size_t i = 0; i < sizeof vals / sizeof *vals; i++) {
    json_w_init(&w);
    json_w_number(&w, vals[i]);
    char *s = json_w_take(&w, NULL);
    CHECK(s && strtod(s, NULL) == vals[i]);
    free(s);
  }
}

static void parser_values(void) {
  const char *text =
      " {\"n\": -12.5e-1, \"i\": 0, \"big\": 1E3, \"t\": true, \"f\": false, \"z\": null,"
      " \"s\": \"a\\u00e9\\ud83d\\ude00\\/\\b\\f\\n\\r\\t\\\"\\\\\", \"nul\": \"x\\u0000y\","
      " \"arr\": [1, [2, []], {}], \"\xc3\xa9\": \"\xe2\x82\xac\"} ";
  json_doc d;
  char e[128];
  CHECK_MSG(json_parse(text, strlen(text), NULL, &d, e, sizeof e) == 0, "%s", e);
  const json_node *r = json_root(&d);
  CHECK(r && r->type == JSON_OBJECT && r->count == 10);
  CHECK(json_get(&d, r, "n")->num == -1.25);
  CHECK(json_get(&d, r, "i")->num == 0 && json_get(&d, r, "big")->num == 1000);
  CHECK(json_get(&d, r, "t")->type == JSON_TRUE && json_get(&d, r, "f")->type == JSON_FALSE);
  CHECK(json_get(&d, r, "z")->type == JSON_NULL);
  const json_node *s = json_get(&d, r, "s");
  CHECK(s->type == JSON_STRING &&
        !strcmp(s->str, "a\xc3\xa9\xf0\x9f\x98\x80/\b\f\n\r\t\"\\") && s->len == strlen(s->str));
  const json_node *nul = json_get(&d, r, "nul");
  CHECK(nul->len == 3 && nul->str[1] == '\0' && nul->str[2] == 'y');
  const json_node *arr = json_get(&d, r, "arr");
  CHECK(arr->type == JSON_ARRAY && arr->count == 3);
  const json_node *a0 = json_first(&d, arr), *a1 = json_next(&d, a0), *a2 = json_next(&d, a1);
  CHECK(a0->num == 1 && a1->type == JSON_ARRAY && a1->count == 2 && a2->type == JSON_OBJECT);
  CHECK(json_next(&d, a2) == NULL);
  CHECK(json_first(&d, json_next(&d, json_first(&d, a1)))== NULL);
  CHECK(!strcmp(json_get(&d, r, "\xc3\xa9")->str, "\xe2\x82\xac"));
  CHECK(json_get(&d, r, "missing") == NULL && json_get(&d, arr, "n") == NULL);
  json_doc_free(&d);
  /* top-level scalars (RFC 8259) */
  CHECK(parses("1") && parses("\"x\"") && parses("null") && parses(" [ ] ") && parses("-0"));
  CHECK(parses("1.5e+10") && parses("[1e-400]")); /* underflow to 0 is a number */
}

static void parser_rejects(void) {
  const char *bad[] = {
      "", " ", "[", "]", "{", "[1,]", "[,1]", "{\"a\":1,}", "{\"a\" 1}", "{a:1}", "{'a':1}",
      "['a']", "[01]", "[-]", "[1.]", "[.5]", "[1e]", "[1e+]", "[+1]", "[0x10]", "[NaN]",
      "[Infinity]", "[-Infinity]", "[1e400]", "[tru]", "[True]", "[nul]", "[\"a]",
      "[\"\\x41\"]", "[\"\\u12\"]", "[\"\\u12G4\"]", "[\"\\ud800\"]", "[\"\\udc00\"]",
      "[\"\\ud800\\u0041\"]", "[\"\\ud800x\"]", "[\"a\tb\"]", "[\"a\nb\"]",
      "[\"\xc0\xaf\"]",             /* overlong '/' */
      "[\"\xe0\x80\xaf\"]",         /* overlong */
      "[\"\xed\xa0\x80\"]",         /* UTF-8 encoded surrogate */
      "[\"\xf4\x90\x80\x80\"]",     /* above U+10FFFF */
      "[\"\xff\"]", "[\"\xc3\"]", "[\"\x80\"]", "1 2", "[1] x", "{\"a\":1}{}", "[1]]",
      "/* c */ 1", "[1] // c", "{\"a\":1,\"a\":2}", "\xef\xbb\xbf[1]" /* BOM */, "[1,\n]",
      "[\"\\\"]", "\x00", "[\v1]", "[\f1]", "{\"a\":}", "{,}", "[1:2]", "{\"a\",1}"};
  for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
    size_t len = i != 0 && bad[i][0] == '\0' ? 1 : strlen(bad[i]); /* "\x00": one NUL */
    json_doc d;
    char e[128] = "";
    int rc = json_parse(bad[i], len, NULL, &d, e, sizeof e);
    CHECK_MSG(rc == -1, "accepted bad text #%zu '%s'", i, bad[i]);
    CHECK(rc == -1 && strncmp(e, "at byte ", 8) == 0);
    if (rc == 0) json_doc_free(&d);
  }
  /* an embedded NUL outside a string */
  CHECK(json_parse("[1]\0", 4, NULL, &(json_doc){0}, NULL, 0) == -1);
}

static void parser_limits(void) {
  json_limits lim = {.max_depth = 4};
  json_doc d;
  char e[128];
  CHECK(json_parse("[[[[1]]]]", 9, &lim, &d, e, sizeof e) == 0);
  json_doc_free(&d);
  CHECK(json_parse("[[[[[1]]]]]", 11, &lim, &d, e, sizeof e) == -1 && strstr(e, "deep"));
  /* default depth 32: 10000 nested brackets fail cleanly, no stack overflow */
  size_t n = 10000;
  char *deep = malloc(2 * n);
  memset(deep, '[', n);
  memset(deep + n, ']', n);
  CHECK(json_parse(deep, 2 * n, NULL, &d, e, sizeof e) == -1);
  free(deep);
  json_limits small = {.max_bytes = 8};
  CHECK(json_parse("[1,2,3,4]", 9, &small, &d, e, sizeof e) == -1 && strstr(e, "long"));
  json_limits few = {.max_values = 3};
  CHECK(json_parse("[1,2]", 5, &few, &d, e, sizeof e) == 0 && d.count == 3);
  json_doc_free(&d);
  CHECK(json_parse("[1,2,3]", 7, &few, &d, e, sizeof e) == -1 && strstr(e, "too many"));
  /* a wide object: unique keys accepted, one duplicate found, both fast */
  size_t m = 60000;
  char *wide = malloc(m * 16 + 16), *p = wide;
  *p++ = '{';
  for (size_t i = 0; i < m; i++) p += sprintf(p, "%s\"k%zu\":%zu", i ? "," : "", i, i);
  *p++ = '}';
  clock_t t0 = clock();
  json_limits big = {.max_bytes = 4u << 20, .max_values = 200000};
  CHECK(json_parse(wide, (size_t)(p - wide), &big, &d, e, sizeof e) == 0 && d.count == m + 1);
  CHECK(json_get(&d, json_root(&d), "k59999")->num == 59999);
  json_doc_free(&d);
  memcpy(wide + 1, "\"k7\"", 4); /* the first key "k0" becomes "k7": a duplicate */
  CHECK(json_parse(wide, (size_t)(p - wide), &big, &d, e, sizeof e) == -1 && strstr(e, "duplicate"));
  double secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
  CHECK_MSG(secs < 2, "wide objects took %.2f s", secs);
  free(wide);
}

/* NaN and infinities are not JSON: json_w_number and json_w_fixed refuse them and the
 * document fails (the writer used to put null, and the CLI printed -nan); a null written
 * on purpose still goes through. */
static void writer_non_finite(void) {
  const double bad[] = {NAN, -NAN, INFINITY, -INFINITY};
  for (int k = 0; k < 8; k++) {
    json_w w;
    json_w_init(&w);
    json_w_object(&w);
    json_w_key(&w, "mse");
    if (k < 4) json_w_number(&w, bad[k]);
    else json_w_fixed(&w, bad[k - 4], 3);
    json_w_key(&w, "S");
    json_w_number(&w, 1.5);
    json_w_object_end(&w);
    size_t len;
    char *t = json_w_take(&w, &len);
    CHECK_MSG(t == NULL, "value %d: written as %s", k, t ? t : "");
    free(t);
  }
  json_w w;
  json_w_init(&w);
  json_w_array(&w);
  json_w_null(&w);
  json_w_number(&w, -0.25);
  json_w_array_end(&w);
  size_t len;
  char *t = json_w_take(&w, &len);
  CHECK_MSG(t && strcmp(t, "[null,-0.25]") == 0, "%s", t ? t : "(null)");
  free(t);
}

int main(void) {
  writer();
  writer_non_finite();
  parser_values();
  parser_rejects();
  parser_limits();
  return check_summary();
}
