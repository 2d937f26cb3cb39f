#!/usr/bin/env python3
"""tests/cluster/check_units.py PLAN.json WHOLE.gpkg: the units of a plan against the
one-machine map of the same area (isohyp map --geojson WHOLE.gpkg), read through GDAL's
ogr2ogr (GeoJSON), independently of isohyp's reader:
  1. seams: every end of a contour piece (ISOM 101/102) that lies on an edge its unit's core
     shares with an existing neighbour has an end of the same level in that neighbour within
     1 mm, or else the whole map's line ends within the simplification tolerance of it (the
     neighbour's piece was a speck shorter than the tolerance, which simplification drops
     in both maps alike);
  2. union: per contour level, the total length of the units' pieces is within 0.5 % of the
     whole map's (levels with more than 20 m of line in the whole map);
  3. areas: per ISOM code of the areas (vegetation 4xx, water 301, buildings 521), the units'
     total area (cut at their cores) is within 0.5 % of the whole map's (codes with more
     than 100 m²), and every area feature is a Polygon or MultiPolygon.
tests/cluster/check_units.py --seams-only PLAN.json: only 1., for methods whose units are not
the whole map's (naive, optimize: their windows lie elsewhere in each unit), without a whole
map: an end is then excused as a speck when the same unit has another unmatched end of the
same level on the same edge within the simplification tolerance (the neighbour's piece
between the two was shorter than the tolerance and dropped).
Prints the figures; exits 1 on a failure."""
import json, math, os, subprocess, sys, tempfile

seams_only = sys.argv[1:2] == ["--seams-only"]
if seams_only:
    sys.argv.pop(1)
    sys.argv.append("")
plan_path, whole = sys.argv[1], sys.argv[2]
plan = json.load(open(plan_path))
pdir = os.path.dirname(os.path.abspath(plan_path))
tmp = tempfile.mkdtemp()


def features(gpkg):
    out = os.path.join(tmp, "f%d.json" % len(os.listdir(tmp)))
    subprocess.run(["ogr2ogr", "-f", "GeoJSON", out, gpkg, "map"], check=True)
    return json.load(open(out))["features"]


def lines(feats):
    for f in feats:
        p, g = f["properties"], f["geometry"]
        if p["code"] not in ("101", "102") or g is None:
            continue
        if g["type"] == "LineString":
            yield p["level"], g["coordinates"], False
        elif g["type"] == "Polygon":
            yield p["level"], g["coordinates"][0], True


def ring_area(r):
    return 0.5 * abs(sum(r[k][0] * r[k + 1][1] - r[k + 1][0] * r[k][1] for k in range(len(r) - 1)))


def areas(feats, acc):
    bad = 0
    for f in feats:
        g, code = f["geometry"], f["properties"]["code"]
        if g is None or not code.startswith(("3", "4", "5")):
            continue
        if g["type"] not in ("Polygon", "MultiPolygon"):
            bad += 1
            continue
        for poly in ([g["coordinates"]] if g["type"] == "Polygon" else g["coordinates"]):
            acc[code] = acc.get(code, 0) + ring_area(poly[0]) - sum(ring_area(h) for h in poly[1:])
    return bad


def length(c):
    return sum(math.hypot(c[k][0] - c[k - 1][0], c[k][1] - c[k - 1][1]) for k in range(1, len(c)))


def clipped(c, b):
    """length of polyline c inside box b (closed form per segment, Liang-Barsky)"""
    tot = 0.0
    for k in range(1, len(c)):
        p, q = c[k - 1], c[k]
        t0, t1 = 0.0, 1.0
        ok = True
        for a in (0, 1):
            d = q[a] - p[a]
            lo, hi = b[a], b[a + 2]
            if d == 0:
                if p[a] < lo or p[a] > hi: ok = False
                continue
            ta, tb = (lo - p[a]) / d, (hi - p[a]) / d
            if ta > tb: ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
        if ok and t1 > t0:
            tot += (t1 - t0) * math.hypot(q[0] - p[0], q[1] - p[1])
    return tot


units = plan["units"]
by_ij = {(u["i"], u["j"]): u for u in units}
ends = {}  # unit id -> list of (level, x, y)
per_level = {}
unit_area, bad_areas = {}, 0
for u in units:
    feats = features(os.path.join(pdir, u["dir"], "objects.gpkg"))
    bad_areas += areas(feats, unit_area)
    ends[u["id"]] = []
    for lev, c, closed in lines(feats):
        per_level[lev] = per_level.get(lev, 0) + length(c)
        if not closed:
            ends[u["id"]] += [(lev, c[0][0], c[0][1]), (lev, c[-1][0], c[-1][1])]
