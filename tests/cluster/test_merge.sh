# tests/cluster/test_merge.sh: `isohyp merge` (issue 14 item 5) against the one-machine
# `isohyp map` of the same area. The work units are made here, independently of
# `isohyp run` and of the merge: a plan of 2 x 4 units of 150 m (64 m overlap) over the
# shared lasR_bcts_1 + lasR_bcts_2 files, written per the contract (docs/cluster.md); each
# unit's objects by `isohyp map --polygon EXTENT --geojson` on its extent, cut to its core
# box by ogr2ogr -clipsrc (lines cut as lines: closed contours are made lines first).
# Checks, with ogr2ogr/ogrinfo (GDAL, SpatiaLite SQL) and Python on the GeoPackages:
#   - the contour count of the merge is the one-machine map's, within 3 % (the units'
#     contours are computed separately: a contour that only grazes a core edge in one
#     unit's computation can be cut differently there);
#   - no line end of the merge lies on an interior unit edge (1 mm) unless the
#     one-machine map has a line end there too (a true end);
#   - total contour length per level within 0.5 % of the one-machine map;
#   - same-code areas no longer meet along an interior edge (dissolved);
#   - the .omap's reference point is the merged area's centre (the inputs' bounds within
#     the units' cores), each sheet's its own sheet's centre; --sheet makes the expected
#     files; the .omap and the sheets open in OpenOrienteering Mapper without a warning,
#     and Mapper's re-save of the .omap changes nothing but formatting;
#   - --polygon clips (nothing outside it);
#   - a unit without unit.json: exit 1, the message names it, no output.
. "$(dirname "$0")/../lib.sh"
need_shared
[ -n "${IH_KEEP_TMP:-}" ] && { trap - EXIT; echo "TMP=$TMP (kept)"; }
L=$SHARED/data/lidar
TOOLS=$SHARED/tools/mapper
for t in ogr2ogr ogrinfo python3 Mapper Xvfb xdotool import; do
  command -v $t >/dev/null || { echo "FATAL: $t is missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
done
MAPOPT=(--interval 1 --declination 0)
export LC_ALL=C

# ---- the plan (the contract's PLAN.json, version 1) -------------------------------------
"$ISOHYP" info --json "$L/lasR_bcts_1.laz" > "$TMP/i1.json" && "$ISOHYP" info --json "$L/lasR_bcts_2.laz" > "$TMP/i2.json"
check [ $? -eq 0 ]
python3 - "$TMP" "$L" <<'EOF' || { echo "FATAL: cannot write the plan" >&2; exit 1; }
import json, sys, os
tmp, L = sys.argv[1], sys.argv[2]
unit, ov, ox, oy = 150.0, 64.0, 884970.0, 629150.0
inputs = []
for k, name in enumerate(["lasR_bcts_1.laz", "lasR_bcts_2.laz"]):
    i = json.load(open(os.path.join(tmp, "i%d.json" % (k + 1))))
    b = i["bounds"]
    inputs.append({"path": os.path.join(L, name), "bounds": [b["min"][0], b["min"][1], b["max"][0], b["max"][1]],
                   "points": i["points"], "epsg": 3005})
units = []
for j in range(4):
    for i in range(2):
        core = [ox + i * unit, oy + j * unit, ox + (i + 1) * unit, oy + (j + 1) * unit]
        units.append({"id": len(units), "name": "%d_%d" % (i, j), "i": i, "j": j, "dir": "units/%d_%d" % (i, j),
                      "core": core, "extent": [core[0] - ov, core[1] - ov, core[2] + ov, core[3] + ov],
                      "inputs": [0, 1], "neighbours": [], "wave": (i % 2) + 2 * (j % 2)})
plan = {"isohyp_plan": 1, "crs": {"epsg": 3005, "wkt": ""}, "unit": unit, "overlap": ov, "grid_origin": [ox, oy],
        "options": {"interval": "1", "method": "smooth"}, "inputs": inputs, "waves": 4, "units": units}
json.dump(plan, open(os.path.join(tmp, "plan.json"), "w"), indent=1)
for u in units:
    print(u["name"], *u["core"], file=open(os.path.join(tmp, "units.txt"), "a"))
EOF

# ---- the units: isohyp map on each extent, cut to the core ------------------------------
mkdir -p "$TMP/units"
cat > "$TMP/unit.sh" <<'EOF'
set -e
mode=$1 tmp=$2 name=$3 x0=$4 y0=$5 x1=$6 y1=$7; shift 7
d=$tmp/units/.$name.work; mkdir -p "$d"
if [ "$mode" = map ]; then
python3 -c "
import json,sys; x0,y0,x1,y1=map(float,sys.argv[1:5]); ov=64
print(json.dumps({'type':'FeatureCollection','features':[{'type':'Feature','properties':{},'geometry':{'type':'Polygon','coordinates':[[[x0-ov,y0-ov],[x1+ov,y0-ov],[x1+ov,y1+ov],[x0-ov,y1+ov],[x0-ov,y0-ov]]]}}]}))" $x0 $y0 $x1 $y1 > "$d/ext.geojson"
"$ISOHYP" map "$L1" "$L2" --polygon "$d/ext.geojson" -o "$d/u.omap" --geojson "$d/all.gpkg" --dem "$d/surface.tif" --threads 1 "$@" > "$d/unit.log" 2>&1
else cp "$WHOLE" "$d/all.gpkg"; fi
LC="code IN ('101','102','103','201','202','601')"
ogr2ogr -f GPKG "$d/lines.gpkg" "$d/all.gpkg" -where "$LC" -nlt LINESTRING -nln map
ogr2ogr -f GPKG "$d/objects.gpkg" "$d/lines.gpkg" -clipsrc $x0 $y0 $x1 $y1 -explodecollections -nlt GEOMETRY -nln map
ogr2ogr -f GPKG -append -update "$d/objects.gpkg" "$d/all.gpkg" -where "NOT ($LC)" -clipsrc $x0 $y0 $x1 $y1 -explodecollections -nlt GEOMETRY -nln map
rm -f "$d/lines.gpkg" "$d/all.gpkg" "$d/u.omap"
echo "{\"id\": 0, \"name\": \"$name\", \"status\": \"done\"}" > "$d/unit.json"
mv "$d" "$tmp/units/$name"
EOF
export ISOHYP L1="$L/lasR_bcts_1.laz" L2="$L/lasR_bcts_2.laz" WHOLE="$TMP/whole.gpkg"
# the one-machine map of the whole area
"$ISOHYP" map "$L1" "$L2" -o "$TMP/whole.omap" --geojson "$TMP/whole.gpkg" "${MAPOPT[@]}" >"$TMP/whole.out" 2>&1
check [ $? -eq 0 ]
# set A (units/): each unit mapped on its own extent; set B (cut/units/): the one-machine
# map cut into the same cores, whose pieces meet exactly (a check of the merge alone)
mkdir -p "$TMP/cut/units"
cp "$TMP/plan.json" "$TMP/cut/plan.json"
# shellcheck disable=SC2016
xargs -P 2 -L 1 sh -c 'bash "$0" map "$1" "$2" "$3" "$4" "$5" "$6" --interval 1 --declination 0' "$TMP/unit.sh" "$TMP" < "$TMP/units.txt" 2>"$TMP/units.err" \
  > /dev/null
# shellcheck disable=SC2016
xargs -P 2 -L 1 sh -c 'bash "$0" cut "$1" "$2" "$3" "$4" "$5" "$6"' "$TMP/unit.sh" "$TMP/cut" < "$TMP/units.txt" 2>>"$TMP/units.err" \
  > /dev/null
check [ "$(ls "$TMP/units" | wc -l)" -eq 8 ]
check [ "$(ls "$TMP/cut/units" | wc -l)" -eq 8 ]

# ---- the merges ----------------------------------------------------------------------------
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/merged.gpkg" --declination 0 >"$TMP/m1.out" 2>&1
check [ $? -eq 0 ]
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/merged.omap" --declination 0 >"$TMP/m2.out" 2>&1
check [ $? -eq 0 ]
cat "$TMP/m1.out"

dump() { ogr2ogr -f CSV "$2" "$1" -dialect SQLite -sql \
  "SELECT code, level, ST_GeometryType(geom) AS t, ST_Length(geom) AS len, ST_Area(geom) AS area, ST_AsText(geom) AS wkt FROM map" ; }
"$ISOHYP" merge "$TMP/cut/plan.json" -o "$TMP/cut/merged.gpkg" --declination 0 >"$TMP/cut/m1.out" 2>&1
check [ $? -eq 0 ]
cat "$TMP/cut/m1.out"
dump "$TMP/whole.gpkg" "$TMP/whole.csv"; dump "$TMP/merged.gpkg" "$TMP/merged.csv"; dump "$TMP/cut/merged.gpkg" "$TMP/cut/merged.csv"
cat > "$TMP/check.py" <<'EOF'
# check.py PLAN WHOLE.csv MERGED.csv strict|units: the merge against the one-machine map
import csv, json, sys, re, collections, math
csv.field_size_limit(1 << 30)
plan = json.load(open(sys.argv[1]))
def rows(p): return list(csv.DictReader(open(p)))
W, M, strict = rows(sys.argv[2]), rows(sys.argv[3]), sys.argv[4] == "strict"
tag = "[%s] " % sys.argv[4]
contour = ("101", "102")
def coords(w): return [tuple(map(float, p.split())) for p in re.findall(r"-?[\d.]+ -?[\d.]+", w)]
def lines(R):  # contours: open lines and closed rings (polygons of line symbols), with length
    out = []
    for r in R:
        if r["code"] not in contour: continue
        c = coords(r["wkt"])
        L = float(r["len"]) if "LINE" in r["t"] else sum(math.dist(c[i], c[i + 1]) for i in range(len(c) - 1))
        out.append((float(r["level"]), L, c, "LINE" in r["t"]))
    return out
w, m = lines(W), lines(M)
ok = True
print(tag + "contours: one machine %d, merged %d" % (len(w), len(m)))
if (len(w) != len(m)) if strict else abs(len(w) - len(m)) > max(2, 0.03 * len(w)):
    print("FAIL: contour counts differ"); ok = False
lw, lm = collections.Counter(), collections.Counter()
for lev, L, c, o in w: lw[lev] += L
for lev, L, c, o in m: lm[lev] += L
worst, lim = 0, 1e-6 if strict else 0.005
for lev in sorted(set(lw) | set(lm)):
    rel = abs(lm[lev] - lw[lev]) / max(lw[lev], 1e-9)
    worst = max(worst, rel)
    if rel > lim: print("FAIL: level %g: length %.3f m merged, %.3f m one machine" % (lev, lm[lev], lw[lev])); ok = False
print(tag + "contour length per level: worst difference %.4f %% (limit %g %%)" % (100 * worst, 100 * lim))
xs = sorted({u["core"][k] for u in plan["units"] for k in (0, 2)})[1:-1]
ys = sorted({u["core"][k] for u in plan["units"] for k in (1, 3)})[1:-1]
def edge(p):
    for x in xs:
        if abs(p[0] - x) <= 1e-3: return ("x", x)
    for y in ys:
        if abs(p[1] - y) <= 1e-3: return ("y", y)
wends = [c[i] for lev, L, c, o in w if o for i in (0, -1)]
loose = [(lev, p, edge(p)) for lev, L, c, o in m if o for p in (c[0], c[-1]) if edge(p)]
loose = [e for e in loose if not any(math.dist(e[1], q) < 1.0 for q in wends)]  # not true ends
# units mapped separately may disagree by more than 1 mm where a line crosses an edge: such
# an end must have its partner (same level, same edge) within 1 m; the cut set none at all
far = [e for e in loose if strict or not any(f is not e and f[0] == e[0] and f[2] == e[2] and math.dist(f[1], e[1]) < 1.0 for f in loose)]
print(tag + "merged line ends on an interior unit edge that are not true ends: %d (%d without a partner end within 1 m)" % (len(loose), len(far)))
if far: ok = False
areas = collections.defaultdict(list)
for r in M:
    if r["t"].startswith("POLYGON") and r["code"] not in contour and r["code"] != "103":
        areas[r["code"]].append(coords(r["wkt"]))
shared = 0
for code, polys in areas.items():
    segs = collections.defaultdict(set)
    for k, c in enumerate(polys):
        for a, b in zip(c, c[1:]):
            for x in xs:
                if abs(a[0] - x) < 1e-6 and abs(b[0] - x) < 1e-6 and abs(a[1] - b[1]) > 1e-3: segs[("x", x)].add((k, min(a[1], b[1]), max(a[1], b[1])))
            for y in ys:
                if abs(a[1] - y) < 1e-6 and abs(b[1] - y) < 1e-6 and abs(a[0] - b[0]) > 1e-3: segs[("y", y)].add((k, min(a[0], b[0]), max(a[0], b[0])))
    for key, s in segs.items():
        s = sorted(s, key=lambda t: t[1])
        for i in range(len(s)):
            for j in range(i + 1, len(s)):
                if s[j][1] >= s[i][2] - 1e-3: break
                if s[i][0] != s[j][0]: shared += 1
print(tag + "same-code areas of the merge meeting along an interior edge: %d" % shared)
if shared: ok = False
if strict:  # the cut areas dissolved back: the one-machine map's areas, count and area per code
    def per_code(R):
        c = collections.defaultdict(lambda: [0, 0.0])
        for r in R:
            if r["t"].startswith("POLYGON") and r["code"] not in contour and r["code"] != "103":
                c[r["code"]][0] += 1; c[r["code"]][1] += float(r["area"])
        return c
    a, b = per_code(W), per_code(M)
    for code in sorted(set(a) | set(b)):
        if a[code][0] != b[code][0] or abs(a[code][1] - b[code][1]) > 1e-6 * max(a[code][1], 1):
            print("FAIL: areas %s: one machine %d (%.3f m²), merged %d (%.3f m²)" % (code, a[code][0], a[code][1], b[code][0], b[code][1])); ok = False
    print(tag + "areas per code: one machine %s, merged %s" % ({k: v[0] for k, v in sorted(a.items())}, {k: v[0] for k, v in sorted(b.items())}))
sys.exit(0 if ok else 1)
EOF
check python3 "$TMP/check.py" "$TMP/cut/plan.json" "$TMP/whole.csv" "$TMP/cut/merged.csv" strict
check python3 "$TMP/check.py" "$TMP/plan.json" "$TMP/whole.csv" "$TMP/merged.csv" units

# the georeferencing at the merged area's centre, worked out here from the plan
ref() { python3 -c '
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r"<projected_crs.*?<ref_point x=\"([-0-9.]+)\" y=\"([-0-9.]+)\"", t, re.S)
print(m.group(1), m.group(2))' "$1"; }
centre=$(python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))
c = [min(u["core"][0] for u in p["units"]), min(u["core"][1] for u in p["units"]), max(u["core"][2] for u in p["units"]), max(u["core"][3] for u in p["units"])]
b = [min(i["bounds"][0] for i in p["inputs"]), min(i["bounds"][1] for i in p["inputs"]), max(i["bounds"][2] for i in p["inputs"]), max(i["bounds"][3] for i in p["inputs"])]
a = [max(c[0], b[0]), max(c[1], b[1]), min(c[2], b[2]), min(c[3], b[3])]
print((a[0] + a[2]) / 2, (a[1] + a[3]) / 2, *a)' "$TMP/plan.json")
read -r cx cy ax0 ay0 ax1 ay1 <<<"$centre"
read -r rx ry <<<"$(ref "$TMP/merged.omap")"
check awk -v a="$rx" -v b="$cx" -v c="$ry" -v d="$cy" 'BEGIN{exit !((a-b)^2 < 1e-6 && (c-d)^2 < 1e-6)}'
echo "merged area centre $cx $cy, .omap reference point $rx $ry"

