#!/usr/bin/env bash
# tests/cluster/test_plan_copc.sh: `isohyp plan` weighs its units by the COPC hierarchy's
# point counts (issue 14, item 1: "the COPC hierarchy where a file has one"): PLAN.json's
# points_est per unit, against the true count of each unit's core binned by
# tests/cluster/check_plan_points.py from the file's points. The two shared COPC files:
# pdal_lone-star.copc.laz (15 nodes, 518,862 points on 32 m x 41 m; 25 m units: 9, most of
# them partly covered) and laspy_simple.copc.laz (65 nodes, 1,065 points on 3.4 x 4.6 km;
# 500 m units: 77). A plain LAZ file spreads its header's count over its bounds.
. "$(dirname "$0")/../lib.sh"
need_shared
command -v python3 >/dev/null || { echo "FAIL: python3 is missing" >&2; exit 1; }
L=$SHARED/data/lidar
cd "$TMP"
mkdir -p a b c
check "$ISOHYP" plan "$L/pdal_lone-star.copc.laz" -o a/PLAN.json --unit 25 --crs EPSG:32613 --knoll-min 0.5 --knoll-max 1 --res 0.05
"$ISOHYP" points "$L/pdal_lone-star.copc.laz" >a/points.txt
check test $? -eq 0
check python3 "$IH_SOURCE/tests/cluster/check_plan_points.py" a/PLAN.json a/points.txt 0.5
check "$ISOHYP" plan "$L/laspy_simple.copc.laz" -o b/PLAN.json --unit 500
"$ISOHYP" points "$L/laspy_simple.copc.laz" >b/points.txt
check test $? -eq 0
check python3 "$IH_SOURCE/tests/cluster/check_plan_points.py" b/PLAN.json b/points.txt 0.9
# a file without a hierarchy: its header's count over its bounds, exactly
check "$ISOHYP" plan "$L/lasR_bcts_1.laz" -o c/PLAN.json --unit 100
check python3 - c/PLAN.json <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); b, N = p["inputs"][0]["bounds"], p["inputs"][0]["points"]
for u in p["units"]:
    c = u["core"]
    f = N * max(0, min(b[2], c[2]) - max(b[0], c[0])) * max(0, min(b[3], c[3]) - max(b[1], c[1])) / ((b[2] - b[0]) * (b[3] - b[1]))
    assert abs(u["points_est"] - f) <= 0.5 + 1e-9, (u["name"], u["points_est"], f)
print("plain LAZ: points_est is the header's count over the bounds in all %d units" % len(p["units"]))
PY
finish
