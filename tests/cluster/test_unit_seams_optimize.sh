#!/usr/bin/env bash
# tests/cluster/test_unit_seams_optimize.sh: with the optimize method, whose result depends
# on whole mosaic windows (so a unit's overlap is not the neighbour's), work units join
# across their edges because each unit freezes the overlaps of its finished neighbours of
# earlier waves (src/cluster/unit_pin.c; issue 14, item 3). A plan of ../shared
# lasR_bcts_1 + lasR_bcts_2 with 200 m units (the smallest above optimize's overlap: 2 x 4
# units, all four waves), 10 optimizer evaluations to keep it fast:
#   1. run wave by wave: tests/cluster/check_units.py --seams-only (contour ends read
#      through GDAL's ogr2ogr) finds every end on a shared core edge joined within 1 mm,
#      bar specks shorter than the simplification tolerance;
#   2. run again with each wave's units in reverse order and one thread: objects.gpkg,
#      surface.tif and unit.log are byte-identical (the result does not depend on the
#      order within a wave, nor on the thread count);
#   3. a unit of wave 3 run before its neighbours fails, naming the missing neighbour, and
#      leaves no unit folder;
#   4. control: the same plan with --no-freeze does not join (some ends on shared edges
#      are more than 1 mm from every neighbour's), so step 1 can fail.
. "$(dirname "$0")/../lib.sh"
need_shared
command -v ogr2ogr >/dev/null || { echo "FAIL: ogr2ogr (gdal-bin) is needed" >&2; exit 1; }
L=$SHARED/data/lidar
cd "$TMP"
mkdir a b c d
check "$ISOHYP" plan "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" -o a/PLAN.json --unit 200 --method optimize \
  --optimize-evaluations 10 --interval 1 --bezier-error 0 --declination 0
for x in b c d; do cp a/PLAN.json $x/; done
count() { python3 -c "import json,sys; print(sum(u['wave'] == $2 for u in json.load(open(sys.argv[1]))['units']))" "$1"; }
waves() { # DIR ORDER(forward|reverse) THREADS [run options]
  local dir=$1 order=$2 th=$3 w n k ks; shift 3
  for w in 0 1 2 3; do
    n=$(count "$dir/PLAN.json" $w)
    if [ "$order" = forward ]; then ks=$(seq 0 $((n - 1))); else ks=$(seq $((n - 1)) -1 0); fi
    for k in $ks; do "$ISOHYP" run "$dir/PLAN.json" --wave $w --array-index $k --threads "$th" "$@" >>"$dir/run.log" 2>&1 || return 1; done
  done
}
n=$(python3 -c 'import json; print(len(json.load(open("a/PLAN.json"))["units"]))')
check test "$n" -eq 8
for w in 0 1 2 3; do check test "$(count a/PLAN.json $w)" -gt 0; done

# 1. frozen overlaps: seamless
check waves a forward 2
check test "$(ls a/units/*/unit.json | wc -l)" -eq "$n"
python3 "$IH_SOURCE/tests/cluster/check_units.py" --seams-only a/PLAN.json | tee a/check.txt
check test "${PIPESTATUS[0]}" -eq 0

# 2. another order within the waves, one thread: the same bytes
check waves b reverse 1
for u in a/units/*/; do
  name=$(basename "$u")
  for f in objects.gpkg surface.tif unit.log; do check cmp "$u/$f" "b/units/$name/$f"; done
done

# 3. a later wave before the earlier ones: refused, nothing left
id=$(python3 -c 'import json; print([u["id"] for u in json.load(open("d/PLAN.json"))["units"] if u["wave"] == 3][0])')
"$ISOHYP" run d/PLAN.json --unit "$id" --threads 2 >d/out.txt 2>&1
check test $? -eq 1
check grep -q "needs its neighbour .* done first" d/out.txt
check test -z "$(ls -A d/units 2>/dev/null)"

# 4. control: without the freezing the units do not join
check waves c forward 2 --no-freeze
python3 "$IH_SOURCE/tests/cluster/check_units.py" --seams-only c/PLAN.json | tee c/check.txt
check test "${PIPESTATUS[0]}" -eq 1
check grep -q "^unmatched end" c/check.txt
finish
