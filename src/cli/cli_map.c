/* src/cli/cli_map.c: option parsing and running for `isohyp map` and `isohyp demo`. */
#define _DEFAULT_SOURCE
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/cli.h"
#include "cli/cli_map.h"
#include "cli/cli_wmm.h"
#include "isohyp/cost.h"
#include "isohyp/omap.h"
#include "isohyp/options.h"

/* The tunable parameters (interval, method, iterations, naive-steps, optimize-*, basemap,
 * bezier-error, form-lines, scale, res, lambda, knoll-min/knoll-max) come from the one
 * table of include/isohyp/options.h: the same names, defaults and ranges as the web app.
 * A boolean is a flag (--form-lines) that also takes =on/=off. The options below are the
 * run's own (outputs, CRS, magnetic model, ...) and --knolls MIN,MAX for the two knoll
 * areas at once. */
enum {
  O_BASE = 256, O_FILTER, O_KNOLLS, O_SYMBOLS, O_DATE, O_WMM, O_DECL, O_GEOJSON, O_PNG,
  O_DPI, O_HILLSHADE, O_DEM, O_CLASSES, O_POLYGON, O_CRS, O_THREADS, O_SEED, O_SIZE,
  O_DENSITY, O_MEMORY, O_PARAM /* + the table's index */
};

#define MAX_OPTS 128 /* the fixed options and the whole options table (checked below) */

