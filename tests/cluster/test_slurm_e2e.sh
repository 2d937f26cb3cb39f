#!/usr/bin/env bash
# tests/cluster/test_slurm_e2e.sh: the real end to end of issue 14 (item 6). On the local
# single-node Slurm (scripts/slurm-local.sh, which scripts/test.sh starts for CI; without
# it the test is skipped, and fails when CI=true, as tests/cluster/test_slurm_local.sh):
#   1. `isohyp plan` of ../shared lasR_bcts_1 + lasR_bcts_2 with 100 m units, method smooth:
#      3 x 6 units. A 3 x 3 plan of these files is impossible with square units: they cover
#      195 m x 543 m, so 3 columns need a unit under ~97 m, and that gives 6 rows; 100 m
#      is the nearest (3 columns, the middle one with 4 units that have all 8 neighbours);
#   2. `isohyp slurm PLAN --submit` with the real isohyp: the 4 waves' arrays and the merge
#      run on Slurm, every job COMPLETED, every unit done, no temporaries left;
#   3. against the one-machine `isohyp map` of the same files and options (its
#      --geojson): tests/cluster/check_units.py on the units (every contour end on a shared
#      core edge meets its neighbour's within 1 mm, or is a documented speck; length per
#      level and area per vegetation code within 0.5 %) and tests/cluster/check_merge.py
#      "run" on the merge (contour count and length per level within 0.5 %, area per code
#      within 0.5 %, no loose line end on an interior unit edge unless the one-machine
#      map ends there too, no same-code areas meeting along an interior edge);
#   4. the merged .omap opens in OpenOrienteering Mapper without a warning (../shared
#      tools/mapper/check_omap.sh, as tests/cluster/test_merge.sh);
#   5. the same plan in a second folder: one unit of wave 1 is killed with kill -9 while it
#      runs (its temporary folder exists, its unit.json does not), so its task FAILS and
#      the later waves and the merge are cancelled; the generated submit.sh is run again
#      and finishes the run. Every unit's objects.gpkg, surface.tif, unit.log and template
#      GeoTIFFs, the merged templates and the merged map.omap (but for the folder in its
#      templates' absolute paths) are byte-identical (cmp) to those of the uninterrupted run.
# Polylines (--bezier-error 0), as tests/cluster/test_unit_seams.sh: with Bézier curves the
# ends still join, but a cut piece's fit is not the whole line's fit, and the lengths per
# level then differ by up to 0.55 % (docs/cluster.md), over the 0.5 % limit.
source "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
TIMEOUT=${IH_SLURM_TEST_TIMEOUT:-240} # seconds a chain may take
[ -n "${IH_KEEP_TMP:-}" ] && { trap - EXIT; echo "TMP=$TMP (kept)"; }

source "$HERE/slurm_lib.sh"
need_shared
need_slurm
for t in ogr2ogr python3 Mapper Xvfb xdotool import; do
  command -v $t >/dev/null || { echo "FATAL: $t is missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
done
export LC_ALL=C
PART=$(sinfo -h -o %R | head -n 1)
L=$SHARED/data/lidar
L1=$(cd "$L" && pwd)/lasR_bcts_1.laz L2=$(cd "$L" && pwd)/lasR_bcts_2.laz
OPTS=(--method smooth --interval 1 --bezier-error 0 --declination 0)

dump_logs() { local f; for f in "$1"/logs/*.out; do echo "---- ${f##*/}" >&2; tail -n 20 "$f" >&2; done; }
plan_and_scripts() { # DIR [slurm option...]: the plan and its scripts
  local d=$1; shift
  mkdir -p "$d"
  "$ISOHYP" plan "$L1" "$L2" -o "$d/plan.json" --unit 100 "${OPTS[@]}" >"$d/plan.out" 2>&1 || fail "isohyp plan $d"
}
complete() { # PLANDIR: every unit done, no temporaries, the merged map written
  local n
  for n in $(unit_names "$1"); do check test -f "$1/units/$n/unit.json"; done
  check test "$(find "$1/units" -maxdepth 1 -name '.*tmp*' | wc -l)" -eq 0
  check test -s "$1/map.omap"
}
SLURMOPT=(--partition "$PART" --cpus 1 --mem 1G --time 10)

# ---- 1, 2. the plan, submitted, run to the end ------------------------------------------
A=$TMP/a
plan_and_scripts "$A"
n=$(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["units"]))' "$A/plan.json")
echo "plan: $n units of 100 m"
check test "$n" -eq 18
"$ISOHYP" slurm "$A/plan.json" "${SLURMOPT[@]}" --submit >"$A/submit.out" 2>&1
check test $? -eq 0
wait_chain "$A"
states "$A" >"$TMP/statesA"
check test "$(wc -l <"$TMP/statesA")" -eq $((n + 1)) # every array task and the merge
check test "$(grep -vc ' COMPLETED$' "$TMP/statesA")" -eq 0
grep -vq ' COMPLETED$' "$TMP/statesA" && { cat "$TMP/statesA" >&2; dump_logs "$A"; }
complete "$A"
python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))
for u in p["units"]:
    j = json.load(open("%s/%s/unit.json" % (sys.argv[2], u["dir"])))
    print(u["name"], j["cpu_s"], j["peak_rss_kib"])' "$A/plan.json" "$A" >"$TMP/unit_costs"
