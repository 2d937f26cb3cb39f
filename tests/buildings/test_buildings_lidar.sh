#!/usr/bin/env bash
# tests/buildings/test_buildings_lidar.sh: buildings (ISOM 521) from the class 6 returns of
# real lidar (../shared/data/lidar: laspy_file_with_both_wkt_and_geotiff_vlrs.las, a
# 60 x 40 ft piece of a roof in US feet, and pdal_las_with_several_extra_byte_bloc.laz,
# 350 x 370 m in Lambert-93). For each, `isohyp map` must write at least one 521 area in
# its GeoJSON, every corner of every 521 within 3° of a right angle (squared), and the
# .omap must open in OpenOrienteering Mapper 0.9.5 without a warning (check_omap.sh).
# Files without class 6 go to the roof detection (src/buildings/bld_roofs.c), which must
# not take tree crowns for roofs: the forests lasR_bcts_1.laz, lasR_bcts_2.laz and
# lidR_Megaplot.laz, and pdal_autzen_trim.laz (Autzen, Eugene: trees along the river, a
# 69 m x 3.6 m footbridge, no building; an nDSM made with GDAL alone, gdal_grid of the
# ground and of the other returns, shows the same, docs/buildings.md) give none, and each
# run says that it looked for roofs. And the roofs of a file whose producer classified its
# buildings, lastools_fusa.laz with --building-source roofs (its class 6 ignored), must
# cover its class 6 buildings with IoU >= 0.85 (GEOS through OGR's SQLite dialect): the
# producer's classification is the independent reference. Skips without Mapper unless CI=true.
. "$(dirname "$0")/../lib.sh"
need_mapper import /usr/bin/python3
buildings() { # "COUNT WORST_CORNER_DEG" of the 521 areas of a GeoJSON
  /usr/bin/python3 - "$1" <<'PY'
import json, math, sys
n, worst = 0, 0.0
for f in json.load(open(sys.argv[1]))['features']:
    if f['properties']['code'] != '521':
        continue
    n += 1
    r = f['geometry']['coordinates'][0][:-1]
    for k in range(len(r)):
        a, b, c = r[k - 1], r[k], r[(k + 1) % len(r)]
        ux, uy, vx, vy = b[0] - a[0], b[1] - a[1], c[0] - b[0], c[1] - b[1]
        ang = abs(math.degrees(math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)))
        worst = max(worst, abs(ang - 90))
print(n, round(worst, 3))
PY
}
for f in laspy_file_with_both_wkt_and_geotiff_vlrs.las pdal_las_with_several_extra_byte_bloc.laz; do
  "$ISOHYP" map "$SHARED/data/lidar/$f" -o "$TMP/$f.omap" --geojson "$TMP/$f.geojson" >"$TMP/out" 2>"$TMP/err"
  rc=$?
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || { cat "$TMP/err" >&2; continue; }
  read -r n worst < <(buildings "$TMP/$f.geojson")
  echo "$f: $n buildings, worst corner $worst° off square"
  check [ "$n" -ge 1 ]
  check awk -v w="$worst" 'BEGIN { exit !(w < 3) }'
  bash "$TOOLS/check_omap.sh" "$TMP/$f.omap" "$TMP/$f.png" >"$TMP/mapper" 2>&1
  rc=$?
  [ $rc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$TMP/$f.omap" "$TMP/$f.png" >"$TMP/mapper" 2>&1; rc=$?; }
  check [ "$rc" -eq 0 ]
  [ "$rc" -eq 0 ] || cat "$TMP/mapper" >&2
done
# In memory (--map-unit none), so that the run's summary has the stages' notes: a map in
# work units prints the merge's counts only. These runs were in memory before only because
# a --geojson other than .gpkg could not be merged. (pdal_autzen_trim.laz, in feet, is
# mapped in memory anyway: work units need a CRS in metres, src/cluster/plan.c.)
for f in lasR_bcts_1.laz lasR_bcts_2.laz lidR_Megaplot.laz pdal_autzen_trim.laz; do
  crs=()
  [ "$f" = pdal_autzen_trim.laz ] && crs=(--crs EPSG:2994) # its WKT has no EPSG code (MANIFEST.tsv)
  "$ISOHYP" map "$SHARED/data/lidar/$f" "${crs[@]}" -o "$TMP/b.omap" --geojson "$TMP/b.geojson" \
    --vegetation=off --templates=off --map-unit none >"$TMP/out" 2>&1
  check [ $? -eq 0 ]
  read -r n worst < <(buildings "$TMP/b.geojson")
  echo "$f: $n buildings; $(grep -o 'buildings from flat roofs.*' "$TMP/out")"
  check [ "$n" -eq 0 ]
  check grep -q 'buildings from flat roofs .*the input has no class 6' "$TMP/out"
done
# roofs against the producer's class 6
f=lastools_fusa.laz
for src in class6 roofs; do
  "$ISOHYP" map "$SHARED/data/lidar/$f" --building-source $src -o "$TMP/$src.omap" \
    --geojson "$TMP/$src.geojson" --vegetation=off --templates=off >"$TMP/out" 2>&1
  check [ $? -eq 0 ]
  ogr2ogr -q -f GPKG -overwrite -where "code='521'" -nln $src "$TMP/iou.gpkg" "$TMP/$src.geojson"
done
area() { ogrinfo -q -dialect SQLite -sql "$1" "$TMP/iou.gpkg" | sed -n 's/.*(Real) = //p'; }
a=$(area "select ST_Area(ST_Union(geom)) from class6")
b=$(area "select ST_Area(ST_Union(geom)) from roofs")
i=$(area "select ST_Area(ST_Intersection((select ST_Union(geom) from class6), (select ST_Union(geom) from roofs)))")
echo "$f: class 6 $a m², roofs $b m², both $i m²"
check awk -v a="$a" -v b="$b" -v i="$i" 'BEGIN { u = a + b - i; printf "IoU %.3f, recall %.3f, precision %.3f\n", i / u, i / a, i / b; exit !(a > 0 && i / u >= 0.85) }'
finish
