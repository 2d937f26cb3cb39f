#!/usr/bin/env bash
# tests/cluster/test_unit_cliffs.sh: cliffs (ISOM 201/202) and vegetation areas join across
# unit edges (issue 14, item 3), on a demo survey: no shared data, CPU only.
# `isohyp demo` plants two cliffs (src/demo/plant_relief.c); the one-machine `isohyp map`
# of the survey finds them; the unit size is then chosen (100..160 m, on the plan's fixed
# grid) so that a unit edge crosses every one of them at least 5 m from its ends, and the
# demo's lake (the one-machine map judges part of it a lake without returns) 8 m inside
# its outline. The plan
# is run unit by unit, wave by wave, merged to a GeoPackage, and
# tests/cluster/check_cliffs.py checks through GDAL (ogr2ogr, gdallocationinfo) that every
# cliff end on a shared core edge meets its neighbour's within 1 mm, end to start; that the
# merged map has no loose cliff end on an interior edge, as many cliffs per code as the
# one-machine map, each within a Hausdorff distance of one DEM cell of it, running the same
# way with the lower ground on its right; and that the merged vegetation areas add up to
# the one-machine map's per code (0.5 %) with no sliver and no more boundary along the
# interior unit edges than the one-machine map has there; the same for the water (301):
# the lake's area, cut by the edge, must come out of the units as on the one machine.
# Merged to an .omap, the map links the units' four template GeoTIFFs, mosaicked beside it
# (their values: tests/map/test_map_units_templates.sh).
. "$(dirname "$0")/../lib.sh"
for t in ogr2ogr gdallocationinfo python3; do
  command -v $t >/dev/null || { echo "FAIL: $t is missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
done
opts=(--declination 0 --bezier-error 0 --res 0.5)
cd "$TMP"
check "$ISOHYP" demo -o d --size 300 --density 5 >demo.log 2>&1
check "$ISOHYP" map d/demo.las -o whole.omap --geojson whole.gpkg --dem whole_dem.tif "${opts[@]}" >whole.log 2>&1
ogr2ogr -f GeoJSON whole_cliffs.json whole.gpkg map -where "code IN ('201','202')"
ogr2ogr -f GeoJSON whole_water.json whole.gpkg map -where "code = '301'"
check grep -q ": 1 lakes without returns" whole.log # the demo's lake, judged on the one machine
U=$(python3 - <<'EOF'
import json, math
cl = [f["geometry"]["coordinates"] for f in json.load(open("whole_cliffs.json"))["features"]]
def crossed(c, U):  # a grid line x = kU or y = kU crosses c at least 5 m from both ends
    L = [0]
    for a, b in zip(c, c[1:]): L.append(L[-1] + math.dist(a, b))
    for k, (a, b) in enumerate(zip(c, c[1:])):
        for d in (0, 1):
            lo, hi = sorted((a[d], b[d]))
            g = math.ceil(lo / U) * U
            if lo < g <= hi and 5 < L[k] + abs(g - a[d]) / max(abs(b[d] - a[d]), 1e-9) * (L[k + 1] - L[k]) < L[-1] - 5:
                return True
    return False
def ring_bbox(f):
    c = [p for poly in (f["coordinates"] if f["type"] == "MultiPolygon" else [f["coordinates"]]) for p in poly[0]]
    return min(p[0] for p in c), min(p[1] for p in c), max(p[0] for p in c), max(p[1] for p in c)
lakes = [ring_bbox(f["geometry"]) for f in json.load(open("whole_water.json"))["features"]]
def cuts(b, U):  # a grid line through the lake's box, 8 m inside it
    return any(math.ceil((b[d] + 8) / U) * U < b[d + 2] - 8 for d in (0, 1))
print(next((U for U in range(100, 161) if len(cl) >= 2 and all(crossed(c, U) for c in cl)
            and lakes and all(cuts(b, U) for b in lakes)), 0))
EOF
)
echo "cliffs in the one-machine map: $(python3 -c 'import json; print(len(json.load(open("whole_cliffs.json"))["features"]))'), unit size $U m"
check test "$U" -gt 0
check "$ISOHYP" plan d/demo.las -o PLAN.json --unit "$U" "${opts[@]}"
n=$(python3 -c 'import json; print(len(json.load(open("PLAN.json"))["units"]))')
for w in 0 1 2 3; do # wave by wave, as a cluster would
  k=0
  while SLURM_ARRAY_TASK_ID=$k "$ISOHYP" run PLAN.json --wave $w --threads 2 >>run.log 2>&1; do k=$((k+1)); done
done
check test "$(ls units/*/unit.json | wc -l)" -eq "$n"
check "$ISOHYP" merge PLAN.json -o merged.gpkg
# the units' template GeoTIFFs: mosaicked beside a merged .omap and linked in it
check "$ISOHYP" merge PLAN.json -o merged.omap
for k in hillshade slope canopy vegdensity; do check [ -s merged.$k.tif ]; done
check [ "$(grep -o 'type="GdalTemplate"' merged.omap | wc -l)" = 4 ]
python3 "$IH_SOURCE/tests/cluster/check_cliffs.py" PLAN.json whole.gpkg merged.gpkg whole_dem.tif | tee check.txt
check test "${PIPESTATUS[0]}" -eq 0
finish