awk '{c += $2; if ($3 > m) m = $3} END {printf "units: %.1f CPU-s in all, peak RSS %.0f MiB\n", c, m / 1024}' "$TMP/unit_costs"

# ---- 3. against the one-machine map ------------------------------------------------------
res=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["options"]["res"])' "$A/plan.json")
"$ISOHYP" map "$L1" "$L2" -o "$TMP/whole.omap" --geojson "$TMP/whole.gpkg" --res "$res" "${OPTS[@]}" \
  --threads 2 >"$TMP/whole.out" 2>&1
check test $? -eq 0
python3 "$HERE/check_units.py" "$A/plan.json" "$TMP/whole.gpkg"
check test $? -eq 0
"$ISOHYP" merge "$A/plan.json" -o "$TMP/merged.gpkg" >"$TMP/merge.out" 2>&1
check test $? -eq 0
csv() { ogr2ogr -f CSV "$2" "$1" -dialect SQLite -sql \
  "SELECT code, level, ST_GeometryType(geom) AS t, ST_Length(geom) AS len, ST_Area(geom) AS area, ST_AsText(geom) AS wkt FROM map"; }
csv "$TMP/whole.gpkg" "$TMP/whole.csv"
csv "$TMP/merged.gpkg" "$TMP/merged.csv"
python3 "$HERE/check_merge.py" "$A/plan.json" "$TMP/whole.csv" "$TMP/merged.csv" run
check test $? -eq 0

# ---- 4. Mapper opens the merged map ------------------------------------------------------
TOOLS=$SHARED/tools/mapper
bash "$TOOLS/check_omap.sh" "$A/map.omap" "$TMP/map.check.png" 40 >"$TMP/map.check" 2>&1; crc=$?
[ $crc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$A/map.omap" "$TMP/map.check.png" 60 >"$TMP/map.check" 2>&1; crc=$?; }
if [ $crc -eq 0 ]; then pass; else fail "check_omap.sh map.omap: exit $crc"; cat "$TMP/map.check" >&2; fi

# ---- 5. a unit killed mid-run, the run resumed: identical results ------------------------
B=$TMP/b
plan_and_scripts "$B"
check cmp -s "$A/plan.json" "$B/plan.json" # the same plan (inputs by absolute path)
# the unit of wave 1's array task 1 (the K-th unit by id of wave W)
victim=$(python3 -c 'import json,sys; print([u["name"] for u in json.load(open(sys.argv[1]))["units"] if u["wave"] == 1][1])' "$B/plan.json")
"$ISOHYP" slurm "$B/plan.json" "${SLURMOPT[@]}" --submit >"$B/submit.out" 2>&1
check test $? -eq 0
t0=$SECONDS killed=
while [ -z "$killed" ] && [ $((SECONDS - t0)) -lt "$TIMEOUT" ] && [ ! -e "$B/units/$victim/unit.json" ]; do
  for tmpdir in "$B"/units/."$victim".tmp-*; do
    [ -d "$tmpdir" ] || continue
    pid=${tmpdir##*.tmp-}
    kill -9 "$pid" 2>/dev/null && killed=$pid && break
  done
  sleep 0.05
done
echo "killed unit $victim (pid ${killed:-none}) mid-run"
check test -n "$killed"
check test ! -e "$B/units/$victim/unit.json"
wait_chain "$B"
states "$B" >"$TMP/statesB"
check test "$(count ' FAILED$' "$TMP/statesB")" -eq 1 # the killed task
check test "$(count ' CANCELLED$' "$TMP/statesB")" -ge 1 # the later waves and the merge
check test ! -e "$B/map.omap"
check test ! -e "$B/units/$victim/unit.json"
check test "$(find "$B/units" -maxdepth 1 -name ".$victim.tmp-*" | wc -l)" -eq 1 # what the kill left
bash "$B/slurm/submit.sh" >"$B/submit2.out" 2>&1
check test $? -eq 0
wait_chain "$B"
states "$B" >"$TMP/statesB2"
check test "$(grep -vc ' COMPLETED$' "$TMP/statesB2")" -eq 0
grep -vq ' COMPLETED$' "$TMP/statesB2" && { cat "$TMP/statesB2" >&2; dump_logs "$B"; }
complete "$B"
same=0
for u in $(unit_names "$A"); do
  for f in objects.gpkg surface.tif unit.log hillshade.tif slope.tif canopy.tif vegdensity.tif; do
    if cmp "$A/units/$u/$f" "$B/units/$u/$f"; then same=$((same + 1)); else fail "units/$u/$f differs"; fi
  done
done
echo "identical unit files after the kill and the resumption: $same of $((7 * n))"
# the maps link their templates by relative and by absolute path (as Mapper writes them):
# the same but for the folder
check test -n "$(grep -F "$A/map.hillshade.tif" "$A/map.omap")"
sed "s|$A/|$B/|g" "$A/map.omap" >"$TMP/mapA.omap"
check cmp "$TMP/mapA.omap" "$B/map.omap"
for k in hillshade slope canopy vegdensity; do check cmp "$A/map.$k.tif" "$B/map.$k.tif"; done
finish
