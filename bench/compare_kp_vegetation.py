#!/usr/bin/python3
"""bench/compare_kp_vegetation.py MAP.omap KP_VEGETATION.png [--name NAME] [--diff OUT.png]:
the agreement of an isohyp map's green and yellow areas with Karttapullautin's vegetation
picture of the same lidar file (docs/basemap_vs_kp.md; issue 13, "Real shared lidar").

Karttapullautin (bench/kp_run.sh, measuring only) writes temp/vegetation.png: a palette
picture at 1 m a pixel, georeferenced by its world file vegetation.pgw in the lidar's CRS,
white where it draws nothing, yellow (255, 219, 166) for open land and its green shades
(pullauta.pl makevegenew: shade g of greenshades drawn as (200 - 20 g, 254 - 7.4 g,
200 - 20 g), g = 0 lightest) for forest that is slow to run through. Each pixel is read
into one of: white, yellow, green (any shade; the shade index is kept for the confusion
table).

isohyp's map is read from its .omap (Mapper XML v9): every object of the symbols 401-404
and 406-410, its paper coordinates (micrometres) turned to the ground by the file's
<georeferencing> exactly as src/geo/georef.c (ih_georef_to_ground) does, Bezier segments
(MapCoord flag 1) flattened in 16 steps, parts (flag 16) as rings with holes, and
rasterised by GDAL (gdal.RasterizeLayer, the cell centre inside) on KP's own grid. Two
readings are compared: "strict", the issue's (yellow = 401/403, green = 406/408/410), and
"wide" (yellow also 402/404, open land with scattered trees, which KP has no symbol for;
green also the undergrowth 407/409: KP's green tones count returns from about 1 m up
(pullauta.ini zone1 = 1.0|2.65), through isohyp's undergrowth band 0.25-1.2 m and its
low-vegetation band 0.5-3 m alike, and KP draws undergrowth proper in a separate picture,
undergrowth.png, not compared here).

Only the cells inside both pictures' data are compared: KP's picture covers the bounding
box of its points; isohyp's map the cells of its DEM with a height. Printed (and with
--csv appended as one row): per class the IoU (|A and B| / |A or B|), the share of KP's
class that isohyp also has (recall against KP), the share of isohyp's class that KP also
has (precision against KP), the areas; the agreement over the three classes (share of
cells with the same class), Cohen's kappa; and a confusion table (hectares) of every isohyp
symbol against KP's white, yellow and shade index; and the green IoU of both readings
against KP's green counted from shade k up (k = 0..3: KP's lightest shades start at a value
of 0.02). --diff writes a picture of the wide reading: both green (dark green), only isohyp
green (light green), only KP green (red), both yellow (orange), only isohyp yellow (pale
yellow), only KP yellow (blue), on white.
"""
import argparse, math, sys, xml.etree.ElementTree as ET
import numpy as np
from osgeo import gdal, ogr, osr

gdal.UseExceptions()
NS = '{http://openorienteering.org/apps/mapper/xml/v2}'
# raster values, in drawing order for overlaps (a later one wins)
CODES = ['401', '403', '402', '404', '407', '409', '406', '408', '410']
VAL = {c: i + 1 for i, c in enumerate(CODES)}
# the two readings compared: the (yellow 401/403, green 406/408/410) and a wide one
# (open land with scattered trees counted yellow, undergrowth 407/409 counted green: KP's
# green tones count returns from 0.9 m up, through isohyp's undergrowth band)
READINGS = {'strict': ({'401', '403'}, {'406', '408', '410'}),
            'wide': ({'401', '403', '402', '404'}, {'406', '408', '410', '407', '409'})}
W, Y, G = 0, 1, 2


