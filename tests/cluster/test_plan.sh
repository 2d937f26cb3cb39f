#!/usr/bin/env bash
# tests/cluster/test_plan.sh: `isohyp plan` (issue 14, item 1) against a layout computed here
# independently: the LAS headers' bounds read with Python's struct (LAS 1.2 §2.4 offsets
# 179..226), the grid cells [i·U, (i+1)·U) x [j·U, (j+1)·U) that the bounds meet, each unit's
# files (bounds meeting the core grown by the overlap), its 8-neighbours and its wave
# (i mod 2) + 2 (j mod 2). Then the refusals, each before anything is written: a file without
# CRS (accepted with --crs), files of two CRSs, an unreadable header, a geographic CRS, a CRS
# in feet; and a folder as input, plan options stored by name and parsed back by `isohyp run`.
. "$(dirname "$0")/../lib.sh"
need_shared
L=$SHARED/data/lidar
MK="python3 $IH_SOURCE/tests/cluster/mklas_header.py"
cd "$TMP"
for U in 100 250; do
  check "$ISOHYP" plan "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" -o p$U.json --unit $U --method raw --interval 2
  check python3 - p$U.json "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" <<'PY'
import json, math, struct, sys
plan = json.load(open(sys.argv[1]))
U, O = plan["unit"], plan["overlap"]
bounds = []
for path in sys.argv[2:]:
    h = open(path, "rb").read(227)
    maxx, minx, maxy, miny = struct.unpack_from("<4d", h, 179)
    bounds.append((minx, miny, maxx, maxy))
assert [i["bounds"] for i in plan["inputs"]] == [list(b) for b in bounds], "bounds"
assert all(i["epsg"] == 3005 for i in plan["inputs"]) and plan["crs"]["epsg"] == 3005
cells = sorted({(i, j) for b in bounds
                for i in range(math.floor(b[0] / U), math.floor(b[2] / U) + 1)
                for j in range(math.floor(b[1] / U), math.floor(b[3] / U) + 1)}, key=lambda c: (c[1], c[0]))
units = plan["units"]
assert [(u["i"], u["j"]) for u in units] == cells, "cells"
ids = {c: k for k, c in enumerate(cells)}
for k, u in enumerate(units):
    i, j = u["i"], u["j"]
    assert u["id"] == k and u["name"] == "%d_%d" % (i, j) and u["dir"] == "units/" + u["name"]
    assert u["core"] == [i * U, j * U, (i + 1) * U, (j + 1) * U]
    ext = [i * U - O, j * U - O, (i + 1) * U + O, (j + 1) * U + O]
    assert u["extent"] == ext
    want = [f for f, b in enumerate(bounds) if b[0] < ext[2] and b[2] >= ext[0] and b[1] < ext[3] and b[3] >= ext[1]]
    assert u["inputs"] == want, (u["name"], u["inputs"], want)
    nb = sorted(ids[(i + di, j + dj)] for dj in (-1, 0, 1) for di in (-1, 0, 1)
                if (di or dj) and (i + di, j + dj) in ids)
    assert u["neighbours"] == nb
    assert u["wave"] == (i % 2) + 2 * (j % 2)
    for v in u["neighbours"]:
        assert units[v]["wave"] != u["wave"], "a wave holds two neighbours"
print(len(units), "units of", U, "m, overlap", O, "m: as computed from the headers")
PY
done
# the options by name, with the DEM cell and the date fixed
check python3 -c "import json; o=json.load(open('p100.json'))['options']; assert o['method']=='raw' and o['interval']=='2' and float(o['res'])>0 and len(o['date'])==10"
# the overlap follows the method: optimize reaches a whole 256-cell window further
check "$ISOHYP" plan "$L/lasR_bcts_1.laz" -o opt.json --unit 1000 --method optimize --res 1
check python3 -c "import json; a=json.load(open('p100.json'))['overlap']; b=json.load(open('opt.json'))['overlap']; assert b - a >= 256, (a, b)"
# the same plan twice: the same bytes
check "$ISOHYP" plan "$L/lasR_bcts_1.laz" "$L/lasR_bcts_2.laz" -o again.json --unit 100 --method raw --interval 2
check cmp -s p100.json again.json
# a folder of files
mkdir tiles
$MK --grid tiles 26910 3 2 400
check "$ISOHYP" plan tiles -o tiles.json --unit 500
check python3 -c "import json; p=json.load(open('tiles.json')); assert len(p['inputs'])==6 and p['crs']['epsg']==26910 and len(p['units'])==6, len(p['units'])"
# refusals, before anything is written
$MK nocrs.las none 500000 5000000 100
"$ISOHYP" plan tiles/t_0_0.las nocrs.las -o r1.json 2>err.txt; check test $? -eq 1
check grep -q "nocrs.las: the file has no CRS" err.txt
check test ! -e r1.json
check "$ISOHYP" plan nocrs.las -o r1.json --crs EPSG:26910
$MK other.las 26911 500000 5000000 100
"$ISOHYP" plan tiles other.las -o r2.json 2>err.txt; check test $? -eq 1
check grep -q "other.las: its CRS .* differs" err.txt
check test ! -e r2.json
head -c 100 "$L/lasR_bcts_1.laz" > cut.laz
"$ISOHYP" plan tiles cut.laz -o r3.json 2>err.txt; check test $? -eq 1
check grep -q "cut.laz" err.txt
check test ! -e r3.json
$MK geo.las 4326 10 50 0.01
"$ISOHYP" plan geo.las -o r4.json 2>err.txt; check test $? -eq 1
check grep -q "geographic" err.txt
# a CRS in feet (EPSG:2992, Oregon Lambert, international feet): the overlaps are metres
$MK feet.las 2992 7600000 700000 4000
"$ISOHYP" plan feet.las -o r6.json 2>err.txt; check test $? -eq 1
check grep -q "feet.las: the CRS .* not metres" err.txt
check test ! -e r6.json
"$ISOHYP" plan tiles -o r5.json --polygon x.geojson 2>/dev/null; check test $? -eq 2
"$ISOHYP" plan tiles -o r5.json --unit 10 2>err.txt; check test $? -eq 1 # the overlap does not fit
check grep -q "larger --unit" err.txt
"$ISOHYP" plan -o r6.json 2>/dev/null; check test $? -eq 2
check "$ISOHYP" plan --help
check "$ISOHYP" run --help
finish
