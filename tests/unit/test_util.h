/* tests/unit/test_util.h: the fixtures the unit tests share, written independently of the
 * library: reading a whole file, the xorshift64 generator (Marsaglia 2003, shifts 13, 7,
 * 17) and its uniform doubles, the synthetic rasters (a field in closed form sampled at
 * pixel centres), counting the entries of a folder, and whether the test runs under a
 * sanitizer (whose allocator changes what memory bounds can assert). Header-only (static
 * functions). */
#ifndef IH_TESTS_TEST_UTIL_H
#define IH_TESTS_TEST_UTIL_H

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "isohyp/raster.h"

#if defined(__SANITIZE_ADDRESS__)
#define IH_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define IH_SANITIZED 1
#endif
#endif
#ifndef IH_SANITIZED
#define IH_SANITIZED 0
#endif

/* The whole file, malloc'd, its length in *size; NULL when it cannot be read. */
static inline uint8_t *test_slurp(const char *path, uint64_t *size) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  rewind(f);
  uint8_t *b = malloc((size_t)n);
  if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
    free(b);
    b = NULL;
  }
  fclose(f);
  *size = (uint64_t)n;
  return b;
}

/* The next state of xorshift64 (*state must not be 0). */
static inline uint64_t test_xorshift64(uint64_t *state) {
  uint64_t x = *state;
  x ^= x << 13;
  x ^= x >> 7;
  x ^= x << 17;
  return *state = x;
}

/* A uniform double in [0, 1): the top 53 bits of the next xorshift64 state. */
static inline double test_urand(uint64_t *state) {
  return (double)(test_xorshift64(state) >> 11) / 9007199254740992.0;
}

typedef double (*field_fn)(double x, double y, const void *ctx);

/* An nx x ny raster with origin (x0, y0) (north-west corner) and pixel size h, each
 * pixel the field at its centre. */
static inline ih_raster make_grid(size_t nx, size_t ny, double x0, double y0, double h,
                                  field_fn f, const void *ctx) {
  ih_raster r;
  ih_error err = {0};
  if (ih_raster_alloc(&r, nx, ny, x0, y0, h, h, NULL, &err)) {
    fprintf(stderr, "make_grid: %s\n", err.message);
    exit(1);
  }
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++)
      r.z[j * nx + i] = (float)f(x0 + (i + 0.5) * h, y0 - (j + 0.5) * h, ctx);
  return r;
}

/* The number of entries of a folder other than those starting with '.' (0 if missing). */
static inline size_t test_files_in(const char *dir) {
  DIR *d = opendir(dir);
  size_t n = 0;
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (e->d_name[0] != '.') n++;
  if (d) closedir(d);
  return n;
}

#endif
