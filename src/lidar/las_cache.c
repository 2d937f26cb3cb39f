/* src/lidar/las_cache.c: the decoded-point cache of a map run and the one streamed pass
 * over a file's points that uses it (include/isohyp/las_cache.h: ih_las_stream).
 *
 * The first pass over a file decodes it (ih_las_open, ih_las_read_records,
 * ih_las_point_decode: LAS 1.4 R15) and, while it hands the points out, appends a
 * 17-byte record of each one inside the cache's box to the cache's temporary file; a
 * later pass over the same file reads those records back, a block at a time, rebuilds
 * the points with the file's scale and offset exactly as ih_las_point_decode does, and
 * keeps the ones inside its own box with the reader's test (keep_in_box in
 * src/lidar/las_reader.c), so it gets what the reader would have given it.
 *
 * Record: X, Y, Z (int32, little-endian), intensity (uint16), return number << 4 | number
 * of returns (4 bits each, LAS 1.4's widest), classification, flags. Written here: no
 * library offers it (las_cache.h). */
#define _FILE_OFFSET_BITS 64
#define _POSIX_C_SOURCE 200809L
#include "isohyp/las_cache.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/output_set.h"

/* the fields a record keeps: a pass may ask for any but the GPS time */
#define CACHE_NEEDS_DECODED (IH_SKIP_INTENSITY | IH_SKIP_CLASSIFICATION)

typedef struct cache_entry {
  char *path;
  double scale[3], offset[3];
  int has_box;
  double box[4];
  uint64_t first, count; /* records [first, first + count) of the file */
  int loose;             /* box is the cache's limit alone: compacted by the first pass with a box */
} cache_entry;

struct ih_las_cache {
  FILE *f;
  char dir_label[4096];
  int has_limit;
  double limit[4];
  cache_entry *e;
  size_t n, cap;
  uint64_t end;          /* records written */
  int writing;           /* a pass is writing or reading the file now */
  ih_las_cache_stats st;
};

static _Thread_local ih_las_cache *current;

ih_las_cache *ih_las_cache_use(ih_las_cache *c) {
  ih_las_cache *old = current;
  current = c;
  return old;
}

ih_las_cache *ih_las_cache_current(void) { return current; }

size_t ih_las_cache_memory(void) {
  return (size_t)IH_LAS_CACHE_BLOCK * (IH_LAS_CACHE_RECORD + sizeof(ih_point));
}

ih_status ih_las_cache_new(const char *near_path, ih_las_cache **out, ih_error *err) {
  *out = NULL;
  ih_las_cache *c = calloc(1, sizeof *c);
  if (!c) return ih_fail(err, IH_ERR_NOMEM, "point cache: out of memory");
  if (!near_path) { /* counting only */
    *out = c;
    return IH_OK;
  }
  char name[4096];
  ih_status st = ih__temp_name(near_path, name, sizeof name, err);
  if (st) {
    free(c);
    return st;
  }
  snprintf(c->dir_label, sizeof c->dir_label, "%s", name);
  c->f = fopen(name, "w+b");
  if (!c->f) {
    int e = errno;
    free(c);
    return ih_fail(err, IH_ERR_IO, "%s: cannot create the point cache: %s", name, strerror(e));
  }
  unlink(name); /* the open file lives on until fclose, and nothing is left behind */
  *out = c;
  return IH_OK;
}

void ih_las_cache_free(ih_las_cache *c) {
  if (!c) return;
  if (current == c) current = NULL;
  if (c->f) fclose(c->f);
  for (size_t k = 0; k < c->n; k++) free(c->e[k].path);
  free(c->e);
  free(c);
}

void ih_las_cache_limit(ih_las_cache *c, const double *box) {
  c->has_limit = box != NULL;
  if (box) memcpy(c->limit, box, sizeof c->limit);
}

void ih_las_cache_get_stats(const ih_las_cache *c, ih_las_cache_stats *s) {
  *s = c->st;
  s->files = c->n;
  s->points = 0;
  for (size_t k = 0; k < c->n; k++) s->points += c->e[k].count;
  s->file_bytes = c->end * IH_LAS_CACHE_RECORD;
}

static cache_entry *find(ih_las_cache *c, const char *path) {
  for (size_t k = 0; k < c->n; k++)
    if (!strcmp(c->e[k].path, path)) return &c->e[k];
  return NULL;
}

/* the reader's box test (las_reader.c keep_in_box) */
static int in_box(const double *b, double x, double y) {
  return x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3];
}

static int can_serve(const cache_entry *e, const ih_las_open_options *o) {
  if (!o || !(o->skip & IH_SKIP_GPS_TIME)) return 0;
  if (!e->has_box) return 1;
  if (!o->has_bbox) return 0;
  const double *a = o->bbox, *b = e->box;
  return a[0] >= b[0] && a[1] >= b[1] && a[2] <= b[2] && a[3] <= b[3];
}