# the declination is the WMM's at that centre (as isohyp magnetic gives it there)
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/dated.omap" --date 2026-06-01 >"$TMP/m6.out" 2>&1
check [ $? -eq 0 ]
read -r lat lon decl <<<"$(python3 -c '
import re, sys
t = open(sys.argv[1]).read()
print(re.search(r"<ref_point_deg lat=\"([-0-9.]+)\" lon=\"([-0-9.]+)\"", t).group(1, 2), re.search(r"<georeferencing [^>]*declination=\"([-0-9.]+)\"", t).group(1))' "$TMP/dated.omap" | tr -d "(),'")"
want=$("$ISOHYP" magnetic "$lat" "$lon" --height-km 0.33 --date 2026-06-01 --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["declination"])')
echo "declination at the centre ($lat, $lon): $decl, isohyp magnetic: $want"
check awk -v a="$decl" -v b="$want" 'BEGIN{exit !(a - b <= 0.0051 && b - a <= 0.0051)}'

# ---- sheets: 100 x 300 m from the area's north-west corner ----------------------------------
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/sheet.omap" --sheet 100x300 --declination 0 >"$TMP/m3.out" 2>&1
check [ $? -eq 0 ]
ncols=$(python3 -c "import math; print(math.ceil(($ax1 - $ax0) / 100 - 1e-9))"); nrows=$(python3 -c "import math; print(math.ceil(($ay1 - $ay0) / 300 - 1e-9))")
nsheets=$(ls "$TMP"/sheet_*_*.omap 2>/dev/null | wc -l)
echo "sheets: $nsheets files for $nrows x $ncols sheets"
check [ "$nsheets" -eq $((nrows * ncols)) ]
for r in $(seq 0 $((nrows - 1))); do for c in $(seq 0 $((ncols - 1))); do
  f=$TMP/sheet_${r}_${c}.omap
  [ -f "$f" ] || { fail "no $f"; continue; }
  read -r sx sy <<<"$(ref "$f")"
  check awk -v a="$sx" -v b="$ax0" -v c="$sy" -v d="$ay1" -v r="$r" -v k="$c" \
    'BEGIN{ex = b + (k + 0.5) * 100; ey = d - (r + 0.5) * 300; exit !((a-ex)^2 < 1e-6 && (c-ey)^2 < 1e-6)}'
