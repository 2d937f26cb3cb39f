/* tests/unit/test_library_defaults.c: the defaults that the documentation shows, from the
 * library's own *_options_default() functions (not from the options table, which is what
 * the help text and GET /api/options are generated from).
 *
 * Run as a unit test (no arguments): every option of the table (include/isohyp/options.h)
 * that has a counterpart in a run's options has the library's default, e.g. interval ==
 * ih_method_options_default().score.interval, res == ih_dem_options_default().res.
 * Run with --print: one line "COMMAND<TAB>--OPTION<TAB>VALUE" for every default the
 * library has for a command's option, and "api<TAB>NAME<TAB>VALUE" for every option of
 * GET /api/options; tests/cli/test_help_defaults.sh compares those with what `isohyp CMD
 * --help` prints and what the server answers. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "isohyp/contour.h"
#include "isohyp/dem.h"
#include "isohyp/mapmaker.h"
#include "isohyp/method.h"
#include "isohyp/omap.h"
#include "isohyp/options.h"
#include "isohyp/score.h"

/* The library's default of a table option, as the table formats it; NULL for an option
 * without a counterpart in a run's options (none now: basemap is a map run's too). */
static const char *library_default(const char *name, char *buf, size_t size) {
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  const ih_method_options *m = &mo.method;
  double v;
  if (!strcmp(name, "interval")) v = m->score.interval;
  else if (!strcmp(name, "method")) return snprintf(buf, size, "%s", ih_method_name(m->method)), buf;
  else if (!strcmp(name, "iterations")) v = m->smooth.iterations;
  else if (!strcmp(name, "naive-steps")) v = m->naive.steps;
  else if (!strcmp(name, "optimize-evaluations")) v = m->optimize.max_evaluations;
  else if (!strcmp(name, "optimize-seed")) v = (double)m->optimize.seed;
  else if (!strcmp(name, "lambda")) v = m->score.lambda;
  else if (!strcmp(name, "max-shift")) {
    if (isinf(m->max_shift)) return snprintf(buf, size, "none"), buf;
    v = m->max_shift;
  }
  else if (!strcmp(name, "knoll-min")) v = mo.carto.knoll_min_area;
  else if (!strcmp(name, "knoll-max")) v = mo.carto.knoll_max_area;
  else if (!strcmp(name, "bezier-error")) v = mo.carto.bezier_error;
  else if (!strcmp(name, "form-lines")) return snprintf(buf, size, "%s", mo.form_lines ? "on" : "off"), buf;
  else if (!strcmp(name, "scale")) v = mo.scale;
  else if (!strcmp(name, "cliffs")) return snprintf(buf, size, "%s", mo.relief.cliffs ? "on" : "off"), buf;
  else if (!strcmp(name, "cliff-small")) v = mo.relief.cliff_small;
  else if (!strcmp(name, "cliff-large")) v = mo.relief.cliff_large;
  else if (!strcmp(name, "cliff-min-length")) v = mo.relief.cliff_min_length;
  else if (!strcmp(name, "boulders")) return snprintf(buf, size, "%s", mo.relief.boulders ? "on" : "off"), buf;
  else if (!strcmp(name, "boulder-min")) v = mo.relief.boulder_min;
  else if (!strcmp(name, "north-lines")) return snprintf(buf, size, "%s", mo.relief.north_lines ? "on" : "off"), buf;
  else if (!strcmp(name, "res")) {
    if (mo.dem.res == IH_DEM_RES_AUTO) return snprintf(buf, size, "auto"), buf;
    v = mo.dem.res;
  }
  else if (!strcmp(name, "vegetation")) return snprintf(buf, size, "%s", mo.vegetation ? "on" : "off"), buf;
  else if (!strcmp(name, "veg-cell")) v = mo.veg.cell;
  else if (!strcmp(name, "veg-under-min")) v = mo.veg.under_lo;
  else if (!strcmp(name, "veg-under-max")) v = mo.veg.under_hi;
  else if (!strcmp(name, "veg-low-min")) v = mo.veg.low_lo;
  else if (!strcmp(name, "veg-low-max")) v = mo.veg.low_hi;
  else if (!strcmp(name, "veg-open-cover")) v = mo.veg.open_cover;
  else if (!strcmp(name, "veg-rough-share")) v = mo.veg.rough_share;
  else if (!strcmp(name, "veg-green-1")) v = mo.veg.green_1;
  else if (!strcmp(name, "veg-green-2")) v = mo.veg.green_2;
  else if (!strcmp(name, "veg-green-3")) v = mo.veg.green_3;
  else if (!strcmp(name, "veg-under-1")) v = mo.veg.under_1;
  else if (!strcmp(name, "veg-under-2")) v = mo.veg.under_2;
  else if (!strcmp(name, "buildings")) return snprintf(buf, size, "%s", mo.buildings ? "on" : "off"), buf;
  else if (!strcmp(name, "building-min-area")) v = mo.bld.min_area;
  else if (!strcmp(name, "building-source"))
    return snprintf(buf, size, "%s", mo.bld.source == IH_BLD_CLASS6 ? "class6" : mo.bld.source == IH_BLD_ROOFS ? "roofs" : "auto"), buf;
  else if (!strcmp(name, "building-roof-height")) v = mo.bld.roof_height;
  else if (!strcmp(name, "building-roof-rms")) v = mo.bld.roof_rms;
  else if (!strcmp(name, "building-roof-single")) v = mo.bld.roof_single;
  else if (!strcmp(name, "water")) return snprintf(buf, size, "%s", mo.water ? "on" : "off"), buf;
  else if (!strcmp(name, "water-min-area")) v = mo.wat.min_area;
  else if (!strcmp(name, "water-lakes")) return snprintf(buf, size, "%s", mo.wat.lakes ? "on" : "off"), buf;
  else if (!strcmp(name, "water-lake-spread")) v = mo.wat.lake_level_spread;
  else if (!strcmp(name, "water-lake-min-area")) v = mo.wat.lake_min_area;
  else if (!strcmp(name, "water-shallow")) return snprintf(buf, size, "%s", mo.wat.shallow ? "on" : "off"), buf;
  else if (!strcmp(name, "water-shallow-share")) v = mo.wat.shallow_share;
  else if (!strcmp(name, "intensity")) return snprintf(buf, size, "%s", mo.intensity ? "on" : "off"), buf;
  else if (!strcmp(name, "intensity-min")) v = mo.inten.lo;
  else if (!strcmp(name, "intensity-max")) v = mo.inten.hi;
  else if (!strcmp(name, "intensity-symbol")) return snprintf(buf, size, "%s", mo.intensity_symbol), buf;
  else if (!strcmp(name, "templates")) return snprintf(buf, size, "%s", mo.templates ? "on" : "off"), buf;
  else if (!strcmp(name, "basemap")) v = mo.basemap;
  else if (!strcmp(name, "map-unit")) {
    if (isinf(mo.map_unit)) return snprintf(buf, size, "none"), buf;
    v = mo.map_unit;
  }
  else if (!strcmp(name, "layers")) return snprintf(buf, size, "%s", mo.layers == IH_MAP_LAYERS_ALL ? "all" : "some"), buf;
  else if (!strcmp(name, "vector")) return snprintf(buf, size, "%s", mo.n_vector ? "some" : "none"), buf;
  else return NULL;
  snprintf(buf, size, "%.15g", v);
  return buf;
}

