#!/usr/bin/env bash
# tests/cluster/test_slurm_local.sh: the job chain that `isohyp slurm` writes, run by a real
# Slurm (the single-node one of scripts/slurm-local.sh, which scripts/test.sh starts for
# CI). Needs that Slurm: without it the test is skipped, and fails when CI=true.
#
# The units are done by a stand-in (tests/cluster/standin_isohyp.py, the contract of
# docs/cluster.md for `run` and `merge` without the map), on a hand-written 3 x 3 plan
# (tests/cluster/plan_fixture.py) in a folder whose name has a space and a '%' (both
# must survive the #SBATCH lines). Three runs:
#   1. the chain: every job COMPLETED, every unit done exactly once, every task started
#      after every unit of the earlier waves was done (the stand-in checks it as it starts,
#      and the start and end times say so; unit 0_0 takes 8 s, in which a chain without
#      its dependencies starts later waves: the test then fails), the merge last, a log
#      per task;
#   2. requeue: one task of wave 1 is requeued (scontrol requeue) while it runs; the
#      killed attempt leaves nothing, the task runs again, the later waves wait for it,
#      and the result is complete with each unit done once (wave 0 is cut into two
#      arrays here, --max-array 3);
#   3. resume: one task of wave 1 is killed (kill -9, a failure): the later waves and the
#      merge are cancelled (--kill-on-invalid-dep), nothing of them runs; submit.sh again
#      finishes the run, skipping the units already done.
# To run the real isohyp instead (the end-to-end test): RUNNER=$ISOHYP and a plan from
# `isohyp plan`; the checks marked "contract" hold for it too, those marked "stand-in"
# read the stand-in's own log.
source "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
RUNNER=$HERE/standin_isohyp.py
FIXTURE=$HERE/plan_fixture.py
TIMEOUT=${IH_SLURM_TEST_TIMEOUT:-180} # seconds a chain may take

source "$HERE/slurm_lib.sh"
need_slurm
command -v python3 >/dev/null || { echo "FAIL: python3 is missing" >&2; exit 1; }
PART=$(sinfo -h -o %R | head -n 1)

setup() { # NAME [OPTION...]: a plan and its scripts in a fresh folder; prints the folder
  local d="$TMP/$1 run%1"
  shift
  mkdir -p "$d"
  python3 "$FIXTURE" 3 3 "$d/plan.json"
  "$ISOHYP" slurm "$d/plan.json" --isohyp "$RUNNER" --partition "$PART" --cpus 1 --mem 50M \
    --time 5 --merge-out "$d/merged.txt" "$@" 2>/dev/null || fail "isohyp slurm $d"
  echo "$d"
}
contract_complete() { # PLANDIR: every unit done, no temporaries, the merge written, logs kept
  local d=$1 n
  for n in $(unit_names "$d"); do check test -f "$d/units/$n/unit.json"; done
  check test "$(find "$d/units" -maxdepth 1 -name '.*tmp*' | wc -l)" -eq 0
  check test -s "$d/merged.txt"
  check test "$(ls "$d/logs" | grep -c '^wave-[0-9-]*\.out$')" -eq 9
  check test -f "$d/logs/merge.out"
}
dump() { # PLANDIR STATES: what happened, when a run went wrong
  echo "---- $1: job states" >&2; cat "$2" >&2
  echo "---- standin-runs.log" >&2; cat "$1/standin-runs.log" >&2
  echo "---- jobs.txt" >&2; cat "$1/slurm/jobs.txt" >&2
  local f
  for f in "$1"/logs/*.out; do echo "---- ${f##*/}" >&2; cat "$f" >&2; done
}

# ---- 1. the chain
D=$(setup chain)
STANDIN_LONG_UNIT=0_0 bash "$D/slurm/submit.sh" 2>"$TMP/submit1.err"
check test $? -eq 0
wait_chain "$D"
states "$D" >"$TMP/states1"
grep -vq ' COMPLETED$' "$TMP/states1" && dump "$D" "$TMP/states1"
check test "$(wc -l <"$TMP/states1")" -eq 10 # 9 array tasks and the merge
check test "$(grep -vc ' COMPLETED$' "$TMP/states1")" -eq 0
contract_complete "$D"
L=$D/standin-runs.log
for n in $(unit_names "$D"); do # stand-in: each task ran once
  check test "$(count " $n .* 0 order-ok$" "$L")" -eq 1
  check test "$(count "^done [0-3] [0-9] $n " "$L")" -eq 1
done
check test "$(count order-violated "$L")" -eq 0
check test "$(count '^skip' "$L")" -eq 0
# stand-in: by the clock, wave w starts after wave w-1 is done, the merge after all
python3 - "$L" <<'EOF'
import sys
start, end, merge = {}, {}, None
for line in open(sys.argv[1]):
    f = line.split()
    if f[0] == "start": start.setdefault(int(f[1]), []).append(float(f[4]))
    if f[0] == "done": end.setdefault(int(f[1]), []).append(float(f[4]))
    if f[0] == "merge": merge = float(f[1])
