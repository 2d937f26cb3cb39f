#!/usr/bin/env python3
"""tests/smooth/ref_smooth.py: a plain-Python reference of feature-preserving normal-field
smoothing (FPDEMS, Lindsay, Francioni & Cockburn 2019, Remote Sensing 11(16):1926), written
straight from the method's equations in double precision, cell by cell, with no attempt at
speed, to check src/method/smooth.c (float, vectorised, precomputed weights) against.

  normal      n_i = (-dz/dx, -dz/dy, 1), Horn's 3x3 differences, x east, y north
  similarity  cos θ_ij = n_i . n_j / (|n_i| |n_j|)
  weight      w_ij = (cos θ_ij - cos θt)^2 if cos θ_ij > cos θt else 0
  smoothing   n'_i = sum_j w_ij n_j / sum_j w_ij over the filter x filter window
              (averaging the (a, b) of n = (a, b, 1))
  update      z_i = sum_j w'_ij (z_j + a'_j (x_j - x_i) + b'_j (y_j - y_i)) / sum_j w'_ij over
              the 8 neighbours, w' from the smoothed normals; unchanged if sum w' = 0; back to
              the input value if it moves further than max_diff from it. With midpoint, the
              mean of a'_i, a'_j (b'_i, b'_j) replaces a'_j (b'_j).

Missing 3x3 neighbours for Horn (outside the grid or NaN): mode "wbt" uses the centre value
(WhiteboxTools); mode "plane" averages (weights 1-2-1) the differences along the three rows
(columns) of the block that can be formed, central or else one-sided. Update
order: "plane" mode is Jacobi (reads the previous iteration), "wbt" mode in place in raster
order (WhiteboxTools).

Usage as a check:  ref_smooth.py TEST_SMOOTH_BINARY   (runs the cases below and compares).
"""
import math
import os
import subprocess
import sys
import tempfile

NAN = float("nan")


def at(z, nx, ny, r, c):
    """z[r][c] or None when outside the grid or NaN."""
    if r < 0 or r >= ny or c < 0 or c >= nx:
        return None
    v = z[r * nx + c]
    return None if math.isnan(v) else v


def horn(z, nx, ny, res, r, c, mode):
    zc = z[r * nx + c]
    # the 3x3 block as g[dr+1][dc+1]
    g = [[at(z, nx, ny, r + dr, c + dc) for dc in (-1, 0, 1)] for dr in (-1, 0, 1)]
    g[1][1] = zc
    if mode == "wbt":
        f = [[zc if v is None else v for v in row] for row in g]
        # row 0 is north, column 2 east
        dzdx = ((f[0][2] + 2 * f[1][2] + f[2][2]) - (f[0][0] + 2 * f[1][0] + f[2][0])) / (8 * res)
        dzdy = ((f[0][0] + 2 * f[0][1] + f[0][2]) - (f[2][0] + 2 * f[2][1] + f[2][2])) / (8 * res)
        return (-dzdx, -dzdy)

    def line_diff(lo, mid, hi):
        # difference per cell along one line, central if possible, else one-sided
        if lo is not None and hi is not None:
            return (hi - lo) / 2
        if hi is not None and mid is not None:
            return hi - mid
        if mid is not None and lo is not None:
            return mid - lo
        return None

    def mean121(lines):
        num = den = 0.0
        for w, d in zip((1, 2, 1), lines):
            if d is not None:
                num += w * d
                den += w
        return num / (den * res) if den > 0 else 0.0

    dzdx = mean121([line_diff(g[k][0], g[k][1], g[k][2]) for k in range(3)])  # west -> east
    dzdy = mean121([line_diff(g[2][k], g[1][k], g[0][k]) for k in range(3)])  # south -> north
    return (-dzdx, -dzdy)


def cosang(n1, n2):
    a1, b1 = n1
    a2, b2 = n2
    return (a1 * a2 + b1 * b2 + 1) / math.sqrt((a1 * a1 + b1 * b1 + 1) * (a2 * a2 + b2 * b2 + 1))


