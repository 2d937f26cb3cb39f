/* tests/unit/dem_testutil.h: a store of the tiles the DEM stage hands to its tile
 * callback (dem.h, ih_dem_callbacks), each raster copied, for the DEM tests that compare
 * tiles after the run. Header-only (static functions). */
#ifndef IH_TESTS_DEM_TESTUTIL_H
#define IH_TESTS_DEM_TESTUTIL_H

#include <string.h>

#include "isohyp/dem.h"

#define DEM_STORE_MAX 256

typedef struct dem_store {
  int n;
  ih_dem_tile t[DEM_STORE_MAX]; /* t[k].raster points to r[k] */
  ih_raster r[DEM_STORE_MAX];
} dem_store;

/* The tile callback: copies the tile's raster into the store (user). */
static inline ih_status dem_store_keep(void *user, const ih_dem_tile *t, ih_error *err) {
  dem_store *s = user;
  if (s->n == DEM_STORE_MAX) return ih_fail(err, IH_ERR_ARG, "too many tiles for the test");
  ih_raster *c = &s->r[s->n];
  ih_status st = ih_raster_alloc(c, t->raster->nx, t->raster->ny, t->raster->x0, t->raster->y0,
                                 t->raster->dx, t->raster->dy, NULL, err);
  if (st) return st;
  memcpy(c->z, t->raster->z, c->nx * c->ny * sizeof(float));
  s->t[s->n] = *t;
  s->t[s->n].raster = c;
  s->n++;
  return IH_OK;
}

static inline void dem_store_free(dem_store *s) {
  for (int k = 0; k < s->n; k++) ih_raster_free(&s->r[k]);
  s->n = 0;
}

#endif
