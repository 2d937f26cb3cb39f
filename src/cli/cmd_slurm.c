/* src/cli/cmd_slurm.c: `isohyp slurm PLAN.json`: the Slurm batch scripts that run a plan's
 * work units (docs/cluster.md): one job array per wave, chained with afterok, then the
 * merge, and submit.sh that submits them (the text from include/isohyp/slurm.h). Reads of
 * the plan (the contract of docs/cluster.md, version 1) only what the scripts need: the
 * number of waves and each unit's wave, through the server's strict JSON parser
 * (src/server/json.h). --dry-run prints the scripts and writes nothing; otherwise they are
 * written together (all or none, base/output_set.h) into DIR (default PLANDIR/slurm/) and
 * PLANDIR/logs/ is made; --submit then runs submit.sh. */
#define _DEFAULT_SOURCE /* realpath */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/ih_base.h"
#include "base/output_set.h"
#include "cli/cli.h"
#include "isohyp/slurm.h"
#include "server/json.h"

#define PLAN_MAX_BYTES ((size_t)1 << 30) /* 1 GiB: some ten million units */
#define PLAN_MAX_WAVES 64

static void help(void) {
  ih_slurm_options d;
  ih_slurm_options_default(&d);
  printf("Usage: isohyp slurm PLAN.json [--partition P] [--cpus N] [--mem M] [--time T]\n"
         "                    [--out DIR] [--dry-run] [--submit] [--isohyp PATH]\n"
         "                    [--merge-out FILE] [--max-array N] [--job-name NAME]\n\n"
         "The Slurm batch scripts that run the plan's work units (isohyp plan): one job array\n"
         "per wave (wave-W.sbatch, task K runs `isohyp run PLAN --wave W --array-index K`,\n"
         "log PLANDIR/logs/wave-W-K.out), the merge (merge.sbatch, `isohyp merge`, log\n"
         "PLANDIR/logs/merge.out), and submit.sh, which submits them in wave order, each\n"
         "after the previous wave succeeded (--dependency=afterok), and writes the job ids\n"
         "to DIR/jobs.txt. Every job is requeue-safe (#SBATCH --requeue: units are complete\n"
         "or absent, done units are skipped); running submit.sh again resumes a stopped run.\n\n"
         "  --partition P    the partition (or several, comma-separated; default: the\n"
         "                   cluster's default partition)\n"
         "  --cpus N         CPUs per task (default %d; 1 to 4096)\n"
         "  --mem M          memory per task as sbatch --mem takes it (default %s)\n"
         "  --time T         time limit per task: MM, HH:MM:SS, D-HH:MM:SS (default %s)\n"
         "  --out DIR        where the scripts go (default: PLANDIR/slurm)\n"
         "  --dry-run        print the scripts to stdout, write nothing\n"
         "  --submit         run submit.sh once the scripts are written\n"
         "  --isohyp PATH    the isohyp program the jobs run (default: this one)\n"
         "  --merge-out FILE the merged map, -o of isohyp merge (default: PLANDIR/map.omap)\n"
         "  --max-array N    most tasks in one job array (default %d; the cluster's\n"
         "                   MaxArraySize - 1): a larger wave is cut into several arrays\n"
         "  --job-name NAME  prefix of the job names (default %s)\n"
         "  -h, --help       this help\n\n"
         "sbatch's own environment variables (SBATCH_ACCOUNT, SBATCH_QOS, ...) apply when\n"
         "submit.sh runs. Exit status: 0 ok, 1 failed (a bad plan, a failed submission),\n"
         "2 usage error.\n",
         d.cpus, d.mem, d.time, d.max_array, d.job_name);
}

/* The whole file into a malloc'd buffer (NUL-terminated), at most PLAN_MAX_BYTES. */
static char *read_file(const char *path, size_t *len, ih_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    ih_fail(err, IH_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    return NULL;
  }
  size_t cap = 65536, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    if (n + 1 >= cap) {
      if (cap > PLAN_MAX_BYTES) {
        ih_fail(err, IH_ERR_NOMEM, "%s: larger than %zu MiB, not a plan", path,
                PLAN_MAX_BYTES >> 20);
        free(buf);
        buf = NULL;
        break;
      }
      char *b = realloc(buf, cap * 2);
      if (!b) {
        free(buf);
        buf = NULL;
        ih_fail(err, IH_ERR_NOMEM, "%s: out of memory reading it", path);
        break;
      }
      buf = b;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - 1 - n, f);
    n += got;
    if (got == 0) {
      if (ferror(f)) {
        ih_fail(err, IH_ERR_IO, "%s: read failed: %s", path, strerror(errno));
        free(buf);
        buf = NULL;
      }
      break;
    }
  }
  if (!buf && err && err->code == IH_OK) ih_fail(err, IH_ERR_NOMEM, "%s: out of memory", path);
  fclose(f);
  if (buf) {
    buf[n] = '\0';
    *len = n;
  }
  return buf;
}

