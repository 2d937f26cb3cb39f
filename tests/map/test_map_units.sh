#!/usr/bin/env bash
# tests/map/test_map_units.sh: `isohyp map` of a survey larger than map-unit runs in work
# units, one after the other, and merges them (src/pipeline/map_units.c; issue 13 "peak
# memory stays flat as the area grows"):
#   1. flat: a 300 m `isohyp demo` survey (2 points per m²) and a 600 m one made of 2 x 2
#      copies of it (tests/map/las_tile.py), mapped with --map-unit 250 (4 and 9 units).
#      The 600 m map's peak RSS (/usr/bin/time -v) must be within 10 % + 8 MiB of the
#      300 m map's (one unit's extent is the same 365 m square of data in both), and below
#      the in-memory map of the same 600 m (--map-unit none), whose rasters grow with the
#      area (about 90 bytes a m², bench/bench_map_area.sh); templates on, so the units'
#      template GeoTIFFs and the merge's mosaics of them (streamed through GDAL's block
#      cache, src/cluster/merge_rasters.c) are in the peaks;
#   2. seamless, as the one-machine map: the 300 m survey in 4 units (--geojson .gpkg)
#      against its in-memory map, by tests/cluster/check_merge.py "run", the tolerances
#      of the Slurm end-to-end test (contour count and length per level and area per
#      vegetation code within 0.5 %, no loose contour end on an interior unit edge), on
#      the plan `isohyp plan` makes of the same options (the same grid); water (301)
#      apart, within 3 % (a lake without returns on a unit edge is judged per unit);
#   3. unchanged where small: with the default map-unit (1000 m) the 300 m map is the
#      in-memory one byte for byte, and a map in units leaves no folder of units behind.
# Polylines (--bezier-error 0), as tests/cluster/test_slurm_e2e.sh (a cut piece's Bézier fit
# is not the whole line's).
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
for t in /usr/bin/time ogr2ogr python3; do
  command -v "$t" >/dev/null || { fail "$t is missing (Debian packages time, gdal-bin, python3)"; finish; }
done
cd "$TMP"
check "$ISOHYP" demo -o demo --size 300 --density 2 >/dev/null
check python3 "$HERE/las_tile.py" demo/demo.las big.las 2 300
OPTS=(--declination 0 --res 0.5 --bezier-error 0 --threads 2)
peak() { # NAME ARGS...: runs isohyp map, prints its peak RSS in KiB
  local name=$1
  shift
  /usr/bin/time -v -o "$name.time" "$ISOHYP" map "$@" "${OPTS[@]}" >"$name.log" 2>&1 ||
    { cat "$name.log" >&2; fail "isohyp map $name"; echo 0; return; }
  awk -F': ' '/Maximum resident set size/ {print $2}' "$name.time"
}
# ---- 1. flat ------------------------------------------------------------------------------
a=$(peak u300 demo/demo.las -o u300.omap --geojson u300.gpkg --map-unit 250)
b=$(peak u600 big.las -o u600.omap --map-unit 250)
c=$(peak m600 big.las -o m600.omap --map-unit none)
echo "peak RSS: 300 m in units $((a / 1024)) MiB, 600 m in units $((b / 1024)) MiB, 600 m in memory $((c / 1024)) MiB"
check grep -q "mapped in 4 work units of 250 m" u300.log
check grep -q "mapped in 9 work units of 250 m" u600.log
check grep -q "4 templates" u600.log # the merge's mosaics, in the peak above
check python3 -c "import sys; a, b = int(sys.argv[1]), int(sys.argv[2]); sys.exit(0 if a > 0 and b <= 1.10 * a + 8192 else 1)" "$a" "$b"
check python3 -c "import sys; b, c = int(sys.argv[1]), int(sys.argv[2]); sys.exit(0 if b > 0 and c > b else 1)" "$b" "$c"
check test -s u600.omap
check test -z "$(find . -name '.*.units-*')"
# ---- 2. seamless, as the one-machine map -------------------------------------------------
mkdir plan
check "$ISOHYP" plan demo/demo.las -o plan/PLAN.json --unit 250 "${OPTS[@]}" >/dev/null
w=$(peak m300 demo/demo.las -o m300.omap --geojson m300.gpkg --map-unit none)
check test "$w" -gt 0
csv() { ogr2ogr -f CSV "$2" "$1" -dialect SQLite -sql \
  "SELECT code, level, ST_GeometryType(geom) AS t, ST_Length(geom) AS len, ST_Area(geom) AS area, ST_AsText(geom) AS wkt FROM map"; }
csv m300.gpkg whole.csv
csv u300.gpkg merged.csv
# water (301) apart: a lake without returns is judged per unit (src/water/wat_gaps.c sees
# only its unit's extent: a known limit of units, not fixed here), and the demo's lake lies on a
# unit edge; its area is checked within 3 % instead, everything else as the Slurm test
python3 - whole.csv merged.csv <<'PY'
import csv, sys
csv.field_size_limit(1 << 30)
water = []
for name in sys.argv[1:]:
    rows = list(csv.DictReader(open(name)))
    water.append(sum(float(r["area"] or 0) for r in rows if r["code"] == "301"))
    with open(name, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=rows[0].keys())
        w.writeheader()
        w.writerows(r for r in rows if r["code"] != "301")
print("water 301: one machine %.1f m², in units %.1f m²" % tuple(water))
sys.exit(0 if water[0] > 0 and abs(water[1] - water[0]) <= 0.03 * water[0] else 1)
PY
check test $? -eq 0
check python3 "$HERE/../cluster/check_merge.py" plan/PLAN.json whole.csv merged.csv run
# ---- 3. unchanged where small --------------------------------------------------------------
check "$ISOHYP" map demo/demo.las -o d300.omap "${OPTS[@]}" >d300.log 2>&1
# (the maps link their templates by their own names: d300.hillshade.tif, m300.hillshade.tif)
check cmp -s <(sed 's/d300\./m300./g' d300.omap) m300.omap
finish
