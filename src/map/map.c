/* src/map/map.c: the map-object list (see include/isohyp/omap.h): points, open paths and
 * closed rings with Mapper-style cubic Bezier segments, validated on entry so that the
 * writer can emit them without further checks. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "isohyp/omap.h"

ih_status ih_map_new(ih_map **out, ih_error *err) {
  ih_map *m = calloc(1, sizeof *m);
  if (!m) return ih_fail(err, IH_ERR_NOMEM, "map: out of memory");
  *out = m;
  return IH_OK;
}

void ih_map_free(ih_map *map) {
  if (!map) return;
  for (size_t i = 0; i < map->count; i++) free(map->objects[i].vertices);
  free(map->objects);
  free(map);
}

static ih_status set_code(ih_map_object *o, const char *code, ih_error *err) {
  if (!code || !code[0]) return ih_fail(err, IH_ERR_ARG, "map: empty symbol code");
  size_t n = strlen(code);
  if (n >= IH_MAP_CODE_MAX)
    return ih_fail(err, IH_ERR_ARG, "map: symbol code '%.32s' is longer than %d characters", code,
                   IH_MAP_CODE_MAX - 1);
  memcpy(o->code, code, n + 1);
  return IH_OK;
}

/* Reserve one more object slot; returns it zeroed, not yet counted. */
static ih_map_object *new_object(ih_map *map, ih_error *err) {
  if (map->count == map->capacity) {
    size_t cap = map->capacity ? 2 * map->capacity : 64;
    ih_map_object *o = realloc(map->objects, cap * sizeof *o);
    if (!o) {
      ih_fail(err, IH_ERR_NOMEM, "map: out of memory for %zu objects", cap);
      return NULL;
    }
    map->objects = o;
    map->capacity = cap;
  }
  ih_map_object *o = &map->objects[map->count];
  memset(o, 0, sizeof *o);
  return o;
}

ih_status ih_map_add_point(ih_map *map, const char *code, double x, double y, double angle_rad,
                           ih_error *err) {
  if (!map) return ih_fail(err, IH_ERR_ARG, "map: no map");
  if (!isfinite(x) || !isfinite(y) || !isfinite(angle_rad))
    return ih_fail(err, IH_ERR_ARG, "map: point %s: coordinate or angle is not finite",
                   code ? code : "?");
  ih_map_object *o = new_object(map, err);
  if (!o) return IH_ERR_NOMEM;
  ih_status st = set_code(o, code, err);
  if (st) return st;
  o->vertices = malloc(sizeof *o->vertices);
  if (!o->vertices) return ih_fail(err, IH_ERR_NOMEM, "map: out of memory");
  o->vertices[0] = (ih_map_vertex){x, y, 0};
  o->nvertices = 1;
  o->geometry = IH_MAP_POINT;
  o->angle = angle_rad;
  map->count++;
  return IH_OK;
}

/* Check one part's vertices: finite, curve structure. what: "line"/"ring". */
static ih_status check_part(const ih_map_vertex *v, size_t n, const char *what, ih_error *err) {
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(v[i].x) || !isfinite(v[i].y))
      return ih_fail(err, IH_ERR_ARG, "map: %s vertex %zu is not finite", what, i);
    if (v[i].flags & ~(IH_MAP_CURVE_START | IH_MAP_PART_END | IH_MAP_DASH_POINT))
      return ih_fail(err, IH_ERR_ARG, "map: %s vertex %zu has unknown flags 0x%x", what, i,
                     v[i].flags);
  }
  for (size_t i = 0; i < n; i++) {
    if (!(v[i].flags & IH_MAP_CURVE_START)) continue;
    if (i + 3 >= n)
      return ih_fail(err, IH_ERR_ARG,
                     "map: %s vertex %zu starts a curve but only %zu vertices follow (need 3)",
                     what, i, n - 1 - i);
    if ((v[i + 1].flags | v[i + 2].flags) & IH_MAP_CURVE_START)
      return ih_fail(err, IH_ERR_ARG, "map: %s control point %zu or %zu is flagged as a curve start",
                     what, i + 1, i + 2);
    i += 2; /* the end vertex i+3 is examined next */
  }
  return IH_OK;
}