/* A whole number in [lo, hi] from a JSON number node. */
static int json_whole(const json_node *n, double lo, double hi, long *out) {
  if (!n || n->type != JSON_NUMBER || n->num != (double)(long)n->num || n->num < lo || n->num > hi)
    return 0;
  *out = (long)n->num;
  return 1;
}

/* The plan's waves and the units in each (PLAN.json version 1, docs/cluster.md). */
static ih_status read_plan(const char *path, int *waves, size_t *wave_units, ih_error *err) {
  size_t len = 0;
  char *text = read_file(path, &len, err);
  if (!text) return err->code;
  json_limits lim = {.max_bytes = len + 1, .max_depth = 32, .max_values = 200000000};
  json_doc doc = {0};
  char msg[256];
  if (json_parse(text, len, &lim, &doc, msg, sizeof msg)) {
    free(text);
    return ih_fail(err, IH_ERR_FORMAT, "%s: not JSON: %s", path, msg);
  }
  free(text);
  ih_status st = IH_OK;
  const json_node *root = json_root(&doc);
  const json_node *ver = json_get(&doc, root, "isohyp_plan");
  const json_node *nw = json_get(&doc, root, "waves");
  const json_node *units = json_get(&doc, root, "units");
  long v = 0, w = 0;
  if (!root || root->type != JSON_OBJECT || !ver) {
    st = ih_fail(err, IH_ERR_FORMAT, "%s: not an isohyp plan (no \"isohyp_plan\" key; "
                 "write one with isohyp plan)", path);
  } else if (!json_whole(ver, 1, 1, &v)) {
    st = ih_fail(err, IH_ERR_UNSUPPORTED, "%s: plan version is not 1, the one this isohyp "
                 "reads", path);
  } else if (!json_whole(nw, 1, PLAN_MAX_WAVES, &w)) {
    st = ih_fail(err, IH_ERR_FORMAT, "%s: \"waves\" is missing or not a whole number from 1 "
                 "to %d", path, PLAN_MAX_WAVES);
  } else if (!units || units->type != JSON_ARRAY || units->count == 0) {
    st = ih_fail(err, IH_ERR_EMPTY, "%s: \"units\" is missing, not an array or empty", path);
  } else {
    *waves = (int)w;
    for (int i = 0; i < *waves; i++) wave_units[i] = 0;
    size_t k = 0;
    for (const json_node *u = json_first(&doc, units); u; u = json_next(&doc, u), k++) {
      long uw;
      if (u->type != JSON_OBJECT || !json_whole(json_get(&doc, u, "wave"), 0, w - 1, &uw)) {
        st = ih_fail(err, IH_ERR_FORMAT, "%s: unit %zu (of \"units\") has no \"wave\" from 0 "
                     "to %ld", path, k, w - 1);
        break;
      }
      wave_units[uw]++;
    }
  }
  json_doc_free(&doc);
  return st;
}

/* path made absolute against the working folder (not resolved: it may not exist yet). */
static int absolute(const char *path, char *out, size_t cap) {
  if (path[0] == '/') return snprintf(out, cap, "%s", path) < (int)cap ? 0 : -1;
  char cwd[IH_PATH_MAX];
  if (!getcwd(cwd, sizeof cwd)) return -1;
  return snprintf(out, cap, "%s/%s", cwd, path) < (int)cap ? 0 : -1;
}

static int mkdir_p(const char *path) {
  char p[IH_PATH_MAX];
  if (snprintf(p, sizeof p, "%s", path) >= (int)sizeof p) return -1;
  for (char *s = p + 1; *s; s++)
    if (*s == '/') {
      *s = '\0';
      if (mkdir(p, 0777) && errno != EEXIST) return -1;
      *s = '/';
    }
  if (mkdir(p, 0777) && errno != EEXIST) return -1;
  struct stat sb;
  return stat(p, &sb) == 0 && S_ISDIR(sb.st_mode) ? 0 : -1;
}

