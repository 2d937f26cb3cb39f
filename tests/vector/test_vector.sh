#!/usr/bin/env bash
# tests/vector/test_vector.sh: `isohyp map --vector FILE` (include/isohyp/vector.h) on the
# demo's lidar (isohyp demo, density 4: SWEREF99 TM, planted buildings with class 6 and a
# lake with class 9) and tests/vector/demo.osm, a hand-written OSM file in WGS84:
#   - every way becomes one object of the ISOM code data/vector_mapping.tsv gives it (502,
#     504-507, 509-511, 516, 304-306, 521, 301), in the GeoJSON and in the .omap alike; the
#     tagged node and the track 14 km away are left out;
#   - positions: each OSM node inside the map, reprojected independently with PROJ's
#     cs2cs (EPSG:4326 -> EPSG:3006), is a vertex of its object within 5 mm; the road from
#     beyond the west edge is cut at the map's edge (the extent of the DEM's cells with
#     data, read with gdal_translate -of XYZ);
#   - precedence: the lidar building under the OSM building and the lidar lake under the
#     OSM pond are gone, the other lidar buildings stay as they were; no contour inside
#     the pond (with the lidar's water off, which would blank the lake itself);
#   - the same data as a GeoPackage (ogr2ogr, EPSG:4326) and its lines as a Shapefile in
#     another CRS (ogr2ogr -t_srs EPSG:3857) give the same objects (within 1 cm);
#   - an unreadable file (not vector data, missing, truncated, a Shapefile without its
#     .prj) fails with exit 1, names the file and leaves no output;
#   - the map opens in OpenOrienteering Mapper without a warning (../shared check_omap.sh).
. "$(dirname "$0")/../lib.sh"
need_shared
HERE=$(cd "$(dirname "$0")" && pwd)
OSM=$HERE/demo.osm
for t in cs2cs ogr2ogr gdalinfo gdal_translate /usr/bin/python3; do
  command -v "$t" >/dev/null 2>&1 || { echo "FAIL: $t is missing (scripts/install-deps.sh)" >&2; exit 1; }
done
"$ISOHYP" demo -o "$TMP/demo" --density 4 >/dev/null 2>&1
check test -s "$TMP/demo/demo.las"
LAS=$TMP/demo/demo.las
map() { # OUT [--vector FILE...]: the map, its GeoJSON and DEM
  local out=$1; shift
  "$ISOHYP" map "$LAS" -o "$TMP/$out.omap" --geojson "$TMP/$out.geojson" --dem "$TMP/$out.tif" "$@" \
    >"$TMP/$out.out" 2>"$TMP/$out.err"
}
map base
check [ $? -eq 0 ]
map osm --vector "$OSM"
rc=$?
check [ $rc -eq 0 ]
[ $rc -eq 0 ] || cat "$TMP/osm.err" >&2
grep "vector data" "$TMP/osm.out"

# the checks on one run's GeoJSON and .omap (python, standard library; cs2cs for PROJ)
cat >"$TMP/check.py" <<'PY'
import collections, json, re, subprocess, sys, xml.etree.ElementTree as ET
geo, omap, osm, tif_info, base = sys.argv[1:6]
tol = float(sys.argv[6])
VEC = ['301', '304', '305', '306', '502', '504', '505', '506', '507', '509', '510', '511', '516', '521']
bad = 0
def fail(msg):
    global bad
    bad += 1
    print('FAIL:', msg)
feats = json.load(open(geo))['features']
def rings(f):
    g = f['geometry']
    return g['coordinates'] if g['type'] == 'Polygon' else [g['coordinates']]
count = collections.Counter(f['properties']['code'] for f in feats)
# one object per way of its code; four 521 (two lidar buildings kept, two from OSM), one 301
want = {c: 1 for c in VEC}
want['521'] = 4
for c in VEC:
    if count[c] != want[c]:
        fail(f'{c}: {count[c]} objects, want {want[c]}')
