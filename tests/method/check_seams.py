#!/usr/bin/env python3
"""tests/method/check_seams.py DEM.asc TILES_DIR: the seams of `isohyp contours --tiles-dir`.

Each window's contours come from its own result over its core plus the first column and
row of the next windows, so neighbouring windows' crops share the pixel-centre line
between them. Every line end on such an interior seam must have exactly one partner: an
end of the same level from another window within 1 mm, when the cell on the other side of
the seam has all four corners valid in the DEM (read from GDAL's AAIGrid export), and none
when it has not (the line ends at missing data there). Prints the counts; exits 1 on any
violation or when there are no seam ends at all."""
import json
import math
import sys


def read_asc(path):
    head, rows = {}, []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if len(parts) == 2 and not rows and parts[0][0].isalpha() and parts[0].lower() != "nan":
                head[parts[0].lower()] = float(parts[1])
                continue
            rows.append([float(v) for v in parts])
    nd = head.get("nodata_value")
    valid = [[not (math.isnan(v) or (nd is not None and v == nd)) for v in r] for r in rows]
    x0 = head.get("xllcorner", head.get("xllcenter"))
    ny = len(rows)
    cs = head["cellsize"] if "cellsize" in head else head["dx"]
    y_top = head["yllcorner"] + ny * cs
    return valid, x0, y_top, cs


def main():
    valid, X0, Y0, res = read_asc(sys.argv[1])
    ny, nx = len(valid), len(valid[0])
    tiles = []
    with open(sys.argv[2] + "/tiles.tsv") as f:
        next(f)
        for line in f:
            p = line.split("\t")
            tiles.append((int(p[0]), p[1], *map(float, p[2:6]), *map(int, p[6:10])))
    ends = []  # (x, y, level, tile, side) side: None or 'w','e','n','s'
    for (idx, name, wx, ex, nyy, sy, w, e, n, s) in tiles:
        with open(sys.argv[2] + "/" + name) as f:
            gj = json.load(f)
        for feat in gj["features"]:
            if feat["properties"]["closed"]:
                continue
            xy = feat["geometry"]["coordinates"]
            for (x, y) in (xy[0][:2], xy[-1][:2]):
                side = None
                if w and abs(x - wx) < 1e-6: side = "w"
                elif e and abs(x - ex) < 1e-6: side = "e"
                elif n and abs(y - nyy) < 1e-6: side = "n"
                elif s and abs(y - sy) < 1e-6: side = "s"
                ends.append((x, y, feat["properties"]["level"], idx, side))
    # spatial hash for partners
    grid = {}
    for k, (x, y, lv, t, sd) in enumerate(ends):
        grid.setdefault((round(x / 0.01), round(y / 0.01)), []).append(k)

    def partners(k):
        x, y, lv, t, _ = ends[k]
        out = 0
        gx, gy = round(x / 0.01), round(y / 0.01)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for m in grid.get((gx + dx, gy + dy), []):
                    X, Y, L, T, _ = ends[m]
                    if T != t and L == lv and math.hypot(X - x, Y - y) <= 1e-3:
                        out += 1
        return out

    def other_cell_valid(x, y, side):
        px, py = (x - X0) / res - 0.5, (Y0 - y) / res - 0.5
        if side in "we":
            c = int(round(px)); r = int(math.floor(py))
            c0 = c - 1 if side == "w" else c
            cols, rws = (c0, c0 + 1), (r, r + 1)
        else:
            r = int(round(py)); c = int(math.floor(px))
            r0 = r - 1 if side == "n" else r
            cols, rws = (c, c + 1), (r0, r0 + 1)
        for rr in rws:
            for cc in cols:
                if not (0 <= rr < ny and 0 <= cc < nx) or not valid[rr][cc]:
                    return False
        return True

    seam = bad = at_gap = 0
    for k, (x, y, lv, t, sd) in enumerate(ends):
        if sd is None:
            continue
        seam += 1
        want = 1 if other_cell_valid(x, y, sd) else 0
        at_gap += want == 0
        got = partners(k)
        if got != want:
            bad += 1
            if bad <= 5:
                print("seam end (%.3f, %.3f) level %g of tile %d: %d partners, want %d"
                      % (x, y, lv, t, got, want), file=sys.stderr)
    print("%d line ends, %d on interior seams (%d at missing data), %d wrong"
          % (len(ends), seam, at_gap, bad))
    sys.exit(1 if bad or seam == 0 else 0)


main()
