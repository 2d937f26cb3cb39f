#!/usr/bin/env bash
# tests/score/test_score_normal_form.sh: the normal form of a contour set before it is
# scored (isohyp/score.h: clip, simplify, drop the lines under epsilon), on the shared
# 1 m DTM (issue 16):
#   - three 256 x 256 windows (offsets 100,100 / 500,100 / 700,600): `isohyp contours
#     --method raw --interval 2.5` scored with `isohyp score --interval 2.5` gives S in
#     single digits (it was 1.4e8, 2.7e8, 2.2e8 while marching squares' 1e-5 m rings were
#     scored); the unsimplified lines (contours --simplify 0) score the same in normal
#     form, while with --simplify 0 --knoll-max 0 (no normal form, no dots) they carry an energy above 1e6 (so
#     the windows do hold such rings);
#   - gdal_contour's lines of a smoothed window (running half a cell past the DEM's
#     pixel centres, so clipped by the score): their energy clipped to the window is within
#     a factor 1.5 of their energy unclipped (scored against the window padded by 4 cells);
#   - `--json --lines`: the shares sum to 1, the F sum to the energy, sorted by F; a ring
#     of radius 0.08 m planted into those lines (extent 0.16 m, above epsilon) is the top
#     line (with --knoll-max 0); a ring of radius 0.03 m (under epsilon) is dropped, and kept
#     with --simplify 0; with the default --knoll-max (160 m²) the 0.08 m ring is a dot: listed
#     with F 0, the energy that of the set without it (score.h "Dots").
source "$(dirname "$0")/../lib.sh"
need_shared
D="$SHARED/data/dem/alsroads_j5gr_dtm_north.tif"
J=$TMP/answers.txt
: >"$J"
answer() { local name=$1; shift; printf '%s\t' "$name" >>"$J"; "$@" >>"$J"; check test $? -eq 0; }

for off in "100 100" "500 100" "700 600"; do
  set -- $off
  W=$TMP/w_$1_$2.tif
  gdal_translate -q -srcwin "$1" "$2" 256 256 "$D" "$W"
  "$ISOHYP" contours "$W" -o "$TMP/raw_$1_$2.geojson" --method raw --interval 2.5 >/dev/null
  check test $? -eq 0
  answer "raw_$1_$2" "$ISOHYP" score "$W" "$TMP/raw_$1_$2.geojson" --interval 2.5 --json
  "$ISOHYP" contours "$W" -o "$TMP/raw0_$1_$2.geojson" --method raw --interval 2.5 --simplify 0 >/dev/null
  check test $? -eq 0
  answer "raw0_$1_$2" "$ISOHYP" score "$W" "$TMP/raw0_$1_$2.geojson" --interval 2.5 --json --simplify 0 \
    --knoll-max 0
  answer "raw0n_$1_$2" "$ISOHYP" score "$W" "$TMP/raw0_$1_$2.geojson" --interval 2.5 --json
  answer "own_$1_$2" "$ISOHYP" score "$W" --interval 2.5 --json
done

