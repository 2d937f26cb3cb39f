#!/usr/bin/env bash
# tests/map/test_map_memory.sh: the map's memory per DEM cell (issue 12, item 7). A 2000²
# synthetic 0.5 m DEM (1 km², EPSG:3006, a text grid through gdal_translate) is mapped with
# the default method (smooth); its peak RSS must stay below 48 bytes a cell (183 MiB).
# Before, the whole-DEM smoothing's scratch (about 100 bytes a cell) made it about 125 bytes
# a cell (490 MiB); now the smoothing runs in 512² blocks (a bounded working set) and the
# run holds the DEM mosaic and the method's result (bench/bench_map_memory.sh: 37 bytes a
# cell here, 15 at 4 km²). Run under a 3 GiB address-space limit and a timeout.
. "$(dirname "$0")/../lib.sh"
command -v gdal_translate >/dev/null || { echo "SKIP: gdal_translate is missing" >&2; exit 77; }
n=2000
python3 - "$n" >"$TMP/g.asc" <<'PY'
import math, sys
n = int(sys.argv[1])
print("ncols %d\nnrows %d\nxllcorner 400000\nyllcorner 6500000\ncellsize 0.5" % (n, n))
for j in range(n):
    y = j * 0.5
    print(" ".join("%.2f" % (300 + 60 * math.sin(i * 0.5 / 400) * math.cos(y / 530) +
                             25 * math.sin(i * 0.5 / 97 + y / 150) + 8 * math.sin(i * 0.5 / 23))
                   for i in range(n)))
PY
gdal_translate -q -a_srs EPSG:3006 -ot Float32 -co TILED=YES -co COMPRESS=DEFLATE "$TMP/g.asc" "$TMP/d.tif"
check test -s "$TMP/d.tif"
peak=$(python3 - "$ISOHYP" map "$TMP/d.tif" --declination 0 -o "$TMP/m.omap" <<'PY'
import resource, subprocess, sys
def lim(): resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
try:
    r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       preexec_fn=lim, timeout=120)
    rc = r.returncode
except subprocess.TimeoutExpired:
    rc = -1
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if rc == 0 else -1)
PY
)
echo "map of a ${n}² DEM: peak RSS $((peak / 1024)) MiB, $((peak * 1024 / (n * n))) bytes a cell"
check [ "$peak" -gt 0 ]
check test -s "$TMP/m.omap"
check [ $((peak * 1024)) -lt $((48 * n * n)) ]
finish