def smooth(z, nx, ny, res, filt=15, theta=15.0, iters=3, max_diff=math.inf, mode="plane", midpoint=False):
    ct = math.cos(math.radians(theta))
    valid = [not math.isnan(v) for v in z]
    nrm = [horn(z, nx, ny, res, i // nx, i % nx, mode) if valid[i] else None for i in range(nx * ny)]
    h = filt // 2
    sm = [None] * (nx * ny)
    for r in range(ny):
        for c in range(nx):
            i = r * nx + c
            if not valid[i]:
                continue
            sw = sa = sb = 0.0
            for rr in range(r - h, r + h + 1):
                for cc in range(c - h, c + h + 1):
                    if at(z, nx, ny, rr, cc) is None:
                        continue
                    nj = nrm[rr * nx + cc]
                    d = cosang(nrm[i], nj)
                    if d > ct:
                        w = (d - ct) ** 2
                        sw += w
                        sa += w * nj[0]
                        sb += w * nj[1]
            sm[i] = (sa / sw, sb / sw)
    cur = list(z)
    for _ in range(iters):
        src = cur if mode == "wbt" else list(cur)  # wbt: in place
        dst = cur
        for r in range(ny):
            for c in range(nx):
                i = r * nx + c
                if not valid[i]:
                    continue
                sw = sz = 0.0
                for dr in (-1, 0, 1):
                    for dc in (-1, 0, 1):
                        if dr == 0 and dc == 0:
                            continue
                        if at(z, nx, ny, r + dr, c + dc) is None:
                            continue
                        j = (r + dr) * nx + c + dc
                        d = cosang(sm[i], sm[j])
                        if d > ct:
                            w = (d - ct) ** 2
                            a, b = sm[j]
                            if midpoint:  # trapezoid rule: mean of both ends' gradients
                                a, b = (a + sm[i][0]) / 2, (b + sm[i][1]) / 2
                            # x_j - x_i = dc * res, y_j - y_i = -dr * res (row 0 north)
                            zp = src[j] + a * dc * res + b * (-dr) * res
                            sw += w
                            sz += w * zp
                if sw > 0:
                    v = sz / sw
                    dst[i] = v if abs(v - z[i]) <= max_diff else z[i]
                else:
                    dst[i] = z[i]
        cur = dst
    return cur


class Lcg:
    """A small deterministic generator, so the grid is the same everywhere."""

    def __init__(self, seed):
        self.s = seed

    def uniform(self):
        self.s = (self.s * 6364136223846793005 + 1442695040888963407) % (1 << 64)
        return (self.s >> 11) / float(1 << 53)


def terrain(nx, ny, res, seed):
    """Ridge + scarp + bump + noise, with a few NaN holes and a NaN edge run."""
    g = Lcg(seed)
    z = []
    for r in range(ny):
        for c in range(nx):
            x, y = c * res, (ny - 1 - r) * res
            v = 100 + 0.05 * x + 0.02 * y
            v += 3 - 0.6 * abs(x - 0.45 * nx * res)          # a roof ridge
            v += 2.0 / (1 + math.exp(-(y - 0.6 * ny * res) / 0.8))  # a scarp
            v += 1.5 * math.exp(-((x - 8) ** 2 + (y - 8) ** 2) / 18)  # a bump
            v += 0.15 * (g.uniform() - 0.5)
            z.append(v)
    for (r, c) in ((5, 7), (5, 8), (6, 7), (12, 20), (0, 3), (0, 4), (ny - 1, nx - 1)):
        if r < ny and c < nx:
            z[r * nx + c] = NAN
    return z


def write_grid(path, z, nx, ny, res):
    with open(path, "w") as f:
        f.write(f"{nx} {ny} {res!r}\n")
        f.write(" ".join("nan" if math.isnan(v) else repr(v) for v in z))
        f.write("\n")


def main():
    exe = sys.argv[1]
    nx, ny, res = 31, 27, 1.0
    cases = [
        dict(filt=15, theta=15.0, iters=3, max_diff=math.inf, mode="plane"),
        dict(filt=15, theta=15.0, iters=3, max_diff=math.inf, mode="wbt"),
        dict(filt=5, theta=25.0, iters=6, max_diff=0.08, mode="plane"),
        dict(filt=7, theta=10.0, iters=4, max_diff=0.08, mode="wbt"),
        dict(filt=3, theta=120.0, iters=2, max_diff=math.inf, mode="plane"),
        dict(filt=9, theta=20.0, iters=5, max_diff=math.inf, mode="plane", midpoint=True),
        dict(filt=11, theta=15.0, iters=3, max_diff=math.inf, mode="wbt", midpoint=True),
    ]
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for k, case in enumerate(cases):
            cres = 0.5 if k == 2 else res
            z = terrain(nx, ny, cres, 7 + k)
            src, dst = os.path.join(tmp, "in.txt"), os.path.join(tmp, "out.txt")
            write_grid(src, z, nx, ny, cres)
            md = "inf" if math.isinf(case["max_diff"]) else repr(case["max_diff"])
            args = [exe, "--run", src, dst, str(case["filt"]), repr(case["theta"]), str(case["iters"]),
                    md, "1" if case["mode"] == "wbt" else "0", "2", "1" if case.get("midpoint") else "0"]
            p = subprocess.run(args, capture_output=True, text=True)
            if p.returncode != 0:
                print(f"case {k}: {' '.join(args)} exit {p.returncode}: {p.stderr.strip()}")
                bad += 1
                continue
            got = [float(t) for t in open(dst).read().split()]
            want = smooth(z, nx, ny, cres, **case)
            worst, moved, reset = 0.0, 0.0, 0
            for i in range(nx * ny):
                if math.isnan(want[i]) != math.isnan(got[i]):
                    print(f"case {k}: cell {i}: NaN mismatch ({want[i]} vs {got[i]})")
                    bad += 1
                    continue
                if math.isnan(want[i]):
                    continue
                worst = max(worst, abs(want[i] - got[i]))
                moved = max(moved, abs(want[i] - z[i]))
                if want[i] == z[i]:
                    reset += 1
            print(f"case {k} {case}: max |C - Python| = {worst:.3g} m, max change {moved:.3g} m, "
                  f"{reset} cells at their input value")
            if not worst <= 1e-4:
                bad += 1
            if not moved > 0.02:  # the case must actually smooth something
                print(f"case {k}: nothing moved")
                bad += 1
    print("ok" if bad == 0 else f"{bad} failures")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
