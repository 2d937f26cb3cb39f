/* src/cli/cmd_map.c: `isohyp map INPUT... -o OUT.omap`: lidar (or a DEM) to a
 * georeferenced OpenOrienteering Mapper file in one command (include/isohyp/mapmaker.h). */
#define _DEFAULT_SOURCE
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/cli.h"
#include "cli/cli_map.h"
#include "cli/cli_wmm.h"
#include "isohyp/mapmaker.h"

static void help(void) {
  ih_mapmaker_options d; /* the defaults shown are the library's */
  ih_mapmaker_options_default(&d);
  printf("Usage: isohyp map INPUT... -o OUT.omap [options]\n\n"
         "Make an orienteering map from LAS/LAZ/COPC files (or a DEM raster): a DEM by Sibson\n"
         "natural-neighbour interpolation, contours by the chosen method, knolls, depressions,\n"
         "index contours and slope lines, Bézier curves, georeferenced and rotated to magnetic\n"
         "north, as an OpenOrienteering Mapper file.\n\n"
         "  -o, --output FILE.omap  the map (required)\n"
         "Parameters (the same names, defaults and ranges as the web app of isohyp serve):\n");
  cli_map_options_help();
  printf("  %-26s knoll-min and knoll-max at once, m²\n", "--knolls MIN,MAX");
  printf("Run:\n"
         "  --base M             levels are base + k*interval, metres (default %g)\n"
         "  --filter N           smoothing window, odd (default %d)\n"
         "  --symbols FILE.omap  take colours and symbols by code from this symbol set\n"
         "  --date D             map date for the magnetic declination: YYYY-MM-DD or 2027.5 (default today)\n"
         "  --wmm FILE           World Magnetic Model coefficients (default: see isohyp magnetic --help)\n"
         "  --declination D      use this declination (degrees east) instead of the model\n"
         "  --geojson FILE       also write every object with its ISOM code (.gpkg: GeoPackage)\n"
         "  --png FILE           also write the whole map as a picture in ISOM colours, to print\n"
         "                       at the map scale (--dpi N, default %g; --hillshade)\n"
         "  --dem FILE.tif       also write the DEM\n"
         "  --classes LIST, --polygon FILE, --crs DEF, --threads N: as for isohyp dem\n"
         "  --memory MIB         memory budget: a run whose estimate needs more is refused before\n"
         "                       it starts (default: half of the physical memory)\n"
         "  -h, --help           this help\n",
         d.method.score.base, d.method.smooth.filter, d.png_dpi);
}

int cmd_map(int argc, char **argv) {
  ih_mapmaker_options o;
  ih_mapmaker_options_default(&o);
  cli_map_extra x = {0};
  int rc = cli_map_parse(argc, argv, "map", &o, &x, help);
  if (rc >= 0) return rc;
  if (!o.out_omap) return cli_usage_error("map", "wants -o OUT.omap");
  if (x.first_input >= argc) return cli_usage_error("map", "wants at least one INPUT");
  return cli_map_execute((const char *const *)argv + x.first_input, (size_t)(argc - x.first_input), &o, &x);
}
