/* src/pipeline/map_units.c: `isohyp map` of a large survey in bounded memory (issue 13,
 * "peak memory stays flat as the area grows"; include/isohyp/mapmaker.h, map_unit).
 *
 * The one-machine map holds whole-area rasters (the DEM mosaic, the method's result, the
 * vegetation counters and summed-area tables, the class, building and water grids: about
 * 90 bytes a m² at 0.5 m cells, bench/bench_map_area.sh), so its peak grows with the area.
 * A lidar survey whose headers' bounds are wider or taller than map_unit is mapped instead
 * with the work-unit machinery of `isohyp plan / run / merge` (include/isohyp/cluster.h,
 * merge.h, docs/cluster.md), in this process: the plan of units of map_unit on the CRS's
 * grid, each unit run (ih_unit_run) one after the other, wave by wave, with the overlaps of
 * finished neighbours frozen (naive, optimize), then the merge into out_omap. Each unit's
 * run frees what it held before the next starts, so the peak is that of one unit (its
 * extent: map_unit plus the overlap on each side) plus the merged map's objects, which
 * grow with the area by nature. The units are seamless (the slurm end-to-end test's
 * tolerances, tests/cluster/check_merge.py "run"; tests/map/test_map_units.sh checks this
 * run against the in-memory map the same way).
 *
 * The units live in a hidden folder beside out_omap (.NAME.units-PID: the output's disk,
 * not /tmp, since the units' surfaces are 4 bytes a cell), removed at the end, success or
 * not. The template GeoTIFFs (templates on) are each unit's, cut at its core
 * (src/cluster/unit_run.c, src/pipeline/map_templates.c), mosaicked by the merge into
 * MAP.KIND.tif and linked in the map (src/cluster/merge_rasters.c), streamed through GDAL,
 * so they hold no whole-area raster either; so are out_dem (--dem: the units' dem.tif) and
 * out_surface (the units' surface.tif), all in the map's output set. Not in units, so
 * mapped in memory as before: DEM inputs (the plan reads LAS headers), a refresh of an
 * existing map (--layers), a polygon or in-memory area, and the outputs the merge does not
 * make (--png, a GeoJSON named other than .gpkg, .geojson or .json); and a survey one of whose units has too few
 * points to grid a DEM tile (IH_ERR_EMPTY from the unit: before, the whole map failed
 * there, where the in-memory map grids the tiles that have points; a unit run by
 * `isohyp run` still fails). The DEM cell with res auto is the plan's,
 * from the headers' density of all returns (ih_plan_build), not the ground points'
 * density the in-memory map measures.
 * Written here, not taken from a library: the pieces are isohyp's own (plan, unit, merge).
 */
#define _DEFAULT_SOURCE
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "isohyp/cluster.h"
#include "isohyp/mapmaker.h"
#include "isohyp/merge.h"
#include "isohyp/omap.h"
#include "pipeline/map_units.h"

static int ends_with(const char *s, const char *ext) {
  size_t n = strlen(s), m = strlen(ext);
  return n > m && !strcasecmp(s + n - m, ext);
}

/* line (of a unit's warnings) onto the map's, unless the map's hold it already: units
 * say the same things of the same files */
static void add_line_once(char *all, size_t cap, const char *line, size_t len) {
  size_t have = strlen(all);
  for (const char *q = all; *q;) {
    const char *e = strchr(q, '\n');
    size_t l = e ? (size_t)(e - q) : strlen(q);
    if (l == len && !memcmp(q, line, len)) return;
    q += l + (e != NULL);
  }
  if (have + len + 2 > cap) return;
  memcpy(all + have, line, len);
  all[have + len] = '\n';
  all[have + len + 1] = '\0';
}

/* what a unit's run said, onto the map's summary; veg_units counts the units that had no
 * vegetation to map (the map has none only when every unit had none) */
static void gather_notes(ih_mapmaker_summary *s, const ih_unit_result *r, size_t *veg_units) {
  for (const char *q = r->warnings; *q;) {
    const char *e = strchr(q, '\n');
    size_t l = e ? (size_t)(e - q) : strlen(q);
    if (l) add_line_once(s->dem.warnings, sizeof s->dem.warnings, q, l);
    q += l + (e != NULL);
  }
  if (r->veg_note[0]) {
    if (!(*veg_units)++) snprintf(s->veg_note, sizeof s->veg_note, "%s", r->veg_note);
  }
}

typedef struct unit_progress {
  const ih_mapmaker_options *o;
  size_t k, n; /* unit k of n; the merge is the last 5 % */
} unit_progress;

