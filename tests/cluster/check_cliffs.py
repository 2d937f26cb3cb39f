#!/usr/bin/env python3
"""tests/cluster/check_cliffs.py PLAN.json WHOLE.gpkg MERGED.gpkg WHOLE_DEM.tif: cliffs and
vegetation areas across the unit edges of a plan (issue 14, item 3), read through GDAL's
ogr2ogr (GeoJSON) and gdallocationinfo, independently of isohyp's readers:
  1. unit pieces: every end of a cliff piece (ISOM 201/202) in a unit's objects.gpkg that
     lies on an edge its core shares with an existing neighbour meets an end of a piece of
     the same code in that neighbour within 1 mm, an end to a start (the downhill side
     stays on the right); at least MIN_CROSS such ends, else the plan tests nothing;
  2. merged: no cliff end of the merged map lies on an interior unit edge (1 mm) unless the
     one-machine map has a cliff end within 1 m of it; per code as many cliffs as the
     one-machine map;
  3. each merged cliff has a one-machine cliff of the same code within a Hausdorff distance
     of TOL (one DEM cell: both are the same cells' line, simplified with half a cell's
     tolerance, the merged one piece by piece), both densified to 0.05 m, and runs the same
     way (the mean of its tangents against the one-machine line's nearest tangents > 0);
  4. downhill: along every merged cliff the one-machine DEM (WHOLE_DEM.tif) is lower 2 m to
     the right of the line than 2 m to its left, summed over its segment midpoints;
  5. vegetation (4xx) and water (301, lakes without returns among them) areas: per code, merged area within 0.5 % of the one-machine map's
     (codes over 200 m²); the length of area boundary lying on interior unit edges (within
     1 mm) in the merged map, against the one-machine map's on the same lines (cells of the
     vegetation grid fall on those lines too): a gap or a seam between two units' halves
     is boundary on an edge that the one-machine map does not have; slivers: merged parts
     under 1 m² that touch an interior edge.
Prints the figures; exits 1 on a failure."""
import json, math, os, subprocess, sys, tempfile

plan_path, whole_gpkg, merged_gpkg, dem = sys.argv[1:5]
MIN_CROSS = int(os.environ.get("MIN_CROSS", "2"))
plan = json.load(open(plan_path))
pdir = os.path.dirname(os.path.abspath(plan_path))
TOL = float(plan["options"]["res"])
tmp = tempfile.mkdtemp()
ok = True


def fail(msg):
    global ok
    ok = False
    print("FAIL: " + msg)


def features(gpkg):
    out = os.path.join(tmp, "f%d.json" % len(os.listdir(tmp)))
    subprocess.run(["ogr2ogr", "-f", "GeoJSON", out, gpkg, "map"], check=True)
    return json.load(open(out))["features"]


def cliffs(feats):
    out = []
    for f in feats:
        p, g = f["properties"], f["geometry"]
        if p["code"] not in ("201", "202") or g is None:
            continue
        parts = [g["coordinates"]] if g["type"] == "LineString" else g["coordinates"] if g["type"] == "MultiLineString" else []
        if not parts:
            fail("a cliff that is not a line: %s" % g["type"])
        for c in parts:
            out.append((p["code"], [tuple(v[:2]) for v in c]))
    return out


def polygons(feats):
    out = []
    for f in feats:
        p, g = f["properties"], f["geometry"]
        if not (p["code"].startswith("4") or p["code"] == "301") or g is None:
            continue
        polys = [g["coordinates"]] if g["type"] == "Polygon" else g["coordinates"] if g["type"] == "MultiPolygon" else []
        for rings in polys:
            out.append((p["code"], [[tuple(v[:2]) for v in r] for r in rings]))
    return out


def ring_area(r):
    return 0.5 * sum(r[i][0] * r[i + 1][1] - r[i + 1][0] * r[i][1] for i in range(len(r) - 1))


units = plan["units"]
by_ij = {(u["i"], u["j"]): u for u in units}
xs = sorted({u["core"][k] for u in units for k in (0, 2)})
ys = sorted({u["core"][k] for u in units for k in (1, 3)})


def shared_edge(u, p, tol=1e-3):
    """the neighbour across the core edge that p lies on, or None"""
    c = u["core"]
    for dx, dy, on in ((-1, 0, abs(p[0] - c[0]) <= tol), (1, 0, abs(p[0] - c[2]) <= tol),
                       (0, -1, abs(p[1] - c[1]) <= tol), (0, 1, abs(p[1] - c[3]) <= tol)):
        if on and c[0] - tol <= p[0] <= c[2] + tol and c[1] - tol <= p[1] <= c[3] + tol:
            v = by_ij.get((u["i"] + dx, u["j"] + dy))
            if v is not None:
                return v
    return None


