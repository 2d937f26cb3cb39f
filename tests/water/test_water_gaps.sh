#!/usr/bin/env bash
# tests/water/test_water_gaps.sh: lakes without returns (src/water/wat_gaps.c) on real
# lidar, through `isohyp map`:
#   - ../shared/data/lidar/lastools_lake.laz (a mountain lake with an area of about
#     18,500 m² without returns, MANIFEST.tsv; no CRS record, EPSG:26913 as the manifest
#     guesses): at least one lake without returns, the 301 areas together at least
#     15,000 m² (the class 9 returns alone give about 5,000 m²; --water-lakes=off is the
#     control), and no contour, index contour or form line vertex inside a 301 area
#     (ray casting in Python, independent of the GEOS/GDAL the stage uses);
#   - data gaps that are not lakes give none: ign_lidarhd_tile_thinned.laz as it is;
#     its ground points kept in two 100 m strips along its south and north edges only
#     (tests/dem/thin_las.py --strips, issue 16's tile: one large gap between the strips);
#     and lidaRtRee_chablais_steep.laz with every return inside a 30 m x 30 m box in the
#     middle of its steep slope removed (thin_las.py --gap): an enclosed gap that the
#     stage must see and judge not level ("gaps not level" >= 1), not a lake.
. "$(dirname "$0")/../lib.sh"
export WATER_PY="$(cd "$(dirname "$0")" && pwd)" # tests/water/geojson_water.py
need_shared
D=$SHARED/data/lidar
THIN=$(dirname "$0")/../dem/thin_las.py
need_tool python3
# (the map prints its lakes line only when it found a lake or a gap it left out)
lakes() { x=$(sed -n 's/.*: \([0-9]*\) lakes without returns.*/\1/p' "$1" | head -1); echo "${x:-0}"; }
notlevel() { x=$(sed -n 's/.* \([0-9]*\) enclosed gaps without returns not level.*/\1/p' "$1" | head -1); echo "${x:-0}"; }
water() { # "AREA_M2 CONTOUR_VERTICES_INSIDE" of a GeoJSON in metres
  python3 - "$1" <<'PY'
import sys, os; sys.path.insert(0, os.environ["WATER_PY"])
from geojson_water import *
feats = features(sys.argv[1])
polys = [f['geometry']['coordinates'] for f in feats if f['properties']['code'] == '301']
a = sum(poly_area(p) for p in polys)
n_in = contour_vertices_in(feats, polys)
print(int(a), n_in)
PY
}

# the lake
"$ISOHYP" map "$D/lastools_lake.laz" --crs EPSG:26913 --vegetation=off -o "$TMP/lake.omap" \
  --geojson "$TMP/lake.geojson" >"$TMP/lake.out" 2>&1
check [ $? -eq 0 ]
n=$(lakes "$TMP/lake.out")
read -r a inside < <(water "$TMP/lake.geojson")
echo "lastools_lake: $n lakes without returns, 301 $a m², $inside contour vertices inside"
grep "lakes without returns" "$TMP/lake.out"
check [ "$n" -ge 1 ]
check [ "$a" -ge 15000 ]
check [ "$inside" -eq 0 ]
"$ISOHYP" map "$D/lastools_lake.laz" --crs EPSG:26913 --vegetation=off --water-lakes=off \
  -o "$TMP/lake0.omap" --geojson "$TMP/lake0.geojson" >/dev/null 2>&1
check [ $? -eq 0 ]
read -r a0 _ < <(water "$TMP/lake0.geojson")
echo "lastools_lake --water-lakes=off: 301 $a0 m² (class 9 alone)"
check [ "$a0" -lt 15000 ]

# gaps that are not lakes
"$ISOHYP" map "$D/ign_lidarhd_tile_thinned.laz" --vegetation=off -o "$TMP/ign.omap" >"$TMP/ign.out" 2>&1
check [ $? -eq 0 ]
echo "ign_lidarhd_tile_thinned: $(lakes "$TMP/ign.out") lakes, $(notlevel "$TMP/ign.out") gaps not level"
check [ "$(lakes "$TMP/ign.out")" = 0 ]

"$ISOHYP" points "$D/ign_lidarhd_tile_thinned.laz" --class 2 >"$TMP/ign.txt"
check [ $? -eq 0 ]
python3 "$THIN" "$TMP/strips.las" --keep 1 --strips 100 <"$TMP/ign.txt" >/dev/null
check [ $? -eq 0 ]
"$ISOHYP" map "$TMP/strips.las" --crs EPSG:2154 --vegetation=off -o "$TMP/strips.omap" >"$TMP/strips.out" 2>&1
check [ $? -eq 0 ]
echo "ign strips: $(lakes "$TMP/strips.out") lakes, $(notlevel "$TMP/strips.out") gaps not level"
check [ "$(lakes "$TMP/strips.out")" = 0 ]

"$ISOHYP" points "$D/lidaRtRee_chablais_steep.laz" >"$TMP/steep.txt"
check [ $? -eq 0 ]
python3 "$THIN" "$TMP/steep.las" --keep 1 --gap 974352,6581646,974382,6581676 <"$TMP/steep.txt" >/dev/null
check [ $? -eq 0 ]
"$ISOHYP" map "$TMP/steep.las" --crs EPSG:2154 --vegetation=off -o "$TMP/steep.omap" >"$TMP/steep.out" 2>&1
check [ $? -eq 0 ]
echo "chablais with a 30 m gap: $(lakes "$TMP/steep.out") lakes, $(notlevel "$TMP/steep.out") gaps not level"
check [ "$(lakes "$TMP/steep.out")" = 0 ]
check [ "$(notlevel "$TMP/steep.out")" -ge 1 ]
finish
