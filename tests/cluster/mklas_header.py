#!/usr/bin/env python3
"""tests/cluster/mklas_header.py: small LAS 1.2 (point format 0) files written from the
ASPRS LAS 1.2 layout, with the CRS as a GeoTIFF GeoKeyDirectory VLR (LASF_Projection 34735:
GTModelType projected, ProjectedCSType EPSG; for 4326, 4258 and 4269 geographic,
GeographicType EPSG), for the plan's tests and bench/bench_plan.sh.

  mklas_header.py OUT.las EPSG|none MINX MINY SIZE [POINTS]
  mklas_header.py --grid DIR EPSG NX NY SIZE [POINTS]   NX x NY abutting tiles DIR/t_I_J.las

Points (default 4) are spread over the square [MINX, MINX+SIZE] x [MINY, MINY+SIZE]; the
header's bounds are theirs."""
import os, struct, sys


def write(out, epsg, minx, miny, size, npts=4):
    k = max(1, int(npts ** 0.5))
    pts = [(minx + size * (a + 0.5) / k, miny + size * (b + 0.5) / k, 100.0 + a) for a in range(k) for b in range(k)]
    pts = pts[:npts] if len(pts) >= npts else pts
    pts[0] = (minx, miny, 100.0)
    pts[-1] = (minx + size, miny + size, 101.0)
    scale, off = 0.01, (float(int(minx)), float(int(miny)), 0.0)
    vlr = b""
    if epsg != "none":
        geographic = int(epsg) in (4326, 4258, 4269)  # GTModelType 2, GeographicType 2048
        keys = [1, 1, 0, 2, 1024, 0, 1, 2 if geographic else 1, 2048 if geographic else 3072, 0, 1, int(epsg)]
        payload = struct.pack("<%dH" % len(keys), *keys)
        vlr = struct.pack("<H16sHH32s", 0, b"LASF_Projection", 34735, len(payload), b"GeoKeyDirectoryTag") + payload
    h = bytearray(227)
    h[0:4] = b"LASF"
    h[24], h[25] = 1, 2
    h[26:58] = b"isohyp tests".ljust(32, b"\0")
    h[58:90] = b"mklas_header.py".ljust(32, b"\0")
    struct.pack_into("<HHHIIBHI", h, 90, 1, 2026, 227, 227 + len(vlr), 1 if vlr else 0, 0, 20, len(pts))
    struct.pack_into("<I", h, 111, len(pts))
    struct.pack_into("<3d3d", h, 131, scale, scale, scale, *off)
    xs = [p[0] for p in pts]; ys = [p[1] for p in pts]; zs = [p[2] for p in pts]
    struct.pack_into("<6d", h, 179, max(xs), min(xs), max(ys), min(ys), max(zs), min(zs))
    with open(out, "wb") as f:
        f.write(h)
        f.write(vlr)
        for x, y, z in pts:
            f.write(struct.pack("<iiiHBBbBH", round((x - off[0]) / scale), round((y - off[1]) / scale),
                                round(z / scale), 0, 0x09, 2, 0, 0, 0))


if sys.argv[1] == "--grid":
    d, epsg, nx, ny, size = sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])
    npts = int(sys.argv[7]) if len(sys.argv) > 7 else 4
    os.makedirs(d, exist_ok=True)
    for j in range(ny):
        for i in range(nx):
            write(os.path.join(d, "t_%d_%d.las" % (i, j)), epsg, 500000 + i * size, 5000000 + j * size, size, npts)
else:
    write(sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]),
          int(sys.argv[6]) if len(sys.argv) > 6 else 4)
