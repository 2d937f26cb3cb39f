/* src/server/area.c: the area polygon of the Area step (thesis §5.2, figure 5.8: "A
 * polygon filter can easily be added to limit the area that has to be processed"): kept
 * in memory, validated strictly, saved to OUT/area.geojson (outdir.h: a temporary name
 * created exclusively, then renamed over it; a link planted at either name is never
 * written through) and read back from there when the server starts. */
#define _DEFAULT_SOURCE
#include "server/area.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "server/outdir.h"

#define AREA_FILE "area.geojson"
#define AREA_MAX_VERTICES 10000
#define AREA_MAX_RINGS 64

void area_init(serve_area *a) {
  memset(a, 0, sizeof *a);
  a->dirfd = -1;
  pthread_mutex_init(&a->mu, NULL);
}

void area_free(serve_area *a) {
  free(a->geojson);
  free(a->path);
  pthread_mutex_destroy(&a->mu);
}

static int fail(char *msg, size_t size, const char *text) {
  snprintf(msg, size, "area: %s", text);
  return -1;
}

/* Write a validated Polygon geometry node as a Feature. */
static int polygon_feature(const json_doc *d, const json_node *geom, json_w *w, char *msg,
                           size_t size) {
  if (!geom || geom->type != JSON_OBJECT) return fail(msg, size, "a Polygon geometry is expected");
  for (const json_node *m = json_first(d, geom); m; m = json_next(d, m))
    if (strcmp(m->key, "type") && strcmp(m->key, "coordinates"))
      return fail(msg, size, "a Polygon has only \"type\" and \"coordinates\"");
  const json_node *t = json_get(d, geom, "type"), *rings = json_get(d, geom, "coordinates");
  if (!t || t->type != JSON_STRING || strcmp(t->str, "Polygon"))
    return fail(msg, size, "the geometry must be a Polygon");
  if (!rings || rings->type != JSON_ARRAY || rings->count < 1 || rings->count > AREA_MAX_RINGS)
    return fail(msg, size, "a Polygon needs 1 to 64 rings");
  size_t total = 0;
  json_w_object(w);
  json_w_kv_str(w, "type", "Feature");
  json_w_key(w, "properties");
  json_w_object(w);
  json_w_object_end(w);
  json_w_key(w, "geometry");
  json_w_object(w);
  json_w_kv_str(w, "type", "Polygon");
  json_w_key(w, "coordinates");
  json_w_array(w);
  for (const json_node *r = json_first(d, rings); r; r = json_next(d, r)) {
    if (r->type != JSON_ARRAY || r->count < 4) return fail(msg, size, "a ring needs at least 4 positions");
    total += r->count;
    if (total > AREA_MAX_VERTICES) return fail(msg, size, "more than 10000 positions");
    double first[2] = {0}, last[2] = {0};
    int k = 0;
    json_w_array(w);
    for (const json_node *p = json_first(d, r); p; p = json_next(d, p), k++) {
      if (p->type != JSON_ARRAY || p->count < 2 || p->count > 3)
        return fail(msg, size, "a position is [longitude, latitude]");
      const json_node *x = json_first(d, p), *y = json_next(d, x), *z = json_next(d, y);
      if (x->type != JSON_NUMBER || y->type != JSON_NUMBER || (z && z->type != JSON_NUMBER))
        return fail(msg, size, "a position is [longitude, latitude]");
      if (fabs(x->num) > 180 || fabs(y->num) > 90)
        return fail(msg, size, "positions are longitudes and latitudes (EPSG:4326)");
      if (k == 0) first[0] = x->num, first[1] = y->num;
      last[0] = x->num, last[1] = y->num;
      json_w_array(w);
      json_w_number(w, x->num);
      json_w_number(w, y->num);
      json_w_array_end(w);
    }
    if (first[0] != last[0] || first[1] != last[1])
      return fail(msg, size, "a ring must end where it starts");
    json_w_array_end(w);
  }
  json_w_array_end(w);
  json_w_object_end(w);
  json_w_object_end(w);
  return 0;
}