static void put_record(uint8_t *r, const ih_point *p) {
  uint32_t v[3] = {(uint32_t)p->X, (uint32_t)p->Y, (uint32_t)p->Z};
  for (int k = 0; k < 3; k++)
    for (int b = 0; b < 4; b++) r[4 * k + b] = (uint8_t)(v[k] >> (8 * b));
  r[12] = (uint8_t)p->intensity;
  r[13] = (uint8_t)(p->intensity >> 8);
  r[14] = (uint8_t)((p->return_number & 0x0f) << 4 | (p->number_of_returns & 0x0f));
  r[15] = p->classification;
  r[16] = p->flags;
}

static void get_record(const uint8_t *r, const cache_entry *e, ih_point *p) {
  uint32_t v[3];
  for (int k = 0; k < 3; k++)
    v[k] = (uint32_t)r[4 * k] | (uint32_t)r[4 * k + 1] << 8 | (uint32_t)r[4 * k + 2] << 16 |
           (uint32_t)r[4 * k + 3] << 24;
  p->X = (int32_t)v[0];
  p->Y = (int32_t)v[1];
  p->Z = (int32_t)v[2];
  /* ih_las_point_decode's arithmetic, + 0.0 included */
  p->x = p->X * e->scale[0] + e->offset[0] + 0.0;
  p->y = p->Y * e->scale[1] + e->offset[1] + 0.0;
  p->z = p->Z * e->scale[2] + e->offset[2] + 0.0;
  p->intensity = (uint16_t)(r[12] | r[13] << 8);
  p->return_number = r[14] >> 4;
  p->number_of_returns = r[14] & 0x0f;
  p->classification = r[15];
  p->flags = r[16];
  p->gps_time = 0.0;
}

/* Remove entry k (its records may be half overwritten). */
static void drop(ih_las_cache *c, size_t k) {
  if (c->e[k].first + c->e[k].count == c->end) c->end = c->e[k].first;
  free(c->e[k].path);
  memmove(&c->e[k], &c->e[k + 1], (c->n - k - 1) * sizeof *c->e);
  c->n--;
}

/* Stream entry e's points inside o's box to fn. A loose entry (its box only the cache's
 * limit, kept by a first pass without a box of its own: a unit's density measure) is
 * compacted in place to the points this pass keeps, and its box becomes this pass's:
 * the first pass with a box is the DEM's, whose box holds every later grid pass's. */
static ih_status serve(ih_las_cache *c, cache_entry *e, const char *path,
                       const ih_las_open_options *o, ih_las_block_fn fn, void *user, ih_error *err) {
  if (o->has_bbox && !(o->bbox[0] <= o->bbox[2] && o->bbox[1] <= o->bbox[3]))
    return ih_fail(err, IH_ERR_ARG, "%s: the box %g %g %g %g is not xmin, ymin, xmax, ymax", path,
                   o->bbox[0], o->bbox[1], o->bbox[2], o->bbox[3]);
  uint8_t *rec = malloc((size_t)IH_LAS_CACHE_BLOCK * IH_LAS_CACHE_RECORD);
  ih_point *pts = malloc((size_t)IH_LAS_CACHE_BLOCK * sizeof *pts);
  ih_status st = IH_OK;
  const int compact = e->loose && o->has_bbox;
  int compact_ok = 1;
  uint64_t rpos = e->first, wpos = e->first; /* records; wpos <= rpos */
  if (!rec || !pts) st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  for (uint64_t left = e->count; !st && left;) {
    size_t want = left < IH_LAS_CACHE_BLOCK ? (size_t)left : IH_LAS_CACHE_BLOCK, m = 0;
    if (fseeko(c->f, (off_t)(rpos * IH_LAS_CACHE_RECORD), SEEK_SET) ||
        fread(rec, IH_LAS_CACHE_RECORD, want, c->f) != want) {
      st = ih_fail(err, IH_ERR_IO, "%s: point cache %s: cannot read it back", path, c->dir_label);
      break;
    }
    left -= want;
    rpos += want;
    for (size_t i = 0; i < want; i++) {
      get_record(rec + i * IH_LAS_CACHE_RECORD, e, &pts[m]);
      if (o->has_bbox && !in_box(o->bbox, pts[m].x, pts[m].y)) continue;
      if (compact && m != i) memcpy(rec + m * IH_LAS_CACHE_RECORD, rec + i * IH_LAS_CACHE_RECORD, IH_LAS_CACHE_RECORD);
      m++;
    }
    if (compact && compact_ok && m) {
      if (fseeko(c->f, (off_t)(wpos * IH_LAS_CACHE_RECORD), SEEK_SET) ||
          fwrite(rec, IH_LAS_CACHE_RECORD, m, c->f) != m)
        compact_ok = 0;
      wpos += m;
    }
    if (m) st = fn(user, pts, m, err);
  }
  free(rec);
  free(pts);
  c->st.served++;
  if (compact) {
    if (!st && compact_ok && !fflush(c->f)) {
      int last = e->first + e->count == c->end;
      e->count = wpos - e->first;
      if (last) c->end = wpos;
      for (int k = 0; k < 4; k++)
        e->box[k] = k < 2 ? fmax(e->box[k], o->bbox[k]) : fmin(e->box[k], o->bbox[k]);
      e->loose = 0;
    } else {
      drop(c, (size_t)(e - c->e));
    }
  }
  return st;
}

