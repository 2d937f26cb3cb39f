/* src/cli/cmd_merge.c: `isohyp merge PLAN.json -o OUT.omap|OUT.gpkg|OUT.geojson [--polygon F]
 * [--sheet WxH] [--templates on|off]`: the finished work units of a plan (docs/cluster.md)
 * joined into one map (include/isohyp/merge.h), with the units' template GeoTIFFs. The plan is read with the server's strict JSON parser
 * (src/server/json.c); the library gets the units' folders and cores. */
#define _DEFAULT_SOURCE
#include <getopt.h>
#include <libgen.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "cli/cli.h"
#include "cli/cli_wmm.h"
#include "isohyp/merge.h"
#include "isohyp/options.h"
#include "server/json.h"

static void help(void) {
  ih_merge_options d;
  ih_merge_options_default(&d);
  printf("Usage: isohyp merge PLAN.json -o OUT.omap|OUT.gpkg|OUT.geojson [options]\n\n"
         "Join the finished work units of a plan (isohyp plan, isohyp run) into one map. Lines\n"
         "that meet at a unit edge (same code and level, ends within %g mm) become one object,\n"
         "chains that close become rings; areas cut at unit edges are dissolved (GEOS union).\n"
         "The map is georeferenced, with the declination of the World Magnetic Model, at the\n"
         "centre of the merged area. Refused (exit 1, nothing written) while any unit is\n"
         "missing or incomplete.\n\n"
         "  -o, --output FILE    OUT.omap (OpenOrienteering Mapper), OUT.gpkg or OUT.geojson (every\n"
         "                       layer, no size limit, as isohyp map --geojson writes it) (required)\n"
         "  --polygon FILE       clip the merged map to this polygon (any OGR vector file)\n"
         "  --sheet WxH          one .omap per map sheet of W x H metres on the ground, from the\n"
         "                       area's north-west corner: OUT_ROW_COL.omap, each georeferenced\n"
         "                       at its own centre (e.g. 4000x3000)\n"
         "  --symbols FILE.omap  take colours and symbols by code from this symbol set\n"
         "  --date D             map date for the magnetic declination: YYYY-MM-DD or 2027.5 (default today)\n"
         "  --wmm FILE           World Magnetic Model coefficients (default: see isohyp magnetic --help)\n"
         "  --declination D      use this declination (degrees east) instead of the model\n"
         "  --templates on|off   the units' template GeoTIFFs (hillshade, slope, canopy height,\n"
         "                       vegetation density: isohyp map's templates option, which the\n"
         "                       plan's units were run with) mosaicked as OUT.KIND.tif beside the\n"
         "                       .omap (each sheet's cut to its sheet) and linked as georeferenced\n"
         "                       templates; on unless off here, made only of what the units hold\n"
         "  -h, --help           this help\n"
         "The scale and north lines are the plan's options (scale, north-lines).\n"
         "Exit status: 0 ok, 1 failed (missing units, unreadable files), 2 usage error.\n",
         d.join_tol * 1000);
}

typedef struct plan {
  char *text;
  json_doc doc;
  ih_merge_unit *units;
  char **dirs, **names;
  size_t n;
  double *bounds;
  size_t ninputs;
  int epsg;
  const char *wkt;
  unsigned scale;
  int north_lines;
} plan;

static void plan_free(plan *p) {
  for (size_t k = 0; k < p->n; k++) {
    free(p->dirs ? p->dirs[k] : NULL);
    free(p->names ? p->names[k] : NULL);
  }
  free(p->dirs);
  free(p->names);
  free(p->units);
  free(p->bounds);
  json_doc_free(&p->doc);
  free(p->text);
}

static int box4(const json_doc *d, const json_node *n, double out[4]) {
  if (!n || n->type != JSON_ARRAY || n->count != 4) return -1;
  int k = 0;
  for (const json_node *c = json_first(d, n); c; c = json_next(d, c)) {
    if (c->type != JSON_NUMBER) return -1;
    out[k++] = c->num;
  }
  return out[2] > out[0] && out[3] > out[1] ? 0 : -1;
}

