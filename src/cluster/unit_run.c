/* src/cluster/unit_run.c: one work unit of a plan (include/isohyp/cluster.h, ih_unit_run;
 * the folder's layout is docs/cluster.md's).
 *
 * The map run (ih_mapmaker_run) on the unit's files with the DEM limited to the unit's
 * extent (ih_dem_options.area, a box: the DEM tiles touching it, on the CRS's fixed tile
 * grid, so a cell has the same value in every unit that holds it), its traced contours cut
 * at the core before simplification, areas and cliffs cut at the core and points kept when
 * the core holds them. North lines are left to the merge (they run through the merged
 * map's reference point).
 *
 * All or nothing: the unit is computed in units/.NAME.tmp-PID, its files written there
 * (each through its own temporary, base/output_set.h), unit.json last, and the folder is
 * renamed to units/NAME, which is atomic on POSIX file systems. A unit is done iff
 * units/NAME/unit.json exists; a done unit is skipped. Temporaries of dead processes (a
 * kill -9) are removed when the unit is run again. Beside objects.gpkg and surface.tif (its
 * extent) the unit holds the template GeoTIFFs of the map options (templates on: KIND.tif,
 * src/pipeline/map_templates.c) cut at its core, whose DEM cells see their real neighbours
 * in the overlap, so hillshade and slope at the core's edge are the whole map's; and with
 * out_dem (a map in units with --dem, src/pipeline/map_units.c) dem.tif over its extent.
 * Same bytes every time: the GeoPackage's
 * gpkg_contents.last_change is GDAL's "current date", fixed here through GDAL's
 * OGR_CURRENT_DATE configuration option (GDAL's GPKG driver documentation); GeoTIFF has no
 * date unless one is set; unit.log holds counts, no times; unit.json's wall_s, cpu_s and
 * peak_rss_kib are measurements and differ between runs.
 */
#define _DEFAULT_SOURCE
#include <dirent.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cpl_conv.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "ih_version.h"
#include "isohyp/cluster.h"
#include "server/json.h"

/* The fixed date of every unit's GeoPackage (gpkg_contents.last_change). */
#define UNIT_GPKG_DATE "2000-01-01T00:00:00.000Z"

/* A path from parts (vsnprintf: truncation is checked by the caller's length limit on
 * the plan's path, which leaves room for every name added here). */
