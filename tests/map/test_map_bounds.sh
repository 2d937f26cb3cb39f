#!/usr/bin/env bash
# tests/map/test_map_bounds.sh: bounded work for every accepted value (issue 12, item 6),
# on synthetic DEMs written here (a text grid through gdal_translate, EPSG:3006, 0.5 m):
#  - `score --interval 0.0001` on a 300² DEM of 50 m relief (494 000 levels; before it ran
#    past 60 s and 9.5 GB) and `contours --interval 0.1` on one of 1000 m relief (10 000
#    levels) are refused at once as usage errors (exit 2), the message stating the levels,
#    the limit (5000) and the interval that would work;
#  - `map --memory 10` is refused (exit 2) with the estimate and the budget;
#  - `map --res 0.1` works (before: "overlap 14 m + margin 10 m must be under half a tile");
#  - a 100000 x 1 DEM maps in under 200 MiB (before: 2.8 GB and 10 s, padded to tiles).
# Every command runs under `ulimit -v` (3 GiB) and a timeout, so that a regression fails
# instead of exploding.
. "$(dirname "$0")/../lib.sh"
command -v gdal_translate >/dev/null || { echo "SKIP: gdal_translate is missing" >&2; exit 77; }
grid() { # OUT.tif NX NY RELIEF: a text grid of hills, through gdal_translate
  python3 - "$2" "$3" "$4" >"$TMP/g.asc" <<'PY'
import math, sys
nx, ny, relief = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
print("ncols %d\nnrows %d\nxllcorner 400000\nyllcorner 6500000\ncellsize 0.5" % (nx, ny))
for j in range(ny):
    print(" ".join("%.3f" % (300 + relief * (0.5 + 0.25 * math.sin(i / 37.0) + 0.25 * math.cos(j / 53.0)))
                   for i in range(nx)))
PY
  gdal_translate -q -a_srs EPSG:3006 -ot Float32 "$TMP/g.asc" "$1"
}
run() { # EXPECTED_RC LOG CMD...: run bounded, check the exit status
  local want=$1 log=$2; shift 2
  ( ulimit -v 3145728; timeout 60 "$@" ) >"$log" 2>&1
  local rc=$?
  [ "$rc" -eq "$want" ] || { echo "exit $rc, wanted $want: $*" >&2; cat "$log" >&2; return 1; }
}
grid "$TMP/d300.tif" 300 300 50
grid "$TMP/tall.tif" 300 300 1000
check run 2 "$TMP/s.log" "$ISOHYP" score "$TMP/d300.tif" --interval 0.0001
check grep -q "contour levels.*at most 5000.*choose an interval of at least" "$TMP/s.log"
check run 2 "$TMP/c.log" "$ISOHYP" contours "$TMP/tall.tif" --interval 0.1 -o "$TMP/c.geojson"
check grep -q "interval 0.1 gives [0-9]* contour levels.*at most 5000" "$TMP/c.log"
check test ! -e "$TMP/c.geojson"
check run 2 "$TMP/m.log" "$ISOHYP" map "$TMP/d300.tif" --memory 10 --declination 0 -o "$TMP/m.omap"
check grep -q "the map needs about .* MiB .* over the memory budget of 10 MiB" "$TMP/m.log"
check run 0 "$TMP/r.log" "$ISOHYP" map "$TMP/d300.tif" --res 0.1 --declination 0 -o "$TMP/r.omap"
check test -s "$TMP/r.omap"
# a thin raster costs its cells
grid "$TMP/thin.tif" 100000 1 20
peak=$(python3 - "$ISOHYP" map "$TMP/thin.tif" --declination 0 -o "$TMP/t.omap" <<'PY'
import resource, subprocess, sys
def lim(): resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
try:
    r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       preexec_fn=lim, timeout=60)
    rc = r.returncode
except subprocess.TimeoutExpired:
    rc = -1
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if rc == 0 else -1)
PY
)
echo "100000 x 1 DEM: peak RSS $((peak / 1024)) MiB"
check [ "$peak" -gt 0 ]
check [ "$peak" -lt $((200 * 1024)) ]
finish
