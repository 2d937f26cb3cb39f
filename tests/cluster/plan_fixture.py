#!/usr/bin/env python3
# tests/cluster/plan_fixture.py NX NY PLAN.json: a hand-written plan of NX x NY work units of
# 1000 m, as docs/cluster.md's contract (PLAN.json version 1) describes one: ids in (j, i)
# order, wave = (i mod 2) + 2 (j mod 2), unit folders units/I_J, neighbours the
# 8-neighbours. For the tests of `isohyp slurm` and its job chain (tests/cluster/), which
# need a plan but not `isohyp plan`; its one input is never read by them.
import json, sys

nx, ny, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
unit, overlap = 1000, 64
ids = {}
for j in range(ny):
    for i in range(nx):
        ids[(i, j)] = len(ids)
units = []
for (i, j), k in ids.items():
    core = [i * unit, j * unit, (i + 1) * unit, (j + 1) * unit]
    units.append({
        "id": k, "name": f"{i}_{j}", "i": i, "j": j, "dir": f"units/{i}_{j}",
        "core": core,
        "extent": [core[0] - overlap, core[1] - overlap, core[2] + overlap, core[3] + overlap],
        "inputs": [0],
        "neighbours": sorted(ids[(i + di, j + dj)] for di in (-1, 0, 1) for dj in (-1, 0, 1)
                             if (di or dj) and (i + di, j + dj) in ids),
        "wave": (i % 2) + 2 * (j % 2),
    })
plan = {
    "isohyp_plan": 1,
    "crs": {"epsg": 26917, "wkt": ""},
    "unit": unit, "overlap": overlap, "grid_origin": [0, 0],
    "options": {"method": "smooth", "interval": "5"},
    "inputs": [{"path": "survey.laz", "bounds": [0, 0, nx * unit, ny * unit], "points": 1, "epsg": 26917}],
    "waves": 4,
    "units": units,
}
with open(out, "w") as f:
    json.dump(plan, f, indent=1)
