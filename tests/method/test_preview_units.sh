#!/usr/bin/env bash
# tests/method/test_preview_units.sh: on a survey in US feet (../shared/data/lidar/
# pdal_autzen_trim.laz, gridded by `isohyp dem`), the preview of `isohyp serve` and
# `isohyp contours` run the same method with the same options in metres and draw the same
# contours (tests/method/preview_units.mjs says how close and why). Before the method's
# units were converted in one place (ih_method_run) the preview smoothed with the cell size
# in metres and contours in feet, and the two drifted apart by tens of centimetres.
source "$(dirname "$0")/../lib.sh"
need_shared
command -v node >/dev/null || { echo "FAIL: node is missing" >&2; exit 1; }
command -v ogr2ogr >/dev/null || { echo "FAIL: ogr2ogr is missing" >&2; exit 1; }
"$ISOHYP" dem "$SHARED/data/lidar/pdal_autzen_trim.laz" -o "$TMP/autzen.tif" >/dev/null 2>&1
check test -s "$TMP/autzen.tif"
"$ISOHYP" contours "$TMP/autzen.tif" -o "$TMP/c.gpkg" --method smooth --interval 1 \
  --iterations 3 >/dev/null
check test $? -eq 0
ogr2ogr -f GeoJSON -t_srs EPSG:4326 -lco COORDINATE_PRECISION=10 "$TMP/c4326.geojson" "$TMP/c.gpkg"
check test -s "$TMP/c4326.geojson"
mkdir -p "$TMP/out"
timeout 120 node "$(dirname "$0")/preview_units.mjs" "$ISOHYP" "$TMP/autzen.tif" "$TMP/c4326.geojson" 1 "$TMP/out"
check test $? -eq 0
finish