/* Read and check PLAN.json; prints the error and returns nonzero on failure. */
static int plan_read(const char *path, plan *p) {
  memset(p, 0, sizeof *p);
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "isohyp: %s: cannot open the plan\n", path);
    return 1;
  }
  size_t cap = 1 << 16, len = 0;
  p->text = malloc(cap);
  for (size_t r; p->text && (r = fread(p->text + len, 1, cap - len, f)) > 0;) {
    len += r;
    if (len == cap) {
      char *nt = realloc(p->text, cap *= 2);
      if (!nt) free(p->text);
      p->text = nt;
    }
  }
  fclose(f);
  if (!p->text) {
    fprintf(stderr, "isohyp: %s: out of memory\n", path);
    return 1;
  }
  char msg[256];
  json_limits lim = {.max_bytes = (size_t)1 << 30, .max_depth = 32, .max_values = (size_t)100 << 20};
  if (json_parse(p->text, len, &lim, &p->doc, msg, sizeof msg)) {
    fprintf(stderr, "isohyp: %s: not a plan: %s\n", path, msg);
    return 1;
  }
  const json_doc *d = &p->doc;
  const json_node *root = json_root(d), *ver = json_get(d, root, "isohyp_plan");
  if (!ver || ver->type != JSON_NUMBER || ver->num != 1) {
    fprintf(stderr, "isohyp: %s: not an isohyp plan of version 1 (\"isohyp_plan\": 1)\n", path);
    return 1;
  }
  const json_node *crs = json_get(d, root, "crs"), *epsg = json_get(d, crs, "epsg"), *wkt = json_get(d, crs, "wkt");
  if (!epsg || epsg->type != JSON_NUMBER || epsg->num <= 0) {
    fprintf(stderr, "isohyp: %s: the plan's crs has no EPSG code: a map must be georeferenced\n", path);
    return 1;
  }
  p->epsg = (int)epsg->num;
  p->wkt = wkt && wkt->type == JSON_STRING && wkt->len ? wkt->str : NULL;
  p->scale = 15000;
  p->north_lines = 1;
  const json_node *opts = json_get(d, root, "options"), *sc = json_get(d, opts, "scale"),
                  *nl = json_get(d, opts, "north-lines");
  if (sc && sc->type == JSON_STRING) p->scale = (unsigned)strtoul(sc->str, NULL, 10);
  if (sc && sc->type == JSON_NUMBER) p->scale = (unsigned)sc->num;
  if (nl && nl->type == JSON_STRING)
    p->north_lines = !(strcmp(nl->str, "off") == 0 || strcmp(nl->str, "false") == 0 || strcmp(nl->str, "no") == 0 ||
                       strcmp(nl->str, "0") == 0);
  if (nl && (nl->type == JSON_FALSE || nl->type == JSON_TRUE)) p->north_lines = nl->type == JSON_TRUE;
  const json_node *inputs = json_get(d, root, "inputs");
  if (inputs && inputs->type == JSON_ARRAY && inputs->count) {
    p->bounds = malloc(4 * inputs->count * sizeof *p->bounds);
    if (!p->bounds) return fprintf(stderr, "isohyp: out of memory\n"), 1;
    for (const json_node *c = json_first(d, inputs); c; c = json_next(d, c))
      if (!box4(d, json_get(d, c, "bounds"), p->bounds + 4 * p->ninputs)) p->ninputs++;
  }
  const json_node *units = json_get(d, root, "units");
  if (!units || units->type != JSON_ARRAY || !units->count) {
    fprintf(stderr, "isohyp: %s: the plan has no units\n", path);
    return 1;
  }
  p->units = calloc(units->count, sizeof *p->units);
  p->dirs = calloc(units->count, sizeof *p->dirs);
  p->names = calloc(units->count, sizeof *p->names);
  if (!p->units || !p->dirs || !p->names) return fprintf(stderr, "isohyp: out of memory\n"), 1;
  char *pc = strdup(path);
  if (!pc) return fprintf(stderr, "isohyp: out of memory\n"), 1;
  const char *pdir = dirname(pc);
  size_t k = 0;
  for (const json_node *c = json_first(d, units); c; c = json_next(d, c), k++) {
    const json_node *name = json_get(d, c, "name"), *dir = json_get(d, c, "dir"), *id = json_get(d, c, "id");
    ih_merge_unit *u = &p->units[k];
    if (!dir || dir->type != JSON_STRING || !dir->len || box4(d, json_get(d, c, "core"), u->core)) {
      fprintf(stderr, "isohyp: %s: unit %zu has no \"dir\" or no valid \"core\" [minx, miny, maxx, maxy]\n", path, k);
      free(pc);
      p->n = k;
      return 1;
    }
    char buf[64];
    if (name && name->type == JSON_STRING) p->names[k] = strdup(name->str);
    else {
      snprintf(buf, sizeof buf, "%g", id && id->type == JSON_NUMBER ? id->num : (double)k);
      p->names[k] = strdup(buf);
    }
    size_t dl = strlen(pdir) + dir->len + 2;
    p->dirs[k] = malloc(dl);
    if (!p->names[k] || !p->dirs[k]) {
      free(pc);
      p->n = k + 1;
      return fprintf(stderr, "isohyp: out of memory\n"), 1;
    }
    if (dir->str[0] == '/') snprintf(p->dirs[k], dl, "%s", dir->str);
    else snprintf(p->dirs[k], dl, "%s/%s", pdir, dir->str);
    u->name = p->names[k];
    u->dir = p->dirs[k];
  }
  p->n = k;
  free(pc);
  return 0;
}

