# tests/relief/test_cliffs_lidar.sh: the relief stage (include/isohyp/relief.h) on real lidar.
# 1. ign_lidarhd_tile_thinned.laz (a 1 x 1 km IGN LiDAR HD tile with road and rail
#    embankments and quarry edges) gives cliff lines (201/202) in its map and GeoJSON, and
#    north lines (601).
# 2. lidaRtRee_chablais_steep.laz (steep forest in the Chablais Alps, 5500 m²): its ground is
#    steep (slopes to about 37 degrees in the DEM) but even Karttapullautin's basic cliff
#    rule (two ground points of neighbouring 3 m cells that differ by more than cliff1 =
#    1.15 m and by more than 1.15 + 0.85 (d - 1.15), pullauta.pl `makecliffs`, before its
#    limits rise with steepness; computed here in Python on the raw ground points of
#    `isohyp points`, independently of the library) finds fewer than 5 such pairs in
#    it: it has no cliffs, and the map must have no cliff line longer than the minimum
#    either. A uniform steep slope is not a cliff.
# 3. Both maps open in OpenOrienteering Mapper 0.9.5 without a warning and come back
#    unchanged from Mapper's re-save (../shared/tools/mapper).
. "$(dirname "$0")/../lib.sh"
L=$SHARED/data/lidar
need_mapper import /usr/bin/python3

"$ISOHYP" map "$L/ign_lidarhd_tile_thinned.laz" -o "$TMP/ign.omap" --geojson "$TMP/ign.geojson" >"$TMP/ign.out" 2>"$TMP/ign.err"
check [ $? -eq 0 ]
cat "$TMP/ign.out"
check grep -qE "ign.omap: [1-9][0-9]* cliffs" "$TMP/ign.out"
check /usr/bin/python3 -c '
import json, sys, collections
d = json.load(open(sys.argv[1]))
c = collections.Counter(f["properties"]["code"] for f in d["features"])
print({k: c[k] for k in ("201", "202", "601")})
sys.exit(0 if c["201"] + c["202"] > 0 and c["601"] > 0 else 1)' "$TMP/ign.geojson"

"$ISOHYP" map "$L/lidaRtRee_chablais_steep.laz" -o "$TMP/steep.omap" >"$TMP/steep.out" 2>"$TMP/steep.err"
check [ $? -eq 0 ]
cat "$TMP/steep.out"
"$ISOHYP" points "$L/lidaRtRee_chablais_steep.laz" --class 2 >"$TMP/steep.xyz"
check /usr/bin/python3 -c '
import math, sys, collections
g = collections.defaultdict(list)
for l in open(sys.argv[1]):
    x, y, z = map(float, l.split()[:3])
    g[(int(x // 3), int(y // 3))].append((x, y, z))
n = 0
for (i, j), P in g.items():
    T = [q for a in (-1, 0, 1) for b in (-1, 0, 1) for q in g.get((i + a, j + b), [])]
    for p in P:
        for q in T:
            d, t = math.hypot(p[0] - q[0], p[1] - q[1]), p[2] - q[2]
            if d > 0 and t > 1.15 and t > 1.15 + (d - 1.15) * 0.85: n += 1
print("Karttapullautin cliff1 pairs:", n)
sys.exit(0 if n < 5 else 1)' "$TMP/steep.xyz"
check grep -q "steep.omap: 0 cliffs" "$TMP/steep.out"

for m in "$TMP/ign.omap" "$TMP/steep.omap"; do
  b=$(basename "$m" .omap)
  bash "$TOOLS/check_omap.sh" "$m" "$TMP/$b.check.png" 40 > "$TMP/$b.check" 2>&1; crc=$?
  [ $crc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$m" "$TMP/$b.check.png" 60 > "$TMP/$b.check" 2>&1; crc=$?; }
  [ $crc -eq 0 ] && pass || { fail "$b: check_omap.sh exit $crc"; cat "$TMP/$b.check" >&2; }
  bash "$TOOLS/roundtrip_omap.sh" "$m" "$TMP/$b.resaved.omap" > "$TMP/$b.rt" 2>&1; rc=$?
  [ $rc -eq 3 ] && { bash "$TOOLS/roundtrip_omap.sh" "$m" "$TMP/$b.resaved.omap" > "$TMP/$b.rt" 2>&1; rc=$?; }
  if [ $rc -ne 0 ]; then fail "$b: roundtrip_omap.sh exit $rc"; cat "$TMP/$b.rt" >&2; continue; fi
  pass
  /usr/bin/python3 "$TOOLS/compare_omap.py" "$m" "$TMP/$b.resaved.omap" > "$TMP/$b.cmp" 2>&1 \
    && pass || { fail "$b: Mapper changed the map"; cat "$TMP/$b.cmp" >&2; }
done
finish