int cli_map_parse_ex(int argc, char **argv, const char *cmd, ih_mapmaker_options *o, cli_map_extra *x,
                     void (*help)(void), int demo) {
  static const struct option fixed[] = {
      {"output", required_argument, 0, 'o'}, {"base", required_argument, 0, O_BASE},
      {"filter", required_argument, 0, O_FILTER}, {"knolls", required_argument, 0, O_KNOLLS},
      {"symbols", required_argument, 0, O_SYMBOLS}, {"date", required_argument, 0, O_DATE},
      {"wmm", required_argument, 0, O_WMM}, {"declination", required_argument, 0, O_DECL},
      {"geojson", required_argument, 0, O_GEOJSON}, {"png", required_argument, 0, O_PNG},
      {"dpi", required_argument, 0, O_DPI}, {"hillshade", no_argument, 0, O_HILLSHADE},
      {"dem", required_argument, 0, O_DEM}, {"classes", required_argument, 0, O_CLASSES},
      {"polygon", required_argument, 0, O_POLYGON}, {"crs", required_argument, 0, O_CRS},
      {"threads", required_argument, 0, O_THREADS}, {"seed", required_argument, 0, O_SEED},
      {"size", required_argument, 0, O_SIZE}, {"density", required_argument, 0, O_DENSITY},
      {"memory", required_argument, 0, O_MEMORY},
      {"help", no_argument, 0, 'h'}};
  struct option opts[MAX_OPTS];
  size_t nopt = 0;
  for (size_t i = 0; i < sizeof fixed / sizeof *fixed; i++) opts[nopt++] = fixed[i];
  for (size_t i = 0; i < ih_param_count() && nopt + 1 < MAX_OPTS; i++) {
    const ih_param_desc *d = ih_param_at(i);
    opts[nopt++] = (struct option){d->name, d->type == IH_PARAM_BOOL ? optional_argument
                                                                     : required_argument,
                                   0, O_PARAM + (int)i};
  }
  opts[nopt] = (struct option){0, 0, 0, 0};
  if (nopt != sizeof fixed / sizeof *fixed + ih_param_count()) { /* never silently drop a table option */
    fprintf(stderr, "isohyp %s: internal error: %zu options do not fit MAX_OPTS %d\n", cmd,
            sizeof fixed / sizeof *fixed + ih_param_count(), MAX_OPTS);
    return 2;
  }
  ih_params p;
  ih_params_default(&p);
  ih_error err = {0};
  int res_given = 0, layers_given = 0;
  int c;
  long lv;
  double dv, v2[2];
  optind = 1;
  while ((c = getopt_long(argc, argv, "o:h", opts, NULL)) != -1) {
    if (c >= O_PARAM && c < O_PARAM + (int)ih_param_count()) {
      const ih_param_desc *d = ih_param_at((size_t)(c - O_PARAM));
      const char *v = optarg ? optarg : "on"; /* a bare boolean flag */
      if (ih_param_set_text(&p, d->name, v, &err))
        return cli_usage_error(cmd, "--%s: %s", d->name, err.message);
      if (!strcmp(d->name, "res")) res_given = 1;
      if (!strcmp(d->name, "layers")) layers_given = 1;
      continue;
    }
    if (c >= O_BASE && c < O_PARAM && optarg && x->n_given < 32)
      for (size_t f = 0; f < sizeof fixed / sizeof *fixed; f++)
        if (fixed[f].val == c) {
          x->given_name[x->n_given] = fixed[f].name;
          x->given_value[x->n_given++] = optarg;
        }
    switch (c) {
      case 'o':
        if (demo) x->demo_dir = optarg;
        else o->out_omap = optarg;
        break;
      case O_BASE:
        if (cli_parse_double(optarg, &dv)) return cli_usage_error(cmd, "--base wants metres");
        o->method.score.base = dv;
        break;
      case O_FILTER:
        if (cli_parse_int(optarg, &lv) || lv < 3 || lv > 101 || lv % 2 == 0) return cli_usage_error(cmd, "--filter wants an odd 3..101");
        o->method.smooth.filter = (int)lv;
        break;
      case O_KNOLLS:
        if (cli_parse_double_list(optarg, v2, 2) != 2 || v2[0] < 0 || v2[1] < v2[0] ||
            ih_param_set_number(&p, "knoll-min", v2[0], &err) ||
            ih_param_set_number(&p, "knoll-max", v2[1], &err))
          return cli_usage_error(cmd, "--knolls wants MIN,MAX in m² with 0 <= MIN <= MAX <= 1e6");
        break;
      case O_SYMBOLS: o->symbols = optarg; break;
      case O_DATE: x->date = optarg; break;
      case O_WMM: x->wmm = optarg; break;
      case O_DECL:
        if (cli_parse_double(optarg, &dv) || dv < -180 || dv > 180) return cli_usage_error(cmd, "--declination wants degrees");
        o->declination = dv;
        x->have_declination = 1;
        break;
      case O_GEOJSON: o->out_geojson = optarg; break;
      case O_PNG: o->out_png = optarg; break;
      case O_DPI:
        if (cli_parse_double(optarg, &dv) || dv < 10 || dv > 2400) return cli_usage_error(cmd, "--dpi wants 10..2400");
        o->png_dpi = dv;
        break;
      case O_HILLSHADE: o->png_hillshade = 1; break;
      case O_DEM: o->out_dem = optarg; break;
      case O_CLASSES:
        if (ih_dem_parse_classes(optarg, o->dem.classes)) return cli_usage_error(cmd, "--classes wants a list such as 2,9");
        break;
      case O_POLYGON: o->dem.polygon = optarg; break;
      case O_CRS: o->dem.crs = optarg; break;
      case O_THREADS:
        if (cli_parse_int(optarg, &lv) || lv < 0 || lv > 1024) return cli_usage_error(cmd, "--threads wants a number");
        o->dem.threads = (int)lv;
        break;
      case O_SEED:
        if (!demo || cli_parse_int(optarg, &lv)) return cli_usage_error(cmd, "--seed wants a number");
        x->seed = lv;
        break;
      case O_SIZE:
        if (!demo || cli_parse_double(optarg, &dv) || dv < 50 || dv > 5000) return cli_usage_error(cmd, "--size wants metres in 50..5000");
        x->size = dv;
        break;
      case O_DENSITY:
        if (!demo || cli_parse_double(optarg, &dv) || dv <= 0 || dv > 100) return cli_usage_error(cmd, "--density wants points/m² in 0..100");
        x->density = dv;
        break;
      case O_MEMORY: /* a resource limit of this run, not a tunable of the table: the
                        server keeps its own (src/server/cost.c) */
        if (cli_parse_double(optarg, &dv) || !(dv >= 0) || dv > 16777216)
          return cli_usage_error(cmd, "--memory wants MiB, 0..16777216 (0: half the physical memory)");
        o->memory_budget = ih_cost_memory_budget(dv);
        break;
      case 'h': help(); return IH_EXIT_OK;
      default: return cli_usage_error(cmd, "unknown option");
    }
  }
  if (ih_params_apply(&p, o, &err)) return cli_usage_error(cmd, "%s", err.message);
  /* an explicit --res X also resamples a DEM input (--res auto keeps its cells) */
  if (res_given && p.res != IH_DEM_RES_AUTO) o->dem.resample = 1;
  if (layers_given) o->refresh = 1; /* --layers all too: the map's hand-drawn objects kept */
  x->basemap = p.basemap;
  x->params = p;
  x->first_input = optind;
  return -1;
}

