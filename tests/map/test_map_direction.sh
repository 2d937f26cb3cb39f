#!/usr/bin/env bash
# tests/map/test_map_direction.sh: the map's own GeoJSON / GeoPackage declares its contours'
# direction (field "higher": "right" on every 101, 102 and 103 line, closed ones written as
# polygons included; include/isohyp/contour.h IH_CONTOUR_HIGHER_FIELD), as `isohyp
# contours` does, and the declaration holds:
#   - independently: tests/map/contour_direction.py samples the DEM (GDAL, numpy) a quarter
#     pixel right and left of every segment's midpoint: the declared higher side is the
#     higher one on >= 99 % of the segments away from flats; a copy that declares every
#     line "left" fails that check (the check can fail) and `isohyp score` reverses all;
#   - `isohyp score --json`: read.declared = read.features > 0, and the score S equals that
#     of the same lines without the field, oriented by the DEM (nothing reversed then);
#   - the same for a map in work units (--map-unit 250 of a 300 m demo survey: the merge's
#     GeoPackage, its joined lines), and for `isohyp merge --polygon` of the same plan run
#     with `isohyp run` (lines cut by GEOS at the polygon keep their direction);
#   - the units' outputs stay byte-identical between two runs.
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
PY=/usr/bin/python3
need_tool ogr2ogr "$PY"
need_python "python3-gdal or python3-numpy" 'from osgeo import gdal, ogr; import numpy'
cd "$TMP"
check "$ISOHYP" demo -o demo --size 300 --density 2 >/dev/null
OPTS=(--declination 0 --res 0.5 --interval 2 --form-lines --templates=off --threads 2)
# score FILE: one line "S declared features reversed"
score() { "$ISOHYP" score m.tif "$1" --interval 2 --json |
  "$PY" -c 'import json, sys; d = json.load(sys.stdin); r = d["read"]; print(d["S"], r["declared"], r["features"], r["reversed"])'; }
judge() { # NAME FILE: the independent check and the score with / without the field
  local name=$1 f=$2
  "$PY" "$HERE/contour_direction.py" m.tif "$f" > "$name.dir" || { cat "$name.dir"; fail "$name: direction check"; }
  cat "$name.dir"
  ogr2ogr -f GPKG "$name.plain.gpkg" "$f" -select code,level,angle_deg
  ogr2ogr -f GeoJSON "$name.left.geojson" "$f"
  sed -i 's/"higher": "right"/"higher": "left"/g' "$name.left.geojson"
  if "$PY" "$HERE/contour_direction.py" m.tif "$name.left.geojson" > "$name.left.dir"; then fail "$name: all-left passes"; else pass; fi
  local a b c
  a=$(score "$f") b=$(score "$name.plain.gpkg") c=$(score "$name.left.geojson")
  echo "$name: score declared: $a; oriented by the DEM: $b; declared left: $c"
  "$PY" - "$a" "$b" "$c" <<'PY'
import sys
(sa, da, fa, ra), (sb, db, fb, rb), (sc, dc, fc, rc) = [[float(v) for v in s.split()] for s in sys.argv[1:]]
ok = fa > 0 and da == fa and ra == 0 and db == 0 and fb == fa and rb == 0 and abs(sa - sb) <= 1e-12 * abs(sb)
ok = ok and dc == fc == fa and rc == fa
sys.exit(0 if ok else 1)
PY
  check test $? -eq 0
}
# ---- the in-memory map ------------------------------------------------------------------
check "$ISOHYP" map demo/demo.las -o m.omap --geojson m.geojson --dem m.tif --map-unit none "${OPTS[@]}" >m.log 2>&1
judge memory m.geojson
# closed contours are polygons there, and they declare too
n=$(ogrinfo -q -ro -dialect SQLite -sql "SELECT count(*) AS n FROM map WHERE code IN ('101','102','103') AND ST_GeometryType(geometry) = 'POLYGON' AND higher = 'right'" m.geojson | awk '/n \(Integer\)/ {print $4}')
echo "closed contours as polygons, declared: $n"
check test "${n:-0}" -gt 0
# ---- a map in work units, and isohyp merge of the same plan with a polygon --------------
check "$ISOHYP" map demo/demo.las -o u.omap --geojson u.gpkg --map-unit 250 "${OPTS[@]}" >u.log 2>&1
check grep -q "mapped in 4 work units of 250 m" u.log
judge units u.gpkg
mkdir plan
check "$ISOHYP" plan demo/demo.las -o plan/PLAN.json --unit 250 "${OPTS[@]}" >/dev/null
for id in 0 1 2 3; do check "$ISOHYP" run plan/PLAN.json --unit "$id" --threads 2 >/dev/null 2>&1; done
cp -r plan plan2 && rm -rf plan2/units
for id in 0 1 2 3; do check "$ISOHYP" run plan2/PLAN.json --unit "$id" --threads 2 >/dev/null 2>&1; done
for id in $(cd plan/units && ls); do check cmp -s "plan/units/$id/objects.gpkg" "plan2/units/$id/objects.gpkg"; done
read -r x0 y0 x1 y1 < <(ogrinfo -ro -so u.gpkg map | awk -F'[(), -]+' '/Extent/ {print $2, $3, $4, $5}')
"$PY" - "$x0" "$y0" "$x1" "$y1" > clip.geojson <<'PY'
import json, sys
x0, y0, x1, y1 = map(float, sys.argv[1:])
cx, cy, r = 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.35 * min(x1 - x0, y1 - y0)
ring = [[cx - r, cy - r], [cx + r, cy - 0.5 * r], [cx + 0.6 * r, cy + r], [cx - 0.8 * r, cy + 0.7 * r], [cx - r, cy - r]]
print(json.dumps({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
                  "geometry": {"type": "Polygon", "coordinates": [ring]}}]}))
PY
check "$ISOHYP" merge plan/PLAN.json -o clip.gpkg --polygon clip.geojson --declination 0 >clip.log 2>&1
judge clip clip.gpkg
finish