# 1. unit pieces
pieces = {}
for u in units:
    pieces[u["name"]] = cliffs(features(os.path.join(pdir, u["dir"], "objects.gpkg")))
cross, unmatched = 0, 0
for u in units:
    for code, c in pieces[u["name"]]:
        for end, p in ((0, c[0]), (1, c[-1])):
            v = shared_edge(u, p)
            if v is None:
                continue
            cross += 1
            hit = [(d, e) for code2, c2 in pieces[v["name"]] if code2 == code
                   for e, q in ((0, c2[0]), (1, c2[-1])) for d in [math.dist(p, q)] if d <= 1e-3]
            if not hit:
                unmatched += 1
                print("  unit %s: %s cliff end (%.3f, %.3f) has no partner in %s within 1 mm" % (u["name"], code, p[0], p[1], v["name"]))
            elif not any(e != end for d, e in hit):
                unmatched += 1
                print("  unit %s: %s cliff end (%.3f, %.3f) meets its partner in %s the wrong way round" % (u["name"], code, p[0], p[1], v["name"]))
print("unit cliff pieces: %d ends on shared core edges, %d without a partner end (end to start) within 1 mm" % (cross, unmatched))
if cross < MIN_CROSS:
    fail("only %d cliff ends on shared core edges (want >= %d): the plan tests no seam" % (cross, MIN_CROSS))
if unmatched:
    fail("%d cliff ends on a shared core edge are not joined within 1 mm" % unmatched)

# 2. merged against the one-machine map
W, M = features(whole_gpkg), features(merged_gpkg)
wc, mc = cliffs(W), cliffs(M)
ix, iy = xs[1:-1], ys[1:-1]


def on_interior(p, tol=1e-3):
    return any(abs(p[0] - x) <= tol and ys[0] <= p[1] <= ys[-1] for x in ix) or \
        any(abs(p[1] - y) <= tol and xs[0] <= p[0] <= xs[-1] for y in iy)


wends = [p for code, c in wc for p in (c[0], c[-1])]
loose = [p for code, c in mc for p in (c[0], c[-1]) if on_interior(p) and not any(math.dist(p, q) < 1.0 for q in wends)]
print("merged cliffs: %d (201: %d, 202: %d), one machine: %d (201: %d, 202: %d); loose ends on interior unit edges: %d" % (
    len(mc), sum(c == "201" for c, _ in mc), sum(c == "202" for c, _ in mc),
    len(wc), sum(c == "201" for c, _ in wc), sum(c == "202" for c, _ in wc), len(loose)))
for p in loose[:10]:
    print("  loose end at (%.3f, %.3f)" % p)
if loose:
    fail("%d merged cliff ends lie on an interior unit edge" % len(loose))
for code in ("201", "202"):
    if sum(c == code for c, _ in mc) != sum(c == code for c, _ in wc):
        fail("%s: %d merged cliffs, %d in the one-machine map" % (code, sum(c == code for c, _ in mc), sum(c == code for c, _ in wc)))


# 3. Hausdorff and direction
def densify(c, step=0.05):
    out = []
    for a, b in zip(c, c[1:]):
        n = max(1, int(math.ceil(math.dist(a, b) / step)))
        out += [(a[0] + (b[0] - a[0]) * t / n, a[1] + (b[1] - a[1]) * t / n, (b[0] - a[0]), (b[1] - a[1])) for t in range(n)]
    out.append((c[-1][0], c[-1][1], c[-1][0] - c[-2][0], c[-1][1] - c[-2][1]))
    return out


def bbox(c):
    return (min(p[0] for p in c), min(p[1] for p in c), max(p[0] for p in c), max(p[1] for p in c))


