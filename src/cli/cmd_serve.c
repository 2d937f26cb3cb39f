/* src/cli/cmd_serve.c: `isohyp serve [INPUT...|DIR] [--port 8765] [--host 127.0.0.1]
 * [--out DIR]`: the web app for tuning the map parameters on a test tile (the thesis's
 * OmapMaker, §5.2) over a local HTTP server (src/server/server.h). Prints the address
 * with a fresh access token, like Jupyter; stops on Ctrl-C (SIGINT) or SIGTERM. */
#define _DEFAULT_SOURCE
#include <getopt.h>
#include <gdal.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "isohyp/vector.h"
#include "cli/cli_wmm.h"
#include "server/catalog.h"
#include "server/server.h"

static void help(void) {
  printf("Usage: isohyp serve [INPUT...|DIR] [--port 8765] [--host 127.0.0.1] [--out DIR]\n"
         "                    [--threads N] [--wmm FILE | --declination D]\n\n"
         "Serve the isohyp web app: choose the files, the area and a test tile on a map,\n"
         "tune the parameters and see the contours of the tile and its neighbours. INPUTs\n"
         "are lidar files (LAS, LAZ, COPC) and DEMs (GeoTIFF), or folders whose .las, .laz,\n"
         "and .tif files are taken. The server reads only these files and writes only\n"
         "under --out. It prints its address with an access token: open that in a browser.\n\n"
         "  --port N      TCP port (default 8765; 0 picks a free one)\n"
         "  --host ADDR   address to listen on (default 127.0.0.1, this machine only); another\n"
         "                address lets other machines in, protected by the token alone\n"
         "  --out DIR     where the area and the maps are written (default isohyp-out); the\n"
         "                server writes nothing anywhere else\n"
         "  --threads N   threads for a preview and a map (default: all cores)\n"
         "  --wmm FILE    World Magnetic Model coefficients for the maps' magnetic north\n"
         "                (default: as isohyp map finds them, see isohyp magnetic --help)\n"
         "  --declination D  use this declination (degrees east) instead of the model\n"
         "  --vector FILE roads, paths, buildings, water... of a vector file (OSM, GeoPackage,\n"
         "                Shapefile) in every map (as isohyp map --vector); repeatable\n"
         "  -h, --help    this help\n");
}