static int unit_cb(void *user, uint64_t done, uint64_t total) {
  unit_progress *p = user;
  if (!p->o->progress.fn || !total) return 0;
  double f = ((double)p->k + (double)done / (double)total) / (double)p->n;
  return p->o->progress.fn(p->o->progress.user, (uint64_t)(950 * f), 1000);
}

int ih__map_units_apply(const char *const *inputs, size_t n, const ih_mapmaker_options *o) {
  if (o->has_core || !(o->map_unit > 0) || isinf(o->map_unit) || !o->out_omap) return 0;
  if (o->dem_given || o->out_blank) return 0; /* the page's preview: its own window */
  if (o->dem.polygon || o->dem.area.kind != IH_DEM_AREA_NONE) return 0;
  if (o->out_png ||
      (o->out_geojson && !ends_with(o->out_geojson, ".gpkg") && !ends_with(o->out_geojson, ".geojson") &&
       !ends_with(o->out_geojson, ".json")))
    return 0;
  if (o->layers && (o->layers & IH_MAP_LAYERS_ALL) != IH_MAP_LAYERS_ALL) return 0;
  if (!n) return 0;
  for (size_t k = 0; k < n; k++)
    if (!ends_with(inputs[k], ".las") && !ends_with(inputs[k], ".laz")) return 0;
  return 1;
}

