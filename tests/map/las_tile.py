#!/usr/bin/env python3
"""tests/map/las_tile.py SRC.las DST.las K STEP: a larger survey from a small one, for the
memory tests (tests/map/test_map_units.sh, tests/cluster/test_unit_memory.sh): K x K
copies of SRC's point records, shifted by multiples of STEP metres east and north, in one
LAS file (SRC's header with the point count, the counts by return and the bounds
updated). SRC must be LAS 1.2 point format 1 (isohyp demo's), little-endian."""
import struct, sys
from array import array

src, dst, k, step = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
b = open(src, "rb").read()
off = struct.unpack_from("<I", b, 96)[0]
fmt, rl = b[104], struct.unpack_from("<H", b, 105)[0]
n = struct.unpack_from("<I", b, 107)[0]
assert fmt == 1 and rl == 28, (fmt, rl)  # 7 little-endian 32-bit words a record
assert sys.byteorder == "little"
sx, sy = struct.unpack_from("<dd", b, 131)
maxx, minx, maxy, miny = struct.unpack_from("<dddd", b, 179)
recs = array("i", b[off:off + n * rl])
h = bytearray(b[:off])
struct.pack_into("<I", h, 107, k * k * n)
by_return = struct.unpack_from("<5I", b, 111)
struct.pack_into("<5I", h, 111, *(k * k * c for c in by_return))
struct.pack_into("<dddd", h, 179, maxx + (k - 1) * step, minx, maxy + (k - 1) * step, miny)
with open(dst, "wb") as f:
    f.write(h)
    for j in range(k):
        for i in range(k):
            a = array("i", recs)
            ix, iy = round(i * step / sx), round(j * step / sy)
            a[0::7] = array("i", (v + ix for v in recs[0::7]))
            a[1::7] = array("i", (v + iy for v in recs[1::7]))
            f.write(a.tobytes())
