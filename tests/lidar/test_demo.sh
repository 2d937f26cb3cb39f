# tests/lidar/test_demo.sh: `isohyp demo` and the LAS files isohyp writes.
# 1. The default run exits 0, leaves exactly DIR/demo.las, names it, then prints what
#    `isohyp info` prints for it; the file has ground (2), water (9), vegetation and the
#    planted buildings (6); the map's picture has the size that 600 dpi at 1:15000 gives
#    (its pixels: tests/unit/test_map_png.c).
# 2. Same seed, same file (creation date bytes aside); another seed, another file.
# 3. Failures exit 1 and leave nothing: a missing parent, a folder in the way of the
#    target, a write that fails part-way (file size limit), SIGTERM part-way, a
#    read-only folder (not as root, who may write anyway). Usage errors exit 2.
# 4. An independent reader (../shared/tools/lasinfo.py, las2txt.py, Python stdlib):
#    the header's count, points by return and bounds equal what it counts and finds in
#    the records, the GeoKeys are EPSG:3006 in metres with RH2000, and its text dump
#    is byte-identical to `isohyp points`.
. "$(dirname "$0")/../lib.sh"

# 1. default run
t0=$(date +%s%N)
"$ISOHYP" demo -o "$TMP/d" >"$TMP/out" 2>"$TMP/err"; rc=$?
t1=$(date +%s%N)
echo "isohyp demo (default, 400 m, 10 pts/m2): $(( (t1 - t0) / 1000000 )) ms"
check [ "$rc" -eq 0 ]
check [ -f "$TMP/d/demo.las" ]
check [ "$(ls -A "$TMP/d" | tr '\n' ' ')" = "demo.canopy.tif demo.hillshade.tif demo.las demo.omap demo.png demo.slope.tif demo.vegdensity.tif " ] # the map and its templates
check grep -q "$TMP/d/demo.omap: 1:15000, EPSG:3006" "$TMP/out"
check grep -q "wrote $TMP/d/demo.las" "$TMP/out"
"$ISOHYP" info "$TMP/d/demo.las" >"$TMP/info"
check [ "$(tail -n +3 "$TMP/out" | head -n "$(wc -l < "$TMP/info")")" = "$(cat "$TMP/info")" ]
"$ISOHYP" info --json "$TMP/d/demo.las" >"$TMP/info.json"
check python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
c = {int(k): v for k, v in d["classes"].items()}
area = 400.0 * 400.0
ok = d["version"] == "1.2" and d["point_format"] == 1 and c.get(2, 0) > 0 and c.get(9, 0) > 0 \
     and sum(c.get(k, 0) for k in (3, 4, 5)) > 0 and 8 <= d["points"] / area <= 12 \
     and 0.3 <= c[2] / d["points"] <= 0.5 and set(c) <= {2, 3, 4, 5, 6, 9} and c.get(6, 0) > 0
sys.exit(0 if ok else 1)' "$TMP/info.json"
# the picture of the whole map: 400 m at 600 dpi of 1:15000 is ceil(400 / 15000 / 0.0254 x 600)
# = 630 pixels a side, and its pHYs says 600 dpi (23622 pixels a metre)
check python3 -c '
import struct, sys
d = open(sys.argv[1], "rb").read(80)
w, h = struct.unpack(">II", d[16:24])
k = d.find(b"pHYs")
px, py, unit = struct.unpack(">IIB", d[k + 4:k + 13])
sys.exit(0 if (w, h) == (630, 630) and k > 0 and px == py == 23622 and unit == 1 else 1)' "$TMP/d/demo.png"
rm -rf "$TMP/d"

# 2. determinism
for s in a:5 b:5 c:6; do
  "$ISOHYP" demo -o "$TMP/${s%:*}" --seed "${s#*:}" --size 120 --density 4 >/dev/null
done
same() { cmp -s <(head -c 90 "$1") <(head -c 90 "$2") && cmp -s <(tail -c +95 "$1") <(tail -c +95 "$2"); }
check same "$TMP/a/demo.las" "$TMP/b/demo.las"
check test -n "$(cmp "$TMP/a/demo.las" "$TMP/c/demo.las" 2>&1)"