int cmd_serve(int argc, char **argv) {
  static const struct option opts[] = {{"port", required_argument, 0, 'p'},
                                       {"host", required_argument, 0, 'H'},
                                       {"out", required_argument, 0, 'o'},
                                       {"threads", required_argument, 0, 't'},
                                       {"wmm", required_argument, 0, 'w'},
                                       {"declination", required_argument, 0, 'd'},
                                       {"vector", required_argument, 0, 'v'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  serve_config cfg = {.host = "127.0.0.1", .port = 8765, .out_dir = "isohyp-out"};
  long v;
  double dv;
  const char *wmm_file = NULL;
  int c;
  optind = 1;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (c) {
      case 'p':
        if (cli_parse_int(optarg, &v) || v < 0 || v > 65535)
          return cli_usage_error("serve", "--port wants a port number 0..65535");
        cfg.port = (int)v;
        break;
      case 'H': cfg.host = optarg; break;
      case 'o':
        if (!*optarg) return cli_usage_error("serve", "--out wants a folder");
        cfg.out_dir = optarg;
        break;
      case 't':
        if (cli_parse_int(optarg, &v) || v < 0 || v > 1024)
          return cli_usage_error("serve", "--threads wants a number of threads");
        cfg.threads = (int)v;
        break;
      case 'w': wmm_file = optarg; break;
      case 'd':
        if (cli_parse_double(optarg, &dv) || dv < -180 || dv > 180)
          return cli_usage_error("serve", "--declination wants degrees east, -180..180");
        cfg.declination = dv;
        cfg.have_declination = 1;
        break;
      case 'v': {
        ih_params tmp; /* the table's check of the name and of the count */
        ih_error e = {0};
        tmp.vector = cfg.vector;
        if (ih_param_set_text(&tmp, "vector", optarg, &e)) return cli_usage_error("serve", "%s", e.message);
        cfg.vector = tmp.vector;
        break;
      }
      case 'h': help(); return IH_EXIT_OK;
      default: return cli_usage_error("serve", "unknown option");
    }
  }
  /* Signals go to this thread only: block them before any thread starts. */
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, NULL);
  signal(SIGPIPE, SIG_IGN);

  /* the magnetic model for Generate, found as `isohyp map` finds it */
  ih_wmm_model *wmm = NULL;
  if (!cfg.have_declination && cli_wmm_load(wmm_file, &wmm)) {
    if (wmm_file) return IH_EXIT_FAILED; /* the file named does not load */
    snprintf(cfg.magnetic_note, sizeof cfg.magnetic_note,
             "Generate needs the magnetic declination: no World Magnetic Model file was found; "
             "restart isohyp serve with --wmm FILE or --declination D");
    fprintf(stderr, "isohyp serve: warning: %s\n", cfg.magnetic_note);
  }
  cfg.wmm = wmm;
  GDALAllRegister();
  serve_catalog cat;
  catalog_init(&cat);
  ih_error err = {0};
  if (cfg.vector.n && ih_vec_check(cfg.vector.path, (size_t)cfg.vector.n, &err)) {
    cli_print_error(&err); /* an unreadable vector file: before the server starts */
    ih_wmm_free(wmm);
    return IH_EXIT_FAILED;
  }
  for (int i = optind; i < argc; i++)
    if (catalog_add_path(&cat, argv[i], &err)) {
      cli_print_error(&err);
      catalog_free(&cat);
      ih_wmm_free(wmm);
      return IH_EXIT_FAILED;
    }
  for (size_t i = 0; i < cat.n; i++) {
    const char *w = cat.in[i].warnings;
    while (*w) {
      const char *e = strchr(w, '\n');
      int len = e ? (int)(e - w) : (int)strlen(w);
      fprintf(stderr, "isohyp serve: warning: %.*s\n", len, w);
      w += len + (e ? 1 : 0);
    }
  }
  if (cat.n == 0) fprintf(stderr, "isohyp serve: warning: no inputs given\n");
  cfg.catalog = &cat;
  if (serve_make_token(cfg.token, &err)) {
    cli_print_error(&err);
    catalog_free(&cat);
    ih_wmm_free(wmm);
    return IH_EXIT_FAILED;
  }
  serve_server *srv;
  int port;
  if (serve_start(&cfg, &srv, &port, &err)) {
    cli_print_error(&err);
    catalog_free(&cat);
    ih_wmm_free(wmm);
    return IH_EXIT_FAILED;
  }
  int v6 = strchr(cfg.host, ':') != NULL;
  const char *shown = cfg.host;
  if (!strcmp(cfg.host, "0.0.0.0")) shown = "127.0.0.1";
  else if (!strcmp(cfg.host, "::")) shown = "::1";
  printf("isohyp serve: %zu input%s, writing to %s\n", cat.n, cat.n == 1 ? "" : "s", cfg.out_dir);
  printf("Open this address in a browser (Ctrl-C stops the server):\n");
  printf("    http://%s%s%s:%d/?token=%s\n", v6 ? "[" : "", shown, v6 ? "]" : "", port, cfg.token);
  if (strncmp(cfg.host, "127.", 4) && strcmp(cfg.host, "::1"))
    printf("Warning: listening on %s: other machines can reach the server; the token is all "
           "that protects it, and the connection is not encrypted.\n", cfg.host);
  fflush(stdout);
  int sig = 0;
  sigwait(&sigs, &sig);
  fprintf(stderr, "isohyp serve: stopping (%s)\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  serve_stop(srv);
  catalog_free(&cat);
  ih_wmm_free(wmm);
  return IH_EXIT_OK;
}