void cli_param_help(const ih_param_desc *d) {
  char def[64], head[80], range[96] = "";
  ih_param_format_default(d, def, sizeof def);
  if (d->type == IH_PARAM_BOOL)
    snprintf(head, sizeof head, "--%s[=off]", d->name);
  else if (d->type == IH_PARAM_FILES)
    snprintf(head, sizeof head, "--%s FILE", d->name);
  else if (d->type == IH_PARAM_NAMES)
    snprintf(head, sizeof head, "--%s LIST", d->name);
  else
    snprintf(head, sizeof head, "--%s %s", d->name,
             d->type == IH_PARAM_CHOICE ? "NAME" : d->type == IH_PARAM_INT ? "N" : "X");
  if (d->type == IH_PARAM_NUMBER || d->type == IH_PARAM_INT || d->type == IH_PARAM_LIMIT)
    snprintf(range, sizeof range, "%.15g..%.15g%s%s%s, ", d->min, d->max, *d->unit ? " " : "",
             d->unit, d->type == IH_PARAM_LIMIT ? " or none" : "");
  else if (d->type == IH_PARAM_CHOICE || d->type == IH_PARAM_NAMES) {
    size_t len = 0;
    for (size_t k = 0; d->choices[k] && len < sizeof range; k++)
      len += (size_t)snprintf(range + len, sizeof range - len, "%s%s", k ? "|" : "",
                              d->choices[k]);
    if (len + 2 < sizeof range) strcat(range, ", ");
  }
  printf("  %-26s %s (%sdefault %s)\n", head, d->help, range, def);
}

void cli_map_options_help(void) {
  for (size_t i = 0; i < ih_param_count(); i++) cli_param_help(ih_param_at(i));
}