# 3. failures leave nothing
"$ISOHYP" demo -o "$TMP/missing/sub" --size 50 >/dev/null 2>"$TMP/err"; rc=$?
check [ "$rc" -eq 1 ]
check [ ! -e "$TMP/missing" ]
check grep -q "missing/sub" "$TMP/err"
mkdir -p "$TMP/blocked/demo.las"
"$ISOHYP" demo -o "$TMP/blocked" --size 50 >/dev/null 2>"$TMP/err"; rc=$?
check [ "$rc" -eq 1 ]
check [ "$(ls -A "$TMP/blocked")" = demo.las ]
check [ -d "$TMP/blocked/demo.las" ]
(trap '' XFSZ; ulimit -f 100; "$ISOHYP" demo -o "$TMP/full" --size 200 --density 5 >/dev/null 2>"$TMP/err"); rc=$?
check [ "$rc" -eq 1 ]
check [ ! -e "$TMP/full" ]
check grep -q "writing failed" "$TMP/err"
if [ "$(id -u)" != 0 ]; then
  mkdir "$TMP/ro"; chmod 555 "$TMP/ro"
  "$ISOHYP" demo -o "$TMP/ro" --size 50 >/dev/null 2>&1; rc=$?
  check [ "$rc" -eq 1 ]
  check [ -z "$(ls -A "$TMP/ro")" ]
  chmod 755 "$TMP/ro"
else
  echo "note: running as root: the read-only folder case is not tested"
fi
"$ISOHYP" demo -o "$TMP/int" --size 2000 >/dev/null 2>&1 &
sleep 0.5; kill -TERM $! 2>/dev/null; wait $!; rc=$?
check [ "$rc" -ne 0 ]
check [ -z "$(ls -A "$TMP/int" 2>/dev/null)" ]
"$ISOHYP" demo --density 0 -o "$TMP/u" >/dev/null 2>&1; check [ $? -eq 2 ]
"$ISOHYP" demo extra >/dev/null 2>&1; check [ $? -eq 2 ]
"$ISOHYP" demo --size 10 >/dev/null 2>&1; check [ $? -eq 2 ]
"$ISOHYP" demo --help >"$TMP/help"; check [ $? -eq 0 ]
check grep -q -- "--density" "$TMP/help"
check [ ! -e "$TMP/u" ]

# 4. an independent reader
need_shared
T=$SHARED/tools
F=$TMP/a/demo.las
python3 "$T/las2txt.py" "$F" >"$TMP/ref.txt"
"$ISOHYP" points "$F" >"$TMP/ours.txt"
check cmp -s "$TMP/ref.txt" "$TMP/ours.txt"
check [ "$(wc -l <"$TMP/ref.txt")" -gt 20000 ]
python3 "$T/lasinfo.py" --json --classes "$F" >"$TMP/li.json"
"$ISOHYP" info --json "$F" >"$TMP/info.json"
check python3 -c '
import json, sys
li = json.load(open(sys.argv[1]))[0]
ours = json.load(open(sys.argv[2]))
lo = [float("inf")] * 3; hi = [float("-inf")] * 3
n = 0
for line in open(sys.argv[3]):
    v = line.split()
    n += 1
    for k in range(3):
        x = float(v[k]); lo[k] = min(lo[k], x); hi[k] = max(hi[k], x)
b = li["bounds"]
rets = [li["return_numbers"].get(str(r), li["return_numbers"].get(r, 0)) for r in range(1, 6)]
gk = li["crs"]["geokeys"]
checks = {
  "version": li["version"] == "1.2" and li["point_format"] == 1 and li["point_record_length"] == 28,
  "count": li["point_count"] == n == ours["points"],
  "by_return": li["points_by_return"] == rets and sum(rets) == n,
  "bounds": [round(b[k], 2) for k in ("minx", "miny", "minz", "maxx", "maxy", "maxz")]
            == [round(x, 2) for x in lo + hi],
  "inside": 500000 <= lo[0] and hi[0] <= 500120 and 6400000 <= lo[1] and hi[1] <= 6400120,
  "classes": {str(k): v for k, v in li["classes"].items()} == ours["classes"],
  "geokeys": gk.get("ProjectedCSType") == 3006 and gk.get("ProjLinearUnits") == 9001
             and gk.get("GTModelType") == 1 and gk.get("VerticalCSType") == 5613,
  "scale": li["scale"] == [0.01, 0.01, 0.01] and li["offset"] == [500000.0, 6400000.0, 0.0],
}
bad = [k for k, v in checks.items() if not v]
print("independent reader: " + ("all agree" if not bad else "differ: " + ", ".join(bad)))
sys.exit(1 if bad else 0)' "$TMP/li.json" "$TMP/info.json" "$TMP/ref.txt"
finish