whole_level = {}
whole_feats = features(whole) if not seams_only else []
whole_area = {}
areas(whole_feats, whole_area)
whole_lines = list(lines(whole_feats))
whole_ends = []
for lev, c, closed in whole_lines:
    whole_level[lev] = whole_level.get(lev, 0) + length(c)
    if not closed:
        whole_ends += [(lev, c[0][0], c[0][1]), (lev, c[-1][0], c[-1][1])]
tol = float(plan["options"].get("simplify", "0.1")) if "simplify" in plan["options"] else 0.1
if os.environ.get("CHECK_UNITS_DETAIL"):
    for u in units:
        feats = features(os.path.join(pdir, u["dir"], "objects.gpkg"))
        mine = {}
        for lev, c, closed in lines(feats):
            mine[lev] = mine.get(lev, 0) + length(c)
        theirs = {}
        for lev, c, closed in whole_lines:
            theirs[lev] = theirs.get(lev, 0) + clipped(c, u["core"])
        for lev in sorted(set(mine) | set(theirs)):
            if abs(mine.get(lev, 0) - theirs.get(lev, 0)) > 1:
                print("unit %s level %g: unit %.2f m, whole map in its core %.2f m" % (u["name"], lev, mine.get(lev, 0), theirs.get(lev, 0)))

fail = 0
seam_ends = matched = specks = 0
worst = 0.0
for u in units:
    x0, y0, x1, y1 = u["core"]
    for lev, x, y in ends[u["id"]]:
        nb = []
        if abs(x - x0) < 1e-6: nb.append((u["i"] - 1, u["j"]))
        if abs(x - x1) < 1e-6: nb.append((u["i"] + 1, u["j"]))
        if abs(y - y0) < 1e-6: nb.append((u["i"], u["j"] - 1))
        if abs(y - y1) < 1e-6: nb.append((u["i"], u["j"] + 1))
        nb = [by_ij[k] for k in nb if k in by_ij]
        if not nb:
            continue
        seam_ends += 1
        best = min((math.hypot(x - a, y - b) for v in nb for (l2, a, b) in ends[v["id"]] if l2 == lev),
                   default=float("inf"))
        worst = max(worst, best)
        if best <= 1e-3:
            matched += 1
        elif seams_only and any(l2 == lev and (x2, y2) != (x, y) and math.hypot(x - x2, y - y2) < tol
                                and ((abs(x - x0) < 1e-6 and abs(x2 - x0) < 1e-6) or (abs(x - x1) < 1e-6 and abs(x2 - x1) < 1e-6)
                                     or (abs(y - y0) < 1e-6 and abs(y2 - y0) < 1e-6) or (abs(y - y1) < 1e-6 and abs(y2 - y1) < 1e-6))
                                and min((math.hypot(x2 - a, y2 - b) for v in nb for (l3, a, b) in ends[v["id"]] if l3 == lev),
                                        default=float("inf")) > 1e-3
                                for (l2, x2, y2) in ends[u["id"]]):
            specks += 1  # with its unmatched twin within the tolerance: the neighbour's piece between them was a speck
        elif min((math.hypot(x - a, y - b) for (l2, a, b) in whole_ends if l2 == lev), default=9) < tol:
            specks += 1  # the neighbour's piece was shorter than the simplification tolerance: dropped as a speck
        else:
            fail += 1
            if fail < 10:
                print("unmatched end: unit %s level %g at (%.3f, %.3f): nearest %.4f m" % (u["name"], lev, x, y, best))
print("seams: %d line ends on shared core edges, %d joined within 1 mm, %d whose neighbour's piece is a "
      "speck under the simplification tolerance (%g m) %s" % (seam_ends, matched, specks, tol,
      "(an unmatched twin end within it)" if seams_only else "that the whole map also ends within"))
if seam_ends == 0:
    print("no line ends on shared edges: the test proves nothing"); fail += 1
if seams_only:
    sys.exit(1 if fail else 0)
tot_u = tot_w = 0
for lev in sorted(whole_level):
    w, g = whole_level[lev], per_level.get(lev, 0)
    if w < 20: continue
    tot_u += g; tot_w += w
    rel = abs(g - w) / w
    print("level %g: units %.1f m, whole map %.1f m, %+.3f %%" % (lev, g, w, 100 * (g - w) / w))
    if rel > 0.005: fail += 1
print("all levels: units %.1f m, whole map %.1f m, %+.3f %%" % (tot_u, tot_w, 100 * (tot_u - tot_w) / max(tot_w, 1)))
for code in sorted(whole_area):
    w, g = whole_area[code], unit_area.get(code, 0)
    if w < 100: continue
    print("areas %s: units %.1f m², whole map %.1f m², %+.3f %%" % (code, g, w, 100 * (g - w) / w))
    if abs(g - w) / w > 0.005: fail += 1
if bad_areas:
    print("%d area features of the units are not polygons" % bad_areas); fail += 1
sys.exit(1 if fail else 0)
