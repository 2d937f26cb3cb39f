#!/usr/bin/env bash
# tests/map/test_map_units_templates.sh: a map in work units has the templates of the map in
# memory (issue 13 item 7; src/cluster/unit_run.c writes each unit's cut at its core,
# src/cluster/merge_rasters.c mosaics them, src/pipeline/map_units.c), on a 300 m
# `isohyp demo` survey mapped with --map-unit 250 (4 units) and --map-unit none:
#   - tests/map/templates_check.py on the merged map and its --dem mosaic: the .omap links
#     the four GeoTIFFs beside it as Mapper does (GdalTemplate, georef, the map's CRS,
#     name = relpath, absolute path), each gray + alpha bytes on the merged DEM's grid,
#     hillshade and slope against `gdaldem` of that DEM (independent of isohyp's own);
#   - tests/map/units_templates_check.py against the in-memory map's: same CRS, cell and
#     grid, every in-memory cell with data inside the mosaic, alpha equal and gray within 1
#     level on >= 99.9 % of the cells, the --dem mosaic within 1 mm of the in-memory --dem;
#     once at 0.5 m cells (the unit edges on cell edges) and once at 0.75 m (250 m is 333.3
#     cells: each core edge cuts a column of cells, which both units keep);
#   - OpenOrienteering Mapper 0.9.5 (../shared/tools/mapper/check_omap.sh) opens the merged
#     map without a warning with every template made visible, and no GDAL error on its
#     stderr (a template it cannot read);
#   - `isohyp plan / run / merge` (the Slurm path) of the same survey: `merge` links the
#     same four; --sheet 200x200: each sheet links its own four, each inside its sheet (the
#     cells that meet it) and equal to the whole mosaic there; --templates off: none;
#     a unit's template that is no GeoTIFF: merge exits 1 naming it and writes nothing.
# Skips (77) where Mapper, Xvfb, xdotool, ImageMagick or python3-gdal are missing, unless CI=true.
. "$(dirname "$0")/../lib.sh"
need_shared
TOOLS=$SHARED/tools/mapper
HERE=$(cd "$(dirname "$0")" && pwd)
for t in Mapper Xvfb xdotool import /usr/bin/python3; do
  if ! command -v "$t" >/dev/null 2>&1; then
    if [ "${CI:-}" = true ]; then echo "FATAL: $t missing and CI=true (scripts/install-deps.sh)" >&2; exit 1; fi
    echo "SKIP: $t is not installed (scripts/install-deps.sh installs it)" >&2; exit 77
  fi
done
if ! /usr/bin/python3 -c 'from osgeo import gdal; import numpy' 2>/dev/null; then
  if [ "${CI:-}" = true ]; then echo "FATAL: python3-gdal missing and CI=true" >&2; exit 1; fi
  echo "SKIP: python3-gdal is not installed" >&2; exit 77
fi
cd "$TMP"
"$ISOHYP" demo -o demo --size 300 --density 2 > demo.log 2>&1 || { cat demo.log; fail "isohyp demo"; finish; }
OPTS=(--declination 0 --threads 2)
mkdir u m u75 m75
check "$ISOHYP" map demo/demo.las -o u/u.omap --dem u/u.dem.tif --map-unit 250 --res 0.5 "${OPTS[@]}" > u.log 2>&1
check grep -q "mapped in 4 work units of 250 m" u.log
check grep -q "4 templates" u.log
check "$ISOHYP" map demo/demo.las -o m/m.omap --dem m/m.dem.tif --map-unit none --res 0.5 "${OPTS[@]}" > m.log 2>&1
check [ "$(ls u | sort | tr '\n' ' ')" = "u.canopy.tif u.dem.tif u.hillshade.tif u.omap u.slope.tif u.vegdensity.tif " ]
check /usr/bin/python3 "$HERE/templates_check.py" u/u.omap u/u.dem.tif 2 4
check /usr/bin/python3 "$HERE/units_templates_check.py" u/u m/m
check "$ISOHYP" map demo/demo.las -o u75/u.omap --dem u75/u.dem.tif --map-unit 250 --res 0.75 "${OPTS[@]}" > u75.log 2>&1
check "$ISOHYP" map demo/demo.las -o m75/m.omap --dem m75/m.dem.tif --map-unit none --res 0.75 "${OPTS[@]}" > m75.log 2>&1
check /usr/bin/python3 "$HERE/units_templates_check.py" u75/u m75/m

# Mapper: every template shown, each loaded (tests/lib.sh)
mapper_templates_shown u/u.omap 4

# the Slurm path: plan, run wave by wave, merge
mkdir p
check "$ISOHYP" plan demo/demo.las -o p/PLAN.json --unit 250 --res 0.5 --declination 0 >/dev/null
for w in 0 1 2 3; do
  k=0
  while SLURM_ARRAY_TASK_ID=$k "$ISOHYP" run p/PLAN.json --wave $w --threads 2 >>run.log 2>&1; do k=$((k+1)); done
