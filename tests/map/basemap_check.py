#!/usr/bin/python3
"""tests/map/basemap_check.py MAP.omap CONTOURS.gpkg: the base map's 101.2 helper lines of an
isohyp map against gdal_contour's raw isolines of the same DEM at the same interval
(tests/map/test_map_basemap.sh).
 - the symbol 101.2 is a Mapper helper symbol (is_helper_symbol: not printed) and hidden;
 - the count of 101.2 objects equals gdal_contour's feature count within 2 % (at fine
   intervals GDAL has more: slivers of a few centimetres around samples a hair off a
   level, which isohyp's simplification drops: 654 against 684 at 0.25 m on the demo),
   and their total length on the ground (paper micrometres through the georeferencing's scale and
   combined grid scale factor; Bezier-free polylines) is within 2 % of gdal_contour's
   (isohyp stops its lines at the last cell centres, GDAL half a pixel further, and
   simplifies by 0.1 m).
Exit 1 otherwise."""
import math, sys, xml.etree.ElementTree as ET
from osgeo import ogr
omap, gpkg = sys.argv[1:3]
NS = '{http://openorienteering.org/apps/mapper/xml/v2}'
root = ET.parse(omap).getroot()
bad = 0
sym = [s for s in root.iter(NS + 'symbol') if s.get('code') == '101.2']
if len(sym) != 1: print(f'FAIL: {len(sym)} symbols 101.2'); sys.exit(1)
s = sym[0]
if s.get('is_helper_symbol') != 'true' or s.get('is_hidden') != 'true':
    print(f'FAIL: 101.2 not a hidden helper symbol: {s.attrib}'); bad = 1
sid = s.get('id')
g = root.find(NS + 'georeferencing')
m_per_um = float(g.get('scale')) / 1e6 / float(g.get('grid_scale_factor', '1'))
n = 0; length = 0.0; n_all = 0
for o in root.iter(NS + 'object'):
    if o.get('symbol') != sid: continue
    n_all += 1
    pts = [p.split() for p in o.find(NS + 'coords').text.split(';') if p]
    xy = [(float(p[0]), float(p[1])) for p in pts]
    if any(len(p) > 2 and int(p[2]) & 1 for p in pts): print('FAIL: a curve in a base-map line'); bad = 1
    ll = sum(math.dist(a, b) for a, b in zip(xy, xy[1:])) * m_per_um
    length += ll
ds = ogr.Open(gpkg); lyr = ds.GetLayer(0)
gl = [f.GetGeometryRef().Length() for f in lyr]
n, gn, glen = n_all, len(gl), sum(gl)
print(f'base map: {n} lines, {length:.1f} m; gdal_contour: {gn} lines, {glen:.1f} m; '
      f'count ratio {n / max(gn, 1):.4f}, length ratio {length / max(glen, 1e-9):.4f}')
if gn == 0 or abs(n - gn) > 0.02 * gn: print('FAIL: line count'); bad = 1
if abs(length - glen) > 0.02 * glen: print('FAIL: length'); bad = 1
sys.exit(bad)