def kp_classes(png):
    ds = gdal.Open(png)
    pgw = png[:-4] + '.pgw'
    vals = [float(v) for v in open(pgw).read().split()]
    a, d, b, e, x0, y0 = vals[:6]
    if abs(d) > 1e-9 or abs(b) > 1e-9: sys.exit(f'{pgw}: a rotated world file')
    # KP writes the corner of its grid (xmin, ymax: pullauta.pl makevegenew counts a point
    # into cell floor((x - xmin) / size)), not the centre of the top-left pixel that a world
    # file names by its specification: its numbers are taken as the corner
    gt = (x0, a, 0.0, y0, 0.0, e)
    band = ds.GetRasterBand(1)
    ct = band.GetColorTable()
    if ct is not None:
        idx = band.ReadAsArray()
        lut = np.array([ct.GetColorEntry(i)[:3] for i in range(ct.GetCount())], dtype=np.int32)
        rgb = lut[idx]
    else:
        rgb = np.dstack([ds.GetRasterBand(k + 1).ReadAsArray() for k in range(3)]).astype(np.int32)
    r, g, bl = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    cls = np.zeros(r.shape, np.uint8)
    shade = np.full(r.shape, -1, np.int16)
    yel = (r == 255) & (g == 219) & (bl == 166)
    cls[yel] = Y
    grn = (g > r + 20) & (abs(r - bl) <= 2) & ~yel
    cls[grn] = G
    shade[grn] = np.clip(np.rint((200 - r[grn]) / 20.0), 0, 10).astype(np.int16)
    other = ~yel & ~grn & ~((r > 250) & (g > 250) & (bl > 250))
    return cls, shade, gt, int(other.sum())


def omap_rings(path):
    root = ET.parse(path).getroot()
    geo = root.find(NS + 'georeferencing')
    scale = float(geo.get('scale'))
    gsf = float(geo.get('grid_scale_factor', '1'))
    griv = math.radians(float(geo.get('grivation', '0')))
    rp = geo.find(f'{NS}projected_crs/{NS}ref_point')
    rx, ry = (float(rp.get('x')), float(rp.get('y'))) if rp is not None else (0.0, 0.0)
    epsg = int(geo.find(f'{NS}projected_crs/{NS}parameter').text)
    k = gsf * scale / 1000.0 / 1000.0  # ground units per paper micrometre
    c, s = math.cos(griv), math.sin(griv)

    def ground(px, py):
        u, v = px * k, -py * k
        return rx + u * c + v * s, ry - u * s + v * c

    code_of = {}
    for sym in root.iter(NS + 'symbol'):
        code_of[sym.get('id')] = sym.get('code')
    out = []  # (code, [ring, ring, ...]) with the first ring the outer one
    for o in root.iter(NS + 'object'):
        code = code_of.get(o.get('symbol'))
        if code not in VAL: continue
        co = o.find(NS + 'coords')
        pts = []
        for p in (co.text or '').split(';'):
            f = p.split()
            if len(f) >= 2: pts.append((float(f[0]), float(f[1]), int(f[2]) if len(f) > 2 else 0))
        rings, ring, i = [], [], 0
        while i < len(pts):
            x, y, fl = pts[i]
            ring.append(ground(x, y))
            if fl & 1 and i + 3 < len(pts):  # cubic Bezier to pts[i + 3]
                p0, p1, p2, p3 = pts[i], pts[i + 1], pts[i + 2], pts[i + 3]
                for t in (q / 16 for q in range(1, 16)):
                    m = 1 - t
                    bx = m**3 * p0[0] + 3 * m * m * t * p1[0] + 3 * m * t * t * p2[0] + t**3 * p3[0]
                    by = m**3 * p0[1] + 3 * m * m * t * p1[1] + 3 * m * t * t * p2[1] + t**3 * p3[1]
                    ring.append(ground(bx, by))
                i += 3  # pts[i + 3] starts the next segment (or ends the part)
                continue
            if fl & 16:
                if len(ring) >= 3: rings.append(ring)
                ring = []
            i += 1
        if len(ring) >= 3: rings.append(ring)
        if rings: out.append((code, rings))
    return out, epsg


