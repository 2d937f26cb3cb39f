/* src/cluster/plan_json.c: PLAN.json, version 1 (docs/cluster.md), written and read with
 * the repository's own JSON writer and strict parser (src/server/json.c, which the library
 * now builds in too: CMakeLists.txt), not a second JSON library. Numbers are written as the
 * shortest text that reads back as the same double, so a plan read and written again is
 * the same text. The reader checks every field it uses and names the plan and the field. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/output_set.h"
#include "isohyp/cluster.h"
#include "server/json.h"

static void write_box(json_w *w, const char *key, const double *b) {
  json_w_key(w, key);
  json_w_array(w);
  for (int k = 0; k < 4; k++) json_w_number(w, b[k]);
  json_w_array_end(w);
}

static void write_ids(json_w *w, const char *key, const size_t *v, size_t n) {
  json_w_key(w, key);
  json_w_array(w);
  for (size_t k = 0; k < n; k++) json_w_int(w, (long long)v[k]);
  json_w_array_end(w);
}

ih_status ih_plan_write(const ih_plan *p, const char *path, ih_error *err) {
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_int(&w, "isohyp_plan", IH_PLAN_VERSION);
  json_w_key(&w, "crs");
  json_w_object(&w);
  json_w_kv_int(&w, "epsg", p->epsg);
  if (p->crs_wkt) json_w_kv_str(&w, "wkt", p->crs_wkt);
  else json_w_kv_null(&w, "wkt");
  json_w_object_end(&w);
  json_w_kv_num(&w, "unit", p->unit);
  json_w_kv_num(&w, "overlap", p->overlap);
  json_w_key(&w, "grid_origin");
  json_w_array(&w);
  json_w_number(&w, p->grid_origin[0]);
  json_w_number(&w, p->grid_origin[1]);
  json_w_array_end(&w);
  json_w_key(&w, "options");
  json_w_object(&w);
  for (size_t k = 0; k < p->n_options; k++) json_w_kv_str(&w, p->options[k].name, p->options[k].value);
  json_w_object_end(&w);
  json_w_key(&w, "inputs");
  json_w_array(&w);
  for (size_t k = 0; k < p->n_inputs; k++) {
    const ih_plan_input *in = &p->inputs[k];
    json_w_object(&w);
    json_w_kv_str(&w, "path", in->path);
    write_box(&w, "bounds", in->bounds);
    json_w_kv_int(&w, "points", (long long)in->points);
    json_w_kv_int(&w, "epsg", in->epsg);
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_kv_int(&w, "waves", p->waves);
  json_w_key(&w, "units");
  json_w_array(&w);
  for (size_t k = 0; k < p->n_units; k++) {
    const ih_plan_unit *u = &p->units[k];
    json_w_object(&w);
    json_w_kv_int(&w, "id", (long long)u->id);
    json_w_kv_str(&w, "name", u->name);
    json_w_kv_int(&w, "i", u->i);
    json_w_kv_int(&w, "j", u->j);
    json_w_kv_str(&w, "dir", u->dir);
    write_box(&w, "core", u->core);
    write_box(&w, "extent", u->extent);
    write_ids(&w, "inputs", u->inputs, u->n_inputs);
    write_ids(&w, "neighbours", u->neighbours, u->n_neighbours);
    json_w_kv_int(&w, "wave", u->wave);
    if (u->points_est >= 0) json_w_kv_int(&w, "points_est", (long long)llround(u->points_est));
    json_w_object_end(&w);
  }
  json_w_array_end(&w);
  json_w_object_end(&w);
  size_t len;
  char *text = json_w_take(&w, &len);
  if (!text) return ih_fail(err, IH_ERR_NOMEM, "%s: the plan could not be written as JSON", path);
  ih__temp_file tf;
  ih_status st = ih__temp_file_begin(&tf, path, err);
  if (st) {
    free(text);
    return st;
  }
  FILE *f = fopen(tf.path, "wb");
  int ok = f && fwrite(text, 1, len, f) == len && fputc('\n', f) != EOF;
  if (f && fclose(f)) ok = 0;
  free(text);
  if (!ok) {
    int e = errno;
    ih__temp_file_discard(&tf);
    return ih_fail(err, IH_ERR_IO, "%s: cannot write: %s", path, strerror(e));
  }
  return ih__temp_file_commit(&tf, err);
}

/* ---- reading ---- */

typedef struct rd {
  const json_doc *d;
  const char *path;
  ih_error *err;
  ih_status st;
} rd;

