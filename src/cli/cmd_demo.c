/* src/cli/cmd_demo.c: `isohyp demo [-o DIR]`: survey the built-in synthetic
 * orienteering terrain (isohyp/demo.h) into DIR/demo.las with isohyp's LAS writer, then
 * describe the file as `isohyp info` does and map it as `isohyp map` does, with the
 * default options: DIR/demo.omap and the whole base map as a picture, DIR/demo.png (every
 * layer in ISOM 2017-2 colours and patterns at the default 600 dpi, as printed: no
 * hillshade). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "cli/cli.h"
#include "cli/cli_map.h"
#include "cli/cli_wmm.h"
#include "isohyp/demo.h"

/* Set by SIGINT/SIGTERM: the progress callback then cancels, so the writer removes its
 * temporary file instead of leaving it behind. The one mutable static: a signal
 * handler can only talk through one. */
static volatile sig_atomic_t interrupted;

static void on_signal(int sig) {
  (void)sig;
  interrupted = 1;
}

static int progress(void *user, uint64_t done, uint64_t total) {
  if (interrupted) return 1;
  return cli_progress_cb(user, done, total);
}

static void help(void) {
  printf("Usage: isohyp demo [-o DIR] [--seed N] [--size M] [--density D]\n\n"
         "Write a synthetic lidar tile of orienteering terrain (valley with a stream, ridge,\n"
         "knolls, depressions, a lake, forest) as DIR/demo.las (LAS 1.2, point format 1,\n"
         "SWEREF99 TM EPSG:3006 + RH2000), describe it as 'isohyp info' does, and map it as\n"
         "'isohyp map' does with its defaults: DIR/demo.omap and the whole base map as a\n"
         "picture, DIR/demo.png (ISOM colours, 600 dpi at 1:15000).\n"
         "The same seed gives the same points.\n\n"
         "  -o, --output DIR  output folder, created if missing (default demo-out)\n"
         "  --seed N          terrain and point seed, 0 or more (default 1)\n"
         "  --size M          side of the square tile in metres, 20..20000 (default 400)\n"
         "  --density D       points per m², all returns, 0.01..100 (default 10)\n"
         "  -h, --help        this help\n");
}

int cmd_demo(int argc, char **argv) {
  static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                       {"seed", required_argument, 0, 's'},
                                       {"size", required_argument, 0, 'z'},
                                       {"density", required_argument, 0, 'd'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  const char *dir = "demo-out";
  long seed = 1;
  double size = 400, density = 10;
  int c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "o:h", opts, NULL)) != -1) {
    switch (c) {
      case 'o':
        if (!*optarg) return cli_usage_error("demo", "-o wants a folder");
        dir = optarg;
        break;
      case 's':
        if (cli_parse_int(optarg, &seed) || seed < 0)
          return cli_usage_error("demo", "--seed wants a whole number, 0 or more");
        break;
      case 'z':
        if (cli_parse_double(optarg, &size) || size < 20 || size > 20000)
          return cli_usage_error("demo", "--size wants metres in 20..20000");
        break;
      case 'd':
        if (cli_parse_double(optarg, &density) || density < 0.01 || density > 100)
          return cli_usage_error("demo", "--density wants points per m² in 0.01..100");
        break;
      case 'h': help(); return IH_EXIT_OK;
      default: return cli_usage_error("demo", "unknown option");
    }
  }
  if (optind != argc) return cli_usage_error("demo", "takes no arguments (did you mean -o DIR?)");
  if (size * size * density >= 4.0e9)
    return cli_usage_error("demo", "%.0f m x %.0f m at %g points/m² is more than the 4e9 "
                           "points a LAS 1.2 file holds", size, size, density);

  int created = 0;
  if (mkdir(dir, 0777) == 0) {
    created = 1;
  } else {
    struct stat sb;
    if (errno != EEXIST || stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
      fprintf(stderr, "isohyp: cannot create the output folder %s: %s\n", dir,
              errno == EEXIST ? "a file of that name is in the way" : strerror(errno));
      return IH_EXIT_FAILED;
    }
  }
  size_t plen = strlen(dir) + 16;
  char *path = malloc(plen);
  if (!path) {
    fprintf(stderr, "isohyp: out of memory\n");
    if (created) rmdir(dir);
    return IH_EXIT_FAILED;
  }
  snprintf(path, plen, "%s/demo.las", dir);
  {
    char omap[IH_PATH_MAX], png[IH_PATH_MAX]; /* what a killed earlier demo left is swept */
    snprintf(omap, sizeof omap, "%s/demo.omap", dir);
    snprintf(png, sizeof png, "%s/demo.png", dir);
    const char *outs[3] = {path, omap, png};
    cli_outputs_check("demo", NULL, 0, outs, 3);
  }

  ih_error err = {0};
  ih_demo_terrain_options to;
  ih_demo_terrain_options_default(&to);
  to.seed = (uint64_t)seed;
  to.width = to.height = size;
  ih_demo_terrain *t = NULL;
  cli_progress pg;
  cli_progress_init(&pg, "demo.las");
  ih_demo_points_options po;
  ih_demo_points_options_default(&po);
  po.density = density;
  po.progress.fn = progress;
  po.progress.user = &pg;
  uint64_t n = 0;
  struct sigaction sa = {0}, old_int, old_term;
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  ih_status st = ih_demo_terrain_new(&to, &t, &err);
  if (st == IH_OK) st = ih_demo_write_las(t, path, &po, NULL, &n, &err);
  sigaction(SIGINT, &old_int, NULL);
  sigaction(SIGTERM, &old_term, NULL);
  cli_progress_done(&pg);
  ih_demo_terrain_free(t);
  if (st) {
    cli_print_error(&err);
    if (created) rmdir(dir);
    free(path);
    return IH_EXIT_FAILED;
  }
  printf("isohyp demo: wrote %s: %" PRIu64 " points, %.0f m x %.0f m of synthetic terrain "
         "(seed %ld) at x %.0f, y %.0f, EPSG:%d\n\n",
         path, n, to.width, to.height, seed, to.x0, to.y0, to.epsg);
  fflush(stdout);
  int rc = cli_info_file(path, 0, 0);
  if (rc == IH_EXIT_OK) {
    printf("\n");
    fflush(stdout);
    char omap[IH_PATH_MAX], png[IH_PATH_MAX];
    snprintf(omap, sizeof omap, "%s/demo.omap", dir);
    snprintf(png, sizeof png, "%s/demo.png", dir);
    ih_mapmaker_options mo;
    ih_mapmaker_options_default(&mo);
    mo.out_omap = omap;
    mo.out_png = png; /* every layer, as printed (no hillshade) */
    cli_map_extra x = {0};
    ih_wmm_model *probe = NULL;
    if (cli_wmm_load(NULL, &probe)) {
      fprintf(stderr, "isohyp demo: without the magnetic model the map's declination is set to 0\n");
      x.have_declination = 1;
    }
    ih_wmm_free(probe);
    const char *in[1] = {path};
    rc = cli_map_execute(in, 1, &mo, &x);
  }
  free(path);
  return rc;
}
