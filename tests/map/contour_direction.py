#!/usr/bin/python3
# tests/map/contour_direction.py DEM.tif VECTOR [MIN_SHARE]: an independent check of the
# direction a map's GeoJSON / GeoPackage declares on its contour lines (field "higher",
# include/isohyp/contour.h IH_CONTOUR_HIGHER_FIELD): for every feature of code 101, 102 or
# 103 (lines, and closed contours written as polygons: their rings in the order stored),
# the DEM is sampled (bilinear between pixel centres, GDAL + numpy, not isohyp's code) a
# quarter pixel to the right and to the left of each segment's midpoint. Away from flats
# (|right - left| > 1 cm) the declared higher side must be the higher one on at least
# MIN_SHARE (default 0.99) of the segments, and every contour feature must declare
# "right" or "left". Prints one line of JSON: features, declared, segments, judged, agree.
import json
import sys

import numpy as np
from osgeo import gdal, ogr

gdal.UseExceptions()
dem_path, vec_path = sys.argv[1], sys.argv[2]
min_share = float(sys.argv[3]) if len(sys.argv) > 3 else 0.99
ds = gdal.Open(dem_path)
gt = ds.GetGeoTransform()
band = ds.GetRasterBand(1)
z = band.ReadAsArray().astype(np.float64)
nd = band.GetNoDataValue()
if nd is not None:
    z[z == nd] = np.nan
ny, nx = z.shape


def sample(x, y):
    """bilinear between pixel centres; nan outside or next to a missing cell"""
    fx = (x - gt[0]) / gt[1] - 0.5
    fy = (y - gt[3]) / gt[5] - 0.5
    i0 = np.floor(fx).astype(int)
    j0 = np.floor(fy).astype(int)
    ok = (i0 >= 0) & (j0 >= 0) & (i0 + 1 < nx) & (j0 + 1 < ny)
    i0c = np.clip(i0, 0, nx - 2)
    j0c = np.clip(j0, 0, ny - 2)
    tx, ty = fx - i0c, fy - j0c
    v = (z[j0c, i0c] * (1 - tx) * (1 - ty) + z[j0c, i0c + 1] * tx * (1 - ty) +
         z[j0c + 1, i0c] * (1 - tx) * ty + z[j0c + 1, i0c + 1] * tx * ty)
    return np.where(ok, v, np.nan)


def rings(g):
    t = ogr.GT_Flatten(g.GetGeometryType())
    if t in (ogr.wkbLineString, ogr.wkbLinearRing):
        yield np.array(g.GetPoints())[:, :2]
    elif t in (ogr.wkbPolygon, ogr.wkbMultiLineString, ogr.wkbMultiPolygon, ogr.wkbGeometryCollection):
        for k in range(g.GetGeometryCount()):
            yield from rings(g.GetGeometryRef(k))


step = 0.25 * abs(gt[1])
vec = ogr.Open(vec_path)
n_feat = n_decl = n_seg = n_judged = n_agree = 0
for li in range(vec.GetLayerCount()):
    layer = vec.GetLayer(li)
    defn = layer.GetLayerDefn()
    has_higher = defn.GetFieldIndex("higher") >= 0
    for f in layer:
        code = f.GetField("code") or ""
        if code.split(".")[0] not in ("101", "102", "103") or code == "101.1":
            continue
        n_feat += 1
        h = f.GetField("higher") if has_higher else None
        if h not in ("right", "left"):
            continue
        n_decl += 1
        sign = 1.0 if h == "right" else -1.0
        for p in rings(f.GetGeometryRef()):
            d = p[1:] - p[:-1]
            L = np.hypot(d[:, 0], d[:, 1])
            keep = L > 1e-9
            d, L, m = d[keep], L[keep], 0.5 * (p[1:] + p[:-1])[keep]
            nr = np.stack([d[:, 1], -d[:, 0]], axis=1) / L[:, None]  # the right-hand normal
            zr = sample(m[:, 0] + step * nr[:, 0], m[:, 1] + step * nr[:, 1])
            zl = sample(m[:, 0] - step * nr[:, 0], m[:, 1] - step * nr[:, 1])
            diff = sign * (zr - zl)
            judged = np.isfinite(diff) & (np.abs(diff) > 0.01)
            n_seg += len(d)
            n_judged += int(judged.sum())
            n_agree += int((diff[judged] > 0).sum())
share = n_agree / n_judged if n_judged else 0.0
print(json.dumps({"features": n_feat, "declared": n_decl, "segments": n_seg, "judged": n_judged,
                  "agree": n_agree, "share": share}))
ok = n_feat > 0 and n_decl == n_feat and n_judged > 0 and share >= min_share
sys.exit(0 if ok else 1)