done; done

# ---- Mapper opens the merged map and every sheet -----------------------------------------
for m in "$TMP/merged.omap" "$TMP"/sheet_*_*.omap; do
  b=$(basename "$m" .omap)
  bash "$TOOLS/check_omap.sh" "$m" "$TMP/$b.check.png" 40 > "$TMP/$b.check" 2>&1; crc=$?
  [ $crc -eq 3 ] && { bash "$TOOLS/check_omap.sh" "$m" "$TMP/$b.check.png" 60 > "$TMP/$b.check" 2>&1; crc=$?; }
  [ $crc -eq 0 ] && pass || { fail "$b: check_omap.sh exit $crc"; cat "$TMP/$b.check" >&2; }
done

# Mapper's re-save of the merged map changes nothing but formatting (the strong check)
bash "$TOOLS/roundtrip_omap.sh" "$TMP/merged.omap" "$TMP/resaved.omap" > "$TMP/rt.log" 2>&1; rc=$?
[ $rc -eq 3 ] && { bash "$TOOLS/roundtrip_omap.sh" "$TMP/merged.omap" "$TMP/resaved.omap" > "$TMP/rt.log" 2>&1; rc=$?; }
if [ $rc -eq 0 ]; then
  pass
  /usr/bin/python3 "$TOOLS/compare_omap.py" "$TMP/merged.omap" "$TMP/resaved.omap" > "$TMP/cmp.log" 2>&1 \
    && pass || { fail "Mapper changed the merged map"; cat "$TMP/cmp.log" >&2; }
