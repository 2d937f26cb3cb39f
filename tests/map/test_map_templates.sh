# tests/map/test_map_templates.sh: the hillshade, slope, canopy-height and vegetation-density
# GeoTIFFs that `isohyp map` writes beside the map and links as Mapper templates (issue 13
# item 7; src/pipeline/map_templates.c), on the synthetic lidar of `isohyp demo`:
#   - tests/map/templates_check.py: the .omap's <templates> (GdalTemplate, georef, the map's
#     CRS, paths beside the map) and every GeoTIFF against GDAL: the DEM's CRS and grid
#     (the vegetation ones: its origin, veg-cell pixels), hillshade and slope against
#     gdaldem's (GDALDEMProcessing) on the DEM the run wrote with --dem;
#   - OpenOrienteering Mapper 0.9.5 (../shared/tools/mapper/check_omap.sh, opened from
#     another folder) opens it without a
#     warning with the hillshade shown; with all four templates made visible it loads every
#     one (no GDAL error on Mapper's stderr; a missing template is a warning dialog, an
#     unreadable one a GDAL error there: both are checked to be caught, on a copy without
#     its GeoTIFFs and on one with a file that is no GeoTIFF); moved with its GeoTIFFs
#     to a folder where the absolute paths lead nowhere, it finds them by relpath
#     (Mapper's GdalTemplate tries an absolute path that exists before relpath);
#   - Mapper re-saves it (roundtrip_omap.sh) with every object and the georeferencing
#     unchanged (compare_omap.py), the templates the same files (Mapper's relpath is
#     relative to its copy's folder) and everything else element for element the same;
#   - --templates=off writes none and links none; a DEM input gets hillshade and slope only;
#   - a run whose late output fails (--png into a missing folder) leaves no GeoTIFF, no
#     map and no temporary.
# Skips (77) where Mapper, Xvfb, xdotool, ImageMagick or python3-gdal are missing, unless CI=true.
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
need_mapper import /usr/bin/python3
need_python python3-gdal 'from osgeo import gdal; import numpy'
cd "$TMP"
"$ISOHYP" demo -o demo --size 300 --density 4 > demo.log 2>&1 || { cat demo.log; fail "isohyp demo"; finish; }
mkdir out
check "$ISOHYP" map demo/demo.las -o out/m.omap --dem out/m.dem.tif --declination 0 > map.log 2>&1
for k in hillshade slope canopy vegdensity; do check [ -s out/m.$k.tif ]; done
check grep -q "4 templates" map.log
check /usr/bin/python3 "$HERE/templates_check.py" out/m.omap out/m.dem.tif 2 4

# Mapper: opens it, hillshade shown
rc=$(mapper_check "$TMP/out/m.omap" "$TMP/m.png")
[ "$rc" = 0 ] && pass || { fail "check_omap.sh m.omap: exit $rc"; cat "$TMP/m.png.log" >&2; }
# all four shown: each is loaded (tests/lib.sh)
mapper_templates_shown out/m.omap 4
# moved with its GeoTIFFs to a folder where the absolute paths do not lead: found by relpath
mkdir moved lone broken
cp out/m.*.tif moved/
sed 's| path="[^"]*/| path="/nonexistent/|' out/m.all.omap > moved/all.omap
check [ "$(grep -c 'path="/nonexistent/' moved/all.omap)" = 4 ]
rc=$(mapper_check "$TMP/moved/all.omap" "$TMP/moved.png")
[ "$rc" = 0 ] && ! grep -q ERROR moved.png.log && pass || { fail "a moved map: check_omap.sh exit $rc"; cat "$TMP/moved.png.log" >&2; }
# the checks can fail: a map without its GeoTIFFs (warning), an unreadable visible one
"$ISOHYP" map demo/demo.las -o lone/m.omap --declination 0 > lone.log 2>&1
check [ -s lone/m.hillshade.tif ]
rm -f lone/*.tif
rc=$(mapper_check "$TMP/lone/m.omap" "$TMP/lone.png")
[ "$rc" = 1 ] && pass || { fail "a map without its templates: check_omap.sh exit $rc, want 1 (warning)"; cat "$TMP/lone.png.log" >&2; }
cp moved/all.omap broken/all.omap; cp out/m.*.tif broken/
echo "not a GeoTIFF" > broken/m.canopy.tif
rc=$(mapper_check "$TMP/broken/all.omap" "$TMP/broken.png")
grep -q "ERROR.*m.canopy.tif" broken.png.log && pass || { fail "an unreadable template went unnoticed (exit $rc)"; cat "$TMP/broken.png.log" >&2; }

# the round trip
rc=0; (cd / && bash "$TOOLS/roundtrip_omap.sh" "$TMP/out/m.omap" "$TMP/resaved.omap") > rt.log 2>&1 || rc=$?
[ $rc -eq 3 ] && { rc=0; (cd / && bash "$TOOLS/roundtrip_omap.sh" "$TMP/out/m.omap" "$TMP/resaved.omap") > rt.log 2>&1 || rc=$?; }
if [ $rc -ne 0 ]; then fail "roundtrip_omap.sh exit $rc"; cat rt.log >&2
else
  pass
  check /usr/bin/python3 "$TOOLS/compare_omap.py" out/m.omap resaved.omap
  /usr/bin/python3 - out/m.omap resaved.omap "$TMP/out" <<'PY' && pass || fail "Mapper changed the templates or re-saved the map differently"
import sys, os, difflib, xml.etree.ElementTree as ET
def canon(e, d=0):
    a = dict(e.attrib)
    if e.tag.endswith('}template'):  # Mapper writes the absolute path, and relpath from its copy
        a['path'] = os.path.realpath(os.path.join(sys.argv[3], a['path']))
        a.pop('relpath')
    out = ['  ' * d + e.tag.split('}')[-1] + ' ' + repr(sorted(a.items())) + ' ' + repr((e.text or '').strip())]
    for c in e: out += canon(c, d + 1)
    return out
a, b = (canon(ET.parse(f).getroot()) for f in sys.argv[1:3])
diff = list(difflib.unified_diff(a, b, lineterm='', n=0))
print('\n'.join(diff[:40])); sys.exit(1 if diff else 0)
PY
fi

# off; a DEM input; a failing late output leaves nothing
mkdir off dem fails
check "$ISOHYP" map demo/demo.las -o off/m.omap --templates=off --declination 0 > off.log 2>&1
check [ -z "$(ls off | grep -v '^m.omap$')" ]
check grep -q '<templates count="0"' off/m.omap
check "$ISOHYP" map out/m.dem.tif -o dem/d.omap --declination 0 > dem.log 2>&1
check [ "$(ls dem | sort | tr '\n' ' ')" = "d.hillshade.tif d.omap d.slope.tif " ]
check /usr/bin/python3 "$HERE/templates_check.py" dem/d.omap out/m.dem.tif 2 2
"$ISOHYP" map demo/demo.las -o fails/m.omap --png fails/nowhere/m.png --declination 0 > fails.log 2>&1
check [ $? -ne 0 ]
check [ -z "$(ls -A fails)" ]
finish
