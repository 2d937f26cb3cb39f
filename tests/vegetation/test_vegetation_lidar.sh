#!/usr/bin/env bash
# tests/vegetation/test_vegetation_lidar.sh: the vegetation layer on real forest lidar
# (../shared/data/lidar: lasR_bcts_1.laz, lasR_bcts_2.laz, and lidR_Megaplot.laz, which is
# height-normalised: its ground is at z = 0). For each file, `isohyp map` must
#   - write vegetation areas: its GeoJSON (every object with its ISOM code) holds areas of
#     at least two of the classes 401-410, and forest classes (405-410) among them;
#   - give an .omap that OpenOrienteering Mapper 0.9.5 opens without a warning
#     (../shared/tools/mapper/check_omap.sh exit 0); the first one is also re-saved by
#     Mapper and must come back with every object unchanged (roundtrip_omap.sh,
#     compare_omap.py).
# And --vegetation=off leaves the areas out. Needs Mapper, Xvfb, xdotool, ImageMagick
# (skips without them, fails under CI=true).
. "$(dirname "$0")/../lib.sh"
need_mapper import /usr/bin/python3
classes() { # the vegetation codes of a GeoJSON and their areas (m²), one "code area" a line
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
areas = {}
for f in json.load(open(sys.argv[1]))['features']:
    c = f['properties']['code']
    if f['geometry']['type'] != 'Polygon' or not ('401' <= c <= '410'):
        continue
    a = 0.0
    for k, ring in enumerate(f['geometry']['coordinates']):
        s = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(ring, ring[1:])) / 2
        a += abs(s) if k == 0 else -abs(s)
    areas[c] = areas.get(c, 0) + a
for c in sorted(areas):
    print(c, round(areas[c]))
PY
}
first=1
for f in lasR_bcts_1.laz lasR_bcts_2.laz lidR_Megaplot.laz; do
  in=$SHARED/data/lidar/$f
  "$ISOHYP" map "$in" -o "$TMP/$f.omap" --geojson "$TMP/$f.geojson" >"$TMP/out" 2>"$TMP/err"
  rc=$?
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || { cat "$TMP/err" >&2; continue; }
  classes "$TMP/$f.geojson" >"$TMP/classes"
  echo "$f: $(tr '\n' ' ' <"$TMP/classes")"
  check [ "$(wc -l <"$TMP/classes")" -ge 2 ]
  check grep -q '^4\(0[5-9]\|10\) ' "$TMP/classes"
  check grep -q "$TMP/$f.omap: vegetation [0-9]* areas" "$TMP/out"
  bash "$TOOLS/check_omap.sh" "$TMP/$f.omap" "$TMP/$f.png" >"$TMP/mapper" 2>&1
  rc=$?
  [ $rc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$TMP/$f.omap" "$TMP/$f.png" >"$TMP/mapper" 2>&1; rc=$?; }
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || cat "$TMP/mapper" >&2
  if [ $first = 1 ]; then
    first=0
    bash "$TOOLS/roundtrip_omap.sh" "$TMP/$f.omap" "$TMP/resaved.omap" >"$TMP/rt" 2>&1
    rc=$?
    [ $rc -eq 3 ] && { bash "$TOOLS/roundtrip_omap.sh" "$TMP/$f.omap" "$TMP/resaved.omap" >"$TMP/rt" 2>&1; rc=$?; }
    check [ "$rc" -eq 0 ]
    if [ "$rc" -eq 0 ]; then
      /usr/bin/python3 "$TOOLS/compare_omap.py" "$TMP/$f.omap" "$TMP/resaved.omap" >"$TMP/cmp" 2>&1
      rc=$?
      check [ "$rc" -eq 0 ]
      [ "$rc" -eq 0 ] || cat "$TMP/cmp" >&2
    else
      cat "$TMP/rt" >&2
    fi
  fi
done
"$ISOHYP" map "$SHARED/data/lidar/lasR_bcts_1.laz" -o "$TMP/off.omap" --geojson "$TMP/off.geojson" --vegetation=off >/dev/null 2>&1
check [ $? -eq 0 ]
check [ -z "$(classes "$TMP/off.geojson")" ]
finish
