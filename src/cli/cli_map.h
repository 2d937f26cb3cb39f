/* src/cli/cli_map.h: the map options on the command line, shared by `isohyp map` and
 * `isohyp demo` (which maps its synthetic survey with the same options). */
#ifndef IH_CLI_MAP_H
#define IH_CLI_MAP_H

#include "isohyp/mapmaker.h"
#include "isohyp/options.h"

typedef struct cli_map_extra {
  const char *date, *wmm;
  int have_declination;
  int first_input;    /* argv index of the first INPUT */
  const char *demo_dir; /* demo: -o DIR */
  long seed;
  double size, density;
  double basemap;       /* --basemap (also in the map options: o->basemap) */
  ih_params params;     /* the table's values as parsed (isohyp plan stores them) */
  /* the run's own options given with a value (--base 2 ...), by long name, in order
   * (isohyp plan stores them; -o is not among them) */
  int n_given;
  const char *given_name[32], *given_value[32];
} cli_map_extra;

/* Parse argv. Returns -1 to go on, or an exit code (help printed: 0; usage error: 2).
 * demo = 1 takes `demo`'s own options (-o DIR, --seed, --size, --density). */
int cli_map_parse_ex(int argc, char **argv, const char *cmd, ih_mapmaker_options *o, cli_map_extra *x,
                     void (*help)(void), int demo);
#define cli_map_parse(argc, argv, cmd, o, x, help) cli_map_parse_ex(argc, argv, cmd, o, x, help, 0)

/* The table's parameters (include/isohyp/options.h) as help lines, one per option:
 * "  --NAME X   help (MIN..MAX unit, default DEF)", the default from the table. */
void cli_map_options_help(void);
/* One of them. */
void cli_param_help(const ih_param_desc *d);

/* Load the magnetic model, run the map with a progress bar, print the summary and
 * the files written. Returns the exit code. */
int cli_map_execute(const char *const *inputs, size_t n, ih_mapmaker_options *o, const cli_map_extra *x);

#endif