def rasterise(objs, shape, gt, epsg):
    drv = ogr.GetDriverByName('Memory')
    src = drv.CreateDataSource('m')
    srs = osr.SpatialReference(); srs.ImportFromEPSG(epsg)
    lyr = src.CreateLayer('v', srs, ogr.wkbPolygon)
    lyr.CreateField(ogr.FieldDefn('v', ogr.OFTInteger))
    order = sorted(objs, key=lambda cr: VAL[cr[0]])
    for code, rings in order:
        poly = ogr.Geometry(ogr.wkbPolygon)
        for r in rings:
            lr = ogr.Geometry(ogr.wkbLinearRing)
            for x, y in r: lr.AddPoint_2D(x, y)
            lr.CloseRings()
            poly.AddGeometry(lr)
        f = ogr.Feature(lyr.GetLayerDefn())
        f.SetField('v', VAL[code])
        f.SetGeometry(poly)
        lyr.CreateFeature(f)
    mem = gdal.GetDriverByName('MEM').Create('', shape[1], shape[0], 1, gdal.GDT_Byte)
    mem.SetGeoTransform(gt)
    mem.SetProjection(srs.ExportToWkt())
    gdal.RasterizeLayer(mem, [1], lyr, options=['ATTRIBUTE=v'])
    return mem.GetRasterBand(1).ReadAsArray()


