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
export WATER_PY="$(cd "$(dirname "$0")" && pwd)" # tests/water/geojson_water.py
need_mapper import /usr/bin/python3
areas() { # "AREA301 AREA302 N302 CONTOUR_VERTICES_IN_302" of the GeoJSON $1 (m²)
  /usr/bin/python3 - "$1" <<'PY'
import sys, os; sys.path.insert(0, os.environ["WATER_PY"])
from geojson_water import *
feats = features(sys.argv[1])
a = {c: sum(poly_area(r) for r in polygons(feats, c)) for c in ('301', '302')}
p302 = polygons(feats, '302')
n_in = contour_vertices_in(feats, p302)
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
