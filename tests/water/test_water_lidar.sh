#!/usr/bin/env bash
# tests/water/test_water_lidar.sh: water (ISOM 301) from the class 9 returns of real lidar
# (../shared/data/lidar: lasR_Topography.las and lasrs_32-1-472-150-76.laz). For each,
# `isohyp map` must write at least one 301 area in its GeoJSON, no vertex of a contour,
# index contour or form line (101-103) inside a 301 area (point in polygon with holes,
# by ray casting in Python, independent of the GEOS/GDAL the stage uses), and the .omap
# must open in OpenOrienteering Mapper 0.9.5 without a warning (check_omap.sh). The
# control: with --water=off, lasR_Topography.las has contour vertices inside the same
# areas (so the check can fail). Skips without Mapper unless CI=true.
. "$(dirname "$0")/../lib.sh"
export WATER_PY="$(cd "$(dirname "$0")" && pwd)" # tests/water/geojson_water.py
need_mapper import /usr/bin/python3
water() { # "AREAS CONTOUR_VERTICES_INSIDE": the 301 areas of $1, the contours of ${2:-$1}
  /usr/bin/python3 - "$@" <<'PY'
import sys, os; sys.path.insert(0, os.environ["WATER_PY"])
from geojson_water import *
polys = [f['geometry']['coordinates'] for f in features(sys.argv[1]) if f['properties']['code'] == '301']
n_in = contour_vertices_in(features(sys.argv[-1]), polys)
print(len(polys), n_in)
PY
}
for f in lasR_Topography.las lasrs_32-1-472-150-76.laz; do
  "$ISOHYP" map "$SHARED/data/lidar/$f" -o "$TMP/$f.omap" --geojson "$TMP/$f.geojson" >"$TMP/out" 2>"$TMP/err"
  rc=$?
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || { cat "$TMP/err" >&2; continue; }
  read -r n inside < <(water "$TMP/$f.geojson")
  echo "$f: $n water areas, $inside contour vertices inside them"
  check [ "$n" -ge 1 ]
  check [ "$inside" -eq 0 ]
  bash "$TOOLS/check_omap.sh" "$TMP/$f.omap" "$TMP/$f.png" >"$TMP/mapper" 2>&1
  rc=$?
  [ $rc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$TMP/$f.omap" "$TMP/$f.png" >"$TMP/mapper" 2>&1; rc=$?; }
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || cat "$TMP/mapper" >&2
done
f=lasR_Topography.las
"$ISOHYP" map "$SHARED/data/lidar/$f" --water=off -o "$TMP/off.omap" --geojson "$TMP/off.geojson" >/dev/null 2>&1
check [ $? -eq 0 ]
read -r n inside < <(water "$TMP/$f.geojson" "$TMP/off.geojson")
echo "$f --water=off: $inside contour vertices inside the water areas"
check [ "$inside" -ge 1 ]
finish