def hausdorff(A, B):
    def one(P, Q):
        worst = 0
        for p in P[::4]:
            best = min((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 for q in Q[::2])
            worst = max(worst, best)
        return math.sqrt(worst)
    return max(one(A, B), one(B, A))


def direction(A, B):
    s = 0
    for p in A[::8]:
        q = min(B[::2], key=lambda q: (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2)
        s += p[2] * q[2] + p[3] * q[3]
    return s


wd = [(code, c, densify(c), bbox(c)) for code, c in wc]
worst, matched = 0, 0
for code, c in mc:
    D, b = densify(c), bbox(c)
    cand = [w for w in wd if w[0] == code and not (w[3][0] > b[2] + 5 or w[3][2] < b[0] - 5 or w[3][1] > b[3] + 5 or w[3][3] < b[1] - 5)]
    if not cand:
        fail("merged %s cliff at (%.1f, %.1f) has no one-machine cliff near it" % (code, c[0][0], c[0][1]))
        continue
    h, w = min((hausdorff(D, w[2]), w) for w in cand)
    worst = max(worst, h)
    if h > TOL:
        fail("merged %s cliff at (%.1f, %.1f): Hausdorff %.3f m from the nearest one-machine cliff (limit %.2f m)" % (code, c[0][0], c[0][1], h, TOL))
        continue
    if direction(D, w[2]) <= 0:
        fail("merged %s cliff at (%.1f, %.1f) runs against the one-machine cliff" % (code, c[0][0], c[0][1]))
        continue
    matched += 1
print("merged cliffs matched to the one-machine map's: %d of %d, worst Hausdorff %.3f m (limit %.2f m)" % (matched, len(mc), worst, TOL))

# 4. downhill on the right, on the one-machine DEM
pts = []
for k, (code, c) in enumerate(mc):
    for a, b in zip(c, c[1:]):
        L = math.dist(a, b)
        if L < 1e-6:
            continue
        mx, my, nx, ny = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (b[1] - a[1]) / L, -(b[0] - a[0]) / L  # right normal
        pts.append((k, mx + 2 * nx, my + 2 * ny, mx - 2 * nx, my - 2 * ny))
inp = "".join("%.4f %.4f\n%.4f %.4f\n" % (p[1], p[2], p[3], p[4]) for p in pts)
r = subprocess.run(["gdallocationinfo", "-valonly", "-geoloc", dem], input=inp, capture_output=True, text=True, check=True)
vals = r.stdout.split("\n")
drop = [0.0] * len(mc)
for n, p in enumerate(pts):
    try:
        right, left = float(vals[2 * n]), float(vals[2 * n + 1])
    except (ValueError, IndexError):
        continue
    if math.isfinite(right) and math.isfinite(left) and abs(right) < 1e30 and abs(left) < 1e30:
        drop[p[0]] += left - right
uphill = [k for k in range(len(mc)) if not drop[k] > 0]
print("merged cliffs with the lower ground on their right (one-machine DEM, 2 m either side): %d of %d" % (len(mc) - len(uphill), len(mc)))
for k in uphill:
    fail("merged %s cliff at (%.1f, %.1f): the ground on its right is not lower" % (mc[k][0], mc[k][1][0][0], mc[k][1][0][1]))


# 5. vegetation areas
def seg_on_edge(a, b, tol=1e-3):
    for x in ix:
        if abs(a[0] - x) <= tol and abs(b[0] - x) <= tol:
            return abs(a[1] - b[1])
    for y in iy:
        if abs(a[1] - y) <= tol and abs(b[1] - y) <= tol:
            return abs(a[0] - b[0])
    return 0


def veg_figures(P):
    area, edge = {}, {}
    for code, rings in P:
        area[code] = area.get(code, 0) + abs(ring_area(rings[0])) - sum(abs(ring_area(r)) for r in rings[1:])
        edge[code] = edge.get(code, 0) + sum(seg_on_edge(a, b) for r in rings for a, b in zip(r, r[1:]))
    return area, edge


wp, mp = polygons(W), polygons(M)
wa, we = veg_figures(wp)
ma, me = veg_figures(mp)
slivers = [(code, rings) for code, rings in mp if abs(ring_area(rings[0])) < 1.0 and any(on_interior(p) for p in rings[0])]
print("vegetation: %d polygons one machine, %d merged; %d merged slivers (< 1 m2 on an interior edge)" % (len(wp), len(mp), len(slivers)))
worst_a = 0
for code in sorted(set(wa) | set(ma)):
    a0, a1 = wa.get(code, 0), ma.get(code, 0)
    rel = abs(a1 - a0) / max(a0, 1e-9)
    print("  %s: area %.1f m2 one machine, %.1f m2 merged (%.3f %%); boundary on interior unit edges %.1f m one machine, %.1f m merged" % (
        code, a0, a1, 100 * rel, we.get(code, 0), me.get(code, 0)))
    if a0 > 200:
        worst_a = max(worst_a, rel)
        if rel > 0.005:
            fail("%s: merged area %.1f m2 against %.1f m2 (more than 0.5 %%)" % (code, a1, a0))
extra = sum(me.values()) - sum(we.values())
print("vegetation boundary on interior unit edges: %.1f m merged, %.1f m one machine (%.1f m more merged)" % (sum(me.values()), sum(we.values()), extra))
if slivers:
    fail("%d vegetation slivers on interior unit edges" % len(slivers))
if extra > float(os.environ.get("VEG_EDGE_EXTRA", "0.5")):
    fail("the merged vegetation has %.1f m more boundary on the interior unit edges than the one-machine map (a seam)" % extra)
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
