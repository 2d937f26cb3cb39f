/* src/cli/cmd_contours.c: `isohyp contours DEM -o OUT`: contour lines of a DEM
 * (marching squares, then topology-preserving RDP), written with OGR in the format
 * OUT's extension names (.geojson, .gpkg, .shp, .dxf), with the DEM's CRS. The DEM
 * first goes through a contour method (include/isohyp/method.h, default smooth as for
 * `isohyp map`) over the whole DEM in seamless windows (ih_method_run with mosaic
 * options); the lines are those of its result. The tunables are the options table's
 * (include/isohyp/options.h), the other defaults the library's *_options_default(); all
 * lengths are metres, converted to the DEM's units by ih_method_options_in_units.
 * --tiles-dir writes each window's own contours (its core plus the first column and row
 * of the next windows, from the window's OWN result) so that the seams can be checked
 * (tests/method/test_mosaic_seams.sh). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "cli/cli.h"
#include "cli/cli_map.h"
#include "contour/contour_internal.h"
#include "isohyp/contour.h"
#include "isohyp/crs.h"
#include "isohyp/method.h"
#include "isohyp/options.h"
#include "isohyp/raster.h"

/* The map tunables `contours` takes from the table (include/isohyp/options.h): the same
 * names, defaults and ranges as `isohyp map` and the web app. */
static const char *const table_names[] = {"method",    "interval",    "iterations",
                                          "naive-steps", "optimize-evaluations",
                                          "optimize-seed", "lambda", "max-shift"};
#define NTABLE (sizeof table_names / sizeof *table_names)

/* Older spellings, kept as aliases of the table's names. */
static const struct {
  const char *alias, *name;
} aliases[] = {{"steps", "naive-steps"},
               {"evaluations", "optimize-evaluations"},
               {"seed", "optimize-seed"}};
#define NALIAS (sizeof aliases / sizeof *aliases)

static void help(void) {
  ih_method_options md;
  ih_method_options_default(&md);
  ih_mosaic_options zd;
  ih_mosaic_options_default(&zd);
  ih_contour_options cd;
  ih_contour_options_default(&cd);
  printf("Usage: isohyp contours DEM -o OUT [--method NAME] [--interval X] [--iterations N]\n"
         "                         [--naive-steps N] [--optimize-evaluations N]\n"
         "                         [--optimize-seed N] [--lambda X] [--max-shift X|none]\n"
         "                         [--base M]\n"
         "                         [--simplify M] [--band 1] [--saddle mean|fixed]\n"
         "                         [--radius M] [--naive-start dem|smooth] [--threads N]\n"
         "                         [--tile N] [--overlap N] [--blend N] [--tiles-dir DIR]\n\n"
         "Contour lines of a DEM (any raster GDAL reads), one feature per line with the\n"
         "fields \"level\", \"closed\" (0/1) and \"higher\": \"right\" (higher ground on the\n"
         "right of each line, the direction `isohyp score` then keeps; DXF: none).\n"
         "Lines that reach the edge of the data stay open there. Lengths are metres on the\n"
         "ground, whatever the DEM's CRS (a DEM in feet gets the same contours in metres\n"
         "as `isohyp map`); the levels written are in the DEM's own z unit.\n\n"
         "  -o, --output OUT  output file; its extension picks the format: .geojson,\n"
         "                    .json, .gpkg, .shp (ESRI Shapefile), .dxf (3D lines, z = level)\n\n"
         "The contour method (thesis ch. 4) and its parameters, from the table of `isohyp map`\n"
         "and the web app, run over the DEM in overlapping windows from the centre outward,\n"
         "each window's overlap with finished ones frozen, so that the lines have no seams:\n");
  for (size_t i = 0; i < NTABLE; i++) cli_param_help(ih_param_find(table_names[i]));
  for (size_t i = 0; i < NALIAS; i++)
    printf("  --%-24s the same as --%s\n", aliases[i].alias, aliases[i].name);
  printf("\nThe contours' own options:\n"
         "  --base M          levels are BASE + k*INTERVAL, metres (default %g)\n"
         "  --simplify M      Ramer-Douglas-Peucker tolerance in metres, 0 for the raw marching-\n"
         "                    squares lines (default %g); never makes lines cross\n"
         "  --band N          raster band (default 1)\n"
         "  --saddle RULE     saddle cells: mean (by the mean of the 4 corners) or fixed\n"
         "                    (always cut the NE and SW corners, as gdal_contour) (default %s)\n"
         "  --radius M        naive: first averaging radius, metres (default %g)\n"
         "  --naive-start S   naive: start from the smoothed DEM (smooth) or from the DEM\n"
         "                    itself (dem), the two starts of §4.1.3 (default %s)\n"
         "  --threads N       windows at once (default %d: all cores; same result for any N)\n"
         "  --tile N          window side in cells (default %d)\n"
         "  --overlap N       cells shared by neighbouring windows, even (default %d)\n"
         "  --blend N         cells of smooth-step blend beyond the frozen part (default %d)\n"
         "  --memory MIB      memory budget; a DEM that needs more is refused before any work\n"
         "                    (default: half of the physical memory)\n"
         "  --tiles-dir DIR   also write each window's own contours to DIR/tile_NNNN.geojson\n"
         "                    (its core plus the first column / row of the next windows) and\n"
         "                    DIR/tiles.tsv, one line per window: index, file, the x of its\n"
         "                    west and east and the y of its north and south border lines\n"
         "                    (pixel centres), and 1/0 for each of those four sides that\n"
         "                    meets another window\n"
         "  -h, --help        this help\n",
         md.score.base, md.score.simplify, cd.saddle == IH_SADDLE_FIXED ? "fixed" : "mean",
         md.naive.radius, md.naive.init_smooth ? "smooth" : "dem", zd.threads, zd.tile,
         zd.overlap, zd.blend);
}

