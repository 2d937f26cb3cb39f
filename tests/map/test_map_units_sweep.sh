#!/usr/bin/env bash
# tests/map/test_map_units_sweep.sh: a map in work units that was killed (kill -9) leaves
# its folder of units, .NAME.units-PID, beside the map; the next map in units of the same
# NAME removes the folders whose PID is no longer a process and nothing else
# (src/pipeline/map_units.c, ih__sweep_dead of src/base/output_set.c; the same sweep as a
# unit's .NAME.tmp-PID, src/cluster/unit_run.c):
#   1. planted folders: one of a dead PID (a subshell that has finished), with files and a
#      folder in it, is removed; one of a live PID (this shell's), one of another map's
#      NAME and one whose PID part is not a number stay;
#   2. a real kill: `isohyp map` in units, killed with SIGKILL once its folder exists,
#      leaves the folder (the kill is real), and a rerun leaves no folder of units at all;
#   3. the same sweep in `isohyp run` of a plan's unit: a planted units/.NAME.tmp-PID of a
#      dead PID is removed, one of a live PID stays.
. "$(dirname "$0")/../lib.sh"
cd "$TMP"
check "$ISOHYP" demo -o demo --size 300 --density 1 >/dev/null
OPTS=(--declination 0 --res 1 --templates=off --threads 2 --map-unit 250)
# ---- 1. planted folders ---------------------------------------------------------------------
dead=$(sh -c 'echo $$')
while kill -0 "$dead" 2>/dev/null; do sleep 0.05; done # gone (and not reused: checked below)
mkdir -p ".m.omap.units-$dead/units/.0_0.tmp-$dead" ".m.omap.units-$$" ".other.omap.units-$dead" \
  ".m.omap.units-${dead}x"
echo '{}' >".m.omap.units-$dead/PLAN.json"
echo x >".m.omap.units-$dead/units/.0_0.tmp-$dead/dem.tif"
check "$ISOHYP" map demo/demo.las -o m.omap "${OPTS[@]}" >m.log 2>&1
check grep -q "mapped in 4 work units of 250 m" m.log
check test -s m.omap
if kill -0 "$dead" 2>/dev/null; then fail "PID $dead was reused: rerun"; fi
check test ! -e ".m.omap.units-$dead"
check test -d ".m.omap.units-$$"
check test -d ".other.omap.units-$dead"
check test -d ".m.omap.units-${dead}x"
# ---- 2. a real kill -9 ----------------------------------------------------------------------
"$ISOHYP" map demo/demo.las -o k.omap "${OPTS[@]}" >k.log 2>&1 &
pid=$!
for _ in $(seq 600); do [ -d ".k.omap.units-$pid/units" ] && break; sleep 0.05; done
kill -9 "$pid"
wait "$pid" 2>/dev/null
check test -d ".k.omap.units-$pid" # the kill left it: what the sweep is for
check "$ISOHYP" map demo/demo.las -o k.omap "${OPTS[@]}" >k2.log 2>&1
check test -s k.omap
check test -z "$(find . -maxdepth 1 -name '.k.omap.units-*')"
# ---- 3. a unit's temporaries in `isohyp run` --------------------------------------------------
mkdir plan
check "$ISOHYP" plan demo/demo.las -o plan/PLAN.json --unit 250 --declination 0 --res 1 >/dev/null
name=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["units"][0]["name"])' plan/PLAN.json)
mkdir -p "plan/units/.$name.tmp-$dead" "plan/units/.$name.tmp-$$"
echo x >"plan/units/.$name.tmp-$dead/dem.tif"
check "$ISOHYP" run plan/PLAN.json --unit 0 --threads 2 >run.log 2>&1
check test -s "plan/units/$name/unit.json"
check test ! -e "plan/units/.$name.tmp-$dead"
check test -d "plan/units/.$name.tmp-$$"
finish
