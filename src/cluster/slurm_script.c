/* src/cluster/slurm_script.c: the text of the sbatch scripts and submit.sh that run a
 * plan's waves of work units on Slurm (include/isohyp/slurm.h; the #SBATCH options and
 * --dependency=afterok / --parsable / --kill-on-invalid-dep as in Slurm 22.05's sbatch(1)).
 *
 * Why written here: the scripts are plain text; Slurm offers no library to write them. */
#include "isohyp/slurm.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define IH_SLURM_MAX_WAVES 64

void ih_slurm_options_default(ih_slurm_options *o) {
  o->partition = NULL;
  o->cpus = 1;
  o->mem = "2G";
  o->time = "1:00:00";
  o->max_array = 1000;
  o->job_name = "isohyp";
}

/* ---- checks of the values written into #SBATCH lines ---- */

ih_status ih_slurm_check_mem(const char *mem, ih_error *err) {
  /* sbatch --mem: a whole number, optionally followed by K, M, G or T (M when absent) */
  const char *p = mem ? mem : "";
  size_t digits = strspn(p, "0123456789");
  if (digits == 0 || digits > 12 || (p[digits] && (!strchr("KMGTkmgt", p[digits]) || p[digits + 1])))
    return ih_fail(err, IH_ERR_ARG,
                   "memory '%s' is not a size as sbatch --mem takes it (a whole number with "
                   "an optional K, M, G or T: 500M, 4G)", p);
  return IH_OK;
}

/* A run of 1 to max_digits digits at *p, its value into *v; advances *p. */
static int take_number(const char **p, int max_digits, long *v) {
  size_t n = strspn(*p, "0123456789");
  if (n == 0 || (int)n > max_digits) return 0;
  *v = strtol(*p, NULL, 10);
  *p += n;
  return 1;
}

ih_status ih_slurm_check_time(const char *time, ih_error *err) {
  /* sbatch --time: "minutes", "minutes:seconds", "hours:minutes:seconds", "days-hours",
   * "days-hours:minutes", "days-hours:minutes:seconds", or UNLIMITED / INFINITE; 0 is no
   * limit */
  const char *s = time ? time : "";
  if (!strcmp(s, "UNLIMITED") || !strcmp(s, "INFINITE")) return IH_OK;
  const char *p = s;
  long f[4];
  int n = 0, days = 0, ok = take_number(&p, 9, &f[n++]);
  if (ok && *p == '-') {
    days = 1;
    p++;
    ok = take_number(&p, 9, &f[n++]);
  }
  while (ok && *p == ':' && n < 4) {
    p++;
    ok = take_number(&p, 9, &f[n++]);
  }
  int fields_after_day = n - days;
  if (!ok || *p || (days && fields_after_day > 3) || (!days && n > 3) || n == 0)
    return ih_fail(err, IH_ERR_ARG,
                   "time limit '%s' is not one that sbatch --time takes (MM, MM:SS, HH:MM:SS, "
                   "D-HH, D-HH:MM or D-HH:MM:SS)", s);
  return IH_OK;
}

/* Letters, digits and -_. : a partition, a job name. */
static int is_name(const char *s, size_t n) {
  if (n == 0 || n > 64) return 0;
  for (size_t i = 0; i < n; i++)
    if (!isalnum((unsigned char)s[i]) && !strchr("-_.", s[i])) return 0;
  return 1;
}

ih_status ih_slurm_check_partition(const char *partition, ih_error *err) {
  /* one name or a comma-separated list (sbatch tries them in turn) */
  const char *p = partition ? partition : "";
  for (;;) {
    size_t n = strcspn(p, ",");
    if (!is_name(p, n)) break;
    if (!p[n]) return IH_OK;
    p += n + 1;
  }
  return ih_fail(err, IH_ERR_ARG,
                 "partition '%s' is not a partition name (letters, digits, '-', '_', '.'; "
                 "several separated by commas)", partition ? partition : "");
}

/* A path written into a script: no control characters (a newline would end the line,
 * whatever the quoting) and no '"' (the #SBATCH lines quote with it). */
static ih_status check_path(const char *what, const char *path, ih_error *err) {
  if (!path || !*path) return ih_fail(err, IH_ERR_ARG, "no %s path given", what);
  if (path[0] != '/')
    return ih_fail(err, IH_ERR_ARG, "%s path '%s' is not absolute", what, path);
  for (const unsigned char *c = (const unsigned char *)path; *c; c++)
    if (*c < 0x20 || *c == 0x7f || *c == '"')
      return ih_fail(err, IH_ERR_ARG,
                     "%s path '%s' holds a control character or '\"', which a batch script "
                     "cannot carry", what, path);
  return IH_OK;
}