int cli_map_execute(const char *const *inputs, size_t n, ih_mapmaker_options *o, const cli_map_extra *x) {
  ih_error err = {0};
  const char **ins = malloc((n + 3 + o->n_vector) * sizeof *ins);
  if (!ins) {
    fprintf(stderr, "isohyp: out of memory\n");
    return IH_EXIT_FAILED;
  }
  for (size_t k = 0; k < n; k++) ins[k] = inputs[k];
  ins[n] = o->dem.polygon;
  ins[n + 1] = o->symbols;
  ins[n + 2] = x->wmm;
  for (size_t k = 0; k < o->n_vector; k++) ins[n + 3 + k] = o->vector[k];
  const char *outs[4] = {o->out_omap, o->out_geojson, o->out_dem, o->out_png};
  int rc = cli_outputs_check(x->demo_dir ? "demo" : "map", ins, n + 3 + o->n_vector, outs, 4);
  free(ins);
  if (rc) return rc;
  if (x->date) {
    if (ih_parse_decimal_year(x->date, &o->decimal_year, &err)) {
      cli_print_error(&err);
      return IH_EXIT_USAGE;
    }
  } else {
    time_t t = time(NULL);
    struct tm tm;
    localtime_r(&t, &tm);
    ih_decimal_year(tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, &o->decimal_year, &err);
  }
  ih_wmm_model *wmm = NULL;
  if (!x->have_declination) {
    if (cli_wmm_load(x->wmm, &wmm)) {
      fprintf(stderr, "isohyp: (or give the declination yourself with --declination D)\n");
      return IH_EXIT_FAILED;
    }
  }
  o->wmm = wmm;
  cli_progress pr;
  cli_progress_init(&pr, "map");
  o->progress = (ih_progress){cli_progress_cb, &pr};
  ih_mapmaker_summary s;
  ih_status st = ih_mapmaker_run(inputs, n, o, &s, &err);
  cli_progress_done(&pr);
  ih_wmm_free(wmm);
  if (s.dem.warnings[0]) {
    char *line = strtok(s.dem.warnings, "\n");
    while (line) {
      fprintf(stderr, "isohyp: warning: %s\n", line);
      line = strtok(NULL, "\n");
    }
  }
  if (st) {
    cli_print_error(&err);
    ih_mapmaker_summary_free(&s);
    return s.refused ? IH_EXIT_USAGE : IH_EXIT_FAILED; /* a value that cannot work */
  }
  if (s.units) { /* mapped in work units (src/pipeline/map_units.c): the merge's counts */
    printf("%s: 1:%u, EPSG:%d, DEM cells %g m; mapped in %zu work units of %g m (map-unit), merged: %zu objects, "
           "%zu lines (%zu joins at unit edges), %zu areas; declination %.2f°, grivation %.2f°; peak RSS %.0f MiB\n",
           o->out_omap, o->scale, s.epsg, s.dem.res_m, s.units, o->map_unit, s.objects, s.merged_lines,
           s.merged_joins, s.merged_areas, s.declination, s.grivation, s.unit_peak_rss_kib / 1024.0);
    if (s.merged_codes[0]) printf("%s: objects by ISOM code: %s\n", o->out_omap, s.merged_codes);
    if (s.veg_note[0]) printf("isohyp: %s\n", s.veg_note);
    if (o->out_geojson) printf("%s: every object with its ISOM code\n", o->out_geojson);
    if (s.templates) /* the units' template GeoTIFFs, mosaicked by the merge */
      printf("%s: %zu templates (hillshade, slope%s) beside it, mosaics of the units'\n", o->out_omap, s.templates,
             s.templates > 2 ? ", canopy height, vegetation density" : "");
    if (o->out_dem) printf("%s: the DEM, a mosaic of the units'\n", o->out_dem);
    fprintf(stderr, "isohyp: times: units %.2fs, merge %.2fs\n", s.seconds_dem, s.seconds_write);
    ih_mapmaker_summary_free(&s);
    return IH_EXIT_OK;
  }
  printf("%s: 1:%u, EPSG:%d, %zu contours (%zu index), %zu knolls, %zu elongated knolls, %zu depressions, "
         "%zu slope lines, %zu form lines; declination %.2f°, convergence %.2f°, grivation %.2f°\n",
         o->out_omap, o->scale, s.epsg, s.contours, s.index_contours, s.knolls, s.elongated_knolls,
         s.depressions, s.slope_lines, s.form_lines, s.declination, s.convergence, s.grivation);
  if (s.refreshed) {
    printf("%s: refreshed: kept %zu objects, replaced %zu of the layers", o->out_omap, s.refresh_kept,
           s.refresh_removed);
    for (int k = 0; k < IH_MAP_LAYER_COUNT; k++)
      if (o->layers & (1u << k)) printf(" %s", ih_map_layer_name(k));
    printf(" by %zu new ones; its georeferencing and symbols as they were; %zu templates of those layers "
           "written anew (%zu not linked before, now linked), the others as they were\n", s.objects, s.templates,
           s.refresh_templates);
  }
  printf("%s: %zu cliffs (%zu impassable), %zu boulders (%zu large), %zu magnetic north lines\n",
         o->out_omap, s.cliffs, s.impassable_cliffs, s.boulders, s.large_boulders, s.north_lines);
  if (s.dem.density_measured)
    printf("%s: DEM cells %.4g m, chosen from %.3g ground points per m² over the %.0f m² they "
           "cover (--res to set them)\n", o->out_omap, s.dem.res_m, s.dem.density, s.dem.covered_m2);
  if (s.veg_polygons) {
    printf("%s: vegetation %zu areas (ha:", o->out_omap, s.veg_polygons);
    for (int c = 1; c < IH_VEG_CLASSES; c++)
      if (s.veg_area_m2[c] > 0) printf(" %s %.2f", ih_veg_code(c), s.veg_area_m2[c] / 1e4);
    printf(")\n");
  }
  if (s.veg_note[0]) printf("isohyp: %s\n", s.veg_note);
  if (s.building_source == IH_BLD_CLASS6)
    printf("%s: %zu buildings from %zu class 6 returns\n", o->out_omap, s.buildings, s.building_returns);
  else if (s.building_source == IH_BLD_ROOFS)
    printf("%s: %zu buildings from flat roofs (%zu single returns; %s)\n", o->out_omap, s.buildings,
           s.roof_returns, s.building_returns ? "asked for: the class 6 returns are not used" : "the input has no class 6");
  if (s.water_returns || s.lakes)
    printf("%s: %zu water areas (301, %.0f m²) from %zu class 9 returns\n", o->out_omap, s.water_areas, s.water_area_m2, s.water_returns);
  if (s.shallow_areas)
    printf("%s: of them %zu shallow water areas (302, %.0f m²): emergent returns among the water's\n", o->out_omap,
           s.shallow_areas, s.shallow_area_m2);
  if (s.lakes || s.gaps_not_level)
    printf("%s: %zu lakes without returns (least confidence %.2f, rim spread up to %.2f m); %zu enclosed gaps "
           "without returns not level, left out\n", o->out_omap, s.lakes, s.lake_confidence_min, s.lake_spread_max,
           s.gaps_not_level);
  if (s.intensity_singles)
    printf("%s: intensity filter: %zu areas (%s) from %zu of %zu single ground returns in range\n", o->out_omap,
           s.intensity_areas, o->intensity_symbol, s.intensity_picked, s.intensity_singles);
  if (o->n_vector)
    printf("%s: %zu objects from the vector data (%zu features read, %zu not in the mapping "
           "table, %zu outside the map); they replace %zu lidar buildings and %zu lidar water areas\n",
           o->out_omap, s.vector_objects, s.vector_read, s.vector_unmapped, s.vector_outside,
           s.vector_replaced_buildings, s.vector_replaced_water);
  if (s.vector_invalid)
    fprintf(stderr, "isohyp: warning: %zu vector features were left out: PROJ could not reproject "
                    "them to the map's CRS or GEOS could not clip them, even made valid\n", s.vector_invalid);
  if (s.basemap_contours)
    printf("%s: base map: %zu contours every %g m (101.2, a hidden helper symbol)\n", o->out_omap,
           s.basemap_contours, o->basemap);
  if (s.templates && !s.refreshed)
    printf("%s: %zu templates (hillshade, slope%s) beside it\n", o->out_omap, s.templates,
           s.templates > 2 ? ", canopy height, vegetation density" : "");
  if (o->out_png) printf("%s: the whole map as a picture, %g dpi at 1:%u\n", o->out_png, o->png_dpi, o->scale);
  if (o->out_geojson && (s.refreshed || o->layers != IH_MAP_LAYERS_ALL))
    printf("%s: %zu features of the named layers written anew, %zu of the other layers kept from the file there\n",
           o->out_geojson, s.geojson_objects - s.geojson_kept, s.geojson_kept);
  else if (o->out_geojson)
    printf("%s: every object with its ISOM code\n", o->out_geojson);
  if (o->out_dem) printf("%s: the DEM\n", o->out_dem);
  fprintf(stderr, "isohyp: times: DEM %.2fs, vegetation %.2fs, buildings %.2fs, method %.2fs, contours %.2fs, cartography %.2fs, relief %.2fs, writing %.2fs (picture %.2fs)\n",
          s.seconds_dem, s.seconds_veg, s.seconds_buildings, s.seconds_method, s.seconds_contours, s.seconds_carto,
          s.seconds_relief, s.seconds_write, s.seconds_png);
  ih_mapmaker_summary_free(&s);
  return IH_EXIT_OK;
}
