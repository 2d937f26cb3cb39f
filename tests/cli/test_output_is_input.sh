#!/usr/bin/env bash
# tests/cli/test_output_is_input.sh: an output that names one of the inputs, directly,
# through a symlink, through a hard link or through a symlinked folder, is refused with
# exit 2 and a message naming both paths, in every subcommand that writes, and the input
# is unchanged (issue 12 item 4: `isohyp map in.laz -o in.laz` overwrote the input).
source "$(dirname "$0")/../lib.sh"
need_shared
LAZ=$SHARED/data/lidar/lasR_bcts_1.laz
DEM=$SHARED/data/dem/terra_elev.tif
cd "$TMP"
cp "$LAZ" in.laz && chmod u+w in.laz
cp "$DEM" dem.tif && chmod u+w dem.tif
ln -s in.laz link.laz
ln in.laz hard.laz
ln -s dem.tif dem_link.tif
ln -s . here
refused() { # WHAT-IT-PROTECTS ORIGINAL command...
  local keep=$1 orig=$2; shift 2
  "$ISOHYP" "$@" >out.txt 2>err.txt
  local rc=$?
  if [ $rc -ne 2 ]; then fail "$* exited $rc, not 2"; cat err.txt >&2; return; fi
  if ! grep -q "is the input\|are the same file" err.txt; then fail "$*: no message naming both: $(cat err.txt)"; return; fi
  if ! cmp -s "$keep" "$orig"; then fail "$*: $keep was changed"; return; fi
  pass
}
D=(--declination 0)
refused in.laz "$LAZ" map in.laz -o in.laz "${D[@]}"
refused in.laz "$LAZ" map in.laz -o link.laz "${D[@]}"
refused in.laz "$LAZ" map in.laz -o hard.laz "${D[@]}"
refused in.laz "$LAZ" map link.laz -o here/in.laz "${D[@]}"
refused in.laz "$LAZ" map in.laz -o new.omap --png hard.laz "${D[@]}"
refused in.laz "$LAZ" map in.laz -o new.omap --geojson link.laz "${D[@]}"
refused in.laz "$LAZ" map in.laz -o new.omap --dem here/hard.laz "${D[@]}"
refused in.laz "$LAZ" map in.laz -o new.omap --png here/new.omap "${D[@]}"
refused in.laz "$LAZ" dem in.laz -o hard.laz
refused in.laz "$LAZ" dem in.laz -o link.laz
refused dem.tif "$DEM" contours dem.tif -o dem_link.tif
refused dem.tif "$DEM" contours dem_link.tif -o here/dem.tif
refused dem.tif "$DEM" score dem.tif --error-png dem_link.tif
echo '{"type":"FeatureCollection","features":[]}' > poly.geojson && cp poly.geojson poly.orig
refused poly.geojson poly.orig map in.laz -o out.omap --geojson poly.geojson --polygon poly.geojson "${D[@]}"
check test ! -e new.omap
check test ! -e out.omap
# a different output next to the inputs still works
check "$ISOHYP" map link.laz -o ok.omap "${D[@]}"
check cmp -s in.laz "$LAZ"
check test -s ok.omap
finish
