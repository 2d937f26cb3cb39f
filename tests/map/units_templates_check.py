#!/usr/bin/python3
"""tests/map/units_templates_check.py UNITS_BASE MEMORY_BASE [KIND ...]: the rasters of a map
in work units (the merge's mosaics, src/cluster/merge_rasters.c) against those of the same
survey mapped in memory (src/pipeline/map_templates.c), read with GDAL
(tests/map/test_map_units_templates.sh). BASE.KIND.tif for each KIND (default hillshade
slope canopy vegdensity dem; dem is BASE.dem.tif, float32):
 - same CRS (OSR IsSame), same cell size, the mosaic's origin on the in-memory grid (a whole
   number of cells off), and every in-memory cell with data inside the mosaic;
 - on the cells both have: the templates' alpha equal on >= 99.9 % and their gray within
   1 level on >= 99.9 % of the cells where both have data (the largest difference printed);
   the DEM's no-data equal on >= 99.9 % and its heights within 1 mm where both have one.
Both maps are gridded on the CRS's fixed DEM tiles, and a DEM cell has the same value in
every unit that holds it (include/isohyp/dem.h), so the rasters are expected to agree
exactly away from the survey's edge, where a unit's ghost corners can leave other cells
missing than the whole map's; the tolerances leave room for that edge only.
Exit 1 on any failure."""
import sys
import numpy as np
from osgeo import gdal
gdal.UseExceptions()
ub, mb = sys.argv[1], sys.argv[2]
kinds = sys.argv[3:] or ['hillshade', 'slope', 'canopy', 'vegdensity', 'dem']
bad = 0


def no(msg):
    global bad
    bad += 1
    print('FAIL:', msg)


for k in kinds:
    uf, mf = f'{ub}.{k}.tif', f'{mb}.{k}.tif'
    try:
        u, m = gdal.Open(uf), gdal.Open(mf)
    except RuntimeError as e:
        no(f'{k}: {e}')
        continue
    if not u.GetSpatialRef() or not u.GetSpatialRef().IsSame(m.GetSpatialRef()):
        no(f'{k}: the CRS differs from the in-memory map\'s')
    ug, mg = u.GetGeoTransform(), m.GetGeoTransform()
    if abs(ug[1] - mg[1]) > 1e-9 or abs(ug[5] - mg[5]) > 1e-9 or ug[2] or ug[4]:
        no(f'{k}: cells {ug[1]} x {ug[5]}, in memory {mg[1]} x {mg[5]}')
        continue
    fx, fy = (ug[0] - mg[0]) / mg[1], (ug[3] - mg[3]) / mg[5]
    if abs(fx - round(fx)) > 1e-6 or abs(fy - round(fy)) > 1e-6:
        no(f'{k}: the mosaic\'s origin is {fx:.4f}, {fy:.4f} cells off the in-memory grid')
        continue
    ox, oy = int(round(fx)), int(round(fy))
    U = [u.GetRasterBand(i + 1).ReadAsArray().astype(float) for i in range(u.RasterCount)]
    M = [m.GetRasterBand(i + 1).ReadAsArray().astype(float) for i in range(m.RasterCount)]
    if len(U) != len(M):
        no(f'{k}: {len(U)} bands, in memory {len(M)}')
        continue
    # the in-memory cells with data all inside the mosaic
    mdata = M[1] == 255 if len(M) == 2 else np.isfinite(M[0])
    inside = np.zeros_like(mdata)
    r0, c0 = max(oy, 0), max(ox, 0)
    r1, c1 = min(oy + U[0].shape[0], M[0].shape[0]), min(ox + U[0].shape[1], M[0].shape[1])
    if r1 <= r0 or c1 <= c0:
        no(f'{k}: the mosaic does not meet the in-memory raster')
        continue
    inside[r0:r1, c0:c1] = True
    if (mdata & ~inside).any():
        no(f'{k}: {np.sum(mdata & ~inside)} in-memory cells with data lie outside the mosaic')
    Mw = [b[r0:r1, c0:c1] for b in M]
    Uw = [b[r0 - oy:r1 - oy, c0 - ox:c1 - ox] for b in U]
    if len(U) == 2:
        agree = np.mean(Uw[1] == Mw[1])
        both = (Uw[1] == 255) & (Mw[1] == 255)
        d = np.abs(Uw[0] - Mw[0])[both]
        within = np.mean(d <= 1) if d.size else 0
        print(f'{k}: {u.RasterXSize}x{u.RasterYSize} cells; on the {agree * 100:.3f} % of the common cells where '
              f'alpha agrees, {both.sum()} with data: {within * 100:.3f} % within 1 grey level, '
              f'{np.mean(d == 0) * 100:.3f} % equal, largest difference {d.max() if d.size else -1:.0f}')
        if not both.any(): no(f'{k}: no common cell with data')
        if agree < 0.999: no(f'{k}: alpha agrees on {agree * 100:.3f} % of the cells, want >= 99.9 %')
        if within < 0.999: no(f'{k}: gray within 1 level on {within * 100:.3f} %, want >= 99.9 %')
    else:
        fu, fm = np.isfinite(Uw[0]), np.isfinite(Mw[0])
        agree = np.mean(fu == fm)
        both = fu & fm
        d = np.abs(Uw[0] - Mw[0])[both]
        print(f'{k}: {u.RasterXSize}x{u.RasterYSize} cells; no-data agrees on {agree * 100:.3f} %, {both.sum()} heights, '
              f'largest difference {d.max() if d.size else -1:.6f} m')
        if not both.any(): no(f'{k}: no common height')
        if agree < 0.999: no(f'{k}: no-data agrees on {agree * 100:.3f} %, want >= 99.9 %')
        if d.size and d.max() > 0.001: no(f'{k}: heights differ by up to {d.max():.4f} m, want <= 1 mm')
print('units templates OK' if not bad else f'{bad} failures')
sys.exit(1 if bad else 0)
