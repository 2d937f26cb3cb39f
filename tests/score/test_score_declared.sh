#!/usr/bin/env bash
# tests/score/test_score_declared.sh: the declared direction of a contour file (contour.h,
# field "higher"; issue 16). A synthetic ridge T = 100 - |x - 50| / 2 (101 x 101 cells of
# 1 m, written as an ASCII grid and turned into a GeoTIFF by gdal_translate) and two lines
# at level 95 on its flanks, x = 40 and x = 60, both drawn northwards: the west one runs
# with higher ground on its right, the east one backwards. No neighbour of either line
# rises (the other line is at the same level, T's corners are lower), so the direction
# decides the gradient at its vertices (score.h, eq. 3.3) and the score differs with it.
#   - declared "right" on both: `isohyp score` keeps them (read.declared 2, reversed 0);
#   - no field: the DEM orients them (declared 0, reversed 1: the east line turned);
#   - declared "left" on the east line (which then runs as declared): reversed 1,
#     declared 2, and the same S as the oriented set;
#   - the independent checker tests/cgal/score_reference (CGAL, GEOS, GDAL) honours the
#     same field: it agrees with isohyp on each set (S to 1%, mse to 1%), and in both the
#     backwards-declared set scores more than 1.2 times the oriented one (1.42);
#   - `isohyp contours` writes "higher": "right" on every line (GeoJSON, GeoPackage), and
#     its raw isolines read back are all declared, none reversed.
# Needs the reference program (built when CGAL and GEOS are installed; missing: FAIL).
source "$(dirname "$0")/../lib.sh"
REF=${IH_SCORE_REFERENCE:-}
if [ -z "$REF" ] || [ ! -x "$REF" ]; then
  echo "FAIL: tests/cgal/score_reference is not built (CGAL or GEOS missing: libcgal-dev," \
    "libgeos-dev, see scripts/install-deps.sh)" >&2
  exit 1
fi
python3 - "$TMP" <<'PY'
import json, sys
d = sys.argv[1]
with open(d + "/t.asc", "w") as f:
    f.write("ncols 101\nnrows 101\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n")
    for j in range(101):
        f.write(" ".join("%.6g" % (100 - abs(i + 0.5 - 50.5) / 2) for i in range(101)) + "\n")
# cell centres at 0.5 .. 100.5; T = 95 at x = 40.5 and x = 60.5
def line(x, north, higher):
    ys = [1.0 + 2 * k for k in range(50)]
    if not north:
        ys.reverse()
    p = {"level": 95.0}
    if higher:
        p["higher"] = higher
    return {"type": "Feature", "properties": p,
            "geometry": {"type": "LineString", "coordinates": [[x, y] for y in ys]}}
sets = {
    "declared": [line(40.5, True, "right"), line(60.5, True, "right")],
    "plain": [line(40.5, True, None), line(60.5, True, None)],
    "left": [line(40.5, True, "right"), line(60.5, True, "left")],
}
for k, feats in sets.items():
    json.dump({"type": "FeatureCollection", "features": feats}, open("%s/%s.geojson" % (d, k), "w"))
PY
check test $? -eq 0
gdal_translate -q -a_srs EPSG:32633 "$TMP/t.asc" "$TMP/t.tif"
check test -f "$TMP/t.tif"
J=$TMP/answers.txt
: >"$J"
for s in declared plain left; do
  printf '%s\t' "$s" >>"$J"
  "$ISOHYP" score "$TMP/t.tif" "$TMP/$s.geojson" --interval 2.5 --json | tr -d '\n' >>"$J"
  check test "${PIPESTATUS[0]}" -eq 0
  printf '\t' >>"$J"
  "$REF" "$TMP/t.tif" "$TMP/$s.geojson" --interval 2.5 >>"$J"
  check test $? -eq 0
done
# isohyp's own files declare their direction
"$ISOHYP" contours "$TMP/t.tif" -o "$TMP/own.geojson" --method raw --interval 2.5 >/dev/null
check test $? -eq 0
"$ISOHYP" contours "$TMP/t.tif" -o "$TMP/own.gpkg" --method raw --interval 2.5 >/dev/null
check test $? -eq 0
for e in geojson gpkg; do
  printf 'own_%s\t' "$e" >>"$J"
  "$ISOHYP" score "$TMP/t.tif" "$TMP/own.$e" --interval 2.5 --json | tr -d '\n' >>"$J"
  check test "${PIPESTATUS[0]}" -eq 0
  printf '\t{}\n' >>"$J"
  n=$(ogrinfo -q -ro -where "higher = 'right'" "$TMP/own.$e" contours | grep -c 'OGRFeature(contours)')
  m=$(ogrinfo -q -ro "$TMP/own.$e" contours | grep -c 'OGRFeature(contours)')
  check test "$m" -gt 0
  check test "$n" -eq "$m"
done
python3 - "$J" <<'PY'
import json, sys
A = {}
for line in open(sys.argv[1]):
    k, a, b = line.rstrip("\n").split("\t")
    A[k] = (json.loads(a), json.loads(b))
bad = []
def need(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        bad.append(what)
def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)
for k in ("declared", "plain", "left"):
    a, b = A[k]
    need(rel(a["S"], b["S"]) <= 0.01 and rel(a["mse"], b["mse"]) <= 0.01,
         "%s: isohyp S %.6g mse %.6g, reference S %.6g mse %.6g" % (k, a["S"], a["mse"], b["S"], b["mse"]))
r = {k: A[k][0]["read"] for k in A}
need(r["declared"]["declared"] == 2 and r["declared"]["reversed"] == 0, "declared kept %r" % r["declared"])
need(r["plain"]["declared"] == 0 and r["plain"]["reversed"] == 1, "undeclared oriented %r" % r["plain"])
need(r["left"]["declared"] == 2 and r["left"]["reversed"] == 1, "declared left reversed %r" % r["left"])
for i, who in ((0, "isohyp"), (1, "reference")):
    sd, sp, sl = A["declared"][i]["S"], A["plain"][i]["S"], A["left"][i]["S"]
    need(sd > 1.2 * sp, "%s: the backwards-declared set scores %.4g, the oriented %.4g" % (who, sd, sp))
    need(rel(sl, sp) <= 1e-9, "%s: declared left %.9g = oriented %.9g" % (who, sl, sp))
for e in ("own_geojson", "own_gpkg"):
    a = A[e][0]
    need(a["read"]["declared"] == a["read"]["features"] > 0 and a["read"]["reversed"] == 0,
         "%s: every line declared, none reversed %r" % (e, a["read"]))
sys.exit(1 if bad else 0)
PY
check test $? -eq 0
finish
