#!/usr/bin/env bash
# tests/cluster/test_slurm_script.sh: the scripts of `isohyp slurm PLAN.json` for hand-written
# plans (tests/cluster/plan_fixture.py, the contract of docs/cluster.md): one job array per
# wave whose size is the wave's number of units (counted from the plan by python, not by
# isohyp), the resources asked for, the run and merge command lines; submit.sh run against
# a recording sbatch gives the afterok chain wave 0 -> 1 -> 2 -> 3 -> merge and cancels
# what it submitted when a submission fails; --dry-run writes nothing; bad plans and bad
# options are refused with exit 1 / 2 and nothing written. When a Slurm answers
# (scripts/slurm-local.sh, or SLURM_CONF), sbatch --test-only accepts every script.
source "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
FIXTURE=$HERE/plan_fixture.py
STANDIN=$HERE/standin_isohyp.py
command -v python3 >/dev/null || { echo "FAIL: python3 is missing" >&2; exit 1; }

# units per wave, from the plan itself
wave_counts() { python3 -c 'import json,sys
p=json.load(open(sys.argv[1])); c=[0]*p["waves"]
for u in p["units"]: c[u["wave"]]+=1
print(" ".join(map(str,c)))' "$1"; }

# the text of one script NAME from a --dry-run output (the part after "==> DIR/NAME <==")
part() { awk -v n="$2" '/^==> .* <==$/ {on = (substr($0, length($0) - length(n) - 4) == "/" n " <==")} on' "$1" | sed '1d; ${/^$/d}'; }

P=$TMP/plan\ dir
mkdir -p "$P"
python3 "$FIXTURE" 3 3 "$P/plan.json"
read -r -a counts < <(wave_counts "$P/plan.json")
check test "${counts[*]}" = "4 2 2 1"

# ---- --dry-run: the scripts on stdout, nothing written
"$ISOHYP" slurm "$P/plan.json" --dry-run --partition debug --cpus 3 --mem 700M \
  --time 0-00:20:00 --isohyp "$STANDIN" >"$TMP/dry.txt" 2>"$TMP/dry.err"
check test $? -eq 0
check test ! -e "$P/slurm"
check test ! -e "$P/logs"
names=$(grep '^==> ' "$TMP/dry.txt" | sed 's|.*/||; s| <==||' | tr '\n' ' ')
check test "$names" = "wave-0.sbatch wave-1.sbatch wave-2.sbatch wave-3.sbatch merge.sbatch submit.sh "
for w in 0 1 2 3; do
  part "$TMP/dry.txt" "wave-$w.sbatch" >"$TMP/w$w"
  n=${counts[$w]}
  check grep -qx "#SBATCH --array=0-$((n - 1))" "$TMP/w$w"
  check grep -qx "#SBATCH --partition=debug" "$TMP/w$w"
  check grep -qx "#SBATCH --cpus-per-task=3" "$TMP/w$w"
  check grep -qx "#SBATCH --mem=700M" "$TMP/w$w"
  check grep -qx "#SBATCH --time=0-00:20:00" "$TMP/w$w"
  check grep -qx "#SBATCH --requeue" "$TMP/w$w"
  check grep -qx "#SBATCH --output=\"$P/logs/wave-$w-%a.out\"" "$TMP/w$w"
  check grep -qxF "exec '$STANDIN' run '$P/plan.json' --wave $w --array-index \"\$SLURM_ARRAY_TASK_ID\"" "$TMP/w$w"
  check test "$(grep -c '^#SBATCH --array' "$TMP/w$w")" -eq 1
  check bash -n "$TMP/w$w"
done
part "$TMP/dry.txt" merge.sbatch >"$TMP/merge"
check grep -qxF "exec '$STANDIN' merge '$P/plan.json' -o '$P/map.omap'" "$TMP/merge"
check grep -qx "#SBATCH --output=\"$P/logs/merge.out\"" "$TMP/merge"
check grep -qx "#SBATCH --mem=700M" "$TMP/merge"
part "$TMP/dry.txt" submit.sh >"$TMP/submit"
check bash -n "$TMP/submit"

# ---- the files: the same text as the dry run, in PLANDIR/slurm, executable; logs/ made
"$ISOHYP" slurm "$P/plan.json" --partition debug --cpus 3 --mem 700M --time 0-00:20:00 \
  --isohyp "$STANDIN" 2>"$TMP/write.err"
check test $? -eq 0
for f in wave-0.sbatch wave-1.sbatch wave-2.sbatch wave-3.sbatch merge.sbatch submit.sh; do
  check test -x "$P/slurm/$f"
  check cmp -s "$P/slurm/$f" <(part "$TMP/dry.txt" "$f")
done
check test "$(ls -A "$P/slurm" | wc -l)" -eq 6 # no temporaries left
check test -d "$P/logs"
# the default isohyp is this program, by its absolute path
"$ISOHYP" slurm "$P/plan.json" --dry-run >"$TMP/dry2.txt"
check grep -qF "exec '$(readlink -f "$ISOHYP")' run '$P/plan.json' --wave 0 " "$TMP/dry2.txt"
check grep -qx '#SBATCH --cpus-per-task=1' "$TMP/dry2.txt"
check grep -qx '#SBATCH --mem=2G' "$TMP/dry2.txt"
check grep -qx '#SBATCH --time=1:00:00' "$TMP/dry2.txt"
check test "$(grep -c '^#SBATCH --partition' "$TMP/dry2.txt")" -eq 0

# ---- submit.sh against a recording sbatch: the dependency chain
mkdir -p "$TMP/bin"
cat >"$TMP/bin/sbatch" <<'EOF'
#!/bin/bash
n=$(( $(cat "$FAKE_DIR/count" 2>/dev/null || echo 0) + 1 ))
echo "$n" >"$FAKE_DIR/count"
echo "$*" >>"$FAKE_DIR/sbatch.calls"
[ "$n" = "${FAKE_FAIL_AT:-0}" ] && { echo "sbatch: error: refused" >&2; exit 1; }
[ "$n" = 2 ] && { echo "$((100 + n));cluster-a"; exit 0; } # --parsable with a cluster name
echo $((100 + n))
EOF
printf '#!/bin/bash\necho "$*" >>"$FAKE_DIR/scancel.calls"\n' >"$TMP/bin/scancel"
# squeue: the jobs named in $FAKE_QUEUED are still queued
printf '#!/bin/bash\necho "$*" >>"$FAKE_DIR/squeue.calls"\nfor j in ${FAKE_QUEUED:-}; do echo "$j"; done\n' >"$TMP/bin/squeue"
chmod +x "$TMP/bin/sbatch" "$TMP/bin/scancel" "$TMP/bin/squeue"
export FAKE_DIR=$TMP/fake
mkdir -p "$FAKE_DIR"
PATH=$TMP/bin:$PATH bash "$P/slurm/submit.sh" 2>"$TMP/submit.err"
check test $? -eq 0
S=$P/slurm
check test "$(sed -n 1p "$FAKE_DIR/sbatch.calls")" = "--parsable $S/wave-0.sbatch"
check test "$(sed -n 2p "$FAKE_DIR/sbatch.calls")" = "--parsable --kill-on-invalid-dep=yes --dependency=afterok:101 $S/wave-1.sbatch"
check test "$(sed -n 3p "$FAKE_DIR/sbatch.calls")" = "--parsable --kill-on-invalid-dep=yes --dependency=afterok:102 $S/wave-2.sbatch"
check test "$(sed -n 4p "$FAKE_DIR/sbatch.calls")" = "--parsable --kill-on-invalid-dep=yes --dependency=afterok:103 $S/wave-3.sbatch"
check test "$(sed -n 5p "$FAKE_DIR/sbatch.calls")" = "--parsable --kill-on-invalid-dep=yes --dependency=afterok:104 $S/merge.sbatch"
check test "$(wc -l <"$FAKE_DIR/sbatch.calls")" -eq 5
check test "$(cat "$S/jobs.txt" | tr '\n' ' ')" = "wave-0.sbatch 101 wave-1.sbatch 102 wave-2.sbatch 103 wave-3.sbatch 104 merge.sbatch 105 "
check test ! -e "$FAKE_DIR/scancel.calls"
# again while a job of that submission is queued: refused, nothing submitted
rm -rf "$FAKE_DIR"; mkdir -p "$FAKE_DIR"
FAKE_QUEUED=104 PATH=$TMP/bin:$PATH bash "$P/slurm/submit.sh" 2>"$TMP/submit.err"
check test $? -eq 1
check grep -q 'still queued or running (104)' "$TMP/submit.err"
check test "$(cat "$FAKE_DIR/squeue.calls")" = "-h -o %A -j 101,102,103,104,105"
check test ! -e "$FAKE_DIR/sbatch.calls"
# a submission that fails: exit non-zero, the jobs submitted before it cancelled
rm -rf "$FAKE_DIR"; mkdir -p "$FAKE_DIR"
FAKE_FAIL_AT=3 PATH=$TMP/bin:$PATH bash "$P/slurm/submit.sh" 2>"$TMP/submit.err"
check test $? -ne 0
check test "$(cat "$FAKE_DIR/scancel.calls" 2>/dev/null)" = "101 102"
check test "$(wc -l <"$FAKE_DIR/sbatch.calls")" -eq 3
# --submit runs submit.sh
rm -rf "$FAKE_DIR"; mkdir -p "$FAKE_DIR"
PATH=$TMP/bin:$PATH "$ISOHYP" slurm "$P/plan.json" --submit --out "$TMP/sub" 2>"$TMP/sub.err"
check test $? -eq 0
check test "$(wc -l <"$FAKE_DIR/sbatch.calls")" -eq 5
check test -s "$TMP/sub/jobs.txt"

# ---- a wave larger than --max-array: several arrays, each task adding its part's start;
# the next wave after all of them
"$ISOHYP" slurm "$P/plan.json" --dry-run --max-array 3 --isohyp "$STANDIN" >"$TMP/split.txt"
names=$(grep '^==> ' "$TMP/split.txt" | sed 's|.*/||; s| <==||' | tr '\n' ' ')
check test "$names" = "wave-0-0.sbatch wave-0-1.sbatch wave-1.sbatch wave-2.sbatch wave-3.sbatch merge.sbatch submit.sh "
check grep -qx '#SBATCH --array=0-2' <(part "$TMP/split.txt" wave-0-0.sbatch)
check grep -qx '#SBATCH --array=0-0' <(part "$TMP/split.txt" wave-0-1.sbatch)
check grep -qF -- '--wave 0 --array-index "$((SLURM_ARRAY_TASK_ID + 3))"' <(part "$TMP/split.txt" wave-0-1.sbatch)
part "$TMP/split.txt" submit.sh >"$TMP/split-submit.sh"
rm -rf "$FAKE_DIR"; mkdir -p "$FAKE_DIR"
PATH=$TMP/bin:$PATH bash "$TMP/split-submit.sh" 2>/dev/null
check grep -qx -- "--parsable $TMP/wave-0-1.sbatch" "$FAKE_DIR/sbatch.calls"
check grep -qx -- "--parsable --kill-on-invalid-dep=yes --dependency=afterok:101:102 $TMP/wave-1.sbatch" "$FAKE_DIR/sbatch.calls"

# ---- a plan of one unit: wave 0 and the merge only
python3 "$FIXTURE" 1 1 "$TMP/one.json"
"$ISOHYP" slurm "$TMP/one.json" --dry-run >"$TMP/one.txt"
names=$(grep '^==> ' "$TMP/one.txt" | sed 's|.*/||; s| <==||' | tr '\n' ' ')
check test "$names" = "wave-0.sbatch merge.sbatch submit.sh "
check grep -qx '#SBATCH --array=0-0' "$TMP/one.txt"

# ---- refused: exit 1 for a bad plan (named), 2 for bad options; nothing written
expect() { # EXIT WORDS-IN-STDERR -- ARGS...
  local want=$1 words=$2 rc
  shift 3
  "$ISOHYP" slurm "$@" --out "$TMP/never" >"$TMP/bad.out" 2>"$TMP/bad.err"
  rc=$?
  check test "$rc" -eq "$want"
  check grep -qF -- "$words" "$TMP/bad.err"
  check test ! -e "$TMP/never"
}
expect 1 "$TMP/missing.json" -- "$TMP/missing.json"
printf '{"isohyp_plan": 1, "waves": 4, "units": [' >"$TMP/trunc.json"
expect 1 "$TMP/trunc.json" -- "$TMP/trunc.json"
echo '{"type": "FeatureCollection"}' >"$TMP/other.json"
expect 1 "not an isohyp plan" -- "$TMP/other.json"
sed 's/"isohyp_plan": 1/"isohyp_plan": 2/' "$P/plan.json" >"$TMP/v2.json"
expect 1 "version" -- "$TMP/v2.json"
python3 -c 'import json,sys; p=json.load(open(sys.argv[1])); p["units"][4]["wave"]=4; json.dump(p,open(sys.argv[2],"w"))' \
  "$P/plan.json" "$TMP/wave4.json"
expect 1 "unit 4" -- "$TMP/wave4.json"
python3 -c 'import json,sys; p=json.load(open(sys.argv[1])); p["units"]=[]; json.dump(p,open(sys.argv[2],"w"))' \
  "$P/plan.json" "$TMP/empty.json"
expect 1 "units" -- "$TMP/empty.json"
expect 2 "--mem" -- "$P/plan.json" --mem 2GB
expect 2 "time limit" -- "$P/plan.json" --time 1:2:3:4
expect 2 "partition" -- "$P/plan.json" --partition 'a b'
expect 2 "--cpus" -- "$P/plan.json" --cpus 0
expect 2 "exclude" -- "$P/plan.json" --dry-run --submit
expect 2 "--isohyp" -- "$P/plan.json" --isohyp "$TMP/none"
expect 2 "PLAN" --
"$ISOHYP" slurm --help >"$TMP/help.txt"
check test $? -eq 0
check grep -q -- '--partition' "$TMP/help.txt"
# the defaults the help states are those the scripts get without options (dry2.txt above)
check grep -q -- '--cpus N .*(default 1;' "$TMP/help.txt"
check grep -q -- '--mem M .*(default 2G)' "$TMP/help.txt"
check grep -q -- '--time T .*(default 1:00:00)' "$TMP/help.txt"
check grep -q -- '--job-name NAME .*(default isohyp)' "$TMP/help.txt"
check grep -qx '#SBATCH --job-name=isohyp-wave-0' "$TMP/dry2.txt"

# ---- a running Slurm accepts the scripts (sbatch --test-only); skipped without one
if eval "$(bash "$HERE/../../scripts/slurm-local.sh" env 2>/dev/null)" &&
   timeout 10 scontrol ping 2>/dev/null | grep -q 'is UP'; then
  part=$(sinfo -h -o %R | head -n 1)
  cpus=$(sinfo -h -o %c | head -n 1)
  "$ISOHYP" slurm "$P/plan.json" --partition "$part" --cpus "$cpus" --mem 100M --time 5 \
    --isohyp "$STANDIN" --out "$TMP/real" 2>/dev/null
  for f in "$TMP"/real/*.sbatch; do
    timeout 20 sbatch --test-only "$f" >"$TMP/test-only.out" 2>&1
    check test $? -eq 0
    check grep -q "using $cpus processors" "$TMP/test-only.out" # sbatch read the #SBATCH lines
  done
else
  echo "note: no Slurm answers; sbatch --test-only not run" >&2
fi
finish
