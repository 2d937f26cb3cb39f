#!/usr/bin/env bash
# tests/score/test_score_reference.sh: `isohyp score` against an independent S_λ
# (tests/cgal/score_reference.cpp: GDAL/OGR reading, GEOS normal form, CGAL's natural
# neighbours and Sibson Z1, written from the convention of isohyp/score.h), issue 16 item 2.
# DEMs: three 256 x 256 windows of the shared 1 m DTM (offsets 100,100, 500,100, 700,600) and
# 256 x 256 windows of the 0.5 m DEMs `isohyp dem` grids from two shared lidar files
# (lasR_bcts_1, a forest survey; lidaRtRee_chablais_steep, a steep mountain slope). On
# each, at intervals 5 m and 2.5 m, three contour sets: `isohyp contours --method raw`
# and `--method smooth` (GeoJSON) and gdal_contour's lines (GeoPackage, field "level",
# running half a cell past the cell centres, so clipped by the normal form); on the DTM
# windows at 2.5 m also the raw lines reversed and without their declared direction
# (contour.h's field "higher"), which both must turn back (all but
# marching squares' 1e-4 m slivers, which have no side: S and mse to 0.5%). Each set is
# scored by both; they must agree to 10% in S and 2% in mse, and rank the three sets of a
# DEM and interval the same way by S (a pair whose reference S differ by under 1% is a tie,
# not ranked). Needs the reference program (built when CGAL and
# GEOS are installed; missing, the test fails).
source "$(dirname "$0")/../lib.sh"
need_shared
REF=${IH_SCORE_REFERENCE:-}
if [ -z "$REF" ] || [ ! -x "$REF" ]; then
  echo "FAIL: tests/cgal/score_reference is not built (CGAL or GEOS missing: libcgal-dev," \
    "libgeos-dev, see scripts/install-deps.sh)" >&2
  exit 1
fi
D="$SHARED/data/dem/alsroads_j5gr_dtm_north.tif"
L="$SHARED/data/lidar"
J=$TMP/answers.txt
: >"$J"

# the DEMs
dems=()
for off in "100 100" "500 100" "700 600"; do
  set -- $off
  gdal_translate -q -srcwin "$1" "$2" 256 256 "$D" "$TMP/dtm_$1_$2.tif"
  check test -f "$TMP/dtm_$1_$2.tif"
  dems+=("dtm_$1_$2")
done
for f in lasR_bcts_1 lidaRtRee_chablais_steep; do
  "$ISOHYP" dem "$L/$f.laz" -o "$TMP/full_$f.tif" --threads 1 2>/dev/null
  check test $? -eq 0
  gdal_translate -q -srcwin 128 128 256 256 "$TMP/full_$f.tif" "$TMP/$f.tif"
  check test -f "$TMP/$f.tif"
  dems+=("$f")
done

for d in "${dems[@]}"; do
  W=$TMP/$d.tif
  for iv in 5 2.5; do
    k=${d}_$iv
    "$ISOHYP" contours "$W" -o "$TMP/${k}_raw.geojson" --method raw --interval "$iv" >/dev/null
    check test $? -eq 0
    "$ISOHYP" contours "$W" -o "$TMP/${k}_smooth.geojson" --method smooth --interval "$iv" >/dev/null
    check test $? -eq 0
    gdal_contour -q -a level -i "$iv" "$W" "$TMP/${k}_gdal.gpkg"
    check test -f "$TMP/${k}_gdal.gpkg"
    sets="raw.geojson smooth.geojson gdal.gpkg"
    if [ "$iv" = 2.5 ] && [ "${d#dtm_}" != "$d" ]; then
      # the raw lines run backwards: both scorers turn them uphill-right from the DEM
      python3 - "$TMP/${k}_raw.geojson" "$TMP/${k}_reversed.geojson" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for f in d["features"]:
    f["geometry"]["coordinates"].reverse()
    f["properties"].pop("higher", None)  # undeclared: both must orient them by the DEM
json.dump(d, open(sys.argv[2], "w"))
PY
      check test $? -eq 0
      sets="$sets reversed.geojson"
    fi
    for s in $sets; do
      c=$TMP/${k}_$s
      printf '%s\t%s\t%s\t' "$d" "$iv" "${s%%.*}" >>"$J"
      "$ISOHYP" score "$W" "$c" --interval "$iv" --json | tr -d '\n' >>"$J"
      check test "${PIPESTATUS[0]}" -eq 0
      printf '\t' >>"$J"
      "$REF" "$W" "$c" --interval "$iv" >>"$J"
      check test $? -eq 0
    done
  done
done

python3 - "$J" <<'PY'
import json, sys
rows = {}
bad = []
def need(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        bad.append(what)
for line in open(sys.argv[1]):
    d, iv, s, a, b = line.rstrip("\n").split("\t")
    a, b = json.loads(a), json.loads(b)
    rows.setdefault((d, iv), {})[s] = (a, b)
    dS = abs(a["S"] - b["S"]) / b["S"]
    dm = abs(a["mse"] - b["mse"]) / b["mse"]
    need(dS <= 0.10 and dm <= 0.02,
         "%-26s %-4s %-6s S %.5g ref %.5g (%.2f%%)  mse %.5g ref %.5g (%.2f%%)  "
         "lambda*energy %.4g ref %.4g  lines %d ref %d"
         % (d, iv, s, a["S"], b["S"], 100 * dS, a["mse"], b["mse"], 100 * dm,
            a["lambda"] * a["energy"], b["lambda_energy"], a["lines"], b["lines"]))
for (d, iv), sets in sorted(rows.items()):
    names = sorted(sets)
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            (ai, bi), (aj, bj) = sets[names[i]], sets[names[j]]
            if abs(bi["S"] - bj["S"]) < 0.01 * max(bi["S"], bj["S"]):
                continue  # a tie
            need((ai["S"] < aj["S"]) == (bi["S"] < bj["S"]),
                 "%s %s: %s %s %s the same way (isohyp %.4g %.4g, ref %.4g %.4g)"
                 % (d, iv, names[i], "<" if bi["S"] < bj["S"] else ">", names[j],
                    ai["S"], aj["S"], bi["S"], bj["S"]))
need(len(rows) == 10, "%d DEM x interval cases of 10" % len(rows))
for (d, iv), sets in sorted(rows.items()):
    if "reversed" in sets:
        (a, b), (ra, rb) = sets["raw"], sets["reversed"]
        # to 0.5%: marching squares' slivers (rings 1e-4 m wide along a row of samples at
        # the level, 1 m long: kept by the normal form) have no side to vote by
        ok = all(abs(r[k] - x[k]) <= 0.005 * x[k] for r, x in ((ra, a), (rb, b)) for k in ("S", "mse"))
        need(ok and ra["read"]["reversed"] >= ra["lines"] - 2,
             "%s %s: the reversed raw lines score as raw in both: S %.6g %.6g, mse %.6g %.6g "
             "(isohyp turned %d of %d)" % (d, iv, ra["S"], rb["S"], ra["mse"], rb["mse"],
                                          ra["read"]["reversed"], ra["lines"]))
sys.exit(1 if bad else 0)
PY
check test $? -eq 0
finish