typedef struct tiles_out {
  const char *dir;
  const ih_raster *dem;
  const ih_contour_options *co;
  double eps;
  FILE *index;
  ih__output_set *outputs; /* the tiles, tiles.tsv and OUT, committed together */
  ih_error err;
  int failed;
} tiles_out;

/* One window's own contours: the core plus one column / row towards the next windows. */
static int write_tile(void *user, const ih_mosaic_tile *t) {
  tiles_out *to = user;
  const ih_raster *d = to->dem;
  int west = t->core_col0 > 0, north = t->core_row0 > 0;
  int east = t->core_col0 + t->core_nx < d->nx, south = t->core_row0 + t->core_ny < d->ny;
  ih_raster r = *d;
  r.nx = t->core_nx + (size_t)east;
  r.ny = t->core_ny + (size_t)south;
  r.x0 = d->x0 + (double)t->core_col0 * d->dx;
  r.y0 = d->y0 - (double)t->core_row0 * d->dy;
  r.has_nodata = 0;
  r.crs_wkt = NULL;
  r.z = malloc(r.nx * r.ny * sizeof *r.z);
  if (!r.z) {
    to->failed = 1;
    ih_fail(&to->err, IH_ERR_NOMEM, "out of memory");
    return 1;
  }
  for (size_t y = 0; y < r.ny; y++)
    memcpy(r.z + y * r.nx, t->A + (t->core_row0 - t->row0 + y) * t->nx + (t->core_col0 - t->col0),
           r.nx * sizeof *r.z);
  char name[64], final_path[IH_PATH_MAX];
  snprintf(name, sizeof name, "tile_%04zu.geojson", t->index);
  snprintf(final_path, sizeof final_path, "%s/%s", to->dir, name);
  const char *path = NULL;
  ih_contour_set set;
  ih_status st = ih__output_set_add(to->outputs, final_path, &path, &to->err);
  if (!st) st = ih_contours_extract(&r, to->co, &set, &to->err);
  if (!st) {
    /* RDP without dropping the lines under eps: a window's lines are pieces of the whole
     * set's, and a small piece cut by a seam continues in the neighbour's window */
    st = ih__contours_rdp(&set, to->eps, NULL, &to->err);
    if (!st) st = ih_contours_write(&set, path, d->crs_wkt, &to->err);
    ih_contour_set_free(&set);
  }
  free(r.z);
  if (st) {
    ih_error_prefix(&to->err, "tile %zu: ", t->index + 1);
    to->failed = 1;
    return 1;
  }
  fprintf(to->index, "%zu\t%s\t%.10g\t%.10g\t%.10g\t%.10g\t%d\t%d\t%d\t%d\n", t->index, name,
          r.x0 + 0.5 * d->dx, r.x0 + (r.nx - 0.5) * d->dx, r.y0 - 0.5 * d->dy,
          r.y0 - (r.ny - 0.5) * d->dy, west, east, north, south);
  return 0;
}

