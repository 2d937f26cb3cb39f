#!/usr/bin/env bash
# tests/water/test_water_shallow_lidar.sh: shallow water (ISOM 302, src/water/wat_shallow.c) on
# real lidar (../shared/data/lidar) and in OpenOrienteering Mapper:
#   1. the class 9 files lasR_Topography.las and lasrs_32-1-472-150-76.laz: the 301 and 302
#      areas of `isohyp map`'s GeoJSON (shoelace areas with holes, in Python, independent
#      of the GDAL/GEOS the stage uses) are printed; each must keep its water (301 + 302
#      > 0) and, open water as both are (a lake and a fjord's shore with no emergent
#      vegetation in the points: single ground returns at most), have at most a tenth of
#      it as 302; no contour vertex (101-103) inside a 302 area;
#   2. the forest files lasR_bcts_1.laz, lasR_bcts_2.laz and lidR_Megaplot.laz: no 302;
#   3. the demo's reed margin (the map that tests/unit/test_water_shallow.c makes and
#      checks against the planted truth, kept through IH_SHALLOW_OMAP) opens in Mapper
#      0.9.5 without a warning (check_omap.sh), with its 302 areas.
# Skips without Mapper unless CI=true.
. "$(dirname "$0")/../lib.sh"
need_mapper import /usr/bin/python3
areas() { # "AREA301 AREA302 N302 CONTOUR_VERTICES_IN_302" of the GeoJSON $1 (m²)
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
def ring_area(r):
    return abs(sum(r[k][0] * r[k + 1][1] - r[k + 1][0] * r[k][1] for k in range(len(r) - 1))) / 2
def poly_area(rings):
    return ring_area(rings[0]) - sum(ring_area(h) for h in rings[1:])
def inside(x, y, ring):
    c = False
    for k in range(len(ring) - 1):
        (x1, y1), (x2, y2) = ring[k][:2], ring[k + 1][:2]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            c = not c
    return c
feats = json.load(open(sys.argv[1]))['features']
a = {'301': 0.0, '302': 0.0}
p302 = []
for f in feats:
    c, g = f['properties']['code'], f['geometry']
    if c in a and g['type'] == 'Polygon':
        a[c] += poly_area(g['coordinates'])
        if c == '302':
            p302.append(g['coordinates'])
n_in = 0
for f in feats:
    if f['properties']['code'] not in ('101', '102', '103') or not p302:
        continue
    g = f['geometry']
    for part in [g['coordinates']] if g['type'] == 'LineString' else g['coordinates']:
        n_in += sum(any(inside(p[0], p[1], r[0]) and not any(inside(p[0], p[1], h) for h in r[1:])
                        for r in p302) for p in part)
print('%.0f %.0f %d %d' % (a['301'], a['302'], len(p302), n_in))
PY
}
for f in lasR_Topography.las lasrs_32-1-472-150-76.laz lasR_bcts_1.laz lasR_bcts_2.laz lidR_Megaplot.laz; do
  "$ISOHYP" map "$SHARED/data/lidar/$f" -o "$TMP/$f.omap" --geojson "$TMP/$f.geojson" --templates=off \
    >"$TMP/out" 2>"$TMP/err"
  rc=$?
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || { cat "$TMP/err" >&2; continue; }
  read -r a301 a302 n302 inside < <(areas "$TMP/$f.geojson")
  echo "$f: 301 $a301 m², 302 $a302 m² in $n302 areas, $inside contour vertices inside them"
  case $f in
    lasR_bcts_* | lidR_*) check [ "$n302" -eq 0 ] ;;
    *)
      check /usr/bin/python3 -c "import sys; a, b = $a301, $a302; sys.exit(not (a + b > 0 and b <= 0.1 * (a + b)))"
      check [ "$inside" -eq 0 ]
      ;;
  esac
done
IH_SHALLOW_OMAP="$TMP/reeds.omap" "$IH_BUILD/tests/test_water_shallow" >"$TMP/unit" 2>&1
check [ $? -eq 0 ]
grep "302 IoU" "$TMP/unit"
check grep -q 'code="302"' "$TMP/reeds.omap"
bash "$TOOLS/check_omap.sh" "$TMP/reeds.omap" "$TMP/reeds.png" >"$TMP/mapper" 2>&1
rc=$?
[ $rc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$TMP/reeds.omap" "$TMP/reeds.png" >"$TMP/mapper" 2>&1; rc=$?; }
check [ "$rc" -eq 0 ]
[ "$rc" -eq 0 ] || cat "$TMP/mapper" >&2
finish
