/* src/cli/cli_util.c: shared helpers of the `isohyp` subcommands (see cli.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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
