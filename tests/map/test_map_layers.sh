# tests/map/test_map_layers.sh: `isohyp map --layers LIST` on an existing map (issue 13
# item 7; src/pipeline/map_refresh.c), on the synthetic lidar of `isohyp demo`:
#   - a demo map is edited as a mapper would (tests/map/layers_edit.py: a hand-drawn pit
#     112 and footpath 505, the first contour moved 5 mm), then re-saved by
#     OpenOrienteering Mapper 0.9.5 (../shared/tools/mapper/roundtrip_omap.sh), so that the
#     map refreshed is one Mapper wrote;
#   - `--layers vegetation --veg-green-1 0.05` on it: tests/map/layers_check.py (Python's
#     XML parser, canonical XML per object) finds every other object, the hand-drawn ones
#     and the moved contour included, unchanged and in order, the vegetation objects
#     exactly those of a full new run with that option (and not the old ones), and the
#     georeferencing, colours, symbols and templates unchanged; Mapper opens the result
#     without a warning (check_omap.sh);
#   - then `--layers contours,cliffs --interval 2.5` on that: every contour (the moved one
#     too) and cliff is a full new run's at that interval, everything else kept;
#   - `--layers vegetation` with no map there writes the vegetation only;
#   - bad input: an unknown layer name is a usage error (exit 2); a corrupt existing map,
#     or one georeferenced otherwise (another scale), fails (exit 1) and leaves the file
#     as it was, with no temporary beside it (the GeoJSON and templates of a refresh:
#     tests/map/test_map_layers_outputs.sh);
#   - --png on a refresh draws the refreshed map: an unedited map's is a full run's
#     picture (python3-gdal compares them), an edited one's shows the edits.
# Skips (77) where Mapper, Xvfb, xdotool or ImageMagick are missing, unless CI=true.
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
need_mapper import /usr/bin/python3
VEG=401,402,403,404,405,406,407,408,409,410
cd "$TMP"
"$ISOHYP" demo -o demo --size 300 --density 4 > demo.log 2>&1 || { cat demo.log; fail "isohyp demo"; finish; }
mkdir out fresh only bad
check "$ISOHYP" map demo/demo.las -o out/m.omap --declination 0 > map.log 2>&1
# the mapper's edits, then Mapper's own save of them
check /usr/bin/python3 "$HERE/layers_edit.py" out/m.omap edited.omap > moved.txt
rc=0; bash "$TOOLS/roundtrip_omap.sh" edited.omap resaved.omap > rt.log 2>&1 || rc=$?
if [ $rc -eq 3 ]; then rc=0; bash "$TOOLS/roundtrip_omap.sh" edited.omap resaved.omap > rt.log 2>&1 || rc=$?; fi
[ $rc -eq 0 ] && [ -s resaved.omap ] && pass || { fail "Mapper did not re-save the edited map (exit $rc)"; cat rt.log >&2; finish; }
cp resaved.omap out/m.omap
check grep -qF -- "$(head -c 40 moved.txt)" out/m.omap   # the moved contour, as Mapper saved it
cp out/m.omap before.omap
# the refresh, and a full new map with the same option
check "$ISOHYP" map demo/demo.las -o out/m.omap --declination 0 --layers vegetation --veg-green-1 0.05 > refresh.log 2>&1
check grep -q "refreshed: kept" refresh.log
check "$ISOHYP" map demo/demo.las -o fresh/m.omap --declination 0 --veg-green-1 0.05 > fresh.log 2>&1
/usr/bin/python3 "$HERE/layers_check.py" before.omap out/m.omap fresh/m.omap "$VEG" > check.log 2>&1 && pass || { fail "layers_check.py"; cat check.log >&2; }
cat check.log
check grep -qF -- "$(head -c 40 moved.txt)" out/m.omap
# the checker can fail: the fresh map against itself keeps nothing the same for the
# vegetation (the old vegetation is not the new one), and a map with a contour changed
/usr/bin/python3 "$HERE/layers_check.py" before.omap before.omap fresh/m.omap "$VEG" > /dev/null 2>&1 && fail "layers_check.py accepts the unrefreshed map" || pass
sed '0,/<object type="1" symbol="[0-9]*"><coords count="[0-9]*">\(-\?[0-9]*\)/s//&1/' out/m.omap > tampered.omap
check [ "$(cmp -s tampered.omap out/m.omap; echo $?)" = 1 ]
/usr/bin/python3 "$HERE/layers_check.py" before.omap tampered.omap fresh/m.omap "$VEG" > /dev/null 2>&1 && fail "layers_check.py misses a changed object" || pass
# two layers at once, one of them the contours (the method runs, the moved contour is
# regenerated like every contour): against a full run at that interval; the vegetation
# just refreshed, the hand-drawn objects, water, buildings, boulders and north lines kept
CL=101,101.1,102,103,103.1,109,110,111,201,202
cp out/m.omap before2.omap
check "$ISOHYP" map demo/demo.las -o out/m.omap --declination 0 --layers contours,cliffs --interval 2.5 > refresh2.log 2>&1
check "$ISOHYP" map demo/demo.las -o fresh/c.omap --declination 0 --interval 2.5 > fresh2.log 2>&1
/usr/bin/python3 "$HERE/layers_check.py" before2.omap out/m.omap fresh/c.omap "$CL" > check2.log 2>&1 && pass || { fail "layers_check.py, contours and cliffs"; cat check2.log >&2; }
cat check2.log
check [ "$(grep -cF -- "$(head -c 40 moved.txt)" out/m.omap)" = 0 ]
# Mapper opens the refreshed map without a warning
rc=0; (cd / && bash "$TOOLS/check_omap.sh" "$TMP/out/m.omap" "$TMP/m.png" 40) > m.check 2>&1 || rc=$?
if [ $rc -eq 3 ]; then rc=0; (cd / && bash "$TOOLS/check_omap.sh" "$TMP/out/m.omap" "$TMP/m.png" 60) > m.check 2>&1 || rc=$?; fi
[ $rc -eq 0 ] && pass || { fail "check_omap.sh on the refreshed map: exit $rc"; cat m.check >&2; }
# the picture of a refreshed map: on an unedited map it is a full run's picture with the
# same option (the kept objects come back from paper micrometres: a few pixels of
# antialiasing may differ); on the edited one the hand-drawn footpath and pit show, so it
# is not
mkdir png
check "$ISOHYP" map demo/demo.las -o png/u.omap --declination 0 > png.log 2>&1
cp before.omap png/e.omap   # the edited map as Mapper saved it
check "$ISOHYP" map demo/demo.las -o png/u.omap --declination 0 --layers vegetation --veg-green-1 0.05 --png png/u.png --dpi 300 > png1.log 2>&1
check "$ISOHYP" map demo/demo.las -o png/e.omap --declination 0 --layers vegetation --veg-green-1 0.05 --png png/e.png --dpi 300 > png2.log 2>&1
check "$ISOHYP" map demo/demo.las -o png/f.omap --declination 0 --veg-green-1 0.05 --png png/f.png --dpi 300 > png3.log 2>&1
if /usr/bin/python3 -c 'from osgeo import gdal; import numpy' 2>/dev/null; then
  /usr/bin/python3 - png/u.png png/e.png png/f.png <<'PY' && pass || fail "the refreshed map's picture"