static void pathf(char *out, size_t cap, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void pathf(char *out, size_t cap, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(out, cap, fmt, ap);
  va_end(ap);
}

static void plan_folder(const char *plan_path, char *out, size_t cap) {
  snprintf(out, cap, "%s", plan_path);
  char *slash = strrchr(out, '/');
  if (slash) *(slash == out ? slash + 1 : slash) = 0;
  else snprintf(out, cap, ".");
}

/* Remove a folder of plain files (a unit's temporary). */
static void remove_folder(const char *dir) {
  DIR *d = opendir(dir);
  if (d) {
    struct dirent *e;
    char p[4096];
    while ((e = readdir(d))) {
      if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
      pathf(p, sizeof p, "%s/%s", dir, e->d_name);
      unlink(p);
    }
    closedir(d);
  }
  rmdir(dir);
}

static ih_status write_text(const char *path, const char *text, ih_error *err) {
  FILE *f = fopen(path, "wb");
  size_t n = strlen(text);
  int ok = f && fwrite(text, 1, n, f) == n;
  if (f && (fflush(f) || fsync(fileno(f)))) ok = 0;
  if (f && fclose(f)) ok = 0;
  if (!ok) return ih_fail(err, IH_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
  return IH_OK;
}

static double cpu_seconds(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_utime.tv_sec + ru.ru_utime.tv_usec / 1e6 + (double)ru.ru_stime.tv_sec +
         ru.ru_stime.tv_usec / 1e6;
}

ih_status ih_unit_run(const ih_plan *p, const char *plan_path, size_t id, const ih_mapmaker_options *mo,
                      int freeze, ih_unit_result *res, ih_error *err) {
  memset(res, 0, sizeof *res);
  if (id >= p->n_units)
    return ih_fail(err, IH_ERR_ARG, "%s: no unit %zu (the plan has %zu, 0..%zu)", plan_path, id, p->n_units,
                   p->n_units ? p->n_units - 1 : 0);
  if (strlen(plan_path) > 3000) return ih_fail(err, IH_ERR_ARG, "%.100s...: the plan's path is too long", plan_path);
  const ih_plan_unit *u = &p->units[id];
  char dir[4096], units_dir[4096], final[4096], tmp[4096], path[4096];
  plan_folder(plan_path, dir, sizeof dir);
  pathf(units_dir, sizeof units_dir, "%s/units", dir);
  pathf(final, sizeof final, "%s/%s", dir, u->dir);
  pathf(path, sizeof path, "%s/unit.json", final);
  struct stat sb;
  if (stat(path, &sb) == 0) {
    res->skipped = 1;
    return IH_OK;
  }
  if (mkdir(units_dir, 0777) && errno != EEXIST)
    return ih_fail(err, IH_ERR_IO, "%s: cannot make the folder: %s", units_dir, strerror(errno));
  char prefix[300];
  snprintf(prefix, sizeof prefix, ".%s.tmp-", u->name);
  ih__sweep_dead(units_dir, prefix); /* the temporaries of processes that are gone */
  if (stat(final, &sb) == 0) /* a folder without unit.json is no unit: not ours to keep */
    remove_folder(final);
  pathf(tmp, sizeof tmp, "%s/.%s.tmp-%ld", units_dir, u->name, (long)getpid());
  remove_folder(tmp);
  if (mkdir(tmp, 0777)) return ih_fail(err, IH_ERR_IO, "%s: cannot make the folder: %s", tmp, strerror(errno));

  /* the inputs, relative to the plan's folder */
  const char **inputs = malloc((u->n_inputs ? u->n_inputs : 1) * sizeof *inputs);
  char *names = malloc((u->n_inputs ? u->n_inputs : 1) * 4096);
  if (!inputs || !names) {
    free(inputs);
    free(names);
    remove_folder(tmp);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  for (size_t k = 0; k < u->n_inputs; k++) {
    const char *in = p->inputs[u->inputs[k]].path;
    char *slot = names + k * 4096;
    if (in[0] == '/') pathf(slot, 4096, "%s", in);
    else pathf(slot, 4096, "%s/%s", dir, in);
    inputs[k] = slot;
  }
  char gpkg[4096], tif[4096], demtif[4096];
  pathf(gpkg, sizeof gpkg, "%s/objects.gpkg", tmp);
  pathf(tif, sizeof tif, "%s/surface.tif", tmp);
  pathf(demtif, sizeof demtif, "%s/dem.tif", tmp);
  ih_mapmaker_options o = *mo;
  o.out_omap = NULL;
  o.out_geojson = gpkg;
  o.out_surface = tif;
  /* the true DEM over the extent, when the map asks for one (map_units.c's --dem): the
   * merge mosaics the cores' cells, as it does the surfaces */
  o.out_dem = mo->out_dem ? demtif : NULL;
  /* the template GeoTIFFs, cut at the core (map_templates.c): hillshade.tif, slope.tif,
   * canopy.tif, vegdensity.tif, which the merge mosaics and links */
  o.templates_dir = mo->templates ? tmp : NULL;
  o.out_png = NULL;
  o.dem.polygon = NULL;
  o.dem.area = (ih_dem_area_shape){.kind = IH_DEM_AREA_BOX,
                                   .box = {u->extent[0], u->extent[1], u->extent[2], u->extent[3]},
                                   .name = u->name};
  o.relief.north_lines = 0;
  o.wat.lake_unit = p->unit; /* lakes without returns: judged where every unit they meet sees them */
  o.wat.lake_overlap = p->overlap;
  o.wat.lake_origin[0] = p->grid_origin[0];
  o.wat.lake_origin[1] = p->grid_origin[1];
  o.has_core = 1;
  memcpy(o.core, u->core, sizeof o.core);
  /* closed contours smaller than ih_plan_whole_ring on both sides are kept whole by the
   * core holding their centre: such a ring lies within that distance of every core it
   * meets, inside the part of the overlap that the method's reach leaves exact
   * (ih_plan_overlap), so every unit that sees it sees the same ring; the knolls,
   * depressions and small loops that the cartography decides by their area stay whole */
  o.core_whole = o.core_whole > 0 ? o.core_whole : ih_plan_whole_ring(&o);
  if (o.core_whole > p->overlap) o.core_whole = p->overlap;
  /* naive, optimize: the overlaps of the finished earlier-wave neighbours frozen
   * (src/cluster/unit_pin.c) */
  ih_mosaic_options mzd;
  ih_mosaic_options_default(&mzd);
  ih_unit_pin_ctx pin = {.plan = p, .id = id, .plan_dir = dir, .depth = o.core_whole,
                         .blend_cells = mzd.blend};
  o.pin = NULL;
  if (freeze && (o.method.method == IH_METHOD_NAIVE || o.method.method == IH_METHOD_OPTIMIZE)) {
    o.pin = ih_unit_pin;
    o.pin_user = &pin;
  }

  double t0 = ih_now_seconds(), c0 = cpu_seconds();
  char *saved = CPLGetConfigOption("OGR_CURRENT_DATE", NULL) ? CPLStrdup(CPLGetConfigOption("OGR_CURRENT_DATE", NULL)) : NULL;
  CPLSetConfigOption("OGR_CURRENT_DATE", UNIT_GPKG_DATE);
  ih_mapmaker_summary s;
  ih_status st = ih_mapmaker_run(inputs, u->n_inputs, &o, &s, err);
  CPLSetConfigOption("OGR_CURRENT_DATE", saved);
  CPLFree(saved);
  free(inputs);
  free(names);
  if (st) {
    ih_mapmaker_summary_free(&s);
    remove_folder(tmp);
    return ih_error_prefix(err, "unit %zu (%s): ", id, u->name);
  }
  res->wall_s = ih_now_seconds() - t0;
  res->cpu_s = cpu_seconds() - c0;
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  res->peak_rss_kib = ru.ru_maxrss;
  res->objects = s.geojson_objects;
  snprintf(res->warnings, sizeof res->warnings, "%s", s.dem.warnings);
  snprintf(res->veg_note, sizeof res->veg_note, "%s", s.veg_note);

  char log[2048];
  snprintf(log, sizeof log,
           "unit %zu %s: core %.17g %.17g %.17g %.17g, extent %.17g %.17g %.17g %.17g, %zu input files\n"
           "DEM: %llu points of the chosen classes, %llu tiles of %g m cells\n"
           "%zu contours (%zu index), %zu knolls, %zu depressions, %zu slope lines, %zu form lines\n"
           "%zu cliffs, %zu boulders, %zu vegetation areas, %zu buildings, %zu water areas\n"
           "%zu objects in objects.gpkg (cut at the core)\n",
           id, u->name, u->core[0], u->core[1], u->core[2], u->core[3], u->extent[0], u->extent[1],
           u->extent[2], u->extent[3], u->n_inputs, (unsigned long long)s.dem.points_read,
           (unsigned long long)s.dem.tiles, s.dem.res_units * s.dem.unit_to_metre, s.contours,
           s.index_contours, s.knolls, s.depressions, s.slope_lines, s.form_lines, s.cliffs, s.boulders,
           s.veg_polygons, s.buildings, s.water_areas, s.geojson_objects);
  if (s.dem.warnings[0]) {
    size_t l = strlen(log);
    pathf(log + l, sizeof log - l, "warnings: %s\n", s.dem.warnings);
  }
  ih_mapmaker_summary_free(&s);
  char lp[4096];
  pathf(lp, sizeof lp, "%s/unit.log", tmp);
  if ((st = write_text(lp, log, err))) {
    remove_folder(tmp);
    return st;
  }
  json_w w;
  json_w_init(&w);
  json_w_object(&w);
  json_w_kv_int(&w, "id", (long long)id);
  json_w_kv_str(&w, "name", u->name);
  json_w_kv_str(&w, "status", "done");
  json_w_kv_fixed(&w, "wall_s", res->wall_s, 3);
  json_w_kv_fixed(&w, "cpu_s", res->cpu_s, 3);
  json_w_kv_int(&w, "peak_rss_kib", res->peak_rss_kib);
  json_w_kv_int(&w, "objects", (long long)res->objects);
  json_w_kv_str(&w, "isohyp_version", IH_VERSION);
  json_w_object_end(&w);
  size_t len;
  char *text = json_w_take(&w, &len);
  if (!text) {
    remove_folder(tmp);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory");
  }
  pathf(lp, sizeof lp, "%s/unit.json", tmp);
  st = write_text(lp, text, err);
  free(text);
  if (st) {
    remove_folder(tmp);
    return st;
  }
  if (rename(tmp, final)) {
    int e = errno;
    if (stat(path, &sb) == 0) { /* another run of the unit finished first */
      remove_folder(tmp);
      res->skipped = 1;
      return IH_OK;
    }
    remove_folder(tmp);
    return ih_fail(err, IH_ERR_IO, "%s: cannot rename to %s: %s", tmp, final, strerror(e));
  }
  return IH_OK;
}