/* ---- a growing text ---- */

typedef struct text {
  char *buf;
  size_t len, cap;
  int failed;
} text;

static void put(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(text *t, const char *fmt, ...) {
  if (t->failed) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    size_t room = t->cap - t->len;
    int n = vsnprintf(t->buf ? t->buf + t->len : NULL, t->buf ? room : 0, fmt, ap);
    va_end(ap);
    if (n < 0) {
      t->failed = 1;
      return;
    }
    if (t->buf && (size_t)n < room) {
      t->len += (size_t)n;
      return;
    }
    size_t cap = t->cap ? t->cap : 1024;
    while (cap < t->len + (size_t)n + 1) cap *= 2;
    char *b = realloc(t->buf, cap);
    if (!b) {
      t->failed = 1;
      return;
    }
    t->buf = b;
    t->cap = cap;
  }
}

/* s in single quotes for the shell ('\'' for each quote). */
static void put_sh(text *t, const char *s) {
  put(t, "'");
  for (const char *p = s; *p; p++) {
    if (*p == '\'') put(t, "'\\''");
    else put(t, "%c", *p);
  }
  put(t, "'");
}

/* dir/logs/file_pattern as the value of an #SBATCH option: in double quotes when it
 * holds a space or a tab (sbatch strips them), each '%' of dir doubled (the value is a
 * filename pattern; the pattern's own %a stays). */
static void put_sbatch_path(text *t, const char *dir, const char *file_pattern) {
  int quote = strpbrk(dir, " \t") != NULL;
  if (quote) put(t, "\"");
  for (const char *p = dir; *p; p++) {
    if (*p == '%') put(t, "%%%%");
    else put(t, "%c", *p);
  }
  put(t, "/logs/%s", file_pattern);
  if (quote) put(t, "\"");
}

/* The #SBATCH lines shared by every job. */
static void put_resources(text *t, const ih_slurm_options *o) {
  if (o->partition && *o->partition) put(t, "#SBATCH --partition=%s\n", o->partition);
  put(t, "#SBATCH --nodes=1\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=%d\n", o->cpus);
  put(t, "#SBATCH --mem=%s\n#SBATCH --time=%s\n", o->mem, o->time);
  put(t, "#SBATCH --requeue\n#SBATCH --open-mode=append\n");
}

/* One job array: the units first .. first+count-1 of wave w (part `part` of `parts`). */
static void put_wave(text *t, const ih_slurm_plan *pl, const ih_slurm_options *o,
                     const char *name, int w, int part, int parts, size_t first, size_t count) {
  put(t, "#!/bin/bash\n");
  put(t, "# %s: written by `isohyp slurm` (include/isohyp/slurm.h): wave %d (of 0 to %d)",
      name, w, pl->waves - 1);
  if (parts > 1) put(t, ", part %d of %d", part + 1, parts);
  put(t, ",\n# units %zu to %zu of the wave's %zu, one array task each (isohyp run --wave %d\n"
         "# --array-index K). Requeue-safe: a unit is complete or absent, done ones are skipped.\n",
      first, first + count - 1, pl->wave_units[w], w);
  if (parts > 1) put(t, "#SBATCH --job-name=%s-wave-%d-%d\n", o->job_name, w, part);
  else put(t, "#SBATCH --job-name=%s-wave-%d\n", o->job_name, w);
  put(t, "#SBATCH --array=0-%zu\n", count - 1);
  char pattern[64];
  if (parts > 1) snprintf(pattern, sizeof pattern, "wave-%d-%d-%%a.out", w, part);
  else snprintf(pattern, sizeof pattern, "wave-%d-%%a.out", w);
  put(t, "#SBATCH --output=");
  put_sbatch_path(t, pl->plan_dir, pattern);
  put(t, "\n");
  put_resources(t, o);
  put(t, "set -eu\ncd ");
  put_sh(t, pl->plan_dir);
  put(t, "\necho \"isohyp slurm: job ${SLURM_ARRAY_JOB_ID:-}_${SLURM_ARRAY_TASK_ID:-} "
         "(restart ${SLURM_RESTART_COUNT:-0}) on $(hostname) at $(date -u +%%Y-%%m-%%dT%%H:%%M:%%SZ)\"\n");
  put(t, "exec ");
  put_sh(t, pl->isohyp);
  put(t, " run ");
  put_sh(t, pl->plan);
  if (first == 0) put(t, " --wave %d --array-index \"$SLURM_ARRAY_TASK_ID\"\n", w);
  else put(t, " --wave %d --array-index \"$((SLURM_ARRAY_TASK_ID + %zu))\"\n", w, first);
}