int cmd_slurm(int argc, char **argv) {
  static const struct option opts[] = {{"partition", required_argument, 0, 'p'},
                                       {"cpus", required_argument, 0, 'c'},
                                       {"mem", required_argument, 0, 'm'},
                                       {"time", required_argument, 0, 't'},
                                       {"out", required_argument, 0, 'o'},
                                       {"dry-run", no_argument, 0, 'n'},
                                       {"submit", no_argument, 0, 's'},
                                       {"isohyp", required_argument, 0, 'i'},
                                       {"merge-out", required_argument, 0, 'M'},
                                       {"max-array", required_argument, 0, 'A'},
                                       {"job-name", required_argument, 0, 'J'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  ih_slurm_options so;
  ih_slurm_options_default(&so);
  const char *out_dir = NULL, *isohyp = NULL, *merge_out = NULL;
  int dry = 0, submit = 0, c;
  long v;
  ih_error err = {0};
  optind = 1;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (c) {
      case 'p': so.partition = optarg; break;
      case 'c':
        if (cli_parse_int(optarg, &v) || v < 1 || v > 4096)
          return cli_usage_error("slurm", "--cpus wants a whole number from 1 to 4096, not '%s'",
                                 optarg);
        so.cpus = (int)v;
        break;
      case 'm': so.mem = optarg; break;
      case 't': so.time = optarg; break;
      case 'o': out_dir = optarg; break;
      case 'n': dry = 1; break;
      case 's': submit = 1; break;
      case 'i': isohyp = optarg; break;
      case 'M': merge_out = optarg; break;
      case 'A':
        if (cli_parse_int(optarg, &v) || v < 1 || v > 1000000)
          return cli_usage_error("slurm", "--max-array wants a whole number from 1 to 1000000, "
                                 "not '%s'", optarg);
        so.max_array = (int)v;
        break;
      case 'J': so.job_name = optarg; break;
      case 'h': help(); return IH_EXIT_OK;
      default: return cli_usage_error("slurm", "unknown option");
    }
  }
  if (optind != argc - 1) return cli_usage_error("slurm", "wants one PLAN.json");
  if (dry && submit) return cli_usage_error("slurm", "--dry-run and --submit exclude each other");
  if ((so.partition && ih_slurm_check_partition(so.partition, &err)) ||
      ih_slurm_check_mem(so.mem, &err) || ih_slurm_check_time(so.time, &err) ||
      (so.job_name && !*so.job_name && ih_fail(&err, IH_ERR_ARG, "--job-name is empty")))
    return cli_usage_error("slurm", "%s", err.message);
  const char *plan_arg = argv[optind];

  /* the paths written into the scripts, all absolute */
  char plan[PATH_MAX], plan_dir[PATH_MAX], exe[PATH_MAX], merge[IH_PATH_MAX], dir[IH_PATH_MAX];
  if (!realpath(plan_arg, plan)) {
    ih_fail(&err, IH_ERR_IO, "%s: %s", plan_arg, strerror(errno));
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  snprintf(plan_dir, sizeof plan_dir, "%s", plan);
  *strrchr(plan_dir, '/') = '\0';
  if (!plan_dir[0]) snprintf(plan_dir, sizeof plan_dir, "/");
  if (isohyp) {
    if (!realpath(isohyp, exe) || access(exe, X_OK))
      return cli_usage_error("slurm", "--isohyp %s: not an executable file", isohyp);
  } else {
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) {
      ih_fail(&err, IH_ERR_IO, "cannot find this program's path (/proc/self/exe): %s; "
              "name it with --isohyp", strerror(errno));
      cli_print_error(&err);
      return IH_EXIT_FAILED;
    }
    exe[n] = '\0';
  }
  if (merge_out ? absolute(merge_out, merge, sizeof merge)
                : snprintf(merge, sizeof merge, "%s/map.omap", plan_dir) >= (int)sizeof merge)
    return cli_usage_error("slurm", "--merge-out: path too long");
  if (out_dir ? absolute(out_dir, dir, sizeof dir)
              : snprintf(dir, sizeof dir, "%s/slurm", plan_dir) >= (int)sizeof dir)
    return cli_usage_error("slurm", "--out: path too long");

  int waves = 0;
  size_t wave_units[PLAN_MAX_WAVES];
  if (read_plan(plan, &waves, wave_units, &err)) {
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  ih_slurm_plan pl = {.isohyp = exe, .plan = plan, .plan_dir = plan_dir, .merge_out = merge,
                      .waves = waves, .wave_units = wave_units};
  ih_slurm_scripts scripts;
  ih_status st = ih_slurm_scripts_make(&pl, &so, &scripts, &err);
  if (st) {
    cli_print_error(&err);
    return st == IH_ERR_ARG ? IH_EXIT_USAGE : IH_EXIT_FAILED;
  }

  if (dry) {
    for (size_t i = 0; i < scripts.n; i++)
      printf("%s==> %s/%s <==\n%s", i ? "\n" : "", dir, scripts.v[i].name, scripts.v[i].text);
    ih_slurm_scripts_free(&scripts);
    return fflush(stdout) || ferror(stdout) ? IH_EXIT_FAILED : IH_EXIT_OK;
  }

  /* the scripts into DIR, all or none */
  char paths[8][IH_PATH_MAX + 64];
  int rc = IH_EXIT_OK;
  char logs[PATH_MAX + 8];
  snprintf(logs, sizeof logs, "%s/logs", plan_dir);
  if (mkdir_p(dir) || mkdir_p(logs)) {
    ih_fail(&err, IH_ERR_IO, "cannot make the folder %s or %s: %s", dir, logs, strerror(errno));
    cli_print_error(&err);
    ih_slurm_scripts_free(&scripts);
    return IH_EXIT_FAILED;
  }
  {
    const char *ins[1] = {plan};
    const char *outs[8];
    size_t n_out = scripts.n < 8 ? scripts.n : 8;
    for (size_t i = 0; i < n_out; i++) {
      if (snprintf(paths[i], sizeof paths[i], "%s/%s", dir, scripts.v[i].name) >=
          (int)sizeof paths[i])
        paths[i][0] = '\0';
      outs[i] = paths[i][0] ? paths[i] : NULL;
    }
    rc = cli_outputs_check("slurm", ins, 1, outs, n_out);
    if (rc) {
      ih_slurm_scripts_free(&scripts);
      return rc;
    }
  }
  ih__output_set set;
  ih__output_set_init(&set);
  char submit_path[IH_PATH_MAX + 16];
  snprintf(submit_path, sizeof submit_path, "%s/submit.sh", dir);
  for (size_t i = 0; i < scripts.n && !st; i++) {
    char final_path[IH_PATH_MAX + 64];
    const char *tmp = NULL;
    if (snprintf(final_path, sizeof final_path, "%s/%s", dir, scripts.v[i].name) >=
        (int)sizeof final_path) {
      st = ih_fail(&err, IH_ERR_ARG, "%s: path too long", dir);
      break;
    }
    if ((st = ih__output_set_add(&set, final_path, &tmp, &err))) break;
    FILE *f = fopen(tmp, "wb");
    if (!f) {
      st = ih_fail(&err, IH_ERR_IO, "%s: cannot write: %s", tmp, strerror(errno));
      break;
    }
    size_t len = strlen(scripts.v[i].text);
    int bad = fwrite(scripts.v[i].text, 1, len, f) != len;
    bad |= fclose(f) != 0;
    if (bad || chmod(tmp, 0755)) st = ih_fail(&err, IH_ERR_IO, "%s: write failed: %s", tmp,
                                              strerror(errno));
  }
  if (!st) st = ih__output_set_commit(&set, &err);
  else ih__output_set_abort(&set);
  if (st) {
    cli_print_error(&err);
    ih_slurm_scripts_free(&scripts);
    return IH_EXIT_FAILED;
  }
  fprintf(stderr, "isohyp slurm: %zu scripts in %s (", scripts.n, dir);
  for (size_t i = 0; i < scripts.n; i++)
    fprintf(stderr, "%s%s", i ? ", " : "", scripts.v[i].name);
  fprintf(stderr, "); logs will be in %s\n", logs);
  ih_slurm_scripts_free(&scripts);
  if (!submit) {
    fprintf(stderr, "isohyp slurm: submit with: bash %s\n", submit_path);
    return IH_EXIT_OK;
  }
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    ih_fail(&err, IH_ERR_IO, "cannot run %s: %s", submit_path, strerror(errno));
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  if (pid == 0) {
    execl("/bin/bash", "bash", submit_path, (char *)NULL);
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ih_fail(&err, IH_ERR_IO, "%s failed (exit %d); it cancelled the jobs it had submitted",
            submit_path, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
    cli_print_error(&err);
    return IH_EXIT_FAILED;
  }
  return IH_EXIT_OK;
}
