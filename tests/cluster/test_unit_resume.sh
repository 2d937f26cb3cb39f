#!/usr/bin/env bash
# tests/cluster/test_unit_resume.sh: a unit is complete or absent, and a unit killed with
# kill -9 at any moment and run again gives the same bytes as an uninterrupted run (issue
# 14, item 2). One unit of a plan of ../shared lasR_bcts_1 + lasR_bcts_2 (100 m units) is
# run once uninterrupted (reference); then, in a copy of the plan, the same unit is started
# and killed with SIGKILL after a delay of 3, 10, 25, 45, 70 and 110 % of the reference's wall time, 6
# times; after each kill units/NAME is either absent or complete (unit.json there), and a
# rerun gives objects.gpkg, surface.tif, unit.log and the template GeoTIFFs (hillshade.tif,
# slope.tif, canopy.tif, vegdensity.tif) byte-identical to the reference
# (cmp), unit.json equal but for its measurements, no temporaries left. A done unit is
# skipped (its files untouched), and --wave W --array-index K / $SLURM_ARRAY_TASK_ID pick
# the K-th unit of wave W by id.
. "$(dirname "$0")/../lib.sh"
need_shared
L=$SHARED/data/lidar
cd "$TMP"
mkdir ref run
check "$ISOHYP" plan "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" -o ref/PLAN.json --unit 100 --interval 1 --declination 0
cp ref/PLAN.json run/PLAN.json
U=7
name=$(python3 -c "import json; print(json.load(open('ref/PLAN.json'))['units'][$U]['name'])")
t0=$(date +%s.%N)
check "$ISOHYP" run ref/PLAN.json --unit $U --threads 2
t1=$(date +%s.%N)
wall=$(python3 -c "print($t1 - $t0)")
same() { # the unit in run/ equals the reference
  for f in objects.gpkg surface.tif unit.log hillshade.tif slope.tif canopy.tif vegdensity.tif; do cmp -s "ref/units/$name/$f" "run/units/$name/$f" || { echo "differs: $f" >&2; return 1; }; done
  python3 - "ref/units/$name/unit.json" "run/units/$name/unit.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for d in (a, b):
    for k in ("wall_s", "cpu_s", "peak_rss_kib"): d.pop(k)
sys.exit(0 if a == b and a["status"] == "done" else 1)
PY
}
kills=0
trial=0
# the kill moments: spread over the run (fractions of the reference's wall time), fixed so
# that the test does not depend on chance; on a loaded machine the later ones may come
# after the end, the first ones always land mid-run
for fraction in 0.03 0.1 0.25 0.45 0.7 1.1; do
  trial=$((trial+1))
  rm -rf run/units
  delay=$(python3 -c "print(round($fraction * $wall, 2))")
  "$ISOHYP" run run/PLAN.json --unit $U --threads 2 >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  if kill -9 $pid 2>/dev/null; then kills=$((kills+1)); fi
  wait $pid 2>/dev/null
  # complete or absent
  if [ -e "run/units/$name" ]; then check test -f "run/units/$name/unit.json"; else pass; fi
  check "$ISOHYP" run run/PLAN.json --unit $U --threads 2
  check same
  check test -z "$(ls -A run/units | grep -v "^$name\$")" # no temporaries left
  echo "trial $trial: killed after ${delay}s of ${wall}s"
done
check test "$kills" -ge 3 # most trials killed it mid-run
# a done unit is skipped, untouched
before=$(stat -c %Y.%s "run/units/$name/objects.gpkg")
out=$("$ISOHYP" run run/PLAN.json --unit $U)
check test "$out" = "unit $U ($name): already done"
check test "$before" = "$(stat -c %Y.%s "run/units/$name/objects.gpkg")"
# --wave / --array-index / $SLURM_ARRAY_TASK_ID: the K-th unit of the wave by id
w=$(python3 -c "import json; print(json.load(open('ref/PLAN.json'))['units'][$U]['wave'])")
k=$(python3 -c "import json; u=json.load(open('ref/PLAN.json'))['units']; print([x['id'] for x in u if x['wave']==$w].index($U))")
out=$(SLURM_ARRAY_TASK_ID=$k "$ISOHYP" run run/PLAN.json --wave $w)
check test "$out" = "unit $U ($name): already done"
out=$("$ISOHYP" run run/PLAN.json --wave $w --array-index "$k")
check test "$out" = "unit $U ($name): already done"
# usage errors: no such unit, no such index, neither --unit nor --wave
"$ISOHYP" run run/PLAN.json --unit 9999 2>/dev/null; check test $? -eq 2
"$ISOHYP" run run/PLAN.json --wave $w --array-index 9999 2>/dev/null; check test $? -eq 2
"$ISOHYP" run run/PLAN.json 2>/dev/null; check test $? -eq 2
echo '{"isohyp_plan":1}' > bad.json
"$ISOHYP" run bad.json --unit 0 2>err.txt; check test $? -eq 1
check grep -q "bad.json" err.txt
finish