# the .omap: objects by their symbol's code
root = ET.parse(omap).getroot()
ns = '{http://openorienteering.org/apps/mapper/xml/v2}'
code_of = {s.get('id'): s.get('code') for s in next(root.iter(ns + 'symbols')).findall(ns + 'symbol')}
ocount = collections.Counter(code_of[o.get('symbol')] for o in root.iter(ns + 'object') if o.get('symbol') in code_of)
for c in VEC:
    if ocount[c] != count[c]:
        fail(f'{c}: {ocount[c]} objects in the .omap, {count[c]} in the GeoJSON')
# the map's area: the extent of the DEM's cells with data (GDAL's XYZ: cell centres)
info = json.loads(subprocess.run(['gdalinfo', '-json', tif_info], capture_output=True, text=True).stdout)
dx, dy = info['geoTransform'][1], -info['geoTransform'][5]
xs, ys = [], []
for line in subprocess.run(['gdal_translate', '-q', '-of', 'XYZ', tif_info, '/vsistdout/'],
                           capture_output=True, text=True).stdout.split('\n'):
    p = line.split()
    if len(p) == 3 and p[2].lower() not in ('nan', '-nan'):
        xs.append(float(p[0]))
        ys.append(float(p[1]))
x0, x1, y0, y1 = min(xs) - dx / 2, max(xs) + dx / 2, min(ys) - dy / 2, max(ys) + dy / 2
print(f'map area (DEM cells with data): {x0} {y0} {x1} {y1}')
# the OSM ways and their nodes, reprojected by cs2cs (EPSG:4326 lat lon -> EPSG:3006 N E)
t = ET.parse(osm).getroot()
nodes = {n.get('id'): (n.get('lat'), n.get('lon')) for n in t.iter('node')}
ids = list(nodes)
out = subprocess.run(['cs2cs', '-f', '%.6f', 'EPSG:4326', 'EPSG:3006'], capture_output=True, text=True,
                     input=''.join(f'{nodes[i][0]} {nodes[i][1]}\n' for i in ids)).stdout.split('\n')
xy = {}
for i, line in zip(ids, out):
    n, e = line.split()[:2]
    xy[i] = (float(e), float(n))
RULES = [('building', None, '521'), ('natural', 'water', '301'), ('highway', 'primary', '502'),
         ('highway', 'track', '504'), ('highway', 'footway', '505'), ('railway', 'rail', '509'),
         ('power', 'line', '511'), ('power', 'minor_line', '510'), ('barrier', 'fence', '516'),
         ('waterway', 'river', '304'), ('waterway', 'stream', '305'), ('waterway', 'ditch', '306')]
checked = 0
for w in t.iter('way'):
    tags = {g.get('k'): g.get('v') for g in w.iter('tag')}
    if tags.get('highway') == 'path':
        code = '507' if tags.get('trail_visibility') == 'bad' else '506'
    else:
        code = next(c for k, v, c in RULES if k in tags and (v is None or tags[k] == v))
    verts = [p for f in feats if f['properties']['code'] == code for r in rings(f) for p in r]
    for nd in w.iter('nd'):
        x, y = xy[nd.get('ref')]
        inside = x0 < x < x1 and y0 < y < y1
        near = any(abs(p[0] - x) <= tol and abs(p[1] - y) <= tol for p in verts)
        if inside != near:
            fail(f'way {w.get("id")} ({code}) node {nd.get("ref")} at {x:.3f} {y:.3f}: inside the map {inside}, a vertex of a {code} there {near}')
        checked += 1
# the road from beyond the west edge ends on the edge
road = [f for f in feats if f['properties']['code'] == '502']
if road and min(p[0] for p in road[0]['geometry']['coordinates']) - x0 > 1e-6:
    fail(f'the road is not cut at the map edge x = {x0}')
