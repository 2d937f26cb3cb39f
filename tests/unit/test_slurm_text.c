/* tests/unit/test_slurm_text.c: the library side of `isohyp slurm` (include/isohyp/slurm.h).
 * The checks of --mem and --time against the formats that Slurm 22.05's sbatch(1) manual
 * lists (and forms it does not take); the scripts' number, names and array sizes for a
 * plan of waves 3, 0, 2 (the empty wave gets no script) and for a wave cut by max_array;
 * paths with a quote, a space and '%' written so that bash (the reference for shell
 * quoting) reads back the same argument, and '%' doubled in the #SBATCH --output pattern;
 * paths that cannot be written (a newline, '"', not absolute) and bad options refused. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "isohyp/slurm.h"

static const char *find(const ih_slurm_scripts *s, const char *name) {
  for (size_t i = 0; i < s->n; i++)
    if (!strcmp(s->v[i].name, name)) return s->v[i].text;
  return NULL;
}

/* The line of text starting with prefix, into buf (without the newline). */
static int line_with(const char *text, const char *prefix, char *buf, size_t size) {
  for (const char *p = text; p && *p;) {
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    if (!strncmp(p, prefix, strlen(prefix)) && n < size) {
      memcpy(buf, p, n);
      buf[n] = '\0';
      return 1;
    }
    p = e ? e + 1 : NULL;
  }
  return 0;
}

/* bash reads the script's exec line with printf in exec's place: one argument a line. */
static int bash_args(const char *exec_line, char *out, size_t size) {
  char path[] = "/tmp/ih_slurm_test_XXXXXX";
  int fd = mkstemp(path);
  if (fd < 0) return 0;
  FILE *f = fdopen(fd, "w");
  fprintf(f, "SLURM_ARRAY_TASK_ID=7\nprintf '%%s\\n' %s\n", exec_line + strlen("exec "));
  fclose(f);
  char cmd[256];
  snprintf(cmd, sizeof cmd, "bash %s", path);
  FILE *p = popen(cmd, "r");
  size_t n = p ? fread(out, 1, size - 1, p) : 0;
  out[n] = '\0';
  int rc = p ? pclose(p) : -1;
  remove(path);
  return rc == 0;
}

