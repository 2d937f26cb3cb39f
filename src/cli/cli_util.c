/* src/cli/cli_util.c: shared helpers of the `isohyp` subcommands (see cli.h). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "isohyp/parallel.h"
#include "cli/cli.h"

void cli_print_error(const ih_error *err) {
  fprintf(stderr, "isohyp: %s\n", err->message[0] ? err->message : ih_status_name(err->code));
}

int cli_usage_error(const char *cmd, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "isohyp %s: ", cmd);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fprintf(stderr, "\nTry 'isohyp %s --help'.\n", cmd);
  return IH_EXIT_USAGE;
}

int cli_parse_double(const char *s, double *out) {
  if (!s || !*s) return -1;
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (*end || errno || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

int cli_parse_int(const char *s, long *out) {
  if (!s || !*s) return -1;
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (*end || errno) return -1;
  *out = v;
  return 0;
}

int cli_parse_double_list(const char *s, double *out, int max) {
  int n = 0;
  const char *p = s;
  while (*p) {
    if (n == max) return -1;
    char buf[64];
    size_t len = strcspn(p, ",");
    if (len == 0 || len >= sizeof buf) return -1;
    memcpy(buf, p, len);
    buf[len] = '\0';
    if (cli_parse_double(buf, &out[n++])) return -1;
    p += len;
    if (*p == ',') {
      p++;
      if (!*p) return -1;
    }
  }
  return n;
}

void cli_progress_init(cli_progress *p, const char *label) {
  p->label = label;
  p->tty = isatty(STDERR_FILENO);
  p->start = ih_now_seconds();
  p->last_permille = -1;
}

int cli_progress_cb(void *user, uint64_t done, uint64_t total) {
  cli_progress *p = user;
  if (!p->tty || total == 0) return 0;
  int permille = (int)(done * 1000 / total);
  if (permille == p->last_permille) return 0;
  p->last_permille = permille;
  double el = ih_now_seconds() - p->start;
  double left = done ? el * (double)(total - done) / (double)done : 0;
  int width = 30, fill = permille * width / 1000;
  char bar[64];
  for (int i = 0; i < width; i++) bar[i] = i < fill ? '#' : '.';
  bar[width] = '\0';
  fprintf(stderr, "\r%-12s [%s] %5.1f%%  %4.0fs left ", p->label, bar, permille / 10.0, left);
  return 0;
}

void cli_progress_done(cli_progress *p) {
  if (p->tty && p->last_permille >= 0) fprintf(stderr, "\r%-12s done in %.1fs%40s\n", p->label,
                                               ih_now_seconds() - p->start, "");
}

void cli_json_number(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fputs("null", f);
}

void cli_json_numbers(FILE *f, const double *v, int n) {
  fputc('[', f);
  for (int i = 0; i < n; i++) {
    if (i) fputc(',', f);
    cli_json_number(f, v[i]);
  }
  fputc(']', f);
}

void cli_json_string(FILE *f, const char *s) {
  fputc('"', f);
  for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
    switch (*c) {
      case '"': fputs("\\\"", f); break;
      case '\\': fputs("\\\\", f); break;
      case '\n': fputs("\\n", f); break;
      case '\r': fputs("\\r", f); break;
      case '\t': fputs("\\t", f); break;
      default:
        if (*c < 0x20) fprintf(f, "\\u%04x", *c);
        else fputc(*c, f);
    }
  }
  fputc('"', f);
}

/* What a path names, to tell two paths apart: the inode of an existing file (so that a
 * hard link or a symlink to it is the same), else the resolved folder plus the name. */
typedef struct path_identity {
  int exists;
  dev_t dev;
  ino_t ino;
  char resolved[IH_PATH_MAX + 256];
} path_identity;

static void identify(const char *path, path_identity *id) {
  struct stat sb;
  memset(id, 0, sizeof *id);
  if (stat(path, &sb) == 0) {
    id->exists = 1;
    id->dev = sb.st_dev;
    id->ino = sb.st_ino;
    return;
  }
  char dir[IH_PATH_MAX], real[PATH_MAX];
  const char *slash = strrchr(path, '/');
  const char *name = slash ? slash + 1 : path;
  size_t dl = slash ? (size_t)(slash - path) : 0;
  if (slash && dl == 0) dl = 1; /* "/name" */
  if (dl >= sizeof dir) dl = sizeof dir - 1;
  memcpy(dir, slash ? path : ".", slash ? dl : 1);
  dir[slash ? dl : 1] = '\0';
  if (realpath(dir, real)) snprintf(id->resolved, sizeof id->resolved, "%s/%s", real, name);
  else snprintf(id->resolved, sizeof id->resolved, "%s", path);
}

static int same_identity(const path_identity *a, const path_identity *b) {
  if (a->exists != b->exists) return 0;
  return a->exists ? a->dev == b->dev && a->ino == b->ino : !strcmp(a->resolved, b->resolved);
}

int cli_outputs_check(const char *cmd, const char *const *inputs, size_t n_inputs,
                      const char *const *outputs, size_t n_outputs) {
  path_identity *ids = malloc((n_inputs + n_outputs + 1) * sizeof *ids);
  if (!ids) {
    fprintf(stderr, "isohyp %s: out of memory\n", cmd);
    return IH_EXIT_FAILED;
  }
  for (size_t k = 0; k < n_inputs; k++)
    if (inputs[k]) identify(inputs[k], &ids[k]);
  int rc = IH_EXIT_OK;
  for (size_t o = 0; o < n_outputs && rc == IH_EXIT_OK; o++) {
    if (!outputs[o]) continue;
    path_identity *id = &ids[n_inputs + o];
    identify(outputs[o], id);
    for (size_t k = 0; k < n_inputs && rc == IH_EXIT_OK; k++)
      if (inputs[k] && ids[k].exists && same_identity(id, &ids[k]))
        rc = cli_usage_error(cmd, "the output %s is the input %s (the same file): it would be "
                             "overwritten; choose another output", outputs[o], inputs[k]);
    for (size_t p = 0; p < o && rc == IH_EXIT_OK; p++)
      if (outputs[p] && same_identity(id, &ids[n_inputs + p]))
        rc = cli_usage_error(cmd, "the outputs %s and %s are the same file", outputs[p],
                             outputs[o]);
  }
  free(ids);
  if (rc == IH_EXIT_OK)
    for (size_t o = 0; o < n_outputs; o++)
      if (outputs[o]) ih__temp_sweep(outputs[o]);
  return rc;
}

/* SIGINT, SIGTERM, SIGHUP: remove the temporaries that exist now, then die of the signal
 * as without the handler (SA_RESETHAND restored the default; the signal is raised again
 * and delivered when the handler returns). Only async-signal-safe calls. */
static void on_fatal_signal(int sig) {
  int saved = errno;
  ih__temp_unlink_all();
  raise(sig);
  errno = saved;
}

void cli_install_signal_cleanup(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
  for (size_t k = 0; k < sizeof sigs / sizeof *sigs; k++) {
    struct sigaction old;
    if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler == SIG_IGN) continue; /* nohup */
    sigaction(sigs[k], &sa, NULL);
  }
}
