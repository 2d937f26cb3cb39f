#!/usr/bin/env bash
# tests/contour/test_contours_cli.sh: `isohyp contours` on the shared 1 m DTM, the output
# read back by GDAL's ogrinfo (an independent reader): every format has the feature
# count isohyp reports and (except DXF, which has no CRS) EPSG:2948; the per-level line
# counts equal gdal_contour's with the same levels and gdal_contour's saddle rule; no
# temporary files are left; errors exit 1 and usage errors 2.
source "$(dirname "$0")/../lib.sh"
need_shared
DEM=$SHARED/data/dem/alsroads_j5gr_dtm_north.tif
OUT=$TMP/out
mkdir -p "$OUT"

# Feature count as ogrinfo sees it.
count() { ogrinfo -ro -so -al "$1" 2>/dev/null | sed -n 's/^Feature Count: //p' | head -1; }
has_crs() { ogrinfo -ro -so -al "$1" 2>/dev/null | grep -q 'ID\["EPSG",2948\]'; }

for ext in geojson gpkg shp dxf; do
  msg=$("$ISOHYP" contours "$DEM" -o "$OUT/c.$ext" --method raw --interval 5 --simplify 0.1 2>&1)
  check test $? -eq 0
  n=$(echo "$msg" | sed -n 's/.*: \([0-9]*\) contours.*/\1/p')
  check test -n "$n"
  got=$(count "$OUT/c.$ext")
  check test "$got" = "$n"
  [ "$got" = "$n" ] || echo "  $ext: ogrinfo counts $got, isohyp said $n" >&2
  [ "$ext" = dxf ] || check has_crs "$OUT/c.$ext"
done
# the fields and their values
check bash -c "ogrinfo -ro -al -q '$OUT/c.gpkg' | grep -q 'level (Real) = 420'"
check bash -c "ogrinfo -ro -al -q '$OUT/c.gpkg' | grep -q 'closed (Integer(Boolean)) = 1' || ogrinfo -ro -al -q '$OUT/c.gpkg' | grep -q 'closed (Integer) = 1'"
# the DXF lines are 3D at their level
check bash -c "ogrinfo -ro -al -q '$OUT/c.dxf' | grep -q 'LINESTRING Z (.* 420,'"
# nothing but the outputs (the shapefile's .shp .shx .dbf .prj .cpg) in the folder
extra=$(ls -A "$OUT" | grep -v -E '^c\.(geojson|gpkg|dxf|shp|shx|dbf|prj|cpg)$' || true)
check test -z "$extra"
[ -z "$extra" ] || echo "  left in the folder: $extra" >&2
# writing over an existing file works
check "$ISOHYP" contours "$DEM" -o "$OUT/c.gpkg" --interval 10 >/dev/null

# per-level counts against gdal_contour (same levels, no simplification, fixed saddles)
levels() {
  ogrinfo -ro -q -dialect sqlite -sql "SELECT $2, COUNT(*) AS n FROM $3 GROUP BY $2 ORDER BY $2" "$1" 2>/dev/null |
    grep -E "^ +($2|n) " | awk '{print $NF}' | paste -d' ' - -
}
"$ISOHYP" contours "$DEM" -o "$OUT/raw.gpkg" --method raw --interval 2.5 --base 1 --simplify 0 --saddle fixed >/dev/null
check test $? -eq 0
gdal_contour -q -i 2.5 -off 1 -a elev -f GPKG "$DEM" "$OUT/gdal.gpkg"
a=$(levels "$OUT/raw.gpkg" level contours)
b=$(levels "$OUT/gdal.gpkg" elev contour)
check test -n "$a"
check test "$a" = "$b"
[ "$a" = "$b" ] || { echo "  isohyp:      $a" >&2; echo "  gdal_contour: $b" >&2; }

# a geographic DEM (EPSG:4326): the default tolerance is 0.1 m in degrees, not 0.1
# degrees (which would leave a small fraction of the vertices)
msg=$("$ISOHYP" contours "$SHARED/data/dem/terra_elev.tif" -o "$OUT/terra.gpkg" --method raw --interval 25)
check test $? -eq 0
after=$(echo "$msg" | sed -n 's/.*closed), \([0-9]*\) vertices.*/\1/p')
before=$(echo "$msg" | sed -n 's/.*(\([0-9]*\) before.*/\1/p')
check test -n "$after" -a -n "$before"
check test $((after * 10)) -ge $((before * 9))
check bash -c "ogrinfo -ro -so -al '$OUT/terra.gpkg' | grep -q 'ID\[\"EPSG\",4326\]'"

# errors
"$ISOHYP" contours "$DEM" -o "$OUT/c.txt" >/dev/null 2>"$TMP/err"
check test $? -eq 1
check grep -q 'unknown output format' "$TMP/err"
"$ISOHYP" contours /nonexistent.tif -o "$OUT/x.gpkg" >/dev/null 2>"$TMP/err"
check test $? -eq 1
check grep -q '/nonexistent.tif' "$TMP/err"
"$ISOHYP" contours "$DEM" >/dev/null 2>&1
check test $? -eq 2
"$ISOHYP" contours "$DEM" -o "$OUT/x.gpkg" --interval -1 >/dev/null 2>&1
check test $? -eq 2
"$ISOHYP" contours "$DEM" -o "$OUT/x.gpkg" --saddle diagonal >/dev/null 2>&1
check test $? -eq 2
check "$ISOHYP" contours --help >/dev/null
check test ! -e "$OUT/x.gpkg"
finish