# a smoothed window (4 m averages, back to 1 m by cubic splines) and gdal_contour's lines
W=$TMP/w_100_100.tif
gdalwarp -q -tr 4 4 -r average "$W" "$TMP/w4.tif"
te=$(gdalinfo -json "$W" | python3 -c '
import json, sys
c = json.load(sys.stdin)["cornerCoordinates"]
print(c["lowerLeft"][0], c["lowerLeft"][1], c["upperRight"][0], c["upperRight"][1])')
gdalwarp -q -te $te -tr 1 1 -r cubicspline "$TMP/w4.tif" "$TMP/s.tif"
gdal_translate -q -a_nodata -9999 -srcwin -4 -4 264 264 "$TMP/s.tif" "$TMP/pad.tif"
gdal_contour -q -a ELEV -i 2.5 "$TMP/s.tif" "$TMP/gc.geojson"
check test -f "$TMP/gc.geojson"
answer clipped "$ISOHYP" score "$TMP/s.tif" "$TMP/gc.geojson" --interval 2.5 --json
answer unclipped "$ISOHYP" score "$TMP/pad.tif" "$TMP/gc.geojson" --interval 2.5 --json
# planted rings at the window's centre
python3 - "$TMP/gc.geojson" "$TMP/s.tif" "$TMP" <<'PY'
import json, math, subprocess, sys
d = json.load(open(sys.argv[1]))
gt = json.loads(subprocess.check_output(["gdalinfo", "-json", sys.argv[2]]))["geoTransform"]
cx, cy = gt[0] + 128.3 * gt[1], gt[3] + 128.3 * gt[5]
for name, r in (("ring_big", 0.08), ("ring_small", 0.03)):
    ring = [[cx + r * math.cos(2 * math.pi * k / 12), cy + r * math.sin(2 * math.pi * k / 12)]
            for k in range(12)]
    ring.append(ring[0])
    e = dict(d)
    e["features"] = d["features"] + [{"type": "Feature", "properties": {"ELEV": 1234.5},
                                      "geometry": {"type": "LineString", "coordinates": ring}}]
    json.dump(e, open("%s/%s.geojson" % (sys.argv[3], name), "w"))
PY
answer lines "$ISOHYP" score "$TMP/s.tif" "$TMP/gc.geojson" --interval 2.5 --json --lines
# (--knoll-max 0: the planted rings bend, which the map would draw as dots; see below)
answer big "$ISOHYP" score "$TMP/s.tif" "$TMP/ring_big.geojson" --interval 2.5 --json --lines \
  --knoll-max 0
answer small "$ISOHYP" score "$TMP/s.tif" "$TMP/ring_small.geojson" --interval 2.5 --json --lines \
  --knoll-max 0
answer small0 "$ISOHYP" score "$TMP/s.tif" "$TMP/ring_small.geojson" --interval 2.5 --json --lines \
  --simplify 0 --knoll-max 0
# the same ring with the default --knoll-max (160 m²): a dot, no energy (score.h "Dots")
answer bigdot "$ISOHYP" score "$TMP/s.tif" "$TMP/ring_big.geojson" --interval 2.5 --json --lines

python3 - "$J" <<'PY'
import json, sys
A = {}
for line in open(sys.argv[1]):
    name, js = line.split("\t", 1)
    A[name] = json.loads(js)
bad = []
def need(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        bad.append(what)
for off in ("100_100", "500_100", "700_600"):
    a, a0, o = A["raw_" + off], A["raw0_" + off], A["own_" + off]
    need(a["S"] < 10, "window %s: S %.4g mse %.4g energy %.4g < 10" % (off, a["S"], a["mse"], a["energy"]))
    need(o["S"] < 10, "window %s: own isolines S %.4g < 10" % (off, o["S"]))
    n = A["raw0n_" + off]
    need(abs(n["S"] - a["S"]) <= 0.05 * a["S"],
         "window %s: unsimplified raw lines in normal form S %.4g ~ %.4g" % (off, n["S"], a["S"]))
    need(a0["energy"] > 1e6, "window %s: --simplify 0 energy %.4g > 1e6 (the rings are there)"
         % (off, a0["energy"]))
    need(a0["lines"] > a["lines"], "window %s: lines %d > %d dropped" % (off, a0["lines"], a["lines"]))
c, u = A["clipped"], A["unclipped"]
need(u["energy"] > 0 and 1 / 1.5 <= c["energy"] / u["energy"] <= 1.5,
     "gdal_contour energy clipped %.4g vs unclipped %.4g" % (c["energy"], u["energy"]))
for name in ("lines", "big", "small", "small0"):
    a = A[name]
    b = a["by_line"]
    need(len(b) == a["lines"], "%s: %d lines listed of %d" % (name, len(b), a["lines"]))
    need(abs(sum(x["share"] for x in b) - 1) < 1e-9, "%s: shares sum to 1" % name)
    need(abs(sum(x["F"] for x in b) - a["energy"]) <= 1e-9 * a["energy"], "%s: F sum to energy" % name)
    need(all(b[i]["F"] >= b[i + 1]["F"] for i in range(len(b) - 1)), "%s: sorted by F" % name)
top = A["big"]["by_line"][0]
need(top["level"] == 1234.5 and top["closed"] and 0.3 < top["length"] < 0.51 and top["share"] > 0.9,
     "the planted ring of radius 0.08 m is the top line: %r" % top)
need(A["big"]["lines"] == A["lines"]["lines"] + 1, "the ring of radius 0.08 m is kept")
need(A["small"]["lines"] == A["lines"]["lines"], "the ring of radius 0.03 m is dropped")
need(A["small0"]["lines"] == A["lines"]["lines"] + 1 and A["small0"]["by_line"][0]["level"] == 1234.5,
     "with --simplify 0 the ring of radius 0.03 m is kept and on top")
d = A["bigdot"]
ring = [x for x in d["by_line"] if x["level"] == 1234.5]
need(d["lines"] == A["big"]["lines"] and len(ring) == 1 and ring[0]["dot"] and ring[0]["F"] == 0,
     "with the default --knoll-max the ring of radius 0.08 m is a dot with F 0: %r" % ring)
need(abs(d["energy"] - A["lines"]["energy"]) <= 1e-9 * A["lines"]["energy"],
     "a dot adds no energy: %.10g vs %.10g" % (d["energy"], A["lines"]["energy"]))
sys.exit(1 if bad else 0)
PY
check test $? -eq 0
finish
