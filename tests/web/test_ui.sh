#!/usr/bin/env bash
# tests/web/test_ui.sh: the web app of `isohyp serve` in headless Chromium
# (tests/web/ui_test.mjs), on the shared DTM and lidar files. Where each file's rectangle
# must be comes from GDAL here: `gdalinfo -json` (wgs84Extent) for the DTM, and for the
# lidar files `gdaltransform` of their header corners, read by ../shared/tools/lasinfo.py.
# The map the page generates is opened in OpenOrienteering Mapper
# (../shared/tools/mapper/check_omap.sh, as tests/map/test_map.sh does): it must open
# without a warning. Screenshots of each step go to $IH_BUILD/web-screenshots/.
source "$(dirname "$0")/../lib.sh"
source "$(dirname "$0")/web_lib.sh"
need_shared
need_tool gdalinfo
need_tool gdaltransform
need_tool python3
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
[ -x "$CHROMIUM" ] || need_tool chromium
need_node_modules
LIDAR=$SHARED/data/lidar
# A copy of lazperf_point10.las without its CRS: its CRS records renamed (same size).
python3 - "$LIDAR/lazperf_point10.las" "$TMP/nocrs_point10.las" <<'PY'
import sys
b = bytearray(open(sys.argv[1], 'rb').read())
head = int.from_bytes(b[96:100], 'little')  # offset to the point data: the VLRs are before it
for old, new in ((b'LASF_Projection', b'XXXX_Projection'), (b'liblas\0', b'xxxxxx\0')):
    i = b.find(old, 0, head)
    while i >= 0:
        b[i:i + len(old)] = new
        i = b.find(old, i + 1, head)
open(sys.argv[2], 'wb').write(b)
PY
corners() { # FILE: its 4 header corners (from lasinfo.py) in lon/lat by gdaltransform, as JSON
  local info epsg
  info=$(python3 "$SHARED/tools/lasinfo.py" "$1")
  epsg=$(sed -n "s/.*'ProjectedCSType': \([0-9]*\).*/\1/p" <<<"$info")
  python3 -c '
import ast, sys
b = ast.literal_eval(next(l for l in sys.stdin if l.startswith("bounds")).split(None, 1)[1])
for x, y in ((b["minx"], b["miny"]), (b["maxx"], b["miny"]), (b["maxx"], b["maxy"]), (b["minx"], b["maxy"])):
    print(repr(x), repr(y))' <<<"$info" |
    gdaltransform -s_srs "EPSG:$epsg" -t_srs EPSG:4326 |
    awk 'BEGIN { printf "[" } { printf "%s[%s,%s]", (NR > 1 ? "," : ""), $1, $2 } END { printf "]" }'
}
dtm=$(gdalinfo -json "$SHARED/data/dem/alsroads_j5gr_dtm_north.tif" |
      python3 -c 'import json,sys; print(json.dumps(json.load(sys.stdin)["wgs84Extent"]["coordinates"][0][:4]))')
cat > "$TMP/expected.json" <<JSON
{"dtm": $dtm,
 "lidR_Topography.laz": $(corners "$LIDAR/lidR_Topography.laz"),
 "lazperf_point10.las": $(corners "$LIDAR/lazperf_point10.las"),
 "nocrs": {"path": "$TMP/nocrs_point10.las"}}
JSON
SHOTS=${IH_BUILD:-$TMP}/web-screenshots
CHROMIUM=$CHROMIUM timeout 150 node "$WEB_DIR/ui_test.mjs" "$ISOHYP" "$SHARED" "$TMP" "$SHOTS" "$TMP/expected.json"
rc=$?
# the generated map in Mapper (exit 3 = Mapper too slow to start on a busy machine: once more)
TOOLS=$SHARED/tools/mapper
if [ -f "$TMP/out/ui-map.omap" ] && command -v Mapper >/dev/null && command -v Xvfb >/dev/null; then
  bash "$TOOLS/check_omap.sh" "$TMP/out/ui-map.omap" "$SHOTS/9-mapper.png" 40 > "$TMP/mapper.check" 2>&1; crc=$?
  [ $crc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$TMP/out/ui-map.omap" "$SHOTS/9-mapper.png" 60 > "$TMP/mapper.check" 2>&1; crc=$?; }
  if [ $crc -eq 0 ]; then echo "Mapper opens the generated ui-map.omap cleanly"
  else echo "FAIL: check_omap.sh ui-map.omap: exit $crc" >&2; cat "$TMP/mapper.check" >&2; rc=1; fi
elif [ -f "$TMP/out/ui-map.omap" ]; then
  if [ "${CI:-}" = true ]; then echo "FATAL: Mapper/Xvfb missing and CI=true" >&2; rc=1
  else echo "note: Mapper or Xvfb missing: the generated map was not opened in Mapper" >&2; fi
else
  echo "FAIL: the page wrote no ui-map.omap" >&2; rc=1
fi
echo "screenshots: $SHOTS"
exit $rc
