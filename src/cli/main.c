/* src/cli/main.c: the `isohyp` program: dispatches to one subcommand per file
 * (src/cli/cmd_*.c). Exit codes: 0 ok, 1 failed, 2 usage. */
#include <string.h>

#include "cli/cli.h"
#include "ih_version.h"

int cmd_demo(int argc, char **argv);
int cmd_info(int argc, char **argv);
int cmd_points(int argc, char **argv);
int cmd_magnetic(int argc, char **argv);
int cmd_contours(int argc, char **argv);
int cmd_dem(int argc, char **argv);
int cmd_map(int argc, char **argv);
int cmd_serve(int argc, char **argv);
int cmd_score(int argc, char **argv);
int cmd_plan(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_merge(int argc, char **argv);
int cmd_slurm(int argc, char **argv);

static const ih_command commands[] = {
    {"demo", cmd_demo, "write a synthetic lidar tile of orienteering terrain and describe it"},
    {"info", cmd_info, "describe LAS/LAZ/COPC files: header, counts, bounds, classes, CRS"},
    {"points", cmd_points, "print points as text: x y z classification intensity return_number"},
    {"magnetic", cmd_magnetic, "magnetic declination and field (World Magnetic Model) at a place"},
    {"map", cmd_map, "lidar or a DEM to a georeferenced OpenOrienteering Mapper map (.omap)"},
    {"dem", cmd_dem, "DEM tiles from lidar: Sibson natural-neighbour gridding, seamless (GeoTIFF)"},
    {"contours", cmd_contours, "contour lines of a DEM (GeoJSON, GeoPackage, Shapefile, DXF)"},
    {"serve", cmd_serve, "web app to tune the map parameters on a test tile (local HTTP server)"},
    {"merge", cmd_merge, "join the finished work units of a plan into one map (.omap, sheets or .gpkg)"},
    {"score", cmd_score, "contour-quality score S (re-interpolation error + energy) against a DEM"},
    {"plan", cmd_plan, "work units of a region from its files' headers, for a cluster (PLAN.json)"},
    {"run", cmd_run, "one work unit of a plan into its folder (resumable; Slurm array task)"},
    {"slurm", cmd_slurm, "Slurm batch scripts of a plan: a job array per wave, then the merge"},
};

static void usage(FILE *f) {
  fprintf(f,
          "isohyp: aerial lidar to orienteering-map contours\n\n"
          "Usage: isohyp COMMAND [OPTIONS] [ARGS]\n\nCommands:\n");
  for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
    fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
  fprintf(f, "\n'isohyp COMMAND --help' describes a command.\n"
             "Exit status: 0 ok, 1 failed, 2 usage error.\n");
}

int main(int argc, char **argv) {
  if (argc < 2) {
    usage(stderr);
    return IH_EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    usage(stdout);
    return IH_EXIT_OK;
  }
  if (!strcmp(argv[1], "--version")) {
    printf("isohyp " IH_VERSION "\n");
    return IH_EXIT_OK;
  }
  for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
    if (!strcmp(argv[1], commands[i].name)) {
      if (commands[i].run != cmd_serve) cli_install_signal_cleanup();
      if (commands[i].run == cmd_map || commands[i].run == cmd_demo || commands[i].run == cmd_run ||
          commands[i].run == cmd_serve)
        cli_tune_allocator(); /* the commands that run maps (ih_mapmaker_run, ih_unit_run) */
      return commands[i].run(argc - 1, argv + 1);
    }
  fprintf(stderr, "isohyp: unknown command '%s'\n\n", argv[1]);
  usage(stderr);
  return IH_EXIT_USAGE;
}