done
check [ "$(ls p/units/*/hillshade.tif | wc -l)" = 4 ]
check "$ISOHYP" merge p/PLAN.json -o p/merged.omap > merge.log 2>&1
check grep -q "4 templates beside it" merge.log
check [ "$(grep -o 'type="GdalTemplate"' p/merged.omap | wc -l)" = 4 ]
for k in hillshade slope canopy vegdensity; do check cmp -s p/merged.$k.tif u/u.$k.tif; done
check "$ISOHYP" merge p/PLAN.json -o p/sh.omap --sheet 200x200 > sheets.log 2>&1
check grep -q "16 templates beside it" sheets.log
/usr/bin/python3 - p <<'PY'
import glob, json, os, re, sys
import numpy as np
from osgeo import gdal
gdal.UseExceptions()
d = sys.argv[1]
bad = 0
plan = json.load(open(os.path.join(d, 'PLAN.json')))
# the merged area (include/isohyp/merge.h): the inputs' bounds within the units' cores
ib = [i['bounds'] for i in plan['inputs']]
cb = [u['core'] for u in plan['units']]
area = (max(min(b[0] for b in ib), min(b[0] for b in cb)), max(min(b[1] for b in ib), min(b[1] for b in cb)),
        min(max(b[2] for b in ib), max(b[2] for b in cb)), min(max(b[3] for b in ib), max(b[3] for b in cb)))
sheets = sorted(glob.glob(os.path.join(d, 'sh_*_*.omap')))
for s in sheets:
    base = s[:-5]
    text = open(s).read()
    names = re.findall(r'<template [^>]*name="([^"]+)"', text)
    want = [os.path.basename(base) + '.' + k + '.tif' for k in ('hillshade', 'slope', 'canopy', 'vegdensity')]
    if names != want: print('FAIL:', s, 'links', names, 'want', want); bad += 1
    r, c = map(int, re.search(r'_(\d+)_(\d+)\.omap$', s).groups())  # from the north-west corner
    sheet = (area[0] + 200 * c, area[3] - 200 * (r + 1), area[0] + 200 * (c + 1), area[3] - 200 * r)
    box = (max(sheet[0], area[0]), max(sheet[1], area[1]), min(sheet[2], area[2]), min(sheet[3], area[3]))
    for k in ('hillshade', 'slope', 'canopy', 'vegdensity'):
        t, w = gdal.Open(f'{base}.{k}.tif'), gdal.Open(os.path.join(d, f'merged.{k}.tif'))
        tg, wg = t.GetGeoTransform(), w.GetGeoTransform()
        ox, oy = round((tg[0] - wg[0]) / wg[1]), round((tg[3] - wg[3]) / wg[5])
        e = (tg[0], tg[3] + t.RasterYSize * tg[5], tg[0] + t.RasterXSize * tg[1], tg[3])
        cell, eps = wg[1], 1e-6
        # the cells that meet the sheet within the area, closed on the east and south
        # (merge.c, add_raster): at most one cell beyond each edge
        if not (box[0] - cell < e[0] <= box[0] + eps and box[1] - cell - eps <= e[1] <= box[1] + eps and
                box[2] - eps <= e[2] <= box[2] + cell + eps and box[3] - eps <= e[3] < box[3] + cell):
            print('FAIL:', f'{base}.{k}.tif', 'covers', e, 'not the cells meeting', box); bad += 1
        a = np.stack([t.GetRasterBand(i).ReadAsArray() for i in (1, 2)])
        b = np.stack([w.GetRasterBand(i).ReadAsArray(ox, oy, t.RasterXSize, t.RasterYSize) for i in (1, 2)])
        if not np.array_equal(a, b): print('FAIL:', f'{base}.{k}.tif', 'differs from the whole mosaic there'); bad += 1
print(len(sheets), 'sheets;', 'sheet templates OK' if not bad else f'{bad} failures')
sys.exit(1 if bad or len(sheets) != 4 else 0)
PY
check [ $? -eq 0 ]
mkdir p/off
check "$ISOHYP" merge p/PLAN.json -o p/off/m.omap --templates off > off.log 2>&1
check [ "$(ls p/off)" = "m.omap" ]
check grep -q '<templates count="0"' p/off/m.omap
# a unit's template that GDAL cannot read: exit 1, naming it, nothing written
mkdir p/bad
one=$(ls -d p/units/*/ | head -n 1)
echo "not a GeoTIFF" > "${one}slope.tif"
"$ISOHYP" merge p/PLAN.json -o p/bad/m.omap > bad.log 2>&1
check [ $? -eq 1 ]
check grep -q "slope.tif" bad.log
check [ -z "$(ls -A p/bad)" ]
finish
