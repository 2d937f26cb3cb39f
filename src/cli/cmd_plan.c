/* src/cli/cmd_plan.c: `isohyp plan INPUT...|DIR -o PLAN.json [--unit M] [map options]`:
 * the work units of a region from its files' headers (include/isohyp/cluster.h,
 * docs/cluster.md). The map options are parsed by `isohyp map`'s own code (cli_map.c, the
 * table of src/pipeline/options.c) and stored in the plan by name, so that every unit is
 * mapped with the same ones (`isohyp run` parses them again the same way). */
#define _DEFAULT_SOURCE
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>

#include "cli/cli.h"
#include "cli/cli_map.h"
#include "isohyp/cluster.h"
#include "isohyp/options.h"

static void help(void) {
  printf("Usage: isohyp plan INPUT...|DIR -o PLAN.json [--unit M] [map options]\n\n"
         "Lay out a region's work units from its LAS/LAZ/COPC files' headers (no point is read):\n"
         "square units on the CRS's grid (unit (i, j) covers [i*M, (i+1)*M) x [j*M, (j+1)*M)),\n"
         "each with the files it needs, its neighbours and its wave (docs/cluster.md). Run the\n"
         "units with isohyp run, in waves 0..3, in any order within a wave.\n"
         "A DIR stands for its *.las and *.laz files. Files without a CRS (unless --crs), of\n"
         "different CRSs or with unreadable headers are refused before anything is written.\n\n"
         "  -o, --output PLAN.json  the plan (required)\n"
         "  --unit M                unit edge in metres (CRS units), default 1000\n"
         "The overlap of a unit on each side is the DEM's overlap and point margin plus the\n"
         "contour method's reach (smooth: its radius in cells; naive, optimize: one 256-cell\n"
         "window), plus 2 cells. With --res auto the plan fixes the DEM cell from the headers'\n"
         "point density (all returns) so that every unit uses the same one.\n"
         "Map options, stored in the plan by name (as for isohyp map):\n");
  cli_map_options_help();
  printf("  --base M, --filter N, --classes LIST, --crs DEF, --symbols FILE, --date D, --wmm FILE,\n"
         "  --declination D, --threads N, --memory MIB: as for isohyp map (the date defaults to\n"
         "  today's, fixed in the plan)\n"
         "  -h, --help              this help\n");
}