static void put_merge(text *t, const ih_slurm_plan *pl, const ih_slurm_options *o) {
  put(t, "#!/bin/bash\n"
         "# merge.sbatch: written by `isohyp slurm` (include/isohyp/slurm.h): joins the units\n"
         "# once every wave is done (isohyp merge).\n");
  put(t, "#SBATCH --job-name=%s-merge\n#SBATCH --output=", o->job_name);
  put_sbatch_path(t, pl->plan_dir, "merge.out");
  put(t, "\n");
  put_resources(t, o);
  put(t, "set -eu\ncd ");
  put_sh(t, pl->plan_dir);
  put(t, "\nexec ");
  put_sh(t, pl->isohyp);
  put(t, " merge ");
  put_sh(t, pl->plan);
  put(t, " -o ");
  put_sh(t, pl->merge_out);
  put(t, "\n");
}

/* submit.sh: the arrays in order, each wave after every array of the wave before. */
static void put_submit(text *t, const ih_slurm_plan *pl, const ih_slurm_scripts *s,
                       const int *wave_of) {
  put(t, "#!/bin/bash\n"
         "# submit.sh: written by `isohyp slurm` (include/isohyp/slurm.h): submits the waves'\n"
         "# job arrays in order, each after the previous wave succeeded (afterok), then the\n"
         "# merge; the job ids go to jobs.txt beside this script. A submission that fails\n"
         "# cancels the jobs submitted before it. Running it again once the jobs of jobs.txt\n"
         "# are over (it checks) resumes the run: isohyp run skips the units already done.\n"
         "set -euo pipefail\n"
         "shopt -s inherit_errexit\n"
         "here=$(cd \"$(dirname \"$0\")\" && pwd)\n"
         "logs=");
  put_sh(t, pl->plan_dir);
  put(t, "/logs\n"
         "mkdir -p \"$logs\"\n"
         "# the jobs of an earlier submission must be over: the same unit twice at once is waste\n"
         "if [ -s \"$here/jobs.txt\" ]; then\n"
         "  old=$(awk '{print $2}' \"$here/jobs.txt\" | paste -sd, -)\n"
         "  left=$(squeue -h -o %%A -j \"$old\" 2>/dev/null | sort -u | paste -sd' ' -) || true\n"
         "  if [ -n \"$left\" ]; then\n"
         "    echo \"submit.sh: jobs of the earlier submission are still queued or running ($left);\" \\\n"
         "      \"wait for them or scancel them, then run submit.sh again\" >&2\n"
         "    exit 1\n"
         "  fi\n"
         "fi\n"
         "ids=()\n"
         "cancel() { [ ${#ids[@]} -eq 0 ] || scancel \"${ids[@]}\" || true; }\n"
         "trap 'echo \"submit.sh: a submission failed; cancelled the jobs submitted before it\" >&2; cancel' ERR\n"
         "# submit DEPENDENCY SCRIPT: sbatch SCRIPT after the jobs DEPENDENCY (a:b:c), print its id\n"
         "submit() {\n"
         "  local out\n"
         "  if [ -n \"$1\" ]; then\n"
         "    out=$(sbatch --parsable --kill-on-invalid-dep=yes --dependency=\"afterok:$1\" \"$here/$2\") || return 1\n"
         "  else\n"
         "    out=$(sbatch --parsable \"$here/$2\") || return 1\n"
         "  fi\n"
         "  out=${out%%%%;*} # --parsable prints JOBID or JOBID;CLUSTER\n"
         "  [[ $out =~ ^[0-9]+$ ]] || { echo \"submit.sh: sbatch $2 printed '$out', not a job id\" >&2; return 1; }\n"
         "  echo \"$out\"\n"
         "}\n"
         "dep=\"\"\n");
  size_t n_jobs = s->n; /* the arrays and the merge, submit.sh not yet among them */
  int prev_wave = -1;
  put(t, "next=\"\"\n");
  for (size_t i = 0; i < n_jobs; i++) {
    int w = i + 1 < n_jobs ? wave_of[i] : -2; /* the merge after the last wave */
    if (w != prev_wave) {
      if (i > 0) put(t, "dep=$next\nnext=\"\"\n");
      prev_wave = w;
    }
    put(t, "id=$(submit \"$dep\" %s)\nids+=(\"$id\")\nnext=${next:+$next:}$id\n"
           "echo \"%s $id\" >&2\n", s->v[i].name, s->v[i].name);
  }
  put(t, "trap - ERR\n"
         "{\n");
  for (size_t i = 0; i < n_jobs; i++) put(t, "  echo \"%s ${ids[%zu]}\"\n", s->v[i].name, i);
  put(t, "} >\"$here/jobs.txt\"\n"
         "echo \"submit.sh: %zu jobs submitted (ids in $here/jobs.txt); logs in $logs\" >&2\n",
      n_jobs);
}

