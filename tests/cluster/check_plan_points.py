#!/usr/bin/env python3
"""tests/cluster/check_plan_points.py PLAN.json POINTS.txt MAX_RATIO: a plan's points_est per
unit (isohyp plan, from the COPC hierarchy) against the true count of points in each unit's
core, binned here from the file's points (`isohyp points FILE`: x y z ...) with the plan's
grid rule (unit (i, j) holds floor(x / U) = i, floor(y / U) = j). Checks: the estimates add
up to the header's count (within one point a unit: each is rounded); the sum of absolute
errors is at most MAX_RATIO times that of the header-only estimate (the count spread evenly
over the file's bounds), which is what a plan without the hierarchy can do. One input file.
Prints the figures; exits 1 on a failure."""
import json, math, sys

plan = json.load(open(sys.argv[1]))
U, lim = float(plan["unit"]), float(sys.argv[3])
true = {}
for line in open(sys.argv[2]):
    f = line.split()
    k = (math.floor(float(f[0]) / U), math.floor(float(f[1]) / U))
    true[k] = true.get(k, 0) + 1
b, N = plan["inputs"][0]["bounds"], plan["inputs"][0]["points"]
ok = True
est = [u.get("points_est") for u in plan["units"]]
if any(e is None for e in est):
    print("FAIL: a unit without points_est"); sys.exit(1)
e_copc = e_flat = 0
for u in plan["units"]:
    c = u["core"]
    ox, oy = max(0, min(b[2], c[2]) - max(b[0], c[0])), max(0, min(b[3], c[3]) - max(b[1], c[1]))
    flat = N * ox * oy / ((b[2] - b[0]) * (b[3] - b[1]))
    t = true.get((u["i"], u["j"]), 0)
    e_copc += abs(u["points_est"] - t)
    e_flat += abs(flat - t)
print("%d units; points_est add up to %d, header %d, points read %d" % (len(est), sum(est), N, sum(true.values())))
print("sum of |estimate - true| over the units: hierarchy %d, header only %.0f (ratio %.3f, limit %.2f)" % (e_copc, e_flat, e_copc / e_flat, lim))
if abs(sum(est) - N) > len(est): print("FAIL: the estimates do not add up to the header's count"); ok = False
if sum(true.values()) != N: print("FAIL: the points read are not the header's count"); ok = False
if not e_copc <= lim * e_flat: print("FAIL: the hierarchy's estimate is not better than the header's"); ok = False
sys.exit(0 if ok else 1)
