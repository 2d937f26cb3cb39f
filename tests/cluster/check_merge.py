#!/usr/bin/env python3
"""tests/cluster/check_merge.py PLAN.json WHOLE.csv MERGED.csv strict|units: a merged map
(isohyp merge -o M.gpkg) against the one-machine map of the same area (isohyp map
--geojson W.gpkg), both dumped to CSV by ogr2ogr's SQLite dialect (code, level, t =
ST_GeometryType, len, area, wkt): contour count, contour length per level, line ends on
interior unit edges, same-code areas meeting along an interior edge; in strict mode also
the areas' count and total per code. Modes: strict (units cut from the one-machine map:
equal counts, lengths within 1e-6, no loose end), units (units mapped separately: counts
within 3 %, lengths within 0.5 %, a loose end needs a partner within 1 m), run (units of
`isohyp run`: counts and lengths per level within 0.5 %, area per code within 0.5 %, no
loose end on an interior edge at all, unless the one-machine map ends within 1 m there). Used by tests/cluster/test_merge.sh and
tests/cluster/test_slurm_e2e.sh (moved here from test_merge.sh's heredoc unchanged, so the
checks are written once). Exits 1 on a failure."""
# check.py PLAN WHOLE.csv MERGED.csv strict|units: the merge against the one-machine map
import csv, json, sys, re, collections, math
csv.field_size_limit(1 << 30)
plan = json.load(open(sys.argv[1]))
def rows(p): return list(csv.DictReader(open(p)))
W, M, strict = rows(sys.argv[2]), rows(sys.argv[3]), sys.argv[4] == "strict"
run = sys.argv[4] == "run"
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
if (len(w) != len(m)) if strict else abs(len(w) - len(m)) > (0.005 * len(w) if run else max(2, 0.03 * len(w))):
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
far = [e for e in loose if strict or run or not any(f is not e and f[0] == e[0] and f[2] == e[2] and math.dist(f[1], e[1]) < 1.0 for f in loose)]
print(tag + "merged line ends on an interior unit edge that are not true ends: %d (%d without a partner end within 1 m)" % (len(loose), len(far)))
for e in far[:10]: print(tag + "loose end: level %g at (%.3f, %.3f)" % (e[0], e[1][0], e[1][1]))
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
if run:  # the units' areas dissolved back: total area per code within 0.5 %
    def tot(R):
        c = collections.Counter()
        for r in R:
            if r["t"].startswith(("POLYGON", "MULTIPOLYGON")) and r["code"] not in contour and r["code"] != "103":
                c[r["code"]] += float(r["area"])
        return c
    a, b = tot(W), tot(M)
    for code in sorted(set(a) | set(b)):
        d = (b[code] - a[code]) / max(a[code], 1e-9)
        print(tag + "areas %s: one machine %.1f m², merged %.1f m², %+.3f %%" % (code, a[code], b[code], 100 * d))
        if a[code] > 100 and abs(d) > 0.005: ok = False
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
