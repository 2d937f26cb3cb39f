/* src/dem/point_bins.c: per-tile point bins with spilling to disk (see point_bins.h).
 * A hash map (open addressing, linear probing) from tile key to bin; spill files are
 * raw arrays of ih_bin_point appended in the order points arrived. */
#define _DEFAULT_SOURCE
#include "dem/point_bins.h"

#include <errno.h>
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct bin {
  ih_tile_key key;
  int used;
  ih_bin_point *pts;
  size_t n, cap;
  uint64_t spilled; /* points in the spill file */
} bin;

struct ih_bins {
  ih_bins_options o;
  char dir[512];
  int have_dir;
  bin *slots;
  size_t n_slots, n_used;
  atomic_size_t mem;
  uint64_t copies, spilled_bytes;
};

static uint64_t key_hash(ih_tile_key k) {
  uint64_t h = ((uint64_t)(uint32_t)k.i << 32) | (uint32_t)k.j;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return h;
}

ih_status ih__bins_new(const ih_bins_options *o, ih_bins **out, ih_error *err) {
  *out = NULL;
  if (!(o->tile_size > 0) || !(o->overlap >= 0) || o->overlap >= o->tile_size / 2)
    return ih_fail(err, IH_ERR_ARG, "tile size %g / overlap %g: the overlap must be under half a tile",
                   o->tile_size, o->overlap);
  ih_bins *b = calloc(1, sizeof *b);
  if (!b) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  b->o = *o;
  b->n_slots = 64;
  b->slots = calloc(b->n_slots, sizeof *b->slots);
  if (!b->slots) {
    free(b);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  atomic_init(&b->mem, 0);
  *out = b;
  return IH_OK;
}

static void spill_path(const ih_bins *b, ih_tile_key k, char *buf, size_t size) {
  snprintf(buf, size, "%s/tile_%d_%d.bin", b->dir, (int)k.i, (int)k.j);
}

void ih__bins_free(ih_bins *b) {
  if (!b) return;
  for (size_t s = 0; s < b->n_slots; s++) {
    bin *x = &b->slots[s];
    if (!x->used) continue;
    free(x->pts);
    if (x->spilled) {
      char path[600];
      spill_path(b, x->key, path, sizeof path);
      unlink(path);
    }
  }
  if (b->have_dir) rmdir(b->dir);
  free(b->slots);
  free(b);
}

static bin *find_slot(bin *slots, size_t n_slots, ih_tile_key k) {
  size_t s = key_hash(k) & (n_slots - 1);
  while (slots[s].used && (slots[s].key.i != k.i || slots[s].key.j != k.j)) s = (s + 1) & (n_slots - 1);
  return &slots[s];
}

static ih_status grow(ih_bins *b, ih_error *err) {
  size_t n = b->n_slots * 2;
  bin *ns = calloc(n, sizeof *ns);
  if (!ns) return ih_fail(err, IH_ERR_NOMEM, "out of memory for tile bins");
  for (size_t s = 0; s < b->n_slots; s++)
    if (b->slots[s].used) *find_slot(ns, n, b->slots[s].key) = b->slots[s];
  free(b->slots);
  b->slots = ns;
  b->n_slots = n;
  return IH_OK;
}

static ih_status make_dir(ih_bins *b, ih_error *err) {
  if (b->have_dir) return IH_OK;
  const char *base = b->o.temp_dir ? b->o.temp_dir : getenv("TMPDIR");
  if (!base || !*base) base = "/tmp";
  snprintf(b->dir, sizeof b->dir, "%s/isohyp-bins-XXXXXX", base);
  if (!mkdtemp(b->dir))
    return ih_fail(err, IH_ERR_IO, "cannot make a temporary directory in %s: %s", base, strerror(errno));
  b->have_dir = 1;
  return IH_OK;
}

static ih_status spill_bin(ih_bins *b, bin *x, ih_error *err) {
  ih_status st = make_dir(b, err);
  if (st) return st;
  char path[600];
  spill_path(b, x->key, path, sizeof path);
  FILE *f = fopen(path, "ab");
  if (!f) return ih_fail(err, IH_ERR_IO, "cannot write spill file %s: %s", path, strerror(errno));
  size_t w = fwrite(x->pts, sizeof *x->pts, x->n, f);
  int bad = fclose(f) != 0 || w != x->n;
  if (bad) return ih_fail(err, IH_ERR_IO, "writing spill file %s failed (disk full?)", path);
  x->spilled += x->n;
  b->spilled_bytes += x->n * sizeof *x->pts;
  atomic_fetch_sub(&b->mem, x->cap * sizeof *x->pts);
  free(x->pts);
  x->pts = NULL;
  x->n = x->cap = 0;
  return IH_OK;
}

static int cmp_bin_size(const void *a, const void *b) {
  size_t x = (*(bin *const *)a)->cap, y = (*(bin *const *)b)->cap;
  return (x < y) - (x > y);
}

/* Spill the largest bins until memory is under half the budget. */
static ih_status spill_some(ih_bins *b, ih_error *err) {
  bin **list = malloc(b->n_used * sizeof *list);
  if (!list) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  size_t n = 0;
  for (size_t s = 0; s < b->n_slots; s++)
    if (b->slots[s].used && b->slots[s].n) list[n++] = &b->slots[s];
  qsort(list, n, sizeof *list, cmp_bin_size);
  ih_status st = IH_OK;
  for (size_t k = 0; k < n && atomic_load(&b->mem) > b->o.memory_budget / 2; k++)
    if ((st = spill_bin(b, list[k], err))) break;
  free(list);
  return st;
}

static ih_status push(ih_bins *b, ih_tile_key k, const ih_bin_point *p, ih_error *err) {
  if (4 * (b->n_used + 1) > 3 * b->n_slots) {
    ih_status st = grow(b, err);
    if (st) return st;
  }
  bin *x = find_slot(b->slots, b->n_slots, k);
  if (!x->used) {
    x->used = 1;
    x->key = k;
    b->n_used++;
  }
  if (x->n == x->cap) {
    size_t ncap = x->cap ? x->cap * 2 : 256;
    ih_bin_point *np = realloc(x->pts, ncap * sizeof *np);
    if (!np) return ih_fail(err, IH_ERR_NOMEM, "out of memory for tile %d,%d", (int)k.i, (int)k.j);
    atomic_fetch_add(&b->mem, (ncap - x->cap) * sizeof *np);
    x->pts = np;
    x->cap = ncap;
  }
  x->pts[x->n++] = *p;
  b->copies++;
  return IH_OK;
}

ih_status ih__bins_add(ih_bins *b, const ih_bin_point *p, size_t n, ih_error *err) {
  const double T = b->o.tile_size, ov = b->o.overlap;
  for (size_t q = 0; q < n; q++) {
    double u = (p[q].x - b->o.origin_x) / T, v = (p[q].y - b->o.origin_y) / T;
    if (!isfinite(u) || !isfinite(v) || fabs(u) > 2e9 || fabs(v) > 2e9)
      return ih_fail(err, IH_ERR_FORMAT, "point (%g, %g) lies outside any tile (NaN or absurd coordinates)",
                     p[q].x, p[q].y);
    int32_t i = (int32_t)floor(u), j = (int32_t)floor(v);
    double fu = (u - i) * T, fv = (v - j) * T; /* position inside the tile core */
    int i0 = fu <= ov ? -1 : 0, i1 = T - fu <= ov ? 1 : 0;
    int j0 = fv <= ov ? -1 : 0, j1 = T - fv <= ov ? 1 : 0;
    for (int dj = j0; dj <= j1; dj++)
      for (int di = i0; di <= i1; di++) {
        ih_status st = push(b, (ih_tile_key){i + di, j + dj}, &p[q], err);
        if (st) return st;
      }
    if (atomic_load(&b->mem) > b->o.memory_budget) {
      ih_status st = spill_some(b, err);
      if (st) return st;
    }
  }
  return IH_OK;
}

static int cmp_key(const void *a, const void *b) {
  const ih_tile_key *x = a, *y = b;
  if (x->j != y->j) return (x->j > y->j) - (x->j < y->j);
  return (x->i > y->i) - (x->i < y->i);
}

ih_status ih__bins_keys(const ih_bins *b, ih_tile_key **keys, size_t *n, ih_error *err) {
  *keys = malloc((b->n_used ? b->n_used : 1) * sizeof **keys);
  *n = 0;
  if (!*keys) return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  for (size_t s = 0; s < b->n_slots; s++)
    if (b->slots[s].used && (b->slots[s].n || b->slots[s].spilled)) (*keys)[(*n)++] = b->slots[s].key;
  qsort(*keys, *n, sizeof **keys, cmp_key);
  return IH_OK;
}

ih_status ih__bins_take(ih_bins *b, ih_tile_key key, ih_bin_point **pts, size_t *n, ih_error *err) {
  *pts = NULL;
  *n = 0;
  bin *x = find_slot(b->slots, b->n_slots, key);
  if (!x->used) return IH_OK;
  size_t total = (size_t)x->spilled + x->n;
  if (total == 0) return IH_OK;
  ih_bin_point *out = malloc(total * sizeof *out);
  if (!out) return ih_fail(err, IH_ERR_NOMEM, "out of memory for %zu points of tile %d,%d", total,
                           (int)key.i, (int)key.j);
  if (x->spilled) {
    char path[600];
    spill_path(b, key, path, sizeof path);
    FILE *f = fopen(path, "rb");
    size_t r = f ? fread(out, sizeof *out, (size_t)x->spilled, f) : 0;
    if (f) fclose(f);
    if (r != x->spilled) {
      free(out);
      return ih_fail(err, IH_ERR_IO, "reading spill file %s failed", path);
    }
    unlink(path);
  }
  if (x->n) memcpy(out + x->spilled, x->pts, x->n * sizeof *out);
  atomic_fetch_sub(&b->mem, x->cap * sizeof *x->pts);
  free(x->pts);
  x->pts = NULL;
  x->n = x->cap = 0;
  x->spilled = 0;
  *pts = out;
  *n = total;
  return IH_OK;
}

uint64_t ih__bins_point_copies(const ih_bins *b) { return b->copies; }
uint64_t ih__bins_spilled_bytes(const ih_bins *b) { return b->spilled_bytes; }
size_t ih__bins_memory_in_use(const ih_bins *b) { return atomic_load(&((ih_bins *)b)->mem); }
