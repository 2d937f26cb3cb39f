/* src/cli/cmd_run.c: `isohyp run PLAN.json --unit ID | --wave W [--array-index K]`: one
 * work unit of a plan (include/isohyp/cluster.h, docs/cluster.md) into PLANDIR/units/NAME,
 * complete or not at all; a done unit is skipped. K defaults to $SLURM_ARRAY_TASK_ID, so
 * one Slurm job array per wave runs `isohyp run PLAN.json --wave W`. The plan's map options
 * are parsed by `isohyp map`'s own code (cli_map.c). */
#define _DEFAULT_SOURCE
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/cli.h"
#include "cli/cli_map.h"
#include "cli/cli_wmm.h"
#include "isohyp/cluster.h"

static void help(void) {
  printf("Usage: isohyp run PLAN.json (--unit ID | --wave W [--array-index K]) [--threads N]\n"
         "                  [--no-freeze]\n\n"
         "Compute one work unit of a plan made by isohyp plan: its DEM, contours (cut at the\n"
         "unit's core box before simplification) and base map layers, with the plan's map\n"
         "options, into PLANDIR/units/NAME/ (objects.gpkg, surface.tif, unit.log, unit.json),\n"
         "written in a temporary folder and renamed when complete. A unit that is done\n"
         "(unit.json there) is skipped; one killed at any moment is redone from the start.\n\n"
         "  --unit ID          the unit by id (0..n-1)\n"
         "  --wave W           the units of wave W (0..3) ...\n"
         "  --array-index K    ... its K-th unit by id (default $SLURM_ARRAY_TASK_ID)\n"
         "  --threads N        threads (default all cores; the plan's --threads if it has one)\n"
         "  --no-freeze        naive, optimize: do not freeze the overlaps of the finished\n"
         "                     neighbours of earlier waves (the units then do not join; for\n"
         "                     comparisons only)\n"
         "  -h, --help         this help\n"
         "Exit status: 0 done or already done, 1 failed, 2 usage (no such unit).\n");
}

static void no_help(void) {}

int cmd_run(int argc, char **argv) {
  static const struct option opts[] = {{"unit", required_argument, 0, 'u'},
                                       {"wave", required_argument, 0, 'w'},
                                       {"array-index", required_argument, 0, 'k'},
                                       {"threads", required_argument, 0, 't'},
                                       {"no-freeze", no_argument, 0, 'f'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  long unit = -1, wave = -1, index = -1, threads = -1;
  int freeze = 1;
  int c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (c) {
      case 'u':
        if (cli_parse_int(optarg, &unit) || unit < 0) return cli_usage_error("run", "--unit wants a unit id");
        break;
      case 'w':
        if (cli_parse_int(optarg, &wave) || wave < 0 || wave > 3) return cli_usage_error("run", "--wave wants 0..3");
        break;
      case 'k':
        if (cli_parse_int(optarg, &index) || index < 0) return cli_usage_error("run", "--array-index wants a number >= 0");
        break;
      case 't':
        if (cli_parse_int(optarg, &threads) || threads < 0 || threads > 1024) return cli_usage_error("run", "--threads wants a number");
        break;
      case 'h': help(); return IH_EXIT_OK;
      case 'f': freeze = 0; break;
      default: return cli_usage_error("run", "unknown option");
    }
  }
  if (optind + 1 != argc) return cli_usage_error("run", "wants one PLAN.json");
  if ((unit >= 0) == (wave >= 0)) return cli_usage_error("run", "wants --unit ID or --wave W");
  if (wave >= 0 && index < 0) {
    const char *e = getenv("SLURM_ARRAY_TASK_ID");
    if (!e || cli_parse_int(e, &index) || index < 0)
      return cli_usage_error("run", "--wave wants --array-index K (or $SLURM_ARRAY_TASK_ID)");
  }
  const char *plan_path = argv[optind];
  ih_plan p;
  ih_error err = {0};
  if (ih_plan_read(plan_path, &p, &err)) {
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  size_t id = (size_t)unit;
  if (wave >= 0) {
    id = ih_plan_wave_unit(&p, (int)wave, (size_t)index);
    if (id == (size_t)-1) {
      size_t n = ih_plan_wave_count(&p, (int)wave);
      ih_plan_free(&p);
      return cli_usage_error("run", "%s: wave %ld has %zu units: no index %ld", plan_path, wave, n, index);
    }
  } else if (id >= p.n_units) {
    size_t n = p.n_units;
    ih_plan_free(&p);
    return cli_usage_error("run", "%s: the plan has %zu units (0..%zu): no unit %ld", plan_path, n, n ? n - 1 : 0, unit);
  }
  /* the plan's options, through isohyp map's parser */
  char **av = calloc(p.n_options + 2, sizeof *av);
  int ac = 0, rc = IH_EXIT_OK;
  if (!av) rc = IH_EXIT_FAILED;
  if (av) av[ac++] = "run";
  for (size_t k = 0; k < p.n_options && av && !rc; k++) {
    size_t l = strlen(p.options[k].name) + strlen(p.options[k].value) + 4;
    if (!(av[ac] = malloc(l))) rc = IH_EXIT_FAILED;
    else snprintf(av[ac++], l, "--%s=%s", p.options[k].name, p.options[k].value);
  }
  ih_mapmaker_options o;
  ih_mapmaker_options_default(&o);
  cli_map_extra x = {0};
  if (!rc) {
    int r = cli_map_parse(ac, av, "run", &o, &x, no_help);
    if (r >= 0) {
      fprintf(stderr, "isohyp: %s: the plan's map options do not parse (above)\n", plan_path);
      rc = IH_EXIT_FAILED;
    } else if (x.first_input < ac) {
      fprintf(stderr, "isohyp: %s: the plan's options hold a stray argument '%s'\n", plan_path, av[x.first_input]);
      rc = IH_EXIT_FAILED;
    }
  }
  ih_wmm_model *wmm = NULL; /* x's strings point into av: freed at the end */
  if (!rc && x.date && ih_parse_decimal_year(x.date, &o.decimal_year, &err)) {
    cli_print_error(&err);
    rc = IH_EXIT_FAILED;
  }
  if (!rc && !x.have_declination && cli_wmm_load(x.wmm, &wmm)) rc = IH_EXIT_FAILED;
  if (rc) {
    for (int k = 1; k < ac; k++) free(av[k]);
    free(av);
    ih_plan_free(&p);
    return rc;
  }
  o.wmm = wmm;
  if (threads >= 0) o.dem.threads = (int)threads;
  ih_unit_result res;
  ih_status st = ih_unit_run(&p, plan_path, id, &o, freeze, &res, &err);
  ih_wmm_free(wmm);
  if (st) {
    cli_print_error(&err);
    rc = IH_EXIT_FAILED;
  } else if (res.skipped) {
    printf("unit %zu (%s): already done\n", id, p.units[id].name);
  } else {
    printf("unit %zu (%s): done in %.2f s (%.2f CPU-s, peak %ld KiB), %zu objects\n", id, p.units[id].name,
           res.wall_s, res.cpu_s, res.peak_rss_kib, res.objects);
  }
  for (int k = 1; k < ac; k++) free(av[k]);
  free(av);
  ih_plan_free(&p);
  return rc;
}