static int has_ext(const char *n, const char *ext) {
  size_t a = strlen(n), b = strlen(ext);
  return a > b && !strcasecmp(n + a - b, ext);
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* The inputs: files as given, a folder as its .las/.laz files in name order. */
static int collect(char **args, int n, char ***out, size_t *count) {
  size_t cap = 64, k = 0;
  char **v = malloc(cap * sizeof *v);
  if (!v) return -1;
  for (int a = 0; a < n; a++) {
    struct stat sb;
    if (stat(args[a], &sb) == 0 && S_ISDIR(sb.st_mode)) {
      DIR *d = opendir(args[a]);
      if (!d) {
        fprintf(stderr, "isohyp: %s: cannot read the folder\n", args[a]);
        goto fail;
      }
      size_t first = k;
      struct dirent *e;
      while ((e = readdir(d))) {
        if (e->d_name[0] == '.' || !(has_ext(e->d_name, ".las") || has_ext(e->d_name, ".laz"))) continue;
        if (k == cap) {
          char **nv = realloc(v, (cap *= 2) * sizeof *nv);
          if (!nv) {
            closedir(d);
            goto fail;
          }
          v = nv;
        }
        size_t l = strlen(args[a]) + strlen(e->d_name) + 2;
        if (!(v[k] = malloc(l))) {
          closedir(d);
          goto fail;
        }
        snprintf(v[k++], l, "%s/%s", args[a], e->d_name);
      }
      closedir(d);
      qsort(v + first, k - first, sizeof *v, cmp_str);
      if (k == first) {
        fprintf(stderr, "isohyp: %s: no .las or .laz file in the folder\n", args[a]);
        goto fail;
      }
    } else {
      if (k == cap) {
        char **nv = realloc(v, (cap *= 2) * sizeof *nv);
        if (!nv) goto fail;
        v = nv;
      }
      if (!(v[k++] = strdup(args[a]))) goto fail;
    }
  }
  *out = v;
  *count = k;
  return 0;
fail:
  for (size_t i = 0; i < k; i++) free(v[i]);
  free(v);
  return -1;
}

int cmd_plan(int argc, char **argv) {
  /* plan's own --unit out of the way of the map options' parser */
  char **av = malloc(((size_t)argc + 1) * sizeof *av);
  if (!av) return IH_EXIT_FAILED;
  int ac = 0;
  double unit = 1000;
  for (int a = 0; a < argc; a++) {
    const char *val = NULL;
    if (!strcmp(argv[a], "--unit")) {
      if (a + 1 >= argc) {
        free(av);
        return cli_usage_error("plan", "--unit wants metres");
      }
      val = argv[++a];
    } else if (!strncmp(argv[a], "--unit=", 7)) {
      val = argv[a] + 7;
    } else {
      av[ac++] = argv[a];
      continue;
    }
    if (cli_parse_double(val, &unit) || !(unit >= 1 && unit <= 1e6)) {
      free(av);
      return cli_usage_error("plan", "--unit wants metres in 1..1000000");
    }
  }
  av[ac] = NULL;
  ih_mapmaker_options o;
  ih_mapmaker_options_default(&o);
  cli_map_extra x = {0};
  int rc = cli_map_parse(ac, av, "plan", &o, &x, help);
  if (rc >= 0) {
    free(av);
    return rc;
  }
  const char *out = o.out_omap;
  if (!out) {
    free(av);
    return cli_usage_error("plan", "wants -o PLAN.json");
  }
  if (x.first_input >= ac) {
    free(av);
    return cli_usage_error("plan", "wants at least one INPUT (files or a folder)");
  }
  static const char *const not_here[] = {"geojson", "png", "dem", "polygon", "dpi", NULL};
  for (int g = 0; g < x.n_given; g++)
    for (int k = 0; not_here[k]; k++)
      if (!strcmp(x.given_name[g], not_here[k])) {
        free(av);
        return cli_usage_error("plan", "--%s is not a plan's option (a unit writes its own files; "
                               "the merge limits the area)", not_here[k]);
      }
  char **inputs = NULL;
  size_t n = 0;
  if (collect(av + x.first_input, ac - x.first_input, &inputs, &n)) {
    free(av);
    return IH_EXIT_FAILED;
  }
  free(av);
  const char *outs[1] = {out};
  rc = cli_outputs_check("plan", (const char *const *)inputs, n, outs, 1);
  ih_plan p = {0};
  ih_error err = {0};
  if (!rc) {
    ih_plan_options po = {.unit = unit, .map = &o, .res = x.params.res, .crs = o.dem.crs, .plan_path = out};
    if (ih_plan_build((const char *const *)inputs, n, &po, &p, &err)) {
      cli_print_error(&err);
      rc = IH_EXIT_FAILED;
    }
  }
  for (size_t k = 0; k < n; k++) free(inputs[k]);
  free(inputs);
  if (rc) return rc;
  /* the options, by name: every one of the table, the DEM cell fixed, then the run's */
  ih_params prm = x.params;
  prm.res = p.res;
  ih_status st = IH_OK;
  for (size_t k = 0; k < ih_param_count() && !st; k++) {
    char buf[64];
    ih_param_format(&prm, ih_param_at(k), buf, sizeof buf);
    st = ih_plan_set_option(&p, ih_param_at(k)->name, buf, &err);
  }
  int have_date = 0, have_decl = 0;
  for (int g = 0; g < x.n_given && !st; g++) {
    have_date |= !strcmp(x.given_name[g], "date");
    have_decl |= !strcmp(x.given_name[g], "declination");
    st = ih_plan_set_option(&p, x.given_name[g], x.given_value[g], &err);
  }
  if (!st && !have_date && !have_decl) { /* the units' declination: one date for all */
    time_t t = time(NULL);
    struct tm tm;
    char d[16];
    gmtime_r(&t, &tm);
    strftime(d, sizeof d, "%Y-%m-%d", &tm);
    st = ih_plan_set_option(&p, "date", d, &err);
  }
  if (!st) st = ih_plan_write(&p, out, &err);
  if (st) {
    cli_print_error(&err);
    ih_plan_free(&p);
    return IH_EXIT_FAILED;
  }
  size_t w[4] = {0};
  for (size_t k = 0; k < p.n_units; k++) w[p.units[k].wave]++;
  printf("%s: %zu units of %g m (waves %zu %zu %zu %zu), overlap %g m each side, DEM cells %g m%s, "
         "%zu input files, EPSG:%d\n",
         out, p.n_units, p.unit, w[0], w[1], w[2], w[3], p.overlap, p.res,
         x.params.res > 0 ? "" : " (from the headers' density)", p.n_inputs, p.epsg);
  ih_plan_free(&p);
  return IH_EXIT_OK;
}
