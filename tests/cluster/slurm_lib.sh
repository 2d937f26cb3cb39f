# tests/cluster/slurm_lib.sh: sourced after tests/lib.sh by the tests that submit to a local
# Slurm (test_slurm_local.sh with the stand-in, test_slurm_e2e.sh with isohyp): that a
# Slurm answers (skip, or fail when CI=true; bash scripts/slurm-local.sh start), and a plan
# folder's jobs (its slurm/jobs.txt): still queued, waited for (TIMEOUT seconds at most),
# their states. Needs HERE (the test's folder) and TIMEOUT.
need_slurm() {
  eval "$(bash "$HERE/../../scripts/slurm-local.sh" env 2>/dev/null)" &&
    timeout 10 scontrol ping 2>/dev/null | grep -q 'is UP' ||
    missing "a local Slurm that answers" "bash scripts/slurm-local.sh start"
}
# ids of jobs.txt still known to squeue
pending() { squeue -h -o %A -j "$(awk '{print $2}' "$1/slurm/jobs.txt" | paste -sd,)" 2>/dev/null; }
wait_chain() { # PLANDIR: until no job of its jobs.txt is queued or running
  local t0=$SECONDS
  while [ -n "$(pending "$1")" ]; do
    if [ $((SECONDS - t0)) -gt "$TIMEOUT" ]; then
      fail "the chain of $1 did not finish within $TIMEOUT s"
      squeue >&2
      scancel $(awk '{print $2}' "$1/slurm/jobs.txt") 2>/dev/null
      return 1
    fi
    sleep 0.5
  done
}
# the states of every job (every array task) of a jobs.txt, one a line: "JOBID STATE"
states() {
  local id
  for id in $(awk '{print $2}' "$1/slurm/jobs.txt"); do
    scontrol -o show job "$id" | sed -E 's/^JobId=([0-9]+) .*JobState=([A-Z_]+) .*/\1 \2/'
  done
}
count() { grep -c "$1" "$2" || true; } # PATTERN FILE
unit_names() { python3 -c 'import json,sys; print(" ".join(u["name"] for u in json.load(open(sys.argv[1]))["units"]))' "$1/plan.json"; }
