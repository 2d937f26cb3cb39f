/* tests/unit/test_options.c: the map-options table (include/isohyp/options.h): defaults,
 * ranges, text parsing, and the rendered `isohyp map` command line, whose words are read
 * back by /bin/sh (the shell is the independent judge of the quoting). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/mapmaker.h"
#include "isohyp/dem.h"
#include "isohyp/omap.h"
#include "isohyp/options.h"

/* Run `printf '%s\n' WORDS` in sh and compare the lines with want[]. */
static int shell_words_are(const char *words, const char *const *want, size_t n) {
  char *cmd = malloc(strlen(words) + 32);
  sprintf(cmd, "printf '%%s\\n' %s", words);
  FILE *f = popen(cmd, "r");
  free(cmd);
  if (!f) return 0;
  char line[4096];
  size_t k = 0;
  int ok = 1;
  while (fgets(line, sizeof line, f)) {
    line[strcspn(line, "\n")] = '\0';
    if (k >= n || strcmp(line, want[k])) ok = 0;
    k++;
  }
  pclose(f);
  return ok && k == n;
}

int main(void) {
  ih_params o;
  ih_error err;
  ih_params_default(&o);
  CHECK(ih_param_count() == 56);
  /* map-unit: 1000 m, 100..100000 or none (one map in memory), into the run's map_unit */
  CHECK(o.map_unit == 1000);
  {
    ih_params v;
    ih_params_default(&v);
    CHECK(ih_param_set_text(&v, "map-unit", "none", &err) == IH_OK && isinf(v.map_unit));
    CHECK(ih_param_set_text(&v, "map-unit", "50", &err) == IH_ERR_ARG);
    CHECK(ih_param_set_text(&v, "map-unit", "250", &err) == IH_OK && v.map_unit == 250);
    ih_mapmaker_options mo;
    ih_mapmaker_options_default(&mo);
    CHECK(mo.map_unit == 1000);
    CHECK(ih_params_apply(&v, &mo, &err) == IH_OK && mo.map_unit == 250);
  }
  CHECK(o.water == 1 && o.water_min_area == 64);
  CHECK(o.water_lakes == 1 && o.water_lake_spread == 0.3 && o.water_lake_min_area == 250);
  CHECK(o.water_shallow == 1 && o.water_shallow_share == 0.25);
  CHECK(o.intensity == 0 && o.intensity_min == 0 && o.intensity_max == 6000 && o.intensity_symbol == 301);
  CHECK(o.buildings == 1 && o.building_min_area == 56.25 && o.building_source == IH_BLD_AUTO);
  CHECK(o.building_roof_height == 2 && o.building_roof_rms == 0.15 && o.building_roof_single == 0.85);
  CHECK(ih_param_set_text(&o, "building-source", "roofs", &err) == IH_OK && o.building_source == IH_BLD_ROOFS);
  CHECK(ih_param_set_text(&o, "building-source", "lidar", &err) != IH_OK);
  CHECK(ih_param_set_text(&o, "building-roof-single", "1.5", &err) != IH_OK);
  ih_params_default(&o);
  CHECK(o.vegetation == 1 && o.veg_cell == 2 && o.veg_under_min == 0.25 && o.veg_under_max == 1.2);
  CHECK(o.veg_low_min == 0.5 && o.veg_low_max == 3 && o.veg_open_cover == 0.25);
  CHECK(o.interval == 5 && o.method == IH_METHOD_SMOOTH && o.iterations == 3);
  CHECK(o.basemap == 0 && o.knoll_min == 10 && o.knoll_max == 160 && o.bezier_error == 1);
  CHECK(o.naive_steps == 4 && o.optimize_evaluations == 60 && o.optimize_seed == 1);
  CHECK(o.form_lines == 0 && o.scale == 15000 && o.res == IH_DEM_RES_AUTO && o.lambda == 0.01);
  CHECK(o.cliffs == 1 && o.cliff_small == 1.15 && o.cliff_large == 2.0 && o.cliff_min_length == 9);
  CHECK(o.boulders == 1 && o.boulder_min == 1 && o.north_lines == 1 && o.templates == 1);
  CHECK(ih_params_check(&o, &err) == IH_OK);

  /* res: "auto" is its 0 (the cell size from the density, dem.h), read and written as the
   * word; any other value stays in the range */
  {
    ih_params a;
    ih_params_default(&a);
    const ih_param_desc *rd = ih_param_find("res");
    char t[32];
    ih_param_format(&a, rd, t, sizeof t);
    CHECK(!strcmp(t, "auto"));
    CHECK(ih_param_set_text(&a, "res", "1.5", &err) == IH_OK && a.res == 1.5);
    ih_param_format(&a, rd, t, sizeof t);
    CHECK(!strcmp(t, "1.5"));
    CHECK(ih_param_set_text(&a, "res", "auto", &err) == IH_OK && a.res == 0);
    CHECK(ih_param_set_number(&a, "res", 0, &err) == IH_OK);
    CHECK(ih_param_set_text(&a, "res", "0.001", &err) == IH_ERR_ARG && strstr(err.message, "or auto"));
    CHECK(ih_param_set_text(&a, "res", "autox", &err) == IH_ERR_ARG);
    CHECK(ih_param_find("interval")->zero_name == NULL);
    CHECK(ih_param_set_number(&a, "interval", 0, &err) == IH_ERR_ARG);
    /* the command line leaves auto out (the default) and writes a set value */
    char cmd[256];
    ih_params_command(&a, NULL, 0, NULL, 0, cmd, sizeof cmd);
    CHECK(strstr(cmd, "--res") == NULL);
    ih_params_command(&a, NULL, 0, NULL, 1, cmd, sizeof cmd);
    CHECK(strstr(cmd, "--res auto") != NULL);
  }

  /* every option: its default as text reads back to the default; names are unique */
  for (size_t i = 0; i < ih_param_count(); i++) {
    const ih_param_desc *d = ih_param_at(i);
    CHECK(ih_param_find(d->name) == d);
    char t[64];
    ih_param_format_default(d, t, sizeof t);
    ih_params x;
    memset(&x, 0, sizeof x);
    ih_params_default(&x);
    CHECK_MSG(ih_param_set_text(&x, d->name, t, &err) == IH_OK, "%s %s", d->name, t);
    CHECK(ih_param_get_number(&x, d) == d->def);
    if (d->type == IH_PARAM_NUMBER || d->type == IH_PARAM_INT) {
      CHECK((d->zero_name && d->def == 0) || (d->min <= d->def && d->def <= d->max));
      CHECK(ih_param_set_number(&x, d->name, d->min, &err) == IH_OK);
      CHECK(ih_param_set_number(&x, d->name, d->max, &err) == IH_OK);
      CHECK(ih_param_set_number(&x, d->name, d->max + 1, &err) == IH_ERR_ARG);
      CHECK(ih_param_set_number(&x, d->name, d->min - 1, &err) == IH_ERR_ARG);
      CHECK(strstr(err.message, d->name) != NULL);
    }
  }
  CHECK(ih_param_find("nope") == NULL);
  CHECK(ih_param_set_text(&o, "nope", "1", &err) == IH_ERR_ARG);

  /* text */
  CHECK(ih_param_set_text(&o, "interval", "2.5", &err) == IH_OK && o.interval == 2.5);
  CHECK(ih_param_set_text(&o, "interval", "0.05", &err) == IH_ERR_ARG && o.interval == 2.5);
  CHECK(strstr(err.message, "0.1") && strstr(err.message, "1000"));
  CHECK(ih_param_set_text(&o, "interval", "2.5x", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "interval", "0x10", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "interval", "nan", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "interval", "", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "iterations", "2.5", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "iterations", "7", &err) == IH_OK && o.iterations == 7);
  CHECK(ih_param_set_text(&o, "method", "raw", &err) == IH_OK && o.method == IH_METHOD_RAW);
  CHECK(ih_param_set_text(&o, "method", "best", &err) == IH_ERR_ARG);
  CHECK(strstr(err.message, "raw, smooth, naive, optimize") != NULL);
  CHECK(ih_param_set_text(&o, "scale", "10000", &err) == IH_OK && o.scale == 10000);
  CHECK(ih_param_set_number(&o, "scale", 12000, &err) == IH_ERR_ARG && o.scale == 10000);
  CHECK(ih_param_set_number(&o, "scale", 15000, &err) == IH_OK && o.scale == 15000);
  CHECK(ih_param_set_text(&o, "form-lines", "off", &err) == IH_OK && o.form_lines == 0);
  CHECK(ih_param_set_text(&o, "form-lines", "TRUE", &err) == IH_OK && o.form_lines == 1);
  CHECK(ih_param_set_text(&o, "form-lines", "maybe", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_number(&o, "form-lines", 0.5, &err) == IH_ERR_ARG);
  CHECK(strcmp(ih_method_name(IH_METHOD_OPTIMIZE), "optimize") == 0);
  /* a LIMIT: a number in range, or none (INFINITY); anything else names the option */
  CHECK(o.max_shift == 0.25);
  CHECK(ih_param_set_text(&o, "max-shift", "none", &err) == IH_OK && isinf(o.max_shift));
  {
    char t[32];
    ih_param_format(&o, ih_param_find("max-shift"), t, sizeof t);
    CHECK(strcmp(t, "none") == 0);
  }
  CHECK(ih_params_check(&o, &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "max-shift", "0.125", &err) == IH_OK && o.max_shift == 0.125);
  CHECK(ih_param_set_text(&o, "max-shift", "11", &err) == IH_ERR_ARG && o.max_shift == 0.125);
  CHECK(strstr(err.message, "max-shift") && strstr(err.message, "0 to 10") &&
        strstr(err.message, "or none"));
  CHECK(ih_param_set_text(&o, "max-shift", "-0.1", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "max-shift", "nan", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_text(&o, "max-shift", "nonsense", &err) == IH_ERR_ARG);
  CHECK(ih_param_set_number(&o, "max-shift", NAN, &err) == IH_ERR_ARG);
  CHECK(ih_param_set_number(&o, "max-shift", -INFINITY, &err) == IH_ERR_ARG);
  CHECK(ih_param_set_number(&o, "max-shift", INFINITY, &err) == IH_OK && isinf(o.max_shift));
  {
    ih_method_options mo;
    ih_method_options_default(&mo);
    ih_params_method_options(&o, &mo);
    CHECK(isinf(mo.max_shift) && ih_method_options_check(&mo, &err) == IH_OK);
    const char *in[] = {"a.laz"};
    char line[256];
    ih_params_command(&o, in, 1, NULL, 0, line, sizeof line);
    CHECK_MSG(strstr(line, "--max-shift none") != NULL, "%s", line);
    mo.max_shift = -1;
    CHECK(ih_method_options_check(&mo, &err) == IH_ERR_ARG && strstr(err.message, "max shift"));
  }

  /* knoll-min above knoll-max */
  ih_params_default(&o);
  o.knoll_min = 200;
  CHECK(ih_params_check(&o, &err) == IH_ERR_ARG && strstr(err.message, "knoll-max"));
  o.knoll_min = 10;
  o.interval = 0.01; /* set directly, out of range */
  CHECK(ih_params_check(&o, &err) == IH_ERR_ARG);

  /* the command line */
  ih_params_default(&o);
  char buf[1024];
  const char *in1[] = {"a.laz"};
  size_t n = ih_params_command(&o, in1, 1, "map.omap", 0, buf, sizeof buf);
  CHECK(strcmp(buf, "isohyp map a.laz -o map.omap") == 0 && n == strlen(buf));
  o.interval = 2.5;
  o.method = IH_METHOD_RAW;
  o.form_lines = 1;
  o.scale = 10000;
  o.knoll_max = 200;
  const char *in2[] = {"my file's.laz", "-odd.las", "/data/b c.tif"};
  n = ih_params_command(&o, in2, 3, "out dir/m.omap", 0, buf, sizeof buf);
  CHECK(n == strlen(buf));
  CHECK(strncmp(buf, "isohyp map ", 11) == 0);
  const char *want[] = {"my file's.laz", "./-odd.las", "/data/b c.tif", "-o", "out dir/m.omap",
                        "--interval", "2.5", "--method", "raw", "--knolls", "10,200",
                        "--form-lines", "--scale", "10000"};
  CHECK_MSG(shell_words_are(buf + 11, want, sizeof want / sizeof *want), "%s", buf);
  /* all options, and truncation reports the full length */
  size_t full = ih_params_command(&o, in1, 1, NULL, 1, buf, sizeof buf);
  CHECK(full == strlen(buf));
  for (size_t i = 0; i < ih_param_count(); i++) {
    char key[64];
    const char *name = ih_param_at(i)->name;
    if (ih_param_at(i)->type == IH_PARAM_FILES) continue; /* no files: nothing to write (below) */
    snprintf(key, sizeof key, "--%s%s", strncmp(name, "knoll-", 6) ? name : "knolls",
             ih_param_at(i)->type == IH_PARAM_BOOL ? "" : " ");
    CHECK_MSG(strstr(buf, key) != NULL, "%s", key);
  }
  CHECK(strstr(buf, "--knolls 10,200 ") != NULL);
  char small[16];
  CHECK(ih_params_command(&o, in1, 1, NULL, 1, small, sizeof small) == full);
  CHECK(strlen(small) == sizeof small - 1 && strncmp(small, buf, sizeof small - 1) == 0);
  /* a FILES option (vector): repeatable, formatted as the names, written once per name,
   * "none" clears it, not a number, at most IH_PARAM_FILES_MAX */
  {
    ih_params v;
    ih_params_default(&v);
    const ih_param_desc *vd = ih_param_find("vector");
    CHECK(vd && vd->type == IH_PARAM_FILES && ih_param_get_number(&v, vd) == 0);
    CHECK(ih_param_set_text(&v, "vector", "a.osm", &err) == IH_OK);
    CHECK(ih_param_set_text(&v, "vector", "b c.gpkg", &err) == IH_OK);
    CHECK(ih_param_get_number(&v, vd) == 2 && v.vector.n == 2 && !strcmp(v.vector.path[1], "b c.gpkg"));
    char t[128], line[512];
    ih_param_format(&v, vd, t, sizeof t);
    CHECK_MSG(!strcmp(t, "a.osm, b c.gpkg"), "%s", t);
    ih_params_command(&v, NULL, 0, NULL, 0, line, sizeof line);
    CHECK_MSG(strstr(line, " --vector a.osm --vector 'b c.gpkg'") != NULL, "%s", line);
    CHECK(ih_params_check(&v, &err) == IH_OK);
    ih_mapmaker_options mv;
    ih_mapmaker_options_default(&mv);
    CHECK(ih_params_apply(&v, &mv, &err) == IH_OK && mv.n_vector == 2 && !strcmp(mv.vector[0], "a.osm"));
    CHECK(ih_param_set_number(&v, "vector", 1, &err) == IH_ERR_ARG);
    CHECK(ih_param_set_text(&v, "vector", "", &err) == IH_ERR_ARG);
    CHECK(ih_param_set_text(&v, "vector", "none", &err) == IH_OK && v.vector.n == 0);
    for (int k = 0; k < IH_PARAM_FILES_MAX; k++) CHECK(ih_param_set_text(&v, "vector", "x.shp", &err) == IH_OK);
    CHECK(ih_param_set_text(&v, "vector", "x.shp", &err) == IH_ERR_ARG && strstr(err.message, "vector"));
  }
  /* a NAMES option (layers): a comma list of the map's layers (omap.h), "all" the default;
   * an unknown name, an empty one, a bit outside the set refused; into the run as the bit
   * set, with refresh on for any list but all */
  {
    ih_params v;
    ih_params_default(&v);
    const ih_param_desc *ld = ih_param_find("layers");
    CHECK(ld && ld->type == IH_PARAM_NAMES && v.layers == (int)IH_MAP_LAYERS_ALL);
    char t[128], line[512];
    ih_param_format(&v, ld, t, sizeof t);
    CHECK_MSG(!strcmp(t, "all"), "%s", t);
    CHECK(ih_param_set_text(&v, "layers", "vegetation,contours", &err) == IH_OK);
    CHECK(v.layers == ((1 << IH_MAP_LAYER_CONTOURS) | (1 << IH_MAP_LAYER_VEGETATION)));
    ih_param_format(&v, ld, t, sizeof t);
    CHECK_MSG(!strcmp(t, "contours,vegetation"), "%s", t);
    ih_params_command(&v, NULL, 0, NULL, 0, line, sizeof line);
    CHECK_MSG(strstr(line, " --layers contours,vegetation") != NULL, "%s", line);
    ih_mapmaker_options mv;
    ih_mapmaker_options_default(&mv);
    CHECK(mv.layers == IH_MAP_LAYERS_ALL && !mv.refresh);
    CHECK(ih_params_apply(&v, &mv, &err) == IH_OK && mv.layers == (unsigned)v.layers && mv.refresh);
    CHECK(ih_param_set_text(&v, "layers", "vegetation,trees", &err) == IH_ERR_ARG && strstr(err.message, "trees"));
    CHECK(ih_param_set_text(&v, "layers", "vegetation,", &err) == IH_ERR_ARG);
    CHECK(ih_param_set_text(&v, "layers", "", &err) == IH_ERR_ARG);
    CHECK(ih_param_set_number(&v, "layers", 0, &err) == IH_ERR_ARG);
    CHECK(ih_param_set_number(&v, "layers", IH_MAP_LAYERS_ALL + 1, &err) == IH_ERR_ARG);
    CHECK(ih_param_set_text(&v, "layers", "all", &err) == IH_OK && v.layers == (int)IH_MAP_LAYERS_ALL);
    /* every layer name parses to its own bit, and the table's codes: each ISOM code the
     * stages write in exactly the layer its stage is (ISOM 2017-2 numbering: 1xx landforms,
     * 2xx rock, 3xx water, 4xx vegetation, 5xx man-made) */
    for (int k = 0; k < IH_MAP_LAYER_COUNT; k++) {
      CHECK(ih_param_set_text(&v, "layers", ih_map_layer_name(k), &err) == IH_OK && v.layers == 1 << k);
    }
    CHECK(ih_map_layer_name(IH_MAP_LAYER_COUNT) == NULL && ih_map_layer_names[IH_MAP_LAYER_COUNT] == NULL);
    for (int c = 401; c <= 410; c++) {
      char code[8];
      snprintf(code, sizeof code, "%d", c);
      CHECK_MSG(ih_map_layer_of(code) == IH_MAP_LAYER_VEGETATION, "%s", code);
    }
    CHECK(ih_map_layer_of("101") == IH_MAP_LAYER_CONTOURS && ih_map_layer_of("102") == IH_MAP_LAYER_CONTOURS);
    CHECK(ih_map_layer_of("201") == IH_MAP_LAYER_CLIFFS && ih_map_layer_of("204") == IH_MAP_LAYER_BOULDERS);
    CHECK(ih_map_layer_of("301") == IH_MAP_LAYER_WATER && ih_map_layer_of("521") == IH_MAP_LAYER_BUILDINGS);
    CHECK(ih_map_layer_of("505") == IH_MAP_LAYER_VECTOR && ih_map_layer_of("601") == IH_MAP_LAYER_NORTH);
    CHECK(ih_map_layer_of("101.2") == IH_MAP_LAYER_BASEMAP);
    CHECK(ih_map_layer_of("112") == -1 && ih_map_layer_of("999") == -1 && ih_map_layer_of(NULL) == -1);
  }
  /* into a map run's options: the defaults agree with the run's own, values go across */
  ih_mapmaker_options mo, md;
  ih_mapmaker_options_default(&mo);
  ih_mapmaker_options_default(&md);
  ih_params_default(&o);
  CHECK(ih_params_apply(&o, &mo, &err) == IH_OK);
  CHECK(mo.method.score.interval == md.method.score.interval && mo.method.method == md.method.method && mo.scale == md.scale);
  CHECK(mo.method.smooth.iterations == md.method.smooth.iterations && mo.dem.res == md.dem.res);
  CHECK(mo.carto.knoll_min_area == md.carto.knoll_min_area && mo.carto.knoll_max_area == md.carto.knoll_max_area);
  CHECK(mo.carto.bezier_error == md.carto.bezier_error && mo.dem.resample == md.dem.resample);
  CHECK(mo.method.naive.steps == md.method.naive.steps && mo.method.optimize.max_evaluations == md.method.optimize.max_evaluations);
  CHECK(mo.method.optimize.seed == md.method.optimize.seed && mo.method.score.lambda == md.method.score.lambda && mo.form_lines == md.form_lines);
  CHECK(ih_param_set_text(&o, "interval", "2.5", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "method", "raw", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "iterations", "7", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "knoll-max", "300", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "bezier-error", "0.5", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "scale", "10000", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "res", "1", &err) == IH_OK);
  CHECK(ih_params_apply(&o, &mo, &err) == IH_OK);
  CHECK(mo.method.score.interval == 2.5 && mo.method.method == IH_METHOD_RAW && mo.method.smooth.iterations == 7);
  CHECK(mo.carto.knoll_max_area == 300 && mo.carto.bezier_error == 0.5 && mo.scale == 10000);
  CHECK(mo.dem.res == 1 && mo.dem.resample == 1);
  CHECK(mo.templates == 1 && mo.basemap == 0);
  CHECK(ih_param_set_text(&o, "templates", "off", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "basemap", "0.5", &err) == IH_OK);
  CHECK(ih_params_apply(&o, &mo, &err) == IH_OK);
  CHECK(mo.templates == 0 && mo.basemap == 0.5);
  CHECK(ih_param_set_text(&o, "method", "naive", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "naive-steps", "6", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "lambda", "0.05", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "form-lines", "on", &err) == IH_OK);
  CHECK(ih_params_apply(&o, &mo, &err) == IH_OK);
  CHECK(mo.method.method == IH_METHOD_NAIVE && mo.method.naive.steps == 6 && mo.method.score.lambda == 0.05 && mo.form_lines == 1);
  CHECK(ih_param_set_text(&o, "method", "optimize", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "optimize-evaluations", "50", &err) == IH_OK);
  CHECK(ih_param_set_text(&o, "optimize-seed", "7", &err) == IH_OK);
  CHECK(ih_params_apply(&o, &mo, &err) == IH_OK);
  CHECK(mo.method.method == IH_METHOD_OPTIMIZE && mo.method.optimize.max_evaluations == 50 && mo.method.optimize.seed == 7);
  /* what the table accepts, the method stage accepts */
  CHECK(ih_method_options_check(&mo.method, &err) == IH_OK);
  o.optimize_evaluations = 0; /* set directly, out of range */
  CHECK(ih_params_apply(&o, &mo, &err) == IH_ERR_ARG && strstr(err.message, "optimize-evaluations"));
  /* the map's progress stages: every method passes all six in order, and optimize, the
   * slow method, spends most of the bar in its own stage */
  static const char *const stages[] = {"reading the points", "building the DEM", "contour method",
                                       "contours", "cartography", "writing"};
  for (int m = IH_METHOD_RAW; m <= IH_METHOD_OPTIMIZE; m++) {
    int k = 0, ok = 1;
    unsigned in_method = 0;
    for (uint64_t pm = 0; pm < 1000; pm++) {
      const char *n = ih_mapmaker_stage_at((ih_method)m, pm);
      while (k < 6 && strcmp(n, stages[k])) k++;
      ok &= k < 6;
      in_method += k == 2;
    }
    CHECK_MSG(ok && k == 5, "method %d: stages out of order", m);
    CHECK(!strcmp(ih_mapmaker_stage_at((ih_method)m, 1000), "done"));
    if (m == IH_METHOD_OPTIMIZE) CHECK(in_method >= 600);
  }
  return check_summary();
}