int area_normalize(const json_doc *d, const json_node *n, char **out, char *msg, size_t size) {
  *out = NULL;
  if (!n || n->type == JSON_NULL) return 0;
  if (n->type != JSON_OBJECT) return fail(msg, size, "a GeoJSON Feature, a Polygon or null is expected");
  const json_node *t = json_get(d, n, "type");
  if (!t || t->type != JSON_STRING) return fail(msg, size, "GeoJSON needs a \"type\"");
  json_w w;
  json_w_init(&w);
  int rc;
  if (!strcmp(t->str, "Feature")) {
    for (const json_node *m = json_first(d, n); m; m = json_next(d, m))
      if (strcmp(m->key, "type") && strcmp(m->key, "geometry") && strcmp(m->key, "properties"))
        return json_w_free(&w), fail(msg, size, "a Feature has only type, properties, geometry");
    rc = polygon_feature(d, json_get(d, n, "geometry"), &w, msg, size);
  } else {
    rc = polygon_feature(d, n, &w, msg, size);
  }
  if (rc) {
    json_w_free(&w);
    return -1;
  }
  *out = json_w_take(&w, NULL);
  if (!*out) return fail(msg, size, "out of memory");
  return 0;
}

char *area_get(serve_area *a) {
  pthread_mutex_lock(&a->mu);
  char *t = strdup(a->geojson ? a->geojson : "null");
  pthread_mutex_unlock(&a->mu);
  return t;
}

ih_status area_set(serve_area *a, char *geojson, ih_error *err) {
  pthread_mutex_lock(&a->mu);
  ih_status st = IH_OK;
  if (a->dirfd >= 0) {
    if (!geojson) {
      if (unlinkat(a->dirfd, AREA_FILE, 0) && errno != ENOENT)
        st = ih_fail(err, IH_ERR_IO, "%s: %s", a->path, strerror(errno));
    } else {
      st = outdir_replace(a->dirfd, AREA_FILE, geojson, a->path, err);
    }
  }
  if (st == IH_OK) {
    free(a->geojson);
    a->geojson = geojson;
  } else {
    free(geojson);
  }
  pthread_mutex_unlock(&a->mu);
  return st;
}

ih_status area_load(serve_area *a, int dirfd, const char *dir, char *warning, size_t size,
                    ih_error *err) {
  warning[0] = '\0';
  free(a->path);
  size_t len = strlen(dir) + sizeof AREA_FILE + 1;
  if (!(a->path = malloc(len))) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  snprintf(a->path, len, "%s/%s", dir, AREA_FILE);
  const char *path = a->path;
  a->dirfd = dirfd;
  int fd = openat(dirfd, AREA_FILE, O_RDONLY | O_CLOEXEC);
  FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
  if (!f) {
    if (fd >= 0) close(fd);
    return IH_OK; /* none yet */
  }
  char *buf = malloc(SERVE_AREA_MAX_BYTES + 1);
  size_t n = buf ? fread(buf, 1, SERVE_AREA_MAX_BYTES + 1, f) : 0;
  fclose(f);
  if (!buf) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  json_doc d;
  char msg[256];
  char *norm = NULL;
  if (n > SERVE_AREA_MAX_BYTES)
    snprintf(warning, size, "%s is larger than 1 MiB: ignored", path);
  else if (json_parse(buf, n, NULL, &d, msg, sizeof msg))
    snprintf(warning, size, "%s: %s: ignored", path, msg);
  else {
    if (area_normalize(&d, json_root(&d), &norm, msg, sizeof msg))
      snprintf(warning, size, "%s: %s: ignored", path, msg);
    json_doc_free(&d);
  }
  free(buf);
  pthread_mutex_lock(&a->mu);
  free(a->geojson);
  a->geojson = norm;
  pthread_mutex_unlock(&a->mu);
  return IH_OK;
}