# precedence: the lidar buildings of the base run that the OSM building covers are gone,
# the others are kept unchanged; the lidar lake is gone (the only 301 is the pond: above)
osm_b = [f for f in feats if f['properties']['code'] == '521']
def box(f):
    r = rings(f)[0]
    return min(p[0] for p in r), min(p[1] for p in r), max(p[0] for p in r), max(p[1] for p in r)
b1 = [xy[n.get('ref')] for n in t.iter('way') if n.get('id') == '1001' for n in n.iter('nd')]
B1 = (min(p[0] for p in b1), min(p[1] for p in b1), max(p[0] for p in b1), max(p[1] for p in b1))
if base != '-':
    gone = kept = 0
    for f in json.load(open(base))['features']:
        if f['properties']['code'] != '521':
            continue
        b = box(f)
        over = b[0] < B1[2] and b[2] > B1[0] and b[1] < B1[3] and b[3] > B1[1]
        same = any(rings(g)[0] == rings(f)[0] for g in osm_b)
        if over == same:
            fail(f'lidar building {b}: overlaps the OSM building {over}, still in the map {same}')
        gone += over
        kept += same
    print(f'lidar buildings: {gone} replaced, {kept} kept')
    if gone != 1 or kept != 2:
        fail('want 1 lidar building replaced and 2 kept')
print(f'{checked} OSM nodes checked, {bad} failures')
sys.exit(1 if bad else 0)
PY
check /usr/bin/python3 "$TMP/check.py" "$TMP/osm.geojson" "$TMP/osm.omap" "$OSM" "$TMP/osm.tif" "$TMP/base.geojson" 0.005
# the lidar lake is there without the vector data, and no 301 but the pond with it (above)
check grep -q '1 water areas (301' "$TMP/base.out"
check grep -q 'they replace 1 lidar buildings and 1 lidar water areas' "$TMP/osm.out"

# no contours inside the vector water: without the lidar's water (--water=off), which
# blanks the lake's cells itself, the pond still has none; without the pond it has some
map nowater --water=off
map pond --water=off --vector "$OSM"
cat >"$TMP/pond.py" <<'PY'
import json, subprocess, sys, xml.etree.ElementTree as ET
t = ET.parse(sys.argv[2]).getroot()
nodes = {n.get('id'): (n.get('lat'), n.get('lon')) for n in t.iter('node')}
way = next(w for w in t.iter('way') if any(g.get('v') == 'water' for g in w.iter('tag')))
refs = [nd.get('ref') for nd in way.iter('nd')]
out = subprocess.run(['cs2cs', '-f', '%.6f', 'EPSG:4326', 'EPSG:3006'], capture_output=True, text=True,
                     input=''.join(f'{nodes[r][0]} {nodes[r][1]}\n' for r in refs)).stdout.split('\n')
poly = [(float(l.split()[1]), float(l.split()[0])) for l in out if l.strip()]
def inside(x, y):
    c = False
    for i in range(len(poly)):
        (x1, y1), (x2, y2) = poly[i], poly[i - 1]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            c = not c
    return c
n = 0
for f in json.load(open(sys.argv[1]))['features']:
    if f['properties']['code'] in ('101', '102', '103'):
        g = f['geometry']
        n += sum(inside(x, y) for x, y in (g['coordinates'] if g['type'] == 'LineString' else g['coordinates'][0]))
print(n)
PY
n_without=$(/usr/bin/python3 "$TMP/pond.py" "$TMP/nowater.geojson" "$OSM")
n_with=$(/usr/bin/python3 "$TMP/pond.py" "$TMP/pond.geojson" "$OSM")
echo "contour vertices inside the pond: $n_without without it, $n_with with it"
check [ "$n_without" -gt 0 ]
check [ "$n_with" -eq 0 ]

