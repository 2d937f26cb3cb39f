#!/usr/bin/env bash
# tests/cluster/test_unit_seams.sh: work units join seamlessly (issue 14, item 3). A plan of
# ../shared lasR_bcts_1 + lasR_bcts_2 with 100 m units (3 x 6 units), method smooth, is run
# unit by unit; tests/cluster/check_units.py then reads every unit's objects.gpkg and the
# one-machine `isohyp map --geojson` of the same files and options through GDAL's ogr2ogr:
# every contour end on a shared core edge meets the neighbour's within 1 mm (or the whole
# map ends within the 0.1 m simplification tolerance there: a speck both maps drop), and per
# contour level the units' total length is within 0.5 % of the whole map's. Polylines
# (--bezier-error 0), so that the lengths compare the contours, not two Bézier fits.
. "$(dirname "$0")/../lib.sh"
need_shared
command -v ogr2ogr >/dev/null || { echo "FAIL: ogr2ogr (gdal-bin) is needed" >&2; exit 1; }
L=$SHARED/data/lidar
opts=(--interval 1 --bezier-error 0 --declination 0)
cd "$TMP"
check "$ISOHYP" plan "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" -o PLAN.json --unit 100 "${opts[@]}"
n=$(python3 -c 'import json; print(len(json.load(open("PLAN.json"))["units"]))')
check test "$n" -eq 18
res=$(python3 -c 'import json; print(json.load(open("PLAN.json"))["options"]["res"])')
for w in 0 1 2 3; do # wave by wave, as a cluster would
  k=0
  while SLURM_ARRAY_TASK_ID=$k "$ISOHYP" run PLAN.json --wave $w --threads 2 >>run.log 2>&1; do k=$((k+1)); done
done
check test "$(ls units | wc -l)" -eq "$n"
check test "$(ls units/*/unit.json | wc -l)" -eq "$n"
check "$ISOHYP" map "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" -o whole.omap --geojson whole.gpkg --res "$res" "${opts[@]}" --threads 2
python3 "$IH_SOURCE/tests/cluster/check_units.py" PLAN.json whole.gpkg | tee check.txt
check test "${PIPESTATUS[0]}" -eq 0
finish
