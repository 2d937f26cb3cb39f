/* src/cli/cli.h: what the subcommands of `isohyp` share: the command table, exit
 * codes, error printing, option-value parsing, a progress bar and JSON output. */
#ifndef IH_CLI_H
#define IH_CLI_H

#include <stdint.h>
#include <stdio.h>

#include "isohyp/error.h"
#include "isohyp/parallel.h"

enum { IH_EXIT_OK = 0, IH_EXIT_FAILED = 1, IH_EXIT_USAGE = 2 };

typedef struct ih_command {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *summary;
} ih_command;

/* Print "isohyp: <message>" to stderr. */
void cli_print_error(const ih_error *err);
/* Print "isohyp CMD: <printf message>" plus a hint to try --help; returns IH_EXIT_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Refuse (usage error, message names both paths; returns IH_EXIT_USAGE) an output that is
 * one of the inputs, or the same file through a hard link or a symlink (st_dev/st_ino of
 * existing files; for an output not yet there, its resolved folder and name), or two
 * outputs that are the same file. NULL entries are skipped. When all is well, removes
 * the temporaries of each output that a killed earlier run left (ih__temp_sweep) and
 * returns IH_EXIT_OK. Every subcommand that writes calls it before any work. */
int cli_outputs_check(const char *cmd, const char *const *inputs, size_t n_inputs,
                      const char *const *outputs, size_t n_outputs);

/* Install the handler of SIGINT, SIGTERM and SIGHUP that removes the registered
 * temporaries (base/output_set.h) and dies of the signal (main.c, for every command but
 * serve). A signal that was ignored (nohup) stays ignored. */
void cli_install_signal_cleanup(void);

/* Fix the allocator's mmap threshold at 1 MiB (glibc; elsewhere nothing), so that the freed
 * rasters of one map or work unit go back to the system rather than fragment the heap
 * (src/cli/cli_alloc.c has the measurements). main.c, once, for the commands that map. */
void cli_tune_allocator(void);

/* Strict number parsing: the whole string must be a number; returns 0 on success. */
/* Bounded work before any (include/isohyp/cost.h): the levels base + k·interval in the
 * DEM's heights (interval 0: not checked) and the DEM's cells against the memory budget
 * (memory_mib, 0: half the physical memory). Prints the estimate and returns non-zero
 * when either is too large (a usage error: exit 2). */
struct ih_raster;
int cli_check_cost(const struct ih_raster *dem, double base, double interval, double memory_mib,
                   const char *cmd);
int cli_parse_double(const char *s, double *out);
int cli_parse_int(const char *s, long *out);
/* "a,b,c,d" into up to max doubles; returns how many, or -1 on a bad number. */
int cli_parse_double_list(const char *s, double *out, int max);

/* A progress bar on stderr, drawn only when stderr is a terminal. */
typedef struct cli_progress {
  const char *label;
  int tty;
  double start;
  int last_permille;
} cli_progress;
void cli_progress_init(cli_progress *p, const char *label);
int cli_progress_cb(void *user, uint64_t done, uint64_t total); /* an ih_progress_fn */
void cli_progress_done(cli_progress *p);

/* `isohyp info` of one file (text, or one JSON line): what cmd_info prints for it,
 * also used by cmd_demo. Returns IH_EXIT_OK or IH_EXIT_FAILED (error printed). */
int cli_info_file(const char *path, int json, int threads);

/* JSON string with escapes. */
void cli_json_string(FILE *f, const char *s);

/* A number of a file's facts in JSON (%.17g), or null when it is not finite (NaN and
 * infinities are not JSON). Results are checked before they are printed: a non-finite
 * result is an error, see cmd_score.c. */
void cli_json_number(FILE *f, double v);
/* n numbers as a JSON array, each as cli_json_number writes it. */
void cli_json_numbers(FILE *f, const double *v, int n);

#endif
