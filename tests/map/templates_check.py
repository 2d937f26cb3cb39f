#!/usr/bin/python3
"""tests/map/templates_check.py MAP.omap DEM.tif VEG_CELL N_EXPECTED: the templates of an
isohyp map against GDAL (tests/map/test_map_templates.sh).
 - the .omap's <templates>: N_EXPECTED GdalTemplate entries, georeferenced, crs_spec the
   map's own +init=epsg:N, relpath = name = a file beside the map, path its absolute path
   (as Mapper writes them); the view lists them all,
   the hillshade visible;
 - every GeoTIFF: 2 bands of bytes, gray and alpha; its CRS the DEM's (OSR IsSame);
   hillshade and slope on the DEM's grid exactly (size and geotransform), canopy and
   density with the DEM's origin and VEG_CELL pixels covering the DEM;
 - hillshade against `gdaldem hillshade` (GDALDEMProcessing, same light) of the DEM: within
   1 grey level where both have data, and alpha 0 exactly where GDAL has no data;
 - slope against `gdaldem slope`: the decoded degrees within the 8-bit step (0.12°) for
   slopes under 60° (plus 0.01° for float32 arithmetic), alpha 0 exactly where GDAL has no data.
Exit 1 on any difference."""
import os, sys, xml.etree.ElementTree as ET
import numpy as np
from osgeo import gdal, osr
gdal.UseExceptions()
omap, demf, cell, nexp = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
bad = 0
def no(msg):
    global bad; bad += 1; print('FAIL:', msg)
NS = '{http://openorienteering.org/apps/mapper/xml/v2}'
root = ET.parse(omap).getroot()
epsg = root.find(f'{NS}georeferencing/{NS}projected_crs/{NS}parameter').text
tpls = root.find(f'{NS}barrier/{NS}templates')
items = tpls.findall(f'{NS}template')
if tpls.get('count') != str(nexp) or len(items) != nexp: no(f'templates: {tpls.get("count")}/{len(items)}, want {nexp}')
here = os.path.dirname(os.path.abspath(omap))
files = []
for t in items:
    a = t.attrib
    if a.get('type') != 'GdalTemplate' or a.get('georef') != 'true' or a.get('open') != 'true':
        no(f'template {a}')
    if a.get('relpath') != a.get('name') or '/' in a.get('name', '/') or \
       a.get('path') != os.path.join(os.path.realpath(here), a.get('name', '')):
        no(f'template paths {a}: want name = relpath beside the map, path its absolute path')
    spec = t.find(f'{NS}crs_spec')
    if spec is None or spec.text != f'+init=epsg:{epsg}': no(f'crs_spec {spec.text if spec is not None else None}')
    f = os.path.join(here, a.get('relpath', ''))
    if not os.path.isfile(f): no(f'{f} is not beside the map')
    files.append(f)
refs = root.find(f'{NS}barrier/{NS}view/{NS}map_view/{NS}templates').findall(f'{NS}ref')
if [r.get('template') for r in refs] != [str(i) for i in range(nexp)]: no('view refs')
if not refs or refs[0].get('visible') != 'true' or any(r.get('visible') for r in refs[1:]): no('only the hillshade visible')
kinds = [os.path.basename(f).split('.')[-2] for f in files]
want = ['hillshade', 'slope', 'canopy', 'vegdensity'][:nexp]
if kinds != want: no(f'kinds {kinds}, want {want}')

dem = gdal.Open(demf)
dsrs = dem.GetSpatialRef()
dgt = dem.GetGeoTransform()
nx, ny = dem.RasterXSize, dem.RasterYSize
def load(f):
    ds = gdal.Open(f)
    if ds.RasterCount != 2: no(f'{f}: {ds.RasterCount} bands')
    b1, b2 = ds.GetRasterBand(1), ds.GetRasterBand(2)
    if b1.DataType != gdal.GDT_Byte or b2.DataType != gdal.GDT_Byte: no(f'{f}: not bytes')
    if b1.GetColorInterpretation() != gdal.GCI_GrayIndex or b2.GetColorInterpretation() != gdal.GCI_AlphaBand:
        no(f'{f}: bands not gray + alpha')
    if not ds.GetSpatialRef() or not ds.GetSpatialRef().IsSame(dsrs): no(f'{f}: CRS differs from the DEM\'s')
    return ds, b1.ReadAsArray().astype(float), b2.ReadAsArray()
for f, k in zip(files, kinds):
    ds, g, a = load(f)
    gt = ds.GetGeoTransform()
    if k in ('hillshade', 'slope'):
        if gt != dgt or (ds.RasterXSize, ds.RasterYSize) != (nx, ny): no(f'{k}: grid {gt} {ds.RasterXSize}x{ds.RasterYSize} != DEM {dgt} {nx}x{ny}')
    else:
        if gt[0] != dgt[0] or gt[3] != dgt[3] or abs(gt[1] - cell) > 1e-9 or abs(gt[5] + cell) > 1e-9 or gt[2] or gt[4]:
            no(f'{k}: geotransform {gt}, want the DEM origin and {cell} m cells')
        if ds.RasterXSize * cell < nx * dgt[1] - cell or ds.RasterYSize * cell < ny * -dgt[5] - cell: no(f'{k}: does not cover the DEM')
        print(f'{k}: {ds.RasterXSize}x{ds.RasterYSize}, data in {np.mean(a == 255):.2%} of the cells, gray {g[a == 255].min():.0f}..{g[a == 255].max():.0f}')
    if k == 'hillshade':
        ref = gdal.DEMProcessing('/vsimem/hs.tif', dem, 'hillshade', azimuth=315, altitude=45).ReadAsArray().astype(float)
        both = (ref > 0) & (a == 255)
        if not np.array_equal(a == 0, ref == 0): no(f'hillshade: no-data cells differ from GDAL\'s ({np.sum((a == 0) != (ref == 0))})')
        d = np.abs(g[both] - ref[both]).max() if both.any() else 99
        print(f'hillshade: {both.sum()} cells, largest difference from gdaldem {d:.0f}')
        if d > 1: no(f'hillshade differs from gdaldem by {d}')
    if k == 'slope':
        ref = gdal.DEMProcessing('/vsimem/sl.tif', dem, 'slope').ReadAsArray().astype(float)
        nd = ref == -9999
        if not np.array_equal(a == 0, nd): no(f'slope: no-data cells differ from GDAL\'s ({np.sum((a == 0) != nd)})')
        both = ~nd & (a == 255) & (ref < 60)
        dec = (255 - g) / 4.25
        d = np.abs(dec[both] - ref[both]).max() if both.any() else 99
        print(f'slope: {both.sum()} cells up to {ref[both].max():.1f}°, largest difference from gdaldem {d:.3f}°')
        if d > 0.5 / 4.25 + 0.01: no(f'slope differs from gdaldem by {d}°')
print('templates OK' if not bad else f'{bad} failures'); sys.exit(1 if bad else 0)
