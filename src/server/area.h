/* src/server/area.h: the area polygon (GET/PUT /api/area), see area.c. */
#ifndef IH_SERVER_AREA_H
#define IH_SERVER_AREA_H

#include <pthread.h>

#include "isohyp/error.h"
#include "server/json.h"

#define SERVE_AREA_MAX_BYTES ((size_t)1 << 20)

typedef struct serve_area {
  pthread_mutex_t mu;
  char *geojson; /* a Feature with a Polygon geometry, or NULL */
  char *path;    /* OUT/area.geojson, for messages */
  int dirfd;     /* a handle on OUT (not owned; -1: the area is not saved) */
} serve_area;

void area_init(serve_area *a);
void area_free(serve_area *a);

/* Validate GeoJSON node n (a Feature with a Polygon geometry, a Polygon, or null) and
 * rewrite it as a Feature (*out, malloc'd; NULL for null). -1 with a message when invalid:
 * rings of at least 4 positions that end where they start, longitudes and latitudes, at
 * most 64 rings and 10000 positions, nothing but the GeoJSON members. */
int area_normalize(const json_doc *d, const json_node *n, char **out, char *msg, size_t size);

/* The current area as text ("null" when none); malloc'd. */
char *area_get(serve_area *a);
/* Replace the area (takes geojson, NULL clears it) and save it to area.geojson in the
 * folder a->dirfd (outdir.h). */
ih_status area_set(serve_area *a, char *geojson, ih_error *err);
/* Remember the folder (dirfd, a handle on dir) and read the area saved there earlier as
 * area.geojson (a bad file is ignored with a warning in warning[]). */
ih_status area_load(serve_area *a, int dirfd, const char *dir, char *warning, size_t size,
                    ih_error *err);

#endif