# the same as a GeoPackage, and the lines as a Shapefile in Web Mercator
ogr2ogr -f GPKG "$TMP/demo.gpkg" "$OSM" >/dev/null 2>&1
check test -s "$TMP/demo.gpkg"
map gpkg --vector "$TMP/demo.gpkg"
check [ $? -eq 0 ]
check /usr/bin/python3 "$TMP/check.py" "$TMP/gpkg.geojson" "$TMP/gpkg.omap" "$OSM" "$TMP/gpkg.tif" "$TMP/base.geojson" 0.005
mkdir -p "$TMP/shp"
ogr2ogr -f "ESRI Shapefile" -t_srs EPSG:3857 "$TMP/shp/lines.shp" "$OSM" lines >/dev/null 2>&1
ogr2ogr -f "ESRI Shapefile" -t_srs EPSG:3857 "$TMP/shp/areas.shp" "$OSM" multipolygons >/dev/null 2>&1
check test -s "$TMP/shp/lines.shp"
map shp --vector "$TMP/shp/lines.shp" --vector "$TMP/shp/areas.shp"
check [ $? -eq 0 ]
check /usr/bin/python3 "$TMP/check.py" "$TMP/shp.geojson" "$TMP/shp.omap" "$OSM" "$TMP/shp.tif" "$TMP/base.geojson" 0.005

# unreadable vector files: exit 1, the file named, no output
printf 'this is not vector data\n' >"$TMP/junk.osm"
head -c 3000 "$OSM" >"$TMP/truncated.osm"
for bad in "$TMP/junk.osm" "$TMP/missing.gpkg" "$TMP/truncated.osm"; do
  rm -f "$TMP/bad.omap" "$TMP/bad.geojson" "$TMP/bad.tif"
  "$ISOHYP" map "$LAS" -o "$TMP/bad.omap" --geojson "$TMP/bad.geojson" --vector "$bad" >/dev/null 2>"$TMP/bad.err"
  rc=$?
  echo "$(basename "$bad"): exit $rc: $(cat "$TMP/bad.err")"
  check [ $rc -eq 1 ]
  check grep -qF "$bad" "$TMP/bad.err"
  check [ ! -e "$TMP/bad.omap" ]
  check [ ! -e "$TMP/bad.geojson" ]
done
check [ -z "$(find "$TMP" -maxdepth 1 -name '*.tmp*' -o -maxdepth 1 -name '.bad*')" ]
# a Shapefile without its .prj: its coordinates cannot be placed, an error naming it
mkdir -p "$TMP/noprj"
cp "$TMP/shp/lines."{shp,shx,dbf} "$TMP/noprj/"
"$ISOHYP" map "$LAS" -o "$TMP/bad.omap" --vector "$TMP/noprj/lines.shp" >/dev/null 2>"$TMP/bad.err"
rc=$?
echo "lines.shp without .prj: exit $rc: $(cat "$TMP/bad.err")"
check [ $rc -eq 1 ]
check grep -qF "$TMP/noprj/lines.shp: layer 'lines' has no CRS" "$TMP/bad.err"
check [ ! -e "$TMP/bad.omap" ]

# OpenOrienteering Mapper opens the map without a warning
TOOLS=$SHARED/tools/mapper
if command -v Mapper >/dev/null 2>&1 && command -v Xvfb >/dev/null 2>&1 && command -v xdotool >/dev/null 2>&1; then
  bash "$TOOLS/check_omap.sh" "$TMP/osm.omap" "$TMP/osm.png" >"$TMP/mapper" 2>&1
  rc=$?
  [ $rc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$TMP/osm.omap" "$TMP/osm.png" >"$TMP/mapper" 2>&1; rc=$?; }
  check [ $rc -eq 0 ]
  [ $rc -eq 0 ] || cat "$TMP/mapper" >&2
elif [ "${CI:-}" = true ]; then
  echo "FAIL: Mapper, Xvfb or xdotool missing and CI=true" >&2; fail mapper
else
  echo "SKIP (part): Mapper is not installed: the map is not opened in it" >&2
fi
finish