enum {
  O_RADIUS = 1000, O_THREADS, O_TILE, O_OVERLAP, O_BLEND, O_TILES_DIR, O_NAIVE_START, O_MEMORY,
  O_PARAM = 2000 /* + the index in table_names, then the aliases */
};

int cmd_contours(int argc, char **argv) {
  static const struct option fixed[] = {{"output", required_argument, 0, 'o'},
                                        {"base", required_argument, 0, 'b'},
                                        {"simplify", required_argument, 0, 's'},
                                        {"band", required_argument, 0, 'n'},
                                        {"saddle", required_argument, 0, 'S'},
                                        {"radius", required_argument, 0, O_RADIUS},
                                        {"naive-start", required_argument, 0, O_NAIVE_START},
                                        {"threads", required_argument, 0, O_THREADS},
                                        {"tile", required_argument, 0, O_TILE},
                                        {"overlap", required_argument, 0, O_OVERLAP},
                                        {"blend", required_argument, 0, O_BLEND},
                                        {"tiles-dir", required_argument, 0, O_TILES_DIR},
                                        {"memory", required_argument, 0, O_MEMORY},
                                        {"help", no_argument, 0, 'h'}};
  struct option opts[sizeof fixed / sizeof *fixed + NTABLE + NALIAS + 1];
  size_t nopt = 0;
  for (size_t i = 0; i < sizeof fixed / sizeof *fixed; i++) opts[nopt++] = fixed[i];
  for (size_t i = 0; i < NTABLE; i++)
    opts[nopt++] = (struct option){table_names[i], required_argument, 0, O_PARAM + (int)i};
  for (size_t i = 0; i < NALIAS; i++)
    opts[nopt++] = (struct option){aliases[i].alias, required_argument, 0,
                                   O_PARAM + (int)(NTABLE + i)};
  opts[nopt] = (struct option){0, 0, 0, 0};
  const char *out = NULL, *tiles_dir = NULL;
  ih_params p;
  ih_params_default(&p);
  ih_contour_options co;
  ih_contour_options_default(&co);
  ih_method_options mo;
  ih_method_options_default(&mo);
  ih_mosaic_options mz;
  ih_mosaic_options_default(&mz);
  ih_error perr = {0};
  long band = 1, lv;
  double memory = 0;
  int c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "ho:", opts, NULL)) != -1) {
    if (c >= O_PARAM && c < O_PARAM + (int)(NTABLE + NALIAS)) {
      size_t k = (size_t)(c - O_PARAM);
      const char *name = k < NTABLE ? table_names[k] : aliases[k - NTABLE].name;
      if (ih_param_set_text(&p, name, optarg, &perr))
        return cli_usage_error("contours", "--%s: %s",
                               k < NTABLE ? name : aliases[k - NTABLE].alias, perr.message);
      continue;
    }
    switch (c) {
      case 'o': out = optarg; break;
      case 'b':
        if (cli_parse_double(optarg, &mo.score.base))
          return cli_usage_error("contours", "--base wants a number");
        break;
      case 's':
        if (cli_parse_double(optarg, &mo.score.simplify) || mo.score.simplify < 0)
          return cli_usage_error("contours", "--simplify wants a tolerance >= 0");
        break;
      case 'n':
        if (cli_parse_int(optarg, &band) || band < 1 || band > 65535)
          return cli_usage_error("contours", "--band wants a band number from 1");
        break;
      case 'S':
        if (!strcmp(optarg, "mean")) mo.score.saddle = IH_SADDLE_MEAN;
        else if (!strcmp(optarg, "fixed")) mo.score.saddle = IH_SADDLE_FIXED;
        else return cli_usage_error("contours", "--saddle wants mean or fixed");
        break;
      case O_NAIVE_START:
        if (!strcmp(optarg, "smooth")) mo.naive.init_smooth = 1;
        else if (!strcmp(optarg, "dem")) mo.naive.init_smooth = 0;
        else return cli_usage_error("contours", "--naive-start wants dem or smooth");
        break;
      case O_RADIUS:
        if (cli_parse_double(optarg, &mo.naive.radius) || !(mo.naive.radius >= 0) ||
            mo.naive.radius > 1e5)
          return cli_usage_error("contours", "--radius wants metres >= 0");
        break;
      case O_THREADS:
        if (cli_parse_int(optarg, &lv) || lv < 0 || lv > 1024)
          return cli_usage_error("contours", "--threads wants 0..1024 (0: all cores)");
        mz.threads = (int)lv;
        break;
      case O_TILE:
        if (cli_parse_int(optarg, &lv) || lv < 16 || lv > 65536)
          return cli_usage_error("contours", "--tile wants 16..65536 cells");
        mz.tile = (int)lv;
        break;
      case O_OVERLAP:
        if (cli_parse_int(optarg, &lv) || lv < 2 || lv % 2 || lv > 32768)
          return cli_usage_error("contours", "--overlap wants an even number of cells >= 2");
        mz.overlap = (int)lv;
        break;
      case O_BLEND:
        if (cli_parse_int(optarg, &lv) || lv < 0 || lv > 65536)
          return cli_usage_error("contours", "--blend wants a number of cells >= 0");
        mz.blend = (int)lv;
        break;
      case O_TILES_DIR: tiles_dir = optarg; break;
      case O_MEMORY:
        if (cli_parse_double(optarg, &memory) || !(memory >= 0) || memory > 16777216)
          return cli_usage_error("contours", "--memory wants MiB, 0..16777216");
        break;
      case 'h': help(); return IH_EXIT_OK;
      default: return cli_usage_error("contours", "unknown option");
    }
  }
  ih_params_method_options(&p, &mo);
  if (optind != argc - 1) return cli_usage_error("contours", "wants exactly one DEM");
  if (!out) return cli_usage_error("contours", "wants an output file (-o OUT)");
  if (2 * mz.overlap >= mz.tile)
    return cli_usage_error("contours", "--overlap %d wants to be below half the tile (%d)",
                           mz.overlap, mz.tile);
  if (mz.blend > mz.tile) return cli_usage_error("contours", "--blend wants at most the tile");
  const char *ins[1] = {argv[optind]}, *outs[2] = {out, tiles_dir};
  int orc = cli_outputs_check("contours", ins, 1, outs, 2);
  if (orc) return orc;
  ih_error err = {0};
  ih_raster dem;
  if (ih_raster_read(argv[optind], (int)band, &dem, &err)) {
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  /* the DEM's units: the options are metres on the ground (ih_method_run converts them;
   * the contours here are drawn with the same converted levels and tolerance) */
  double u2m = 1, lat = 0;
  if (dem.crs_wkt) {
    ih_crs *crs = NULL;
    if (ih_crs_from_user_string(dem.crs_wkt, &crs, &err) == IH_OK) {
      u2m = ih_crs_is_geographic(crs) ? 0 : ih_crs_unit_to_metre(crs);
      lat = dem.y0 - 0.5 * (double)dem.ny * dem.dy;
    }
    ih_crs_free(crs);
  }
  const ih_method_units units = ih_method_units_of(u2m, lat);
  ih_method_options mu;
  if (ih_method_options_in_units(&mo, units, &mu, &err)) {
    cli_print_error(&err);
    ih_raster_free(&dem);
    return IH_EXIT_FAILED;
  }
  co.interval = mu.score.interval;
  co.base = mu.score.base;
  co.saddle = mu.score.saddle;
  if (cli_check_cost(&dem, co.base, co.interval, memory, "contours")) {
    ih_raster_free(&dem);
    return IH_EXIT_USAGE;
  }
  const double eps = mu.score.simplify;
  int rc = IH_EXIT_OK;
  ih_raster A = dem;
  A.z = NULL;
  /* every output to a temporary, all renamed into place at the end (base/output_set.h) */
  ih__output_set outputs;
  ih__output_set_init(&outputs);
  tiles_out to = {.dir = tiles_dir, .dem = &dem, .co = &co, .eps = eps, .outputs = &outputs};
  char index_path[IH_PATH_MAX];
  const char *index_tmp = NULL;
  int made_dir = 0;
  if (tiles_dir) {
    if (mkdir(tiles_dir, 0777) == 0) made_dir = 1;
    else if (errno != EEXIST) {
      fprintf(stderr, "isohyp: %s: cannot create the folder: %s\n", tiles_dir, strerror(errno));
      ih_raster_free(&dem);
      return IH_EXIT_FAILED;
    }
    snprintf(index_path, sizeof index_path, "%s/tiles.tsv", tiles_dir);
    if (ih__output_set_add(&outputs, index_path, &index_tmp, &err)) {
      cli_print_error(&err);
      if (made_dir) rmdir(tiles_dir);
      ih_raster_free(&dem);
      return IH_EXIT_FAILED;
    }
    to.index = fopen(index_tmp, "w");
    if (!to.index) {
      fprintf(stderr, "isohyp: %s: cannot create: %s\n", index_path, strerror(errno));
      ih__output_set_abort(&outputs);
      if (made_dir) rmdir(tiles_dir);
      ih_raster_free(&dem);
      return IH_EXIT_FAILED;
    }
    fprintf(to.index, "index\tfile\twest_x\teast_x\tnorth_y\tsouth_y\twest\teast\tnorth\tsouth\n");
    mz.on_tile = write_tile;
    mz.on_tile_user = &to;
  }
  cli_progress bar;
  cli_progress_init(&bar, ih_method_name(mo.method));
  mz.progress = (ih_progress){cli_progress_cb, &bar};
  A.z = malloc(dem.nx * dem.ny * sizeof *A.z);
  A.has_nodata = 0;
  ih_method_stats mstats;
  memset(&mstats, 0, sizeof mstats);
  ih_status st = A.z ? ih_method_run(&dem, units, &mo, &mz, A.z, &mstats, &err)
                     : ih_fail(&err, IH_ERR_NOMEM, "out of memory for a %zu x %zu DEM",
                               dem.nx, dem.ny);
  cli_progress_done(&bar);
  if (!st && mstats.area_fallback == 3)
    fprintf(stderr, "isohyp: optimize: the windows' mosaic with lambda unscaled scores lower "
            "over the whole DEM than with the windows' lambda: kept it\n");
  else if (!st && mstats.area_fallback == 4)
    fprintf(stderr, "isohyp: optimize: the mosaic over the box of the DEM's data scores lower "
            "over the whole DEM than over the whole grid: kept it\n");
  else if (!st && mstats.area_fallback)
    fprintf(stderr, "isohyp: optimize: %s's contours score lower over the whole DEM than the "
            "optimised windows' mosaic: kept %s's\n", mstats.area_fallback == 1 ? "raw" : "smooth",
            mstats.area_fallback == 1 ? "raw" : "smooth");
  if (st && to.failed) err = to.err;
  if (st) {
    ih_error_prefix(&err, "%s: %s method: ", argv[optind], ih_method_name(mo.method));
    cli_print_error(&err);
    rc = IH_EXIT_FAILED;
  }
  if (to.index) {
    int bad = fclose(to.index) != 0;
    if (rc == IH_EXIT_OK && bad) {
      fprintf(stderr, "isohyp: %s: cannot write\n", index_path);
      rc = IH_EXIT_FAILED;
    }
  }
  ih_contour_set set = {0};
  ih_simplify_stats ss = {0};
  if (rc == IH_EXIT_OK) {
    /* a shapefile is several files, which ih_contours_write renames into place itself:
     * it is written last, just before the others are committed */
    size_t ol = strlen(out);
    int shp = ol >= 4 && !strcasecmp(out + ol - 4, ".shp");
    const char *out_tmp = out;
    if (ih_contours_extract(&A, &co, &set, &err) ||
        ih_contours_simplify(&set, eps, &ss, &err) ||
        (!shp && ih__output_set_add(&outputs, out, &out_tmp, &err)) ||
        ih_contours_write(&set, out_tmp, dem.crs_wkt, &err) ||
        ih__output_set_commit(&outputs, &err)) {
      ih_error_prefix(&err, "%s: ", argv[optind]);
      cli_print_error(&err);
      rc = IH_EXIT_FAILED;
    } else {
      size_t closed = 0;
      for (size_t i = 0; i < set.count; i++) closed += set.lines[i].closed != 0;
      printf("%s: %zu contours (%zu closed), %zu vertices", out, set.count, closed,
             ih_contour_set_vertices(&set));
      if (eps > 0) printf(" (%zu before simplifying)", ss.vertices_in);
      if (mo.method != IH_METHOD_RAW) printf(", method %s", ih_method_name(mo.method));
      printf("\n");
    }
    ih_contour_set_free(&set);
  }
  if (rc != IH_EXIT_OK) {
    ih__output_set_abort(&outputs); /* nothing when committed */
    if (made_dir) rmdir(tiles_dir);
  }
  free(A.z);
  ih_raster_free(&dem);
  return rc;
}