static void print_defaults(void) {
  char buf[64];
  /* the table's options: `isohyp map`, the table part of `contours`, the web app */
  for (size_t i = 0; i < ih_param_count(); i++) {
    const ih_param_desc *d = ih_param_at(i);
    const char *v = library_default(d->name, buf, sizeof buf);
    if (!v) { /* no run has it: the table is its only home */
      ih_param_format_default(d, buf, sizeof buf);
      v = buf;
    }
    printf("map\t--%s\t%s\n", d->name, v);
    printf("api\t%s\t%s\n", d->name, v);
  }
  static const char *const contours_table[] = {"method", "interval", "iterations", "naive-steps",
                                                "optimize-evaluations", "optimize-seed", "lambda",
                                                "max-shift"};
  for (size_t i = 0; i < sizeof contours_table / sizeof *contours_table; i++)
    printf("contours\t--%s\t%s\n", contours_table[i],
           library_default(contours_table[i], buf, sizeof buf));
  ih_mapmaker_options mo;
  ih_mapmaker_options_default(&mo);
  printf("map\t--base\t%.15g\n", mo.method.score.base);
  printf("map\t--filter\t%d\n", mo.method.smooth.filter);
  printf("map\t--png\t%.15g\n", mo.png_dpi); /* "--png FILE ... (--dpi N, default 600" */
  ih_method_options me;
  ih_method_options_default(&me);
  ih_mosaic_options mz;
  ih_mosaic_options_default(&mz);
  ih_contour_options co;
  ih_contour_options_default(&co);
  printf("contours\t--base\t%.15g\n", me.score.base);
  printf("contours\t--simplify\t%.15g\n", me.score.simplify);
  printf("contours\t--saddle\t%s\n", co.saddle == IH_SADDLE_FIXED ? "fixed" : "mean");
  printf("contours\t--radius\t%.15g\n", me.naive.radius);
  printf("contours\t--naive-start\t%s\n", me.naive.init_smooth ? "smooth" : "dem");
  printf("contours\t--threads\t%d\n", mz.threads);
  printf("contours\t--tile\t%d\n", mz.tile);
  printf("contours\t--overlap\t%d\n", mz.overlap);
  printf("contours\t--blend\t%d\n", mz.blend);
  ih_dem_options dm;
  ih_dem_options_default(&dm);
  if (dm.res == IH_DEM_RES_AUTO) printf("dem\t--res\tauto\n");
  else printf("dem\t--res\t%.15g\n", dm.res);
  printf("dem\t--tile\t%d\n", dm.tile_cells);
  printf("dem\t--overlap\t%.15g\n", dm.overlap);
  char classes[128] = "";
  for (int c = 0, n = 0; c < 256; c++)
    if (dm.classes[c]) n += snprintf(classes + n, sizeof classes - (size_t)n, "%s%d", n ? "," : "", c);
  printf("dem\t--classes\t%s\n", classes);
  printf("dem\t--memory\t%zu\n", dm.memory_budget >> 20);
  ih_score_options so;
  ih_score_options_default(&so);
  printf("score\t--interval\t%.15g\n", so.interval);
  printf("score\t--base\t%.15g\n", so.base);
  printf("score\t--lambda\t%.15g\n", so.lambda);
  printf("score\t--simplify\t%.15g\n", so.simplify);
  printf("score\t--knoll-max\t%.15g\n", so.knoll_area);
  /* NaN: interval / IH_SCORE_FLAT_SPACING, which the help says as "interval / 50 m" */
  if (isnan(so.min_slope)) printf("score\t--min-slope\tinterval\n");
  else printf("score\t--min-slope\t%.15g\n", so.min_slope);
}

int main(int argc, char **argv) {
  if (argc > 1 && !strcmp(argv[1], "--print")) {
    print_defaults();
    return 0;
  }
  char buf[64], tab[64];
  size_t with = 0;
  for (size_t i = 0; i < ih_param_count(); i++) {
    const ih_param_desc *d = ih_param_at(i);
    const char *lib = library_default(d->name, buf, sizeof buf);
    if (!lib) continue;
    with++;
    ih_param_format_default(d, tab, sizeof tab);
    if (strcmp(lib, tab)) fprintf(stderr, "  %s: table %s, library %s\n", d->name, tab, lib);
    CHECK(strcmp(lib, tab) == 0);
  }
  CHECK(with == ih_param_count()); /* every option has a map run's counterpart */
  return check_summary();
}
