/* tests/unit/demo_fixture.h: the `isohyp demo` fixture of the unit tests that map the
 * synthetic terrain and check the map against its planted truth (test_buildings.c,
 * test_map_dem_given.c, test_map_png.c, test_relief_demo.c, test_vegetation_demo.c,
 * test_water_demo.c, test_water_lakes.c, test_water_shallow.c): a fresh temporary folder,
 * the terrain (include/isohyp/demo.h) and its points written as LAS files in that folder,
 * then the terrain freed and the folder removed; and a map run of such a file to a
 * GeoJSON read back through GDAL. Each step is CHECKed (tests/check.h).
 * Test-only, header-only (static functions); the truth the tests compare with is the
 * terrain's own closed form, not anything read back from here. */
#ifndef IH_TEST_DEMO_FIXTURE_H
#define IH_TEST_DEMO_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>

#include <gdal.h>

#include "check.h"
#include "isohyp/demo.h"
#include "isohyp/mapmaker.h"

typedef struct demo_fixture {
  char dir[64];               /* /tmp/ih_TAG_XXXXXX, made by demo_fixture_open */
  ih_demo_terrain_options to; /* the terrain's options: the defaults but for its size */
  ih_demo_terrain *t;
} demo_fixture;

/* path = the fixture's folder / name. */
static inline const char *demo_fixture_path(const demo_fixture *f, const char *name, char *path, size_t cap) {
  snprintf(path, cap, "%s/%s", f->dir, name);
  return path;
}

/* A fresh folder /tmp/ih_TAG_XXXXXX and the demo's terrain, size x size m (0: the default
 * size), every other option the default. 0 when both are made. */
static inline int demo_fixture_open(demo_fixture *f, const char *tag, double size) {
  memset(f, 0, sizeof *f);
  snprintf(f->dir, sizeof f->dir, "/tmp/ih_%.32s_XXXXXX", tag);
  int made = mkdtemp(f->dir) != NULL;
  CHECK_MSG(made, "mkdtemp %s", f->dir);
  if (!made) {
    f->dir[0] = '\0';
    return -1;
  }
  ih_demo_terrain_options_default(&f->to);
  if (size > 0) f->to.width = f->to.height = size;
  ih_error err = {0};
  ih_status st = ih_demo_terrain_new(&f->to, &f->t, &err);
  CHECK_MSG(st == IH_OK, "%s", err.message);
  return st == IH_OK ? 0 : -1;
}

/* The terrain's points (po NULL: the default points) as the LAS file folder/name, whose
 * path goes into path. 0 when written. */
static inline int demo_fixture_las(const demo_fixture *f, const char *name, const ih_demo_points_options *po,
                                   char *path, size_t cap) {
  demo_fixture_path(f, name, path, cap);
  ih_error err = {0};
  ih_status st = ih_demo_write_las(f->t, path, po, NULL, NULL, &err);
  CHECK_MSG(st == IH_OK, "%s: %s", path, err.message);
  return st == IH_OK ? 0 : -1;
}

/* The map of las with the options mo (its outputs set here: dir/TAG.omap and
 * dir/TAG.geojson), its summary into s (the caller frees it); the run CHECKed. The GeoJSON
 * as a GDAL vector dataset (the caller closes it), NULL when it cannot be opened. */
static inline GDALDatasetH demo_map_geojson(const char *dir, const char *las, const char *tag, ih_mapmaker_options *mo,
                                            ih_mapmaker_summary *s) {
  char omap[512], gj[512];
  snprintf(omap, sizeof omap, "%s/%s.omap", dir, tag);
  snprintf(gj, sizeof gj, "%s/%s.geojson", dir, tag);
  mo->out_omap = omap;
  mo->out_geojson = gj;
  ih_error err = {0};
  const char *in[] = {las};
  CHECK_MSG(ih_mapmaker_run(in, 1, mo, s, &err) == IH_OK, "%s", err.message);
  mo->out_omap = mo->out_geojson = NULL;
  GDALAllRegister();
  return GDALOpenEx(gj, GDAL_OF_VECTOR, NULL, NULL, NULL);
}

/* Free the terrain and remove the folder with all in it. 0 when the folder is gone. */
static inline int demo_fixture_close(demo_fixture *f) {
  ih_demo_terrain_free(f->t);
  f->t = NULL;
  if (!f->dir[0]) return 0; /* never made */
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", f->dir);
  int rc = system(cmd);
  if (rc != 0) fprintf(stderr, "could not remove %s\n", f->dir);
  return rc;
}

#endif