static const json_node *need(rd *r, const json_node *obj, const char *key, json_type t, const char *where) {
  if (r->st) return NULL;
  const json_node *n = json_get(r->d, obj, key);
  int ok = n && (n->type == t || (t == JSON_TRUE && n->type == JSON_FALSE));
  if (!ok) {
    r->st = ih_fail(r->err, IH_ERR_ARG, "%s: %s: \"%s\" is missing or not a%s %s", r->path, where, key,
                    t == JSON_ARRAY || t == JSON_OBJECT ? "n" : "",
                    t == JSON_NUMBER ? "number" : t == JSON_STRING ? "string" : t == JSON_ARRAY ? "array" : "object");
    return NULL;
  }
  return n;
}

static double num(rd *r, const json_node *obj, const char *key, const char *where) {
  const json_node *n = need(r, obj, key, JSON_NUMBER, where);
  return n ? n->num : 0;
}

static void box(rd *r, const json_node *obj, const char *key, double *out, int count, const char *where) {
  const json_node *a = need(r, obj, key, JSON_ARRAY, where);
  if (!a) return;
  if ((int)a->count != count) {
    r->st = ih_fail(r->err, IH_ERR_ARG, "%s: %s: \"%s\" wants %d numbers", r->path, where, key, count);
    return;
  }
  int k = 0;
  for (const json_node *c = json_first(r->d, a); c; c = json_next(r->d, c), k++) {
    if (c->type != JSON_NUMBER) {
      r->st = ih_fail(r->err, IH_ERR_ARG, "%s: %s: \"%s\" wants numbers", r->path, where, key);
      return;
    }
    out[k] = c->num;
  }
}

static size_t *ids(rd *r, const json_node *obj, const char *key, size_t limit, size_t *n, const char *where) {
  const json_node *a = need(r, obj, key, JSON_ARRAY, where);
  if (!a) return NULL;
  size_t *v = malloc((a->count ? a->count : 1) * sizeof *v);
  if (!v) {
    r->st = ih_fail(r->err, IH_ERR_NOMEM, "out of memory");
    return NULL;
  }
  *n = 0;
  for (const json_node *c = json_first(r->d, a); c; c = json_next(r->d, c)) {
    if (c->type != JSON_NUMBER || c->num < 0 || c->num >= (double)limit || c->num != floor(c->num)) {
      r->st = ih_fail(r->err, IH_ERR_ARG, "%s: %s: \"%s\" holds %s", r->path, where, key,
                      c->type == JSON_NUMBER ? "an index out of range" : "a value that is no index");
      free(v);
      return NULL;
    }
    v[(*n)++] = (size_t)c->num;
  }
  return v;
}