else fail "roundtrip_omap.sh exit $rc"; cat "$TMP/rt.log" >&2; fi

# ---- --polygon: nothing outside it -----------------------------------------------------------
python3 -c "
import json; x0,y0,x1,y1 = 885050,629250,885180,629600
print(json.dumps({'type':'FeatureCollection','features':[{'type':'Feature','properties':{},'geometry':{'type':'Polygon','coordinates':[[[x0,y0],[x1,y0],[x1,y1],[x0,y1],[x0,y0]]]}}]}))" > "$TMP/clip.geojson"
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/clip.gpkg" --polygon "$TMP/clip.geojson" --declination 0 >"$TMP/m4.out" 2>&1
check [ $? -eq 0 ]
ext=$(ogrinfo -so "$TMP/clip.gpkg" map | sed -n 's/^Extent: (\([-0-9.]*\), \([-0-9.]*\)) - (\([-0-9.]*\), \([-0-9.]*\))/\1 \2 \3 \4/p')
echo "clipped extent: $ext"
check awk -v e="$ext" 'BEGIN{split(e, v, " "); exit !(v[1] >= 885050 - 1e-6 && v[2] >= 629250 - 1e-6 && v[3] <= 885180 + 1e-6 && v[4] <= 629600 + 1e-6 && v[3] > v[1])}'

# ---- a missing unit: exit 1, named, nothing written --------------------------------------------
rm "$TMP/units/1_2/unit.json"
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/none.omap" --declination 0 >"$TMP/m5.out" 2>&1
check [ $? -eq 1 ]
check grep -q "1_2" "$TMP/m5.out"
check [ ! -e "$TMP/none.omap" ]
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/none.omap" --sheet 100x300 --declination 0 >/dev/null 2>&1
check [ $? -eq 1 ]
check [ -z "$(ls "$TMP"/none* 2>/dev/null)" ]
# usage errors: exit 2
"$ISOHYP" merge "$TMP/plan.json" >/dev/null 2>&1; check [ $? -eq 2 ]
"$ISOHYP" merge "$TMP/plan.json" -o "$TMP/x.gpkg" --sheet 100x300 >/dev/null 2>&1; check [ $? -eq 2 ]
finish
