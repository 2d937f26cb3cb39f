# tests/map/test_map_layers_outputs.sh: the side outputs of `isohyp map --layers LIST` on
# an existing map (issue 13 item 7; src/pipeline/map_refresh_geojson.c, the templates of
# src/pipeline/map_templates.c, their links in src/pipeline/map_refresh.c), on the synthetic
# lidar of `isohyp demo`, judged by tests/map/layers_outputs_check.py (Python's json, GDAL's
# Python bindings), never by isohyp:
#   - a full map with --geojson, then `--layers vegetation` with other vegetation options:
#     the GeoJSON's vegetation features are those of a full run with those options, every
#     other feature as it was; the canopy-height and vegetation-density GeoTIFFs are the
#     full run's (grid, CRS, GDAL checksums, pixels), the density one changed; hillshade and
#     slope untouched (the same bytes and the same inode: not rewritten);
#   - then `--layers contours,cliffs,boulders --interval 2.5` (boulders too: they keep clear
#     of the knoll dots, which the interval moves): those layers are a full run's at that
#     interval, the rest kept; hillshade and slope written anew (a new inode) equal
#     to the full run's, the vegetation GeoTIFFs untouched; after both refreshes the whole
#     GeoJSON is the full run's with all those options, feature for feature;
#   - the refreshed map links its four templates (paths beside it, the map's CRS) and
#     OpenOrienteering Mapper opens it with all four shown and no GDAL error
#     (../shared/tools/mapper/check_omap.sh);
#   - a map made with --templates=off gets the vegetation templates linked by a vegetation
#     refresh; --layers vegetation with --geojson where no GeoJSON is holds that layer only;
#     --layers water --water=off takes the water's features out of the GeoJSON, and only them;
#     a GeoPackage is merged as the GeoJSON is;
#   - all or nothing: an existing GeoJSON that is not one, one in another CRS, a template
#     path that is a folder (the commit fails), another scale or CRS of the map, and (not
#     as root) an unwritable folder each fail with a message naming the file, and leave
#     every file as it was, with no temporary.
# Skips (77) where Mapper, Xvfb, xdotool or python3-gdal are missing, unless CI=true.
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
need_mapper /usr/bin/python3
need_python python3-gdal 'from osgeo import gdal, osr'
CHK() { /usr/bin/python3 "$HERE/layers_outputs_check.py" "$@"; }
VEG=401,402,403,404,405,406,407,408,409,410
CL=101,101.1,102,103,103.1,109,110,111,201,202,204,205
VOPT="--veg-low-min 0.8 --veg-green-1 0.05"
inode() { stat -c %i "$1"; }
sums() { (cd "$1" && find . -type f | sort | xargs md5sum); }
no_temps() { [ "$(ls -A "$@" | grep -c 'isohyp-')" = 0 ]; }
cd "$TMP"
"$ISOHYP" demo -o demo --size 300 --density 4 > demo.log 2>&1 || { cat demo.log; fail "isohyp demo"; finish; }
mkdir out before f1 f2 only off bad
M() { "$ISOHYP" map demo/demo.las --declination 0 "$@"; }
check M -o out/m.omap --geojson out/m.geojson > map.log 2>&1
cp out/* before/
h0=$(inode out/m.hillshade.tif); s0=$(inode out/m.slope.tif)

# 1. vegetation with other options, against a full run with them
check M -o out/m.omap --geojson out/m.geojson --layers vegetation $VOPT > r1.log 2>&1
check grep -q "2 templates of those layers written anew" r1.log
check M -o f1/m.omap --geojson f1/m.geojson $VOPT > f1.log 2>&1
CHK geojson before/m.geojson out/m.geojson f1/m.geojson $VEG && pass || fail "GeoJSON after a vegetation refresh"
for k in canopy vegdensity; do CHK tif out/m.$k.tif f1/m.$k.tif && pass || fail "the $k template against a full run's"; done
CHK tifdiff out/m.vegdensity.tif before/m.vegdensity.tif && pass || fail "the density template did not change"
for k in hillshade slope; do check cmp -s out/m.$k.tif before/m.$k.tif; done
check [ "$(inode out/m.hillshade.tif)" = "$h0" ]
check [ "$(inode out/m.slope.tif)" = "$s0" ]
CHK linked out/m.omap hillshade slope canopy vegdensity && pass || fail "templates linked after the vegetation refresh"
mkdir mid; cp out/* mid/
c1=$(inode out/m.canopy.tif); v1=$(inode out/m.vegdensity.tif)

# 2. contours and cliffs at another interval, against a full run with all the options
check M -o out/m.omap --geojson out/m.geojson --layers contours,cliffs,boulders --interval 2.5 > r2.log 2>&1
check M -o f2/m.omap --geojson f2/m.geojson $VOPT --interval 2.5 > f2.log 2>&1
CHK geojson mid/m.geojson out/m.geojson f2/m.geojson $CL && pass || fail "GeoJSON after a contours,cliffs,boulders refresh"
CHK same out/m.geojson f2/m.geojson && pass || fail "the whole GeoJSON after both refreshes against a full run's"
for k in hillshade slope canopy vegdensity; do CHK tif out/m.$k.tif f2/m.$k.tif && pass || fail "the $k template against a full run's"; done
check [ "$(inode out/m.hillshade.tif)" != "$h0" ]   # written anew
check [ "$(inode out/m.canopy.tif)" = "$c1" ]       # untouched
check [ "$(inode out/m.vegdensity.tif)" = "$v1" ]
CHK linked out/m.omap hillshade slope canopy vegdensity && pass || fail "templates linked after the contours refresh"
check no_temps out

# 3. Mapper opens the refreshed map with its four templates shown
mapper_templates_shown out/m.omap 4
rm -f out/m.all.omap out/m.all.omap.png*

# 4. a map without templates gets the vegetation ones linked; no GeoJSON there: the layer only
check M -o off/m.omap --templates=off > off0.log 2>&1
check grep -q '<templates count="0"' off/m.omap
check M -o off/m.omap --layers vegetation $VOPT > off1.log 2>&1
check [ "$(ls off | tr '\n' ' ')" = "m.canopy.tif m.omap m.vegdensity.tif " ]
CHK linked off/m.omap canopy vegdensity && pass || fail "templates linked into a map that had none"
CHK tif off/m.vegdensity.tif f1/m.vegdensity.tif && pass || fail "the density template of a map that had none"
cp before/m.omap only/m.omap
check M -o only/m.omap --geojson only/m.geojson --layers vegetation $VOPT > only.log 2>&1
/usr/bin/python3 - only/m.geojson f1/m.geojson "$VEG" <<'PY' && pass || fail "--geojson where none was: not the layer's features only"
import json, sys
named = set(sys.argv[3].split(','))
a = [f for f in json.load(open(sys.argv[1]))['features']]
b = [f for f in json.load(open(sys.argv[2]))['features'] if f['properties']['code'] in named]
sys.exit(0 if a and a == b else 1)
PY
# a layer refreshed to nothing (--water=off): its features go, the others stay; an empty
# run's GeoJSON (no feature, so no fields) is read as such
cp mid/m.omap mid/m.geojson only/
check M -o only/m.omap --geojson only/m.geojson --layers water --water=off > water.log 2>&1
/usr/bin/python3 - only/m.geojson mid/m.geojson <<'PY' && pass || fail "--layers water --water=off: the GeoJSON"
import json, sys
a = [f for f in json.load(open(sys.argv[1]))['features']]
b = [f for f in json.load(open(sys.argv[2]))['features']]
sys.exit(0 if any(f['properties']['code'] == '301' for f in b) and
         a == [f for f in b if f['properties']['code'] not in ('301', '302')] else 1)
PY
# a GeoPackage (--geojson F.gpkg) is merged the same way: after a vegetation refresh its
# features are the full run's (f1) GeoJSON's, read through OGR
mkdir gpkg
check M -o gpkg/m.omap --geojson gpkg/m.gpkg > gpkg0.log 2>&1
check M -o gpkg/m.omap --geojson gpkg/m.gpkg --layers vegetation $VOPT > gpkg1.log 2>&1
/usr/bin/python3 - gpkg/m.gpkg f1/m.geojson <<'PY' && pass || fail "the GeoPackage after a vegetation refresh"
import sys
from osgeo import ogr
def feats(p):
    d = ogr.Open(p)
    r = [(f.GetField('code'), f.GetGeometryRef().ExportToIsoWkt(), f.GetField('level') if f.GetFieldIndex('level') >= 0 else None)
         for f in d.GetLayer(0)]
    return r
a, b = feats(sys.argv[1]), feats(sys.argv[2])
print(f'gpkg: {len(a)} features, full run {len(b)}')
sys.exit(0 if a and a == b else 1)
PY

# 5. all or nothing: each failure leaves every file as it was and no temporary
cp before/* bad/
all0=$(sums bad)
refuse() { # WHAT GREP ARGS...: the refresh fails (exit 1), says GREP, changes nothing
  local what=$1 re=$2; shift 2
  M -o bad/m.omap --geojson bad/m.geojson "$@" > bad.log 2>&1; local rc=$?
  [ $rc -eq 1 ] && grep -q -- "$re" bad.log && [ "$(sums bad)" = "$all0" ] && no_temps bad && pass ||
    { fail "$what: exit $rc, or a file changed"; cat bad.log >&2; }
}
echo '{"type": "FeatureCollection", "features": [' > bad/m.geojson; all0=$(sums bad)
refuse "a corrupt GeoJSON" "bad/m.geojson" --layers vegetation $VOPT
/usr/bin/python3 -c "from osgeo import gdal; gdal.UseExceptions(); gdal.VectorTranslate('bad/m.geojson', 'before/m.geojson', format='GeoJSON', dstSRS='EPSG:3857')"
all0=$(sums bad)
refuse "a GeoJSON in another CRS" "another CRS" --layers vegetation $VOPT
cp before/m.geojson bad/; rm bad/m.vegdensity.tif; mkdir bad/m.vegdensity.tif; all0=$(sums bad)
M -o bad/m.omap --geojson bad/m.geojson --layers vegetation $VOPT > bad.log 2>&1; rc=$?
[ $rc -ne 0 ] && grep -q "m.vegdensity.tif" bad.log && [ "$(sums bad)" = "$all0" ] && [ -d bad/m.vegdensity.tif ] && no_temps bad && pass ||
  { fail "a template path that is a folder: exit $rc, or a file changed"; cat bad.log >&2; }
rmdir bad/m.vegdensity.tif; cp before/m.vegdensity.tif bad/; all0=$(sums bad)
refuse "another scale" "another scale" --layers vegetation --scale 10000
refuse "another CRS of the map" "another CRS: a refresh does not reproject" --layers contours --crs EPSG:3021
if [ "$(id -u)" != 0 ]; then
  chmod a-w bad
  M -o bad/m.omap --geojson bad/m.geojson --layers vegetation $VOPT > bad.log 2>&1; rc=$?
  chmod u+w bad
  [ $rc -eq 1 ] && grep -q "bad/" bad.log && [ "$(sums bad)" = "$all0" ] && no_temps bad && pass ||
    { fail "an unwritable folder: exit $rc, or a file changed"; cat bad.log >&2; }
else
  echo "NOTE: running as root: the unwritable-folder case is not run (root writes anyway)" >&2
fi
finish
