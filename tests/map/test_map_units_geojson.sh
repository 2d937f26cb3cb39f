#!/usr/bin/env bash
# tests/map/test_map_units_geojson.sh: a map in work units writes `--geojson FILE.geojson`
# (the merge's GeoJSON, src/cluster/merge_write.c), not only .gpkg, and `isohyp merge -o
# X.geojson` works:
#   1. a 300 m demo survey with --map-unit 250 (4 units, as tests/map/test_map_units.sh):
#      the run with --geojson v.geojson is mapped in units (its log says so) and its
#      GeoJSON holds, read by GDAL (python, OGR's Length / GetArea), the same features per
#      code, the same length per code and level and the same area per code (to 1e-9) as
#      the .gpkg of the same run; byte-identical between two runs;
#   2. it is the in-memory map's kind of GeoJSON: the same "crs" member (the map's CRS, as
#      GDAL's GeoJSON driver names it) and the same property names, and its contours
#      declare their direction, which holds (tests/map/contour_direction.py);
#   3. `isohyp merge` of the plan `isohyp plan` makes (units run by `isohyp run`) to
#      .geojson equals its merge to .gpkg the same way; `--sheet` with .geojson is a usage
#      error (exit 2) and a merge with a unit missing writes no .geojson (exit 1).
. "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
PY=/usr/bin/python3
need_tool ogr2ogr "$PY"
need_python "python3-gdal or python3-numpy" 'from osgeo import gdal, ogr; import numpy'
cd "$TMP"
check "$ISOHYP" demo -o demo --size 300 --density 2 >/dev/null
OPTS=(--declination 0 --res 0.5 --bezier-error 0 --form-lines --templates=off --threads 2)
same() { # A B WHAT: counts per code, length per code and level, area per code (GDAL)
  "$PY" - "$1" "$2" "$3" <<'PY'
import collections, sys
from osgeo import ogr
def sums(name):
    n, L, A = collections.Counter(), collections.defaultdict(float), collections.defaultdict(float)
    ds = ogr.Open(name)  # kept while its layer is read
    for f in ds.GetLayerByName("map"):
        c, g = f.GetField("code"), f.GetGeometryRef()
        n[c] += 1
        dim = g.GetDimension()
        L[(c, f.GetField("level") or 0.0)] += g.Length() if dim == 1 else 0.0
        A[c] += g.GetArea() if dim == 2 else 0.0
    return n, L, A
(na, La, Aa), (nb, Lb, Ab) = sums(sys.argv[1]), sums(sys.argv[2])
close = lambda a, b: all(abs(a.get(k, 0) - b.get(k, 0)) <= 1e-9 * max(1.0, abs(b.get(k, 0))) for k in set(a) | set(b))
ok = na == nb and sum(na.values()) > 0 and close(La, Lb) and close(Aa, Ab) and len(La) > 1
print("%s: %d features in %d codes, %d codes and levels, %s" % (sys.argv[3], sum(na.values()), len(na), len(La),
      "the same" if ok else "DIFFERENT: %r / %r" % (na, nb)))
sys.exit(0 if ok else 1)
PY
}
# ---- 1. the map in units --------------------------------------------------------------
check "$ISOHYP" map demo/demo.las -o u.omap --geojson u.gpkg --map-unit 250 "${OPTS[@]}" >u1.log 2>&1
check "$ISOHYP" map demo/demo.las -o v.omap --geojson v.geojson --map-unit 250 "${OPTS[@]}" >v1.log 2>&1
check grep -q "mapped in 4 work units of 250 m" v1.log
check "$ISOHYP" map demo/demo.las -o w.omap --geojson w.geojson --map-unit 250 "${OPTS[@]}" >/dev/null 2>&1
check cmp -s v.geojson w.geojson
check cmp -s u.omap v.omap
check same u.gpkg v.geojson "map in units, .geojson against .gpkg"
# ---- 2. the in-memory map's kind of GeoJSON -------------------------------------------
check "$ISOHYP" map demo/demo.las -o m.omap --geojson m.geojson --dem m.tif --map-unit none "${OPTS[@]}" >/dev/null 2>&1
"$PY" - m.geojson v.geojson <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
props = [sorted({k for f in d["features"] for k in f["properties"]}) for d in (a, b)]
print("crs: %s / %s; properties: %s / %s" % (a.get("crs"), b.get("crs"), props[0], props[1]))
sys.exit(0 if a.get("crs") and a.get("crs") == b.get("crs") and props[0] == props[1] and a["name"] == b["name"] else 1)
PY
check test $? -eq 0
check "$PY" "$HERE/contour_direction.py" m.tif v.geojson
# ---- 3. isohyp merge to .geojson ------------------------------------------------------
mkdir plan
check "$ISOHYP" plan demo/demo.las -o plan/PLAN.json --unit 250 "${OPTS[@]}" >/dev/null
for id in 0 1 2 3; do check "$ISOHYP" run plan/PLAN.json --unit "$id" --threads 2 >/dev/null 2>&1; done
check "$ISOHYP" merge plan/PLAN.json -o p.gpkg --declination 0 >/dev/null
check "$ISOHYP" merge plan/PLAN.json -o p.geojson --declination 0 >/dev/null
check same p.gpkg p.geojson "isohyp merge, .geojson against .gpkg"
check same v.geojson p.geojson "isohyp merge against the map in units"
"$ISOHYP" merge plan/PLAN.json -o s.geojson --sheet 100x100 >/dev/null 2>&1
check test $? -eq 2
rm -f "$(ls -d plan/units/* | head -1)/unit.json"
"$ISOHYP" merge plan/PLAN.json -o miss.geojson --declination 0 >miss.log 2>&1
check test $? -eq 1
check grep -q "missing or incomplete" miss.log
check test ! -e miss.geojson
finish