def data_mask(omap, shape, gt):
    """Cells inside isohyp's map: the hillshade template beside the map covers the DEM,
    with alpha 0 (or no data) where the DEM has no height."""
    base = omap[:-5] if omap.endswith('.omap') else omap
    try:
        ds = gdal.Open(base + '.hillshade.tif')
    except RuntimeError:
        return None
    warped = gdal.Warp('', ds, format='MEM', outputBounds=(gt[0], gt[3] + gt[5] * shape[0],
                       gt[0] + gt[1] * shape[1], gt[3]), width=shape[1], height=shape[0],
                       resampleAlg='near', dstAlpha=ds.RasterCount < 2)
    alpha = warped.GetRasterBand(warped.RasterCount).ReadAsArray()
    return alpha > 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('omap'); ap.add_argument('kp_png')
    ap.add_argument('--name', default='')
    ap.add_argument('--diff'); ap.add_argument('--csv')
    a = ap.parse_args()
    kp, shade, gt, n_other = kp_classes(a.kp_png)
    objs, epsg = omap_rings(a.omap)
    iso_raw = rasterise(objs, kp.shape, gt, epsg)
    mask = data_mask(a.omap, kp.shape, gt)
    if mask is None: mask = np.ones(kp.shape, bool)
    # KP leaves a frame of a few pixels unclassified at the picture's edges (its windows)
    m = np.zeros(kp.shape, bool); m[4:-4, 4:-4] = True
    mask &= m
    n = int(mask.sum())
    cell = abs(gt[1] * gt[5])
    name = a.name or a.omap
    print(f'{name}: {n} cells of {cell:g} m2 compared ({n * cell / 1e4:.2f} ha); '
          f'{n_other} KP pixels of another colour counted as white')
    csv = [name, str(n)]
    for reading, (ycodes, gcodes) in READINGS.items():
        yv = [VAL[c] for c in ycodes]; gv = [VAL[c] for c in gcodes]
        iso = np.where(np.isin(iso_raw, gv), G, np.where(np.isin(iso_raw, yv), Y, W)).astype(np.uint8)
        if reading == 'wide': iso_wide = iso
        print(f'  {reading}: yellow {"/".join(sorted(ycodes))}, green {"/".join(sorted(gcodes))}')
        for label, c in (('green', G), ('yellow', Y)):
            A, B = (iso == c) & mask, (kp == c) & mask
            inter, union = int((A & B).sum()), int((A | B).sum())
            iou = inter / union if union else float('nan')
            rec = inter / B.sum() if B.sum() else float('nan')
            pre = inter / A.sum() if A.sum() else float('nan')
            print(f'    {label:6s} IoU {iou:.3f}  of KP\'s also isohyp {rec:.3f}  of isohyp\'s also KP {pre:.3f}  '
                  f'isohyp {A.sum() * cell / 1e4:.3f} ha  KP {B.sum() * cell / 1e4:.3f} ha')
            csv += [f'{iou:.4f}', f'{rec:.4f}', f'{pre:.4f}', f'{A.sum() * cell:.0f}', f'{B.sum() * cell:.0f}']
        agree = float(((iso == kp) & mask).sum()) / n
        pe = sum(float(((iso == c) & mask).sum()) * float(((kp == c) & mask).sum()) for c in (W, Y, G)) / (n * n)
        kappa = (agree - pe) / (1 - pe) if pe < 1 else float('nan')
        print(f'    agreement over white / yellow / green {agree:.3f}, Cohen\'s kappa {kappa:.3f}')
        csv += [f'{agree:.4f}', f'{kappa:.4f}']
    # KP's lightest shades start at a value of 0.02 (greenshades x thresold): green IoU of
    # both readings against KP's green from shade k up
    for reading, (ycodes, gcodes) in READINGS.items():
        A = np.isin(iso_raw, [VAL[c] for c in gcodes]) & mask
        ious = []
        for k in range(4):
            B = (kp == G) & (shade >= k) & mask
            u = int((A | B).sum())
            ious.append(f'{int((A & B).sum()) / u:.3f}' if u else 'nan')
        print(f'  {reading} green IoU against KP shades >= 0, 1, 2, 3: ' + ', '.join(ious))
    # confusion: isohyp's symbol x KP's class (white, yellow, shade 0..)
    ks = np.where(kp == G, 2 + shade, np.where(kp == Y, 1, 0))
    smax = int(ks[mask].max()) if n else 2
    head = ['white', 'yellow'] + [f'shade {s}' for s in range(0, max(smax - 1, 1))]
    print('  confusion (ha): isohyp \\ KP  ' + '  '.join(f'{h:>8s}' for h in head))
    for lab, v in [('none (405)', 0)] + [(c, VAL[c]) for c in CODES]:
        vals = [((iso_raw == v) & (ks == j) & mask).sum() * cell / 1e4 for j in range(len(head))]
        print(f'  {lab:>26s}  ' + '  '.join(f'{x:8.3f}' for x in vals))
    if a.csv:
        new = not __import__('os').path.exists(a.csv)
        with open(a.csv, 'a') as f:
            if new:
                cols = ['name', 'cells']
                for r in READINGS:
                    for c in ('green', 'yellow'):
                        cols += [f'{r}_{c}_{k}' for k in ('iou', 'recall', 'precision', 'iso_m2', 'kp_m2')]
                    cols += [f'{r}_agreement', f'{r}_kappa']
                f.write(','.join(cols) + '\n')
            f.write(','.join(csv) + '\n')
    iso = iso_wide  # the picture shows the wide reading
    if a.diff:
        img = np.full(kp.shape + (3,), 255, np.uint8)
        def put(sel, col): img[sel & mask] = col
        put((iso == G) & (kp == G), (0, 130, 0)); put((iso == G) & (kp != G), (150, 230, 150))
        put((iso != G) & (kp == G), (220, 40, 40)); put((iso == Y) & (kp == Y), (240, 150, 0))
        put((iso == Y) & (kp != Y), (255, 240, 150)); put((iso != Y) & (kp == Y) & (iso != G), (60, 90, 220))
        img[~mask] = (200, 200, 200)
        out = gdal.GetDriverByName('MEM').Create('', kp.shape[1], kp.shape[0], 3, gdal.GDT_Byte)
        for k in range(3): out.GetRasterBand(k + 1).WriteArray(img[..., k])
        gdal.GetDriverByName('PNG').CreateCopy(a.diff, out)


main()