/* Copy n vertices into o (appending), closing the ring if asked; marks the part end. */
static ih_status append_part(ih_map_object *o, const ih_map_vertex *v, size_t n, int ring,
                             const char *what, ih_error *err) {
  if (!v) return ih_fail(err, IH_ERR_ARG, "map: %s without vertices", what);
  ih_status st = check_part(v, n, what, err);
  if (st) return st;
  int closed = n > 1 && v[n - 1].x == v[0].x && v[n - 1].y == v[0].y;
  size_t add = n + (ring && !closed);
  if (ring) {
    /* at least three distinct vertices (the control points count: a curved ring of one
     * segment from a vertex to itself is a loop Mapper can draw) */
    size_t distinct = 0;
    for (size_t i = 0; i < n && distinct < 3; i++) {
      int seen = 0;
      for (size_t j = 0; j < i && !seen; j++) seen = v[j].x == v[i].x && v[j].y == v[i].y;
      if (!seen) distinct++;
    }
    if (distinct < 3)
      return ih_fail(err, IH_ERR_ARG, "map: %s has fewer than 3 distinct vertices", what);
  } else if (n < 2) {
    return ih_fail(err, IH_ERR_ARG, "map: %s has %zu vertex, needs 2", what, n);
  }
  ih_map_vertex *nv = realloc(o->vertices, (o->nvertices + add) * sizeof *nv);
  if (!nv) return ih_fail(err, IH_ERR_NOMEM, "map: out of memory for %zu vertices", add);
  o->vertices = nv;
  ih_map_vertex *dst = nv + o->nvertices;
  for (size_t i = 0; i < n; i++) dst[i] = (ih_map_vertex){v[i].x, v[i].y, v[i].flags & (IH_MAP_CURVE_START | IH_MAP_DASH_POINT)};
  if (add > n) dst[n] = (ih_map_vertex){v[0].x, v[0].y, 0};
  dst[add - 1].flags = IH_MAP_PART_END | (dst[add - 1].flags & IH_MAP_DASH_POINT); /* never a curve start */
  o->nvertices += add;
  return IH_OK;
}

static ih_status add_path(ih_map *map, const char *code, const ih_map_vertex *v, size_t n,
                          ih_map_geometry g, ih_error *err) {
  if (!map) return ih_fail(err, IH_ERR_ARG, "map: no map");
  ih_map_object *o = new_object(map, err);
  if (!o) return IH_ERR_NOMEM;
  ih_status st = set_code(o, code, err);
  if (!st) st = append_part(o, v, n, g == IH_MAP_RING, g == IH_MAP_RING ? "ring" : "line", err);
  if (st) {
    free(o->vertices);
    o->vertices = NULL;
    return ih_error_prefix(err, "object %zu (%s): ", map->count, code ? code : "?");
  }
  o->geometry = g;
  map->count++;
  return IH_OK;
}

ih_status ih_map_add_line(ih_map *map, const char *code, const ih_map_vertex *v, size_t n,
                          ih_error *err) {
  return add_path(map, code, v, n, IH_MAP_LINE, err);
}

ih_status ih_map_add_ring(ih_map *map, const char *code, const ih_map_vertex *v, size_t n,
                          ih_error *err) {
  return add_path(map, code, v, n, IH_MAP_RING, err);
}

ih_status ih_map_add_hole(ih_map *map, const ih_map_vertex *v, size_t n, ih_error *err) {
  if (!map || map->count == 0 || map->objects[map->count - 1].geometry != IH_MAP_RING)
    return ih_fail(err, IH_ERR_ARG, "map: a hole needs a ring object before it");
  ih_map_object *o = &map->objects[map->count - 1];
  size_t before = o->nvertices;
  ih_status st = append_part(o, v, n, 1, "hole", err);
  if (st) {
    o->nvertices = before;
    return ih_error_prefix(err, "object %zu (%s): ", map->count - 1, o->code);
  }
  return IH_OK;
}
