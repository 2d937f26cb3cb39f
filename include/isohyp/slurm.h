/* isohyp/slurm.h: the text of the Slurm batch scripts that run a plan's work units on a
 * cluster (`isohyp slurm`, src/cli/cmd_slurm.c; docs/cluster.md).
 *
 * A plan (docs/cluster.md, PLAN.json) puts each unit in one of `waves` waves; the units of
 * one wave are independent, a wave needs the previous waves done. The scripts follow
 * Slurm's sbatch(1) manual (22.05):
 *   wave-W.sbatch   one job array per wave, `#SBATCH --array=0-(n_W - 1)`; task K runs
 *                   `ISOHYP run PLAN --wave W --array-index $SLURM_ARRAY_TASK_ID`, its log in
 *                   PLANDIR/logs/wave-W-%a.out. A wave of more than max_array units is cut
 *                   into several arrays (wave-W-P.sbatch, part P), each task adding the
 *                   part's first index (Slurm's MaxArraySize is 1001 by default).
 *   merge.sbatch    one job: `ISOHYP merge PLAN -o MERGE_OUT`, log PLANDIR/logs/merge.out.
 *   submit.sh       submits the arrays in wave order, each with
 *                   --dependency=afterok:<every array of the previous wave> (sbatch
 *                   --parsable) and --kill-on-invalid-dep=yes, so that a failed wave ends
 *                   the chain rather than leaving it pending; the merge after the last wave.
 *                   The job ids go to DIR/jobs.txt. Running it again resubmits everything:
 *                   `isohyp run` skips the units already done.
 * Every job has `#SBATCH --requeue` (a job that its node lost runs again; a unit is either
 * complete or absent, so a rerun is safe) and `--open-mode=append` (a requeued task's log
 * keeps its earlier attempts), and runs in PLANDIR. A wave without units gets no script. Paths are written as given (the caller makes them absolute) and quoted
 * for the shell; a path that cannot be written safely into a script (a newline, a quote
 * or a control character) is refused.
 *
 * Why written here: Slurm has no library to write batch scripts; they are text. */
#ifndef ISOHYP_SLURM_H
#define ISOHYP_SLURM_H

#include <stddef.h>

#include "isohyp/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The resources of every job (sbatch's --partition, --cpus-per-task, --mem, --time). */
typedef struct ih_slurm_options {
  const char *partition; /* NULL or "": the cluster's default partition */
  int cpus;              /* CPUs per task, 1..4096; default 1 */
  const char *mem;       /* memory per task as sbatch takes it: 500M, 4G; default 2G */
  const char *time;      /* time limit per task: MM, HH:MM:SS, D-HH[:MM[:SS]]; default 1:00:00 */
  int max_array;         /* most tasks in one job array, 1..1000000; default 1000 */
  const char *job_name;  /* prefix of the job names (letters, digits, -_.); default isohyp */
} ih_slurm_options;

void ih_slurm_options_default(ih_slurm_options *o);

/* What the scripts run. */
typedef struct ih_slurm_plan {
  const char *isohyp;    /* the isohyp program (absolute path) */
  const char *plan;      /* PLAN.json (absolute path) */
  const char *plan_dir;  /* its folder: the jobs' working folder, logs in plan_dir/logs */
  const char *merge_out; /* the merge's output, -o of `isohyp merge` */
  int waves;             /* 1..64 */
  const size_t *wave_units; /* units in each wave, waves entries; their sum > 0 */
} ih_slurm_plan;

typedef struct ih_slurm_script {
  char *name; /* "wave-0.sbatch", "merge.sbatch", "submit.sh" */
  char *text;
} ih_slurm_script;

typedef struct ih_slurm_scripts {
  ih_slurm_script *v; /* the arrays in submission order, then merge.sbatch, then submit.sh */
  size_t n;
} ih_slurm_scripts;

/* Each check returns IH_OK or IH_ERR_ARG with a message naming the value. */
ih_status ih_slurm_check_mem(const char *mem, ih_error *err);
ih_status ih_slurm_check_time(const char *time, ih_error *err);
ih_status ih_slurm_check_partition(const char *partition, ih_error *err);

/* The scripts of plan under opt (NULL: the defaults) into *out (free with
 * ih_slurm_scripts_free). IH_ERR_ARG on a bad option or path, IH_ERR_EMPTY when the plan
 * has no unit, IH_ERR_NOMEM. On failure *out is empty. */
ih_status ih_slurm_scripts_make(const ih_slurm_plan *plan, const ih_slurm_options *opt,
                                ih_slurm_scripts *out, ih_error *err);
void ih_slurm_scripts_free(ih_slurm_scripts *s);

#ifdef __cplusplus
}
#endif
#endif