/* Decode path; when c is given, write the entry w (already added) as the points pass. */
static ih_status decode(ih_las_cache *c, cache_entry *w, const char *path, const ih_las_open_options *opts,
                        ih_las_block_fn fn, void *user, ih_error *err) {
  ih_las_open_options o = opts ? *opts : (ih_las_open_options){0};
  if (w) o.skip &= ~(unsigned)CACHE_NEEDS_DECODED; /* the record keeps them for later passes */
  ih_las_reader *rd;
  ih_status st = ih_las_open(path, &o, &rd, err);
  if (st) return st;
  if (c) c->st.decodes++;
  const ih_las_header *h = ih_las_get_header(rd);
  if (w) {
    memcpy(w->scale, h->scale, sizeof w->scale);
    memcpy(w->offset, h->offset, sizeof w->offset);
  }
  size_t rl = h->record_length;
  uint8_t *buf = malloc((size_t)IH_LAS_CACHE_BLOCK * rl);
  ih_point *pts = malloc((size_t)IH_LAS_CACHE_BLOCK * sizeof *pts);
  uint8_t *rec = w ? malloc((size_t)IH_LAS_CACHE_BLOCK * IH_LAS_CACHE_RECORD) : NULL;
  if (!buf || !pts || (w && !rec)) st = ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  /* a cache that cannot take the points: the pass goes on, and no entry is kept */
  int write_ok = w && !st && !fseeko(c->f, (off_t)(w->first * IH_LAS_CACHE_RECORD), SEEK_SET);
  while (!st) {
    size_t got = 0;
    if ((st = ih_las_read_records(rd, buf, IH_LAS_CACHE_BLOCK, &got, err)) || !got) break;
    size_t m = 0;
    for (size_t i = 0; i < got; i++) {
      ih_las_point_decode(h, buf + i * rl, &pts[i]);
      if (write_ok && (!c->has_limit || in_box(c->limit, pts[i].x, pts[i].y)))
        put_record(rec + m++ * IH_LAS_CACHE_RECORD, &pts[i]);
    }
    if (write_ok && m) {
      if (fwrite(rec, IH_LAS_CACHE_RECORD, m, c->f) != m) write_ok = 0;
      else w->count += m;
    }
    st = fn(user, pts, got, err);
  }
  if (write_ok && fflush(c->f)) write_ok = 0;
  free(buf);
  free(pts);
  free(rec);
  ih_las_close(rd);
  if (w) {
    if (st || !write_ok) {
      c->end = w->first; /* incomplete: dropped, its space reused */
      free(w->path);
      c->n--;
    } else {
      c->end = w->first + w->count;
    }
  }
  return st;
}

ih_status ih_las_stream(const char *path, const ih_las_open_options *opts, ih_las_block_fn fn,
                        void *user, ih_error *err) {
  ih_las_cache *c = current;
  if (!c || !c->f) return decode(c, NULL, path, opts, fn, user, err);
  cache_entry *e = find(c, path);
  if (e && opts && !c->writing && can_serve(e, opts)) {
    c->writing = 1; /* a pass nested in fn (none is) decodes rather than move the file */
    ih_status st = serve(c, e, path, opts, fn, user, err);
    c->writing = 0;
    return st;
  }
  if (e || c->writing) {
    c->st.fallbacks++;
    return decode(c, NULL, path, opts, fn, user, err);
  }
  /* the first pass over path: decode it and keep what passes */
  if (c->n == c->cap) {
    size_t cap = c->cap ? 2 * c->cap : 8;
    cache_entry *ne = realloc(c->e, cap * sizeof *ne);
    if (!ne) return decode(c, NULL, path, opts, fn, user, err);
    c->e = ne, c->cap = cap;
  }
  cache_entry *w = &c->e[c->n];
  memset(w, 0, sizeof *w);
  w->path = strdup(path);
  if (!w->path) return decode(c, NULL, path, opts, fn, user, err);
  w->first = c->end;
  /* what it will hold: the pass's box, within the cache's limit */
  int ob = opts && opts->has_bbox;
  if (ob || c->has_limit) {
    w->has_box = 1;
    w->loose = !ob;
    double b[4] = {-HUGE_VAL, -HUGE_VAL, HUGE_VAL, HUGE_VAL};
    for (int k = 0; k < 4; k++) {
      double a = ob ? opts->bbox[k] : b[k], l = c->has_limit ? c->limit[k] : b[k];
      w->box[k] = k < 2 ? (a > l ? a : l) : (a < l ? a : l);
    }
  }
  c->n++;
  c->writing = 1;
  ih_status st = decode(c, w, path, opts, fn, user, err);
  c->writing = 0;
  return st;
}