ih_status ih__map_units_run(const char *const *inputs, size_t n, const ih_mapmaker_options *o,
                            ih_mapmaker_summary *s, int *done, ih_error *err) {
  *done = 0;
  if (!ih__map_units_apply(inputs, n, o)) return IH_OK;
  /* the folder of the units, beside the map */
  char dir[4096], plan_path[4200];
  const char *slash = strrchr(o->out_omap, '/');
  const char *base = slash ? slash + 1 : o->out_omap;
  int dl = slash ? (int)(slash - o->out_omap) : 1;
  const char *dpart = slash ? o->out_omap : ".";
  if (slash == o->out_omap) dl = 1; /* "/map.omap" */
  if (snprintf(dir, sizeof dir, "%.*s/.%s.units-%ld", dl, dpart, base, (long)getpid()) >= (int)sizeof dir - 64)
    return ih_fail(err, IH_ERR_ARG, "%.100s...: the map's path is too long", o->out_omap);
  snprintf(plan_path, sizeof plan_path, "%s/PLAN.json", dir);

  /* the inputs by absolute path (a unit resolves relative ones against the plan's folder) */
  char **abs = calloc(n, sizeof *abs);
  int bad = !abs;
  for (size_t k = 0; k < n && !bad; k++) bad = !(abs[k] = realpath(inputs[k], NULL));
  ih_plan p = {0};
  ih_plan_options po = {.unit = o->map_unit, .map = o, .res = o->dem.res, .crs = o->dem.crs};
  ih_error perr = {0};
  ih_status st = bad ? IH_ERR_IO : ih_plan_build((const char *const *)abs, n, &po, &p, &perr);
  for (size_t k = 0; abs && k < n; k++) free(abs[k]);
  free(abs);
  if (st == IH_ERR_ARG && strstr(perr.message, "overlap"))
    return ih_fail(err, IH_ERR_ARG, "map-unit %g m: %s", o->map_unit, perr.message);
  if (st) return IH_OK; /* what the headers alone cannot settle: the in-memory run says it */
  double b[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (size_t k = 0; k < p.n_inputs; k++) {
    const double *ib = p.inputs[k].bounds;
    if (ib[0] < b[0]) b[0] = ib[0];
    if (ib[1] < b[1]) b[1] = ib[1];
    if (ib[2] > b[2]) b[2] = ib[2];
    if (ib[3] > b[3]) b[3] = ib[3];
  }
  if (!(b[2] - b[0] > o->map_unit || b[3] - b[1] > o->map_unit) || p.n_units < 2) {
    ih_plan_free(&p);
    return IH_OK; /* small: in memory, the map as it always was */
  }
  *done = 1;
  char parent[4096], prefix[300];
  snprintf(parent, sizeof parent, "%.*s", dl, dpart);
  snprintf(prefix, sizeof prefix, ".%s.units-", base);
  ih__sweep_dead(parent, prefix); /* the units' folders of earlier runs that were killed */
  if (mkdir(dir, 0777)) {
    st = ih_fail(err, IH_ERR_IO, "%s: cannot make the folder of the map's units: %s", dir, strerror(errno));
    ih_plan_free(&p);
    return st;
  }
  /* the peak stays one unit's when the program fixes the allocator's mmap threshold
   * (src/cli/cli_alloc.c): a process-wide setting, the program's, not set here */
  double t0 = ih_now_seconds();
  ih_mapmaker_options uo = *o;
  uo.dem.res = p.res; /* every unit the same cells */
  uo.dem.resample = 1;
  unit_progress up = {o, 0, p.n_units};
  uo.progress = (ih_progress){unit_cb, &up};
  size_t k = 0, veg_units = 0;
  for (int w = 0; w < 4 && !st; w++) /* the waves in order: earlier neighbours are finished */
    for (size_t i = 0; !st; i++) {
      size_t id = ih_plan_wave_unit(&p, w, i);
      if (id == (size_t)-1) break;
      up.k = k++;
      ih_unit_result r;
      st = ih_unit_run(&p, plan_path, id, &uo, 1, &r, err);
      if (!st && r.peak_rss_kib > s->unit_peak_rss_kib) s->unit_peak_rss_kib = r.peak_rss_kib;
      if (!st) gather_notes(s, &r, &veg_units);
    }
  s->seconds_dem = ih_now_seconds() - t0; /* the units' whole runs */
  if (st == IH_ERR_EMPTY) {
    /* a unit of too few points to grid one DEM tile (a sparse survey: the headers' bounds
     * are wide, the points few), which the whole survey's DEM may still grid: mapped in
     * memory instead, which either makes the map or says why not */
    ih_plan_free(&p);
    ih__remove_tree(dir);
    s->unit_peak_rss_kib = 0;
    *done = 0;
    return IH_OK;
  }

  /* the merge: a GeoPackage first (when asked), then the map, which is the run's result */
  ih_merge_unit *mu = st ? NULL : calloc(p.n_units, sizeof *mu);
  char *mdirs = st ? NULL : malloc(p.n_units * 4200);
  double *bounds = st ? NULL : malloc((p.n_inputs ? p.n_inputs : 1) * 4 * sizeof *bounds);
  if (!st && (!mu || !mdirs || !bounds)) st = ih_fail(err, IH_ERR_NOMEM, "out of memory");
  ih_merge_summary ms = {0};
  if (!st) {
    for (size_t u = 0; u < p.n_units; u++) {
      char *d = mdirs + u * 4200;
      snprintf(d, 4200, "%s/%s", dir, p.units[u].dir);
      mu[u] = (ih_merge_unit){.name = p.units[u].name, .dir = d};
      memcpy(mu[u].core, p.units[u].core, sizeof mu[u].core);
    }
    for (size_t i = 0; i < p.n_inputs; i++) memcpy(bounds + 4 * i, p.inputs[i].bounds, 4 * sizeof *bounds);
    ih_merge_options mo;
    ih_merge_options_default(&mo);
    mo.units = mu;
    mo.nunits = p.n_units;
    mo.epsg = p.epsg;
    mo.crs_wkt = p.crs_wkt;
    mo.input_bounds = bounds;
    mo.ninputs = p.n_inputs;
    mo.scale = o->scale;
    mo.symbols = o->symbols;
    mo.north_lines = o->relief.north_lines;
    mo.decimal_year = o->decimal_year;
    mo.wmm = o->wmm;
    mo.declination_deg = o->declination;
    double tw = ih_now_seconds();
    if (o->out_geojson) {
      mo.out = o->out_geojson;
      mo.templates = 0;
      st = ih_merge_run(&mo, &ms, err);
    }
    if (!st) { /* the map, its templates (the units' mosaics), and the DEM and surface asked for */
      mo.out = o->out_omap;
      mo.templates = o->templates;
      mo.out_dem = o->out_dem;
      mo.out_surface = o->out_surface;
      st = ih_merge_run(&mo, &ms, err);
      if (st && o->out_geojson) unlink(o->out_geojson); /* all or nothing */
    }
    s->seconds_write = ih_now_seconds() - tw;
  }
  if (!st) {
    s->units = p.n_units;
    s->objects = ms.objects;
    s->merged_lines = ms.lines_out;
    s->merged_joins = ms.joins;
    s->merged_areas = ms.areas_out;
    ih_merge_codes_text(&ms, s->merged_codes, sizeof s->merged_codes);
    s->declination = ms.declination;
    s->grivation = ms.grivation;
    s->convergence = ms.declination - ms.grivation; /* grivation = declination - convergence */
    s->epsg = p.epsg;
    s->dem.res_m = p.res;
    s->templates = ms.templates;
    if (veg_units < p.n_units) s->veg_note[0] = '\0'; /* some unit has vegetation */
    if (o->progress.fn) o->progress.fn(o->progress.user, 1000, 1000);
  }
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  if (ru.ru_maxrss > s->unit_peak_rss_kib) s->unit_peak_rss_kib = ru.ru_maxrss;
  free(mu);
  free(mdirs);
  free(bounds);
  ih_plan_free(&p);
  ih__remove_tree(dir);
  return st;
}