ih_status ih_plan_read(const char *path, ih_plan *p, ih_error *err) {
  memset(p, 0, sizeof *p);
  FILE *f = fopen(path, "rb");
  if (!f) return ih_fail(err, IH_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
  char *text = NULL;
  size_t len = 0, cap = 0;
  for (;;) {
    if (len + 65536 > cap) {
      size_t nc = cap ? 2 * cap : 1 << 20;
      char *nt = realloc(text, nc);
      if (!nt) {
        free(text);
        fclose(f);
        return ih_fail(err, IH_ERR_NOMEM, "out of memory");
      }
      text = nt;
      cap = nc;
    }
    size_t got = fread(text + len, 1, cap - len, f);
    len += got;
    if (got == 0) break;
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    free(text);
    return ih_fail(err, IH_ERR_IO, "%s: read error", path);
  }
  json_doc d;
  char msg[256];
  json_limits lim = {.max_bytes = len + 1, .max_depth = 8, .max_values = len + 16};
  if (json_parse(text, len, &lim, &d, msg, sizeof msg)) {
    free(text);
    return ih_fail(err, IH_ERR_ARG, "%s: not a plan (JSON: %s)", path, msg);
  }
  free(text);
  rd r = {&d, path, err, IH_OK};
  const json_node *root = json_root(&d);
  if (!root || root->type != JSON_OBJECT) r.st = ih_fail(err, IH_ERR_ARG, "%s: not a plan (no JSON object)", path);
  double ver = num(&r, root, "isohyp_plan", "the plan");
  if (!r.st && ver != IH_PLAN_VERSION)
    r.st = ih_fail(err, IH_ERR_ARG, "%s: plan version %g, this isohyp reads version %d", path, ver, IH_PLAN_VERSION);
  p->version = IH_PLAN_VERSION;
  const json_node *crs = need(&r, root, "crs", JSON_OBJECT, "the plan");
  p->epsg = (int)num(&r, crs, "epsg", "crs");
  const json_node *wkt = r.st ? NULL : json_get(&d, crs, "wkt");
  if (wkt && wkt->type == JSON_STRING && !(p->crs_wkt = strdup(wkt->str)))
    r.st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  p->unit = num(&r, root, "unit", "the plan");
  p->overlap = num(&r, root, "overlap", "the plan");
  box(&r, root, "grid_origin", p->grid_origin, 2, "the plan");
  p->waves = (int)num(&r, root, "waves", "the plan");
  if (!r.st && !(p->unit > 0 && p->overlap >= 0 && p->overlap < p->unit))
    r.st = ih_fail(err, IH_ERR_ARG, "%s: unit %g and overlap %g do not fit (0 <= overlap < unit)", path, p->unit, p->overlap);
  const json_node *opts = need(&r, root, "options", JSON_OBJECT, "the plan");
  for (const json_node *c = opts ? json_first(&d, opts) : NULL; c && !r.st; c = json_next(&d, c)) {
    if (c->type != JSON_STRING) {
      r.st = ih_fail(err, IH_ERR_ARG, "%s: options: \"%s\" is not a string", path, c->key);
      break;
    }
    r.st = ih_plan_set_option(p, c->key, c->str, err);
  }
  const json_node *ins = need(&r, root, "inputs", JSON_ARRAY, "the plan");
  if (ins && !(p->inputs = calloc(ins->count ? ins->count : 1, sizeof *p->inputs)))
    r.st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  for (const json_node *c = ins && !r.st ? json_first(&d, ins) : NULL; c && !r.st; c = json_next(&d, c)) {
    ih_plan_input *in = &p->inputs[p->n_inputs];
    const json_node *ps = need(&r, c, "path", JSON_STRING, "an input");
    box(&r, c, "bounds", in->bounds, 4, "an input");
    in->points = (uint64_t)num(&r, c, "points", "an input");
    in->epsg = (int)num(&r, c, "epsg", "an input");
    if (ps && !r.st && !(in->path = strdup(ps->str))) r.st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
    if (!r.st) p->n_inputs++;
  }
  const json_node *units = need(&r, root, "units", JSON_ARRAY, "the plan");
  if (units && !(p->units = calloc(units->count ? units->count : 1, sizeof *p->units)))
    r.st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  size_t nu = units ? units->count : 0;
  for (const json_node *c = units && !r.st ? json_first(&d, units) : NULL; c && !r.st; c = json_next(&d, c)) {
    ih_plan_unit *u = &p->units[p->n_units];
    char where[48];
    snprintf(where, sizeof where, "unit %zu", p->n_units);
    double id = num(&r, c, "id", where);
    if (!r.st && id != (double)p->n_units)
      r.st = ih_fail(err, IH_ERR_ARG, "%s: %s has id %g: ids must be 0..n-1 in order", path, where, id);
    u->id = p->n_units;
    u->i = (int32_t)num(&r, c, "i", where);
    u->j = (int32_t)num(&r, c, "j", where);
    const json_node *nm = need(&r, c, "name", JSON_STRING, where);
    const json_node *dir = need(&r, c, "dir", JSON_STRING, where);
    if (!r.st && (strlen(nm->str) >= sizeof u->name || strlen(dir->str) >= sizeof u->dir ||
                  strchr(nm->str, '/') || strstr(dir->str, "..") || dir->str[0] == '/'))
      r.st = ih_fail(err, IH_ERR_ARG, "%s: %s: name or dir not of the plan's form (\"units/I_J\")", path, where);
    if (!r.st) {
      snprintf(u->name, sizeof u->name, "%s", nm->str);
      snprintf(u->dir, sizeof u->dir, "%s", dir->str);
    }
    box(&r, c, "core", u->core, 4, where);
    box(&r, c, "extent", u->extent, 4, where);
    u->inputs = ids(&r, c, "inputs", p->n_inputs, &u->n_inputs, where);
    u->neighbours = ids(&r, c, "neighbours", nu, &u->n_neighbours, where);
    u->wave = (int)num(&r, c, "wave", where);
    const json_node *pe = json_get(&d, c, "points_est"); /* optional: plans before it lack it */
    u->points_est = pe && pe->type == JSON_NUMBER && pe->num >= 0 ? pe->num : -1;
    if (!r.st && (u->wave < 0 || u->wave >= p->waves))
      r.st = ih_fail(err, IH_ERR_ARG, "%s: %s: wave %d is not in 0..%d", path, where, u->wave, p->waves - 1);
    p->n_units++;
  }
  json_doc_free(&d);
  if (r.st) ih_plan_free(p);
  return r.st;
}