enum { O_POLYGON = 256, O_SHEET, O_SYMBOLS, O_DATE, O_WMM, O_DECL, O_TEMPLATES };

int cmd_merge(int argc, char **argv) {
  static const struct option longs[] = {
      {"output", required_argument, 0, 'o'},      {"polygon", required_argument, 0, O_POLYGON},
      {"sheet", required_argument, 0, O_SHEET},   {"symbols", required_argument, 0, O_SYMBOLS},
      {"date", required_argument, 0, O_DATE},     {"wmm", required_argument, 0, O_WMM},
      {"declination", required_argument, 0, O_DECL}, {"templates", required_argument, 0, O_TEMPLATES},
      {"help", no_argument, 0, 'h'},
      {0, 0, 0, 0}};
  ih_merge_options o;
  ih_merge_options_default(&o);
  const char *date = NULL, *wmm_path = NULL;
  int have_decl = 0, c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "o:h", longs, NULL)) != -1) {
    switch (c) {
    case 'o': o.out = optarg; break;
    case O_POLYGON: o.polygon = optarg; break;
    case O_SHEET: {
      char *x = strchr(optarg, 'x');
      if (!x) x = strchr(optarg, 'X');
      if (!x) return cli_usage_error("merge", "--sheet wants WxH in metres, e.g. 4000x3000");
      *x = '\0';
      int bad = cli_parse_double(optarg, &o.sheet_w) || cli_parse_double(x + 1, &o.sheet_h);
      *x = 'x';
      if (bad || !(o.sheet_w >= 100 && o.sheet_w <= 1e6 && o.sheet_h >= 100 && o.sheet_h <= 1e6))
        return cli_usage_error("merge", "--sheet wants WxH in metres, each in [100, 1e6], e.g. 4000x3000");
      break;
    }
    case O_SYMBOLS: o.symbols = optarg; break;
    case O_DATE: date = optarg; break;
    case O_WMM: wmm_path = optarg; break;
    case O_DECL: {
      double dv;
      if (cli_parse_double(optarg, &dv) || dv < -180 || dv > 180)
        return cli_usage_error("merge", "--declination wants degrees");
      o.declination_deg = dv;
      have_decl = 1;
      break;
    }
    case O_TEMPLATES: { /* the options table's templates: its values and parser */
      ih_params pt;
      ih_params_default(&pt);
      ih_error e = {0};
      if (ih_param_set_text(&pt, "templates", optarg, &e)) return cli_usage_error("merge", "%s", e.message);
      o.templates = pt.templates;
      break;
    }
    case 'h': help(); return IH_EXIT_OK;
    default: return cli_usage_error("merge", "unknown option");
    }
  }
  if (optind != argc - 1) return cli_usage_error("merge", "wants one PLAN.json");
  if (!o.out) return cli_usage_error("merge", "wants -o OUT.omap, -o OUT.gpkg or -o OUT.geojson");
  size_t ol = strlen(o.out);
  int gpkg = ol > 5 && !strcasecmp(o.out + ol - 5, ".gpkg"), omap = ol > 5 && !strcasecmp(o.out + ol - 5, ".omap");
  int geojson = (ol > 8 && !strcasecmp(o.out + ol - 8, ".geojson")) || (ol > 5 && !strcasecmp(o.out + ol - 5, ".json"));
  if (!gpkg && !omap && !geojson) return cli_usage_error("merge", "-o wants a file ending in .omap, .gpkg or .geojson");
  if ((gpkg || geojson) && o.sheet_w > 0)
    return cli_usage_error("merge", "--sheet makes .omap files (a GeoPackage or GeoJSON has no size limit)");
  const char *plan_path = argv[optind];
  const char *ins[4] = {plan_path, o.polygon, o.symbols, wmm_path};
  const char *outs[1] = {o.out};
  int rc = cli_outputs_check("merge", ins, 4, o.sheet_w > 0 ? NULL : outs, o.sheet_w > 0 ? 0 : 1);
  if (rc) return rc;
  ih_error err = {0};
  if (date) {
    if (ih_parse_decimal_year(date, &o.decimal_year, &err)) {
      cli_print_error(&err);
      return IH_EXIT_USAGE;
    }
  } else {
    time_t t = time(NULL);
    struct tm tm;
    localtime_r(&t, &tm);
    ih_decimal_year(tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, &o.decimal_year, &err);
  }
  plan p;
  if (plan_read(plan_path, &p)) {
    plan_free(&p);
    return IH_EXIT_FAILED;
  }
  ih_wmm_model *wmm = NULL;
  if (!have_decl && cli_wmm_load(wmm_path, &wmm)) {
    fprintf(stderr, "isohyp: (or give the declination yourself with --declination D)\n");
    plan_free(&p);
    return IH_EXIT_FAILED;
  }
  o.wmm = wmm;
  o.units = p.units;
  o.nunits = p.n;
  o.epsg = p.epsg;
  o.crs_wkt = p.wkt;
  o.input_bounds = p.bounds;
  o.ninputs = p.ninputs;
  o.scale = p.scale;
  o.north_lines = p.north_lines;
  ih_merge_summary s;
  ih_status st = ih_merge_run(&o, &s, &err);
  ih_wmm_free(wmm);
  plan_free(&p);
  if (st) {
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  printf("%s: %zu units, %zu features; %zu line pieces joined %zu times into %zu lines (%zu closed into rings); "
         "%zu areas (%zu cut at unit edges) dissolved into %zu\n",
         o.out, s.units, s.features_in, s.line_pieces, s.joins, s.lines_out, s.rings_closed, s.areas_in, s.areas_cut,
         s.areas_out);
  printf("%s: %zu objects in %zu file%s; area %.2f %.2f %.2f %.2f, centre %.3f %.3f, height %.1f m, declination "
         "%.2f°, grivation %.2f°\n",
         o.out, s.objects, s.sheets, s.sheets == 1 ? "" : "s", s.area[0], s.area[1], s.area[2], s.area[3], s.center_x,
         s.center_y, s.height_m, s.declination, s.grivation);
  char codes[1024];
  ih_merge_codes_text(&s, codes, sizeof codes);
  if (codes[0]) printf("%s: objects by ISOM code: %s\n", o.out, codes);
  if (s.templates) printf("%s: %zu templates beside it, mosaics of the units'\n", o.out, s.templates);
  return IH_EXIT_OK;
}