import sys, numpy as np
from osgeo import gdal
u, e, f = (gdal.Open(p).ReadAsArray().astype(int) for p in sys.argv[1:4])
assert u.shape == f.shape == e.shape, (u.shape, f.shape)
d_uf = (np.abs(u - f).max(axis=0) > 64).mean()
d_ef = (np.abs(e - f).max(axis=0) > 64).mean()
print(f'pixels off by > 64: unedited {d_uf:.5f}, edited {d_ef:.5f}')
sys.exit(0 if d_uf < 0.002 and d_ef > 5 * max(d_uf, 1e-4) else 1)
PY
else
  [ "${CI:-}" = true ] && fail "python3-gdal missing and CI=true" || echo "NOTE: python3-gdal missing: the pictures are not compared" >&2
fi
# no map there: the named layers only
check "$ISOHYP" map demo/demo.las -o only/v.omap --declination 0 --layers vegetation > only.log 2>&1
/usr/bin/python3 - only/v.omap "$VEG" <<'PY' && pass || fail "--layers vegetation on no map: other objects written"
import sys, xml.etree.ElementTree as ET
NS = '{http://openorienteering.org/apps/mapper/xml/v2}'
r = ET.parse(sys.argv[1]).getroot()
codes = {s.get('id'): s.get('code') for s in r.iter(NS + 'symbol')}
got = {codes[o.get('symbol')] for o in r.find('.//' + NS + 'parts').iter(NS + 'object')}
sys.exit(0 if got and got <= set(sys.argv[2].split(',')) else 1)
PY
# bad input: nothing written, the map as it was
sum0=$(md5sum < out/m.omap)
"$ISOHYP" map demo/demo.las -o out/m.omap --layers vegetation,trees > bad1.log 2>&1; rc=$?
check [ $rc -eq 2 ]
check grep -q "trees" bad1.log
"$ISOHYP" map demo/demo.las -o out/m.omap --declination 0 --layers vegetation --scale 10000 > bad2.log 2>&1; rc=$?
check [ $rc -eq 1 ]
check grep -q "georeferenced otherwise" bad2.log
check [ "$(md5sum < out/m.omap)" = "$sum0" ]
head -c 20000 out/m.omap > bad/c.omap
sum1=$(md5sum < bad/c.omap)
"$ISOHYP" map demo/demo.las -o bad/c.omap --declination 0 --layers vegetation > bad4.log 2>&1; rc=$?
check [ $rc -eq 1 ]
check grep -q "bad/c.omap" bad4.log
check [ "$(md5sum < bad/c.omap)" = "$sum1" ]
check [ "$(ls -A bad out | grep -c 'isohyp-tmp\|^\.')" = 0 ]
finish
