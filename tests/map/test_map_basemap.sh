# tests/map/test_map_basemap.sh: `isohyp map --basemap INTERVAL` (issue 13 item 7; thesis
# fig. 5.10; src/pipeline/map_basemap.c) on the synthetic lidar of `isohyp demo`:
#   - the 101.2 lines against gdal_contour's isolines of the DEM the run wrote (--dem), at
#     the same interval: count and total length within 2 % (tests/map/basemap_check.py),
#     and 101.2 a hidden, non-printing Mapper helper symbol;
#   - without --basemap the map has no 101.2 object; a user's symbol set without 101.2 is
#     a clear error that leaves no map;
#   - OpenOrienteering Mapper 0.9.5 opens the map without a warning and re-saves it with
#     every object unchanged (check_omap.sh, roundtrip_omap.sh, compare_omap.py).
# Skips (77) where gdal_contour, python3-gdal, Mapper, Xvfb, xdotool or ImageMagick are missing, unless CI=true.
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
need_mapper gdal_contour import /usr/bin/python3
need_python python3-gdal 'from osgeo import ogr'
cd "$TMP"
"$ISOHYP" demo -o demo --size 300 --density 4 > demo.log 2>&1 || { cat demo.log; fail "isohyp demo"; finish; }
check "$ISOHYP" map demo/demo.las -o b.omap --dem b.dem.tif --basemap 1 --templates=off --declination 0 > b.log 2>&1
check grep -q "base map: [0-9]* contours every 1 m" b.log
check gdal_contour -q -i 1 b.dem.tif c1.gpkg -f GPKG
/usr/bin/python3 "$HERE/basemap_check.py" b.omap c1.gpkg && pass || fail "base map against gdal_contour"
# without --basemap: none; a symbol set without 101.2: an error, no map
check "$ISOHYP" map demo/demo.las -o n.omap --templates=off --declination 0 > n.log 2>&1
id=$(grep -o '<symbol type="2" id="[0-9]*" code="101.2"' n.omap | grep -o 'id="[0-9]*"' | grep -o '[0-9]*')
check [ -n "$id" ]
check [ "$(grep -c "symbol=\"$id\"" n.omap)" = 0 ]
"$ISOHYP" map demo/demo.las -o u.omap --symbols "$SHARED/data/omap/mapper_ISOM_2017-2_15000.omap" --basemap 1 \
  --templates=off --declination 0 > u.log 2>&1
check [ $? -ne 0 ]
check grep -q "101.2" u.log
check [ ! -e u.omap ]
# Mapper
rc=0; bash "$TOOLS/check_omap.sh" "$TMP/b.omap" "$TMP/b.png" 40 > b.check 2>&1 || rc=$?
[ $rc -eq 3 ] && { rc=0; bash "$TOOLS/check_omap.sh" "$TMP/b.omap" "$TMP/b.png" 60 > b.check 2>&1 || rc=$?; }
[ $rc -eq 0 ] && pass || { fail "check_omap.sh exit $rc"; cat b.check >&2; }
rc=0; bash "$TOOLS/roundtrip_omap.sh" "$TMP/b.omap" "$TMP/b.resaved.omap" > b.rt 2>&1 || rc=$?
[ $rc -eq 3 ] && { rc=0; bash "$TOOLS/roundtrip_omap.sh" "$TMP/b.omap" "$TMP/b.resaved.omap" > b.rt 2>&1 || rc=$?; }
if [ $rc -ne 0 ]; then fail "roundtrip_omap.sh exit $rc"; cat b.rt >&2
else
  pass
  check /usr/bin/python3 "$TOOLS/compare_omap.py" b.omap b.resaved.omap
  check [ "$(grep -o '<symbol [^>]*code="101.2"[^>]*>' b.omap)" = "$(grep -o '<symbol [^>]*code="101.2"[^>]*>' b.resaved.omap)" ]
fi
finish