ok = all(min(start[w]) >= max(end[w - 1]) for w in range(1, 4)) and merge >= max(end[3])
sys.exit(0 if ok else 1)
EOF
check test $? -eq 0
# contract: the merge holds every unit once, in id order
check test "$(awk '{print $2}' "$D/merged.txt" | tr '\n' ' ')" = "$(unit_names "$D") "

# ---- 2. requeue a running task of wave 1 (unit 1_2, the wave's second); wave 0 in two
# arrays (--max-array 3: tasks 0-2 and 3), which wave 1 waits for both of
D=$(setup requeue --max-array 3)
L=$D/standin-runs.log
STANDIN_SLOW_UNIT=1_2 bash "$D/slurm/submit.sh" 2>"$TMP/submit2.err"
t0=$SECONDS
until grep -q '^start 1 1 1_2 ' "$L" 2>/dev/null || [ $((SECONDS - t0)) -gt "$TIMEOUT" ]; do sleep 0.3; done
check grep -q '^start 1 1 1_2 ' "$L"
W1=$(awk '$1 == "wave-1.sbatch" {print $2}' "$D/slurm/jobs.txt")
check scontrol requeue "${W1}_1"
# Slurm holds a requeued job back until the killed attempt's credential has expired
# (cred_expire, 15 s on the local Slurm): starting it earlier fails it ("credential revoked")
wait_chain "$D"
states "$D" >"$TMP/states2"
grep -vq ' COMPLETED$' "$TMP/states2" && dump "$D" "$TMP/states2"
check test "$(grep -vc ' COMPLETED$' "$TMP/states2")" -eq 0
contract_complete "$D"
check test "$(count '^start 1 1 1_2 .* 0 order-ok$' "$L")" -eq 1 # stand-in: the killed attempt
check test "$(count '^start 1 1 1_2 .* 1 order-ok$' "$L")" -eq 1 # and the requeued one
check test "$(count '^done 1 1 1_2 ' "$L")" -eq 1
check test "$(count '^done ' "$L")" -eq 9
check test "$(count order-violated "$L")" -eq 0
# wave 2 started only after the requeued unit was done
python3 - "$L" <<'EOF'
import sys
lines = [l.split() for l in open(sys.argv[1])]
done12 = [float(f[4]) for f in lines if f[:4] == ["done", "1", "1", "1_2"]]
w2 = [float(f[4]) for f in lines if f[0] == "start" and f[1] in ("2", "3")]
sys.exit(0 if done12 and w2 and min(w2) >= done12[0] else 1)
EOF
check test $? -eq 0
check grep -q 'DUE TO JOB REQUEUE' "$D/logs/wave-1-1.out" # contract: both attempts in its log
check test "$(count '^isohyp slurm: job ' "$D/logs/wave-1-1.out")" -eq 2
check test "$(awk '{print $2}' "$D/merged.txt" | tr '\n' ' ')" = "$(unit_names "$D") "

# ---- 3. a task killed (a failure): the rest of the chain is cancelled; submit.sh resumes
D=$(setup resume)
L=$D/standin-runs.log
STANDIN_SLOW_UNIT=1_2 bash "$D/slurm/submit.sh" 2>"$TMP/submit3.err"
t0=$SECONDS
until grep -q '^start 1 1 1_2 ' "$L" 2>/dev/null || [ $((SECONDS - t0)) -gt "$TIMEOUT" ]; do sleep 0.3; done
pid=$(pgrep -f "standin_isohyp.py run $D/plan.json --wave 1 --array-index 1" | head -n 1)
check test -n "$pid"
[ -n "$pid" ] && kill -9 "$pid"
wait_chain "$D"
states "$D" >"$TMP/states3"
check test "$(count ' FAILED$' "$TMP/states3")" -eq 1
check test "$(count ' COMPLETED$' "$TMP/states3")" -eq 5 # wave 0 and the other task of wave 1
check test "$(count ' CANCELLED$' "$TMP/states3")" -eq 3 # waves 2, 3 and the merge
check test ! -e "$D/merged.txt"
check test "$(count '^start [23] ' "$L")" -eq 0
check test ! -e "$D/units/1_2/unit.json"
STANDIN_SLOW_UNIT= bash "$D/slurm/submit.sh" 2>"$TMP/submit3b.err"
check test $? -eq 0
wait_chain "$D"
states "$D" >"$TMP/states3b"
grep -vq ' COMPLETED$' "$TMP/states3b" && dump "$D" "$TMP/states3b"
check test "$(grep -vc ' COMPLETED$' "$TMP/states3b")" -eq 0
contract_complete "$D"
check test "$(count '^skip ' "$L")" -eq 5    # stand-in: wave 0 and unit 1_0 were done
check test "$(count '^done ' "$L")" -eq 9    # each unit done once over both submissions
check test "$(count order-violated "$L")" -eq 0
check test "$(awk '{print $2}' "$D/merged.txt" | tr '\n' ' ')" = "$(unit_names "$D") "
finish
