#!/usr/bin/env bash
# tests/cluster/test_unit_memory.sh: a unit's peak memory does not grow with the size of
# its input file beyond the unit (issue 14, "peak memory per unit is flat"). A 600 m
# `isohyp demo` survey (2 points per m²), and a 1200 m file made of it and three copies
# shifted by 600 m east and/or north (one LAS file, 4 times the points, written from the
# demo's records by tests/map/las_tile.py). The same 100 m unit, [500200, 500300] ×
# [6400200, 6400300], whose DEM gathers points only from the first copy, is run from a
# plan of each file (--res 0.5 fixed, so that both have the same DEM cells): its peak RSS
# (/usr/bin/time -v, and unit.json's peak_rss_kib) from the large file must be within
# 10 % + 4 MiB of the one from the small file, and its objects.gpkg and surface.tif the
# same bytes (the unit sees the same points). Before the reader's box filter
# (ih_las_restrict) the DEM binned every point of the file and the large file's unit
# needed ~4 times the point memory.
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
command -v /usr/bin/time >/dev/null || { fail "/usr/bin/time is missing (Debian package time)"; finish; }
cd "$TMP"
check "$ISOHYP" demo -o demo --size 600 --density 2 >/dev/null
check python3 "$HERE/../map/las_tile.py" demo/demo.las big.las 2 600
mkdir small large
check "$ISOHYP" plan demo/demo.las -o small/PLAN.json --unit 100 --res 0.5 --declination 0 >/dev/null
check "$ISOHYP" plan big.las -o large/PLAN.json --unit 100 --res 0.5 --declination 0 >/dev/null
unit_of() { python3 -c "
import json, sys
p = json.load(open(sys.argv[1]))
print([u['id'] for u in p['units'] if u['core'][:2] == [500200, 6400200]][0])" "$1"; }
rss() { # PLAN: runs the unit, prints /usr/bin/time's maximum resident set size (KiB)
  /usr/bin/time -v -o "$1.time" "$ISOHYP" run "$1" --unit "$(unit_of "$1")" --threads 1 >"$1.log" 2>&1 ||
    { cat "$1.log" >&2; fail "isohyp run $1"; echo 0; return; }
  awk -F': ' '/Maximum resident set size/ {print $2}' "$1.time"
}
a=$(rss small/PLAN.json)
b=$(rss large/PLAN.json)
echo "peak RSS of the unit: from the 600 m file $a KiB, from the 1200 m file (4 x the points) $b KiB"
check python3 -c "import sys; a, b = int(sys.argv[1]), int(sys.argv[2]); sys.exit(0 if a > 0 and b <= 1.10 * a + 4096 else 1)" "$a" "$b"
# the unit's own measurement says the same
ja=$(python3 -c "import json,glob; print(json.load(open(glob.glob('small/units/*/unit.json')[0]))['peak_rss_kib'])")
jb=$(python3 -c "import json,glob; print(json.load(open(glob.glob('large/units/*/unit.json')[0]))['peak_rss_kib'])")
echo "unit.json peak_rss_kib: $ja and $jb"
check python3 -c "import sys; a, b = int(sys.argv[1]), int(sys.argv[2]); sys.exit(0 if a > 0 and b <= 1.10 * a + 4096 else 1)" "$ja" "$jb"
for f in objects.gpkg surface.tif; do
  check cmp -s small/units/5002_64002/$f large/units/5002_64002/$f
done
finish