/* ---- the scripts ---- */

void ih_slurm_scripts_free(ih_slurm_scripts *s) {
  if (!s) return;
  for (size_t i = 0; i < s->n; i++) {
    free(s->v[i].name);
    free(s->v[i].text);
  }
  free(s->v);
  s->v = NULL;
  s->n = 0;
}

static ih_status add(ih_slurm_scripts *s, const char *name, text *t, ih_error *err) {
  ih_slurm_script *v = realloc(s->v, (s->n + 1) * sizeof *v);
  char *nm = strdup(name);
  if (!v || !nm || t->failed || !t->buf) {
    if (v) s->v = v;
    free(nm);
    free(t->buf);
    return ih_fail(err, IH_ERR_NOMEM, "out of memory writing the Slurm script %s", name);
  }
  s->v = v;
  s->v[s->n].name = nm;
  s->v[s->n].text = t->buf;
  s->n++;
  t->buf = NULL;
  return IH_OK;
}

ih_status ih_slurm_scripts_make(const ih_slurm_plan *pl, const ih_slurm_options *opt,
                                ih_slurm_scripts *out, ih_error *err) {
  out->v = NULL;
  out->n = 0;
  ih_slurm_options def;
  ih_slurm_options_default(&def);
  const ih_slurm_options *o = opt ? opt : &def;
  ih_status st;
  if (!pl) return ih_fail(err, IH_ERR_ARG, "no plan given");
  if ((st = check_path("isohyp", pl->isohyp, err)) || (st = check_path("plan", pl->plan, err)) ||
      (st = check_path("plan folder", pl->plan_dir, err)) ||
      (st = check_path("merge output", pl->merge_out, err)))
    return st;
  if (o->partition && *o->partition && (st = ih_slurm_check_partition(o->partition, err))) return st;
  if ((st = ih_slurm_check_mem(o->mem, err)) || (st = ih_slurm_check_time(o->time, err))) return st;
  if (o->cpus < 1 || o->cpus > 4096)
    return ih_fail(err, IH_ERR_ARG, "CPUs per task %d is out of range (1 to 4096)", o->cpus);
  if (o->max_array < 1 || o->max_array > 1000000)
    return ih_fail(err, IH_ERR_ARG, "largest job array %d is out of range (1 to 1000000)",
                   o->max_array);
  if (!o->job_name || !is_name(o->job_name, strlen(o->job_name)))
    return ih_fail(err, IH_ERR_ARG,
                   "job name '%s' is not a name (letters, digits, '-', '_', '.')",
                   o->job_name ? o->job_name : "");
  if (pl->waves < 1 || pl->waves > IH_SLURM_MAX_WAVES || !pl->wave_units)
    return ih_fail(err, IH_ERR_ARG, "the plan's %d waves are out of range (1 to %d)", pl->waves,
                   IH_SLURM_MAX_WAVES);
  size_t total = 0;
  for (int w = 0; w < pl->waves; w++) total += pl->wave_units[w];
  if (total == 0) return ih_fail(err, IH_ERR_EMPTY, "the plan has no work unit");

  int wave_of[IH_SLURM_MAX_WAVES * 64];
  size_t n_arrays = 0;
  for (int w = 0; w < pl->waves && !st; w++) {
    size_t n = pl->wave_units[w];
    if (n == 0) continue;
    size_t parts = (n + (size_t)o->max_array - 1) / (size_t)o->max_array;
    if (n_arrays + parts > sizeof wave_of / sizeof *wave_of) {
      st = ih_fail(err, IH_ERR_ARG,
                   "wave %d's %zu units need %zu job arrays of at most %d tasks: too many "
                   "(raise the largest array)", w, n, parts, o->max_array);
      break;
    }
    for (size_t p = 0; p < parts && !st; p++) {
      size_t first = p * (size_t)o->max_array;
      size_t count = n - first < (size_t)o->max_array ? n - first : (size_t)o->max_array;
      char name[64];
      if (parts > 1) snprintf(name, sizeof name, "wave-%d-%zu.sbatch", w, p);
      else snprintf(name, sizeof name, "wave-%d.sbatch", w);
      text t = {0};
      put_wave(&t, pl, o, name, w, (int)p, (int)parts, first, count);
      st = add(out, name, &t, err);
      wave_of[n_arrays++] = w;
    }
  }
  if (!st) {
    text t = {0};
    put_merge(&t, pl, o);
    st = add(out, "merge.sbatch", &t, err);
  }
  if (!st) {
    text t = {0};
    put_submit(&t, pl, out, wave_of);
    st = add(out, "submit.sh", &t, err);
  }
  if (st) ih_slurm_scripts_free(out);
  return st;
}