int main(void) {
  /* --mem: "<size>[units]", units K, M, G, T */
  const char *mem_ok[] = {"500", "500M", "4G", "1T", "100k", "0"};
  const char *mem_bad[] = {"", "G", "4GB", "4.5G", "-1G", "4 G", "4G;rm", "1P"};
  for (size_t i = 0; i < sizeof mem_ok / sizeof *mem_ok; i++)
    CHECK_MSG(ih_slurm_check_mem(mem_ok[i], NULL) == IH_OK, "%s", mem_ok[i]);
  for (size_t i = 0; i < sizeof mem_bad / sizeof *mem_bad; i++)
    CHECK_MSG(ih_slurm_check_mem(mem_bad[i], NULL) == IH_ERR_ARG, "%s", mem_bad[i]);
  /* --time: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
   * days-hours:minutes, days-hours:minutes:seconds */
  const char *time_ok[] = {"30", "30:00", "1:00:00", "2-0", "2-12:30", "2-12:30:00", "UNLIMITED", "0"};
  const char *time_bad[] = {"", "1:2:3:4", "1-2:3:4:5", "1h", "-5", "1:", ":30", "1--2", "1 0"};
  for (size_t i = 0; i < sizeof time_ok / sizeof *time_ok; i++)
    CHECK_MSG(ih_slurm_check_time(time_ok[i], NULL) == IH_OK, "%s", time_ok[i]);
  for (size_t i = 0; i < sizeof time_bad / sizeof *time_bad; i++)
    CHECK_MSG(ih_slurm_check_time(time_bad[i], NULL) == IH_ERR_ARG, "%s", time_bad[i]);
  CHECK(ih_slurm_check_partition("gpu,cpu_long", NULL) == IH_OK);
  CHECK(ih_slurm_check_partition("a b", NULL) == IH_ERR_ARG);
  CHECK(ih_slurm_check_partition("a,", NULL) == IH_ERR_ARG);
  CHECK(ih_slurm_check_partition("a\nb", NULL) == IH_ERR_ARG);

  /* waves 3, 0, 2 */
  const char *dir = "/scratch/it's a 100% run";
  char plan[256], merge[256];
  snprintf(plan, sizeof plan, "%s/plan.json", dir);
  snprintf(merge, sizeof merge, "%s/map.omap", dir);
  size_t units[3] = {3, 0, 2};
  ih_slurm_plan pl = {.isohyp = "/opt/isohyp/bin/isohyp", .plan = plan, .plan_dir = dir,
                      .merge_out = merge, .waves = 3, .wave_units = units};
  ih_slurm_scripts s;
  ih_error err = {0};
  CHECK(ih_slurm_scripts_make(&pl, NULL, &s, &err) == IH_OK);
  CHECK(s.n == 4);
  CHECK(find(&s, "wave-0.sbatch") && find(&s, "wave-2.sbatch") && !find(&s, "wave-1.sbatch"));
  CHECK(find(&s, "merge.sbatch") && find(&s, "submit.sh"));
  CHECK(s.n == 4 && !strcmp(s.v[3].name, "submit.sh"));
  char line[1024], args[2048];
  const char *w0 = find(&s, "wave-0.sbatch"), *w2 = find(&s, "wave-2.sbatch");
  CHECK(w0 && line_with(w0, "#SBATCH --array=", line, sizeof line) &&
        !strcmp(line, "#SBATCH --array=0-2"));
  CHECK(w2 && line_with(w2, "#SBATCH --array=", line, sizeof line) &&
        !strcmp(line, "#SBATCH --array=0-1"));
  /* the output pattern: quoted (a space), the folder's '%' doubled, %a kept */
  CHECK(w0 && line_with(w0, "#SBATCH --output=", line, sizeof line) &&
        !strcmp(line, "#SBATCH --output=\"/scratch/it's a 100%% run/logs/wave-0-%a.out\""));
  CHECK(w2 && line_with(w2, "exec ", line, sizeof line) && bash_args(line, args, sizeof args));
  snprintf(line, sizeof line, "/opt/isohyp/bin/isohyp\nrun\n%s\n--wave\n2\n--array-index\n7\n", plan);
  CHECK_MSG(!strcmp(args, line), "bash read: %s", args);
  const char *m = find(&s, "merge.sbatch");
  CHECK(m && line_with(m, "exec ", line, sizeof line) && bash_args(line, args, sizeof args));
  snprintf(line, sizeof line, "/opt/isohyp/bin/isohyp\nmerge\n%s\n-o\n%s\n", plan, merge);
  CHECK_MSG(!strcmp(args, line), "bash read: %s", args);
  /* defaults in every job */
  CHECK(w0 && strstr(w0, "\n#SBATCH --requeue\n") && strstr(w0, "\n#SBATCH --mem=2G\n") &&
        strstr(w0, "\n#SBATCH --cpus-per-task=1\n") && strstr(w0, "\n#SBATCH --time=1:00:00\n") &&
        !strstr(w0, "--partition"));
  ih_slurm_scripts_free(&s);

  /* a wave of 2500 units cut by max_array 1000: 1000 + 1000 + 500, the offsets added */
  ih_slurm_options o;
  ih_slurm_options_default(&o);
  o.partition = "compute";
  size_t big[1] = {2500};
  pl.waves = 1;
  pl.wave_units = big;
  CHECK(ih_slurm_scripts_make(&pl, &o, &s, &err) == IH_OK);
  CHECK(s.n == 5);
  const char *p2 = find(&s, "wave-0-2.sbatch");
  CHECK(p2 && line_with(p2, "#SBATCH --array=", line, sizeof line) &&
        !strcmp(line, "#SBATCH --array=0-499"));
  CHECK(p2 && line_with(p2, "exec ", line, sizeof line) && bash_args(line, args, sizeof args) &&
        strstr(args, "--array-index\n2007\n"));
  CHECK(p2 && strstr(p2, "\n#SBATCH --partition=compute\n"));
  CHECK(find(&s, "submit.sh") &&
        strstr(find(&s, "submit.sh"), "id=$(submit \"$dep\" wave-0-1.sbatch)"));
  ih_slurm_scripts_free(&s);
  pl.waves = 3;
  pl.wave_units = units;

  /* refused */
  ih_slurm_plan bad = pl;
  bad.plan = "/scratch/a\nb/plan.json";
  CHECK(ih_slurm_scripts_make(&bad, NULL, &s, &err) == IH_ERR_ARG && s.n == 0);
  CHECK(strstr(err.message, "plan path"));
  bad = pl;
  bad.plan_dir = "/scratch/a\"b";
  CHECK(ih_slurm_scripts_make(&bad, NULL, &s, &err) == IH_ERR_ARG);
  bad = pl;
  bad.isohyp = "isohyp";
  CHECK(ih_slurm_scripts_make(&bad, NULL, &s, &err) == IH_ERR_ARG && strstr(err.message, "absolute"));
  size_t none[3] = {0, 0, 0};
  bad = pl;
  bad.wave_units = none;
  CHECK(ih_slurm_scripts_make(&bad, NULL, &s, &err) == IH_ERR_EMPTY);
  o.cpus = 0;
  CHECK(ih_slurm_scripts_make(&pl, &o, &s, &err) == IH_ERR_ARG);
  ih_slurm_options_default(&o);
  o.mem = "2 G";
  CHECK(ih_slurm_scripts_make(&pl, &o, &s, &err) == IH_ERR_ARG && strstr(err.message, "2 G"));
  ih_slurm_options_default(&o);
  o.job_name = "a;b";
  CHECK(ih_slurm_scripts_make(&pl, &o, &s, &err) == IH_ERR_ARG);
  return check_summary();
}
