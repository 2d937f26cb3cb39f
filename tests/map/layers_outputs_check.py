#!/usr/bin/env python3
"""tests/map/layers_outputs_check.py: the side outputs of `isohyp map --layers` on an
existing map (src/pipeline/map_refresh_geojson.c, src/pipeline/map_templates.c), judged
with Python's json module and GDAL's Python bindings, for tests/map/test_map_layers_outputs.sh.

  geojson BEFORE AFTER FRESH CODES
      AFTER's features whose "code" is in CODES (comma-separated) are FRESH's of those
      codes (a full run with the same options), feature for feature, in order, properties
      and coordinates exactly equal; its other features are BEFORE's of the other codes,
      in order, exactly equal; and BEFORE's of CODES differ from FRESH's (the options
      changed the layer: else the check proves nothing). Both files in the same CRS.
  same A B
      the GeoJSON files A and B hold the same features in the same order, and the same CRS.
  tif A B
      the GeoTIFFs A and B are the same raster: size, bands, geotransform, CRS, every
      band's GDAL checksum and pixels, and the alpha band.
  tifdiff A B
      A and B have the same grid and CRS but other pixels.
  linked MAP KIND...
      MAP's <templates> link MAP-without-.omap.KIND.tif for each KIND (by name, its path or
      relpath leading to that file beside the map), and each such file's grid is in the
      map's CRS (the EPSG code of its georeferencing).
Prints what it compared; exit 1 with the first difference."""
import json
import os
import sys
import xml.etree.ElementTree as ET

from osgeo import gdal, osr

gdal.UseExceptions()
NS = '{http://openorienteering.org/apps/mapper/xml/v2}'


def features(path):
    with open(path) as f:
        d = json.load(f)
    return d.get('crs'), [(ft['properties'].get('code'), json.dumps(ft, sort_keys=True)) for ft in d['features']]


def die(msg):
    print('FAIL:', msg)
    sys.exit(1)


def cmd_geojson(before_p, after_p, fresh_p, codes_arg):
    named = set(codes_arg.split(','))
    cb, before = features(before_p)
    ca, after = features(after_p)
    cf, fresh = features(fresh_p)
    if not (cb == ca == cf):
        die(f'CRS differ: {cb} {ca} {cf}')
    a_named = [f for c, f in after if c in named]
    f_named = [f for c, f in fresh if c in named]
    b_named = [f for c, f in before if c in named]
    a_other = [f for c, f in after if c not in named]
    b_other = [f for c, f in before if c not in named]
    if not f_named:
        die(f'the full run {fresh_p} has no feature of {codes_arg}')
    if a_named != f_named:
        k = next((i for i, (x, y) in enumerate(zip(a_named, f_named)) if x != y), min(len(a_named), len(f_named)))
        die(f'{len(a_named)} refreshed features against the full run\'s {len(f_named)}; first difference at {k}')
    if a_other != b_other:
        die(f'{len(a_other)} other features against {len(b_other)} before: they changed')
    if b_named == f_named:
        die('the layers are the same before and after: the options changed nothing')
    print(f'geojson: {len(a_named)} features of the refreshed layers equal a full run\'s; '
          f'{len(a_other)} others as before')


def cmd_same(a_p, b_p):
    ca, a = features(a_p)
    cb, b = features(b_p)
    if ca != cb or a != b:
        die(f'{a_p} ({len(a)} features) and {b_p} ({len(b)}) differ')
    print(f'same: {len(a)} features')


def raster(path):
    ds = gdal.Open(path)
    srs = osr.SpatialReference(wkt=ds.GetProjection())
    bands = [ds.GetRasterBand(k + 1) for k in range(ds.RasterCount)]
    return {'size': (ds.RasterXSize, ds.RasterYSize, ds.RasterCount),
            'gt': ds.GetGeoTransform(), 'srs': srs,
            'sums': [b.Checksum() for b in bands],
            'pixels': [b.ReadRaster() for b in bands]}


def cmd_tif(a_p, b_p, differ=False):
    a, b = raster(a_p), raster(b_p)
    if a['size'] != b['size'] or a['gt'] != b['gt'] or not a['srs'].IsSame(b['srs']):
        die(f'{a_p} and {b_p}: other grids ({a["size"]} {a["gt"]} / {b["size"]} {b["gt"]})')
    same = a['sums'] == b['sums'] and a['pixels'] == b['pixels']
    if differ == same:
        die(f'{a_p} and {b_p}: pixels {"equal" if same else "differ"} (checksums {a["sums"]} {b["sums"]})')
    print(f'{"tifdiff" if differ else "tif"}: {os.path.basename(a_p)} {a["size"]} checksums {a["sums"]} / {b["sums"]}')


def cmd_linked(map_p, kinds):
    root = ET.parse(map_p).getroot()
    tpls = next(root.iter(NS + 'templates'))  # the map's list (the view's comes after it)
    epsg = None
    for p in root.iter(NS + 'projected_crs'):
        for q in p.iter(NS + 'parameter'):
            epsg = q.text
    here = os.path.dirname(os.path.abspath(map_p))
    stem = os.path.basename(map_p)[:-5]
    listed = [t for t in tpls.iter(NS + 'template')]
    if tpls.get('count') != str(len(listed)):
        die(f'<templates count="{tpls.get("count")}"> lists {len(listed)}')
    for k in kinds:
        name = f'{stem}.{k}.tif'
        t = [t for t in listed if t.get('name') == name]
        if len(t) != 1:
            die(f'{map_p} links {name} {len(t)} times')
        t = t[0]
        final = os.path.join(here, name)
        ok = [c for c in (t.get('path'), os.path.join(here, t.get('relpath') or '')) if c and os.path.exists(c)
              and os.path.samefile(c, final)]
        if not ok:
            die(f'{name}: neither path {t.get("path")} nor relpath {t.get("relpath")} leads to {final}')
        if t.get('type') != 'GdalTemplate' or t.get('georef') != 'true':
            die(f'{name}: not a georeferenced GdalTemplate')
        srs = osr.SpatialReference(wkt=gdal.Open(final).GetProjection())
        if srs.GetAuthorityCode('PROJCS') != epsg:
            die(f'{name}: CRS EPSG:{srs.GetAuthorityCode("PROJCS")}, the map\'s EPSG:{epsg}')
    print(f'linked: {", ".join(kinds)} in {os.path.basename(map_p)}, EPSG:{epsg}')


if __name__ == '__main__':
    c, args = sys.argv[1], sys.argv[2:]
    if c == 'geojson':
        cmd_geojson(*args)
    elif c == 'same':
        cmd_same(*args)
    elif c == 'tif':
        cmd_tif(*args)
    elif c == 'tifdiff':
        cmd_tif(*args, differ=True)
    elif c == 'linked':
        cmd_linked(args[0], args[1:])
    else:
        die(f'unknown command {c}')
