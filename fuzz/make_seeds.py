#!/usr/bin/env python3
"""fuzz/make_seeds.py: write the seed corpora of the fuzz targets, fuzz/corpus/<target>/.

Every seed is synthetic, built here from the LAS 1.4 R15, LASzip and COPC 1.0 layouts
(no bytes from any real file):
  fuzz_las_file   plain LAS 1.0/1.2/1.3/1.4 in several point formats with VLRs and an
                  EVLR; LAZ files (pointwise v1, chunked v2, layered v3, COPC) with a
                  valid chunk table, so that the fuzzer starts past the table in the
                  chunk decoders; fixed and variable chunks;
  fuzz_laz_chunk  chunks per item layout of fuzz_laz_chunk.c: [layout][skip mask][u16
                  count][chunk]: one-point chunks (valid by construction) and longer
                  ones whose streams are arbitrary bytes;
  fuzz_copc       COPC files: info VLR, hierarchy EVLR (root page, child pages, empty
                  nodes), one LAZ chunk per node, valid chunk table;
  fuzz_crs        the VLR records fuzz_crs.c wraps into a header: GeoKey directories
                  (EPSG codes, unit keys, user-defined with citations, vertical CRSs),
                  doubles, ASCII params, WKT1/WKT2 text, both kinds together.
The chunk tables are arithmetic-coded: the encoder side of LASzip's arithmetic coder
and IntegerCompressor is ported below (as tests/unit/laz_test_encoder.c, in Python) so the
tables decode exactly. Run it again after changing it; it rewrites the seeds (the
regression reproducers under fuzz/corpus/*/crash-* and regress-* are left alone)."""
import os, struct, random

HERE = os.path.dirname(os.path.abspath(__file__))
FMT_SIZE = [20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67]
M32 = 0xFFFFFFFF

# ---------------------------------------------------------------- arithmetic encoder
AC_MIN_LENGTH, AC_MAX_LENGTH = 0x01000000, 0xFFFFFFFF
BM_SHIFT, DM_SHIFT = 13, 15


class Model:  # LASzip ArithmeticModel (adaptive, DM_SHIFT-bit distribution)
    def __init__(self, symbols):
        self.symbols, self.last = symbols, symbols - 1
        self.count = [1] * symbols
        self.dist = [0] * symbols
        self.total = 0
        self.cycle = symbols
        self.update()
        self.cycle = self.until = (symbols + 6) >> 1

    def update(self):
        self.total += self.cycle
        if self.total > (1 << DM_SHIFT):
            self.count = [(c + 1) >> 1 for c in self.count]
            self.total = sum(self.count)
        scale, s = 0x80000000 // self.total, 0
        for k in range(self.symbols):
            self.dist[k] = ((scale * s) & M32) >> (31 - DM_SHIFT)
            s += self.count[k]
        self.cycle = min((5 * self.cycle) >> 2, (self.symbols + 6) << 3)
        self.until = self.cycle


class BitModel:
    def __init__(self):
        self.b0, self.n, self.p0 = 1, 2, 1 << (BM_SHIFT - 1)
        self.cycle = self.until = 4

    def update(self):
        self.n += self.cycle
        if self.n > (1 << BM_SHIFT):
            self.n = (self.n + 1) >> 1
            self.b0 = (self.b0 + 1) >> 1
            if self.b0 == self.n:
                self.n += 1
        self.p0 = ((self.b0 * (0x80000000 // self.n)) & M32) >> (31 - BM_SHIFT)
        self.cycle = min((5 * self.cycle) >> 2, 64)
        self.until = self.cycle


class Encoder:
    def __init__(self):
        self.out, self.base, self.length = bytearray(), 0, AC_MAX_LENGTH

    def _carry(self):
        i = len(self.out)
        while i > 0 and self.out[i - 1] == 0xFF:
            i -= 1
            self.out[i] = 0
        if i > 0:
            self.out[i - 1] += 1

    def _add(self, x):
        self.base += x
        if self.base > M32:
            self.base &= M32
            self._carry()

    def _renorm(self):
        while True:
            self.out.append(self.base >> 24)
            self.base = (self.base << 8) & M32
            self.length = (self.length << 8) & M32
            if self.length >= AC_MIN_LENGTH:
                break

    def symbol(self, m, s):
        if s == m.last:
            x = m.dist[s] * (self.length >> DM_SHIFT)
            self._add(x)
            self.length -= x
        else:
            self.length >>= DM_SHIFT
            x = m.dist[s] * self.length
            self._add(x)
            self.length = m.dist[s + 1] * self.length - x
        if self.length < AC_MIN_LENGTH:
            self._renorm()
        m.count[s] += 1
        m.until -= 1
        if m.until == 0:
            m.update()

    def bit(self, m, s):
        x = m.p0 * (self.length >> BM_SHIFT)
        if s == 0:
            self.length = x
            m.b0 += 1
        else:
            self._add(x)
            self.length -= x
        if self.length < AC_MIN_LENGTH:
            self._renorm()
        m.until -= 1
        if m.until == 0:
            m.update()

    def raw(self, shift, s):
        self.length >>= shift
        self._add(s * self.length)
        if self.length < AC_MIN_LENGTH:
            self._renorm()

    def done(self):
        init, another = self.base, True
        if self.length > 2 * AC_MIN_LENGTH:
            self.base = (self.base + AC_MIN_LENGTH) & M32
            self.length = AC_MIN_LENGTH >> 1
        else:
            self.base = (self.base + (AC_MIN_LENGTH >> 1)) & M32
            self.length = AC_MIN_LENGTH >> 9
            another = False
        if init > self.base:
            self._carry()
        self._renorm()
        self.out += b"\0\0\0" if another else b"\0\0"
        return bytes(self.out)


class IntCompressor:  # LASzip IntegerCompressor(bits=32, contexts, bits_high=8, range=0)
    def __init__(self, contexts, bits_high=8):
        self.bits_high = bits_high
        self.m_bits = [Model(33) for _ in range(contexts)]
        self.m_corr0 = BitModel()
        self.m_corr = [None] + [Model(1 << min(i, bits_high)) for i in range(1, 33)]

    def compress(self, e, pred, real, ctx):
        c = (real - pred) & M32
        c = c - (1 << 32) if c >= 1 << 31 else c
        c1 = -c if c <= 0 else c - 1
        k = c1.bit_length()
        e.symbol(self.m_bits[ctx], k)
        if k == 0:
            e.bit(self.m_corr0, c)
        elif k < 32:
            u = (c + (1 << k) - 1) if c < 0 else c - 1
            if k <= self.bits_high:
                e.symbol(self.m_corr[k], u)
            else:
                k1 = k - self.bits_high
                e.symbol(self.m_corr[k], u >> k1)
                lo = u & ((1 << k1) - 1)
                if k1 > 19:
                    e.raw(16, lo & 0xFFFF)
                    lo, k1 = lo >> 16, k1 - 16
                e.raw(k1, lo)


def chunk_table(chunks, variable):
    """The LAZ chunk table: version 0, count, coded (points,) bytes per chunk."""
    e, ic = Encoder(), IntCompressor(2)
    pp = pb = 0
    for points, data in chunks:
        if variable:
            ic.compress(e, pp, points, 0)
            pp = points
        ic.compress(e, pb, len(data), 1)
        pb = len(data)
    return struct.pack("<II", 0, len(chunks)) + e.done()

# ---------------------------------------------------------------- LAS pieces


def vlr(user, rid, payload):
    return struct.pack("<H16sHH32s", 0, user.encode(), rid, len(payload), b"seed") + payload


def evlr(user, rid, payload):
    return struct.pack("<H16sHQ32s", 0, user.encode(), rid, len(payload), b"seed") + payload


def geokeys(keys):
    return struct.pack("<4H", 1, 1, 0, len(keys)) + b"".join(struct.pack("<4H", *k) for k in keys)


def epsg_keys(epsg, unit=9001):
    return geokeys([(1024, 0, 1, 1), (3072, 0, 1, epsg), (3076, 0, 1, unit)])


HSIZE = {0: 227, 1: 227, 2: 227, 3: 235, 4: 375}


def header(minor, fmt, raw_fmt, npoints, nvlrs, offset, evlr_off=0, nevlr=0, reclen=None,
           encoding=0, bounds=(10, 0, 10, 0, 5, 0), scale=0.01, origin=(500000.0, 6400000.0, 0.0)):
    hsize = HSIZE[minor]
    reclen = reclen or FMT_SIZE[fmt]
    h = bytearray(hsize)
    h[0:4] = b"LASF"
    struct.pack_into("<H", h, 6, encoding)
    h[24], h[25] = 1, minor
    h[26:58] = b"isohyp seed".ljust(32, b"\0")
    h[58:90] = b"make_seeds.py".ljust(32, b"\0")
    struct.pack_into("<HHHIIBHI", h, 90, 1, 2026, hsize, offset, nvlrs, raw_fmt, reclen,
                     npoints if npoints < 2**32 and fmt < 6 else 0)
    struct.pack_into("<3d3d", h, 131, scale, scale, scale, *origin)
    struct.pack_into("<6d", h, 179, *bounds)
    if minor >= 4:
        struct.pack_into("<QIQ", h, 235, evlr_off, nevlr, npoints)
    return bytes(h)


def point(fmt, i, extra=0):
    b = bytearray(FMT_SIZE[fmt] + extra)
    struct.pack_into("<iiiH", b, 0, 100 * i, 200 * i, 30 * i, 7 * i)
    if fmt <= 5:
        b[14] = 0x09  # return 1 of 1
        b[15] = 2
    else:
        b[14] = 0x11
        b[16] = 2
    return bytes(b)


def plain(minor, fmt, n, extra_evlr=False):
    vl = vlr("LASF_Projection", 34735, epsg_keys(3006))
    offset = HSIZE[minor] + len(vl)
    pts = b"".join(point(fmt, i) for i in range(n))
    ev = evlr("isohyp", 1, b"extended payload") if extra_evlr else b""
    h = header(minor, fmt, fmt, n, 1, offset, offset + len(pts) if ev else 0, 1 if ev else 0)
    return h + vl + pts + ev


def laszip_vlr(compressor, items, chunk):
    body = struct.pack("<HHBBHIIqqH", compressor, 0, 3, 4, 3, 0, chunk, -1, -1, len(items))
    return body + b"".join(struct.pack("<3H", *it) for it in items)


def rec_size(items):
    return sum(it[1] for it in items)


def layer_count(items):
    n = 0
    for t, size, _ in items:
        n += {10: 9, 11: 1, 12: 2, 13: 1}.get(t, size if t == 14 else 0)
    return n


def make_chunk(items, fmt, n, rnd, first=1):
    """One chunk of n points: the raw first record, then (pointwise) arbitrary stream
    bytes, or (layered) the count, the layer table and arbitrary layer bytes. A
    one-point pointwise chunk is the record and the coder's 4 initial bytes, so it
    decodes exactly; a one-point layered chunk is always valid."""
    rec = point(fmt, first, rec_size(items) - FMT_SIZE[fmt])
    layered = items[0][0] == 10
    if not layered:
        return rec + bytes(rnd.getrandbits(8) for _ in range(4 if n == 1 else 16 + 16 * n))
    nl = layer_count(items)
    sizes = [0 if n == 1 else rnd.choice([0, 6, 12]) for _ in range(nl)]
    if n > 1:
        sizes[0], sizes[1] = 40, 16  # XY and Z always have bytes
    return (rec + struct.pack("<I", n) + struct.pack(f"<{nl}I", *sizes) +
            bytes(rnd.getrandbits(8) for _ in range(sum(sizes))))


def laz(minor, fmt, items, compressor, counts, rnd, chunk=50000, extra_vlrs=b"", nextra=0,
        evl=b"", vlrs_first=b"", nfirst=0):
    """A LAZ file whose chunks hold counts[i] points each (chunk table coded)."""
    vl = vlrs_first + vlr("laszip encoded", 22204, laszip_vlr(compressor, items, chunk)) + extra_vlrs
    offset = HSIZE[minor] + len(vl)
    npts = sum(counts)
    chunks = [(c, make_chunk(items, fmt, c, rnd, i + 1)) for i, c in enumerate(counts)]
    if compressor == 1:
        data = chunks[0][1]
    else:
        body = b"".join(d for _, d in chunks)
        table_off = offset + 8 + len(body)
        data = struct.pack("<q", table_off) + body + chunk_table(chunks, chunk in (0, 0xFFFFFFFF))
    evoff = offset + len(data) if evl else 0
    h = header(minor, fmt, fmt | 0x80, npts, nfirst + 1 + nextra, offset, evoff, 1 if evl else 0,
               rec_size(items))
    return h + vl + data + evl


P14 = (10, 30, 3)


def las_file_seeds(rnd):
    return {
        "las10_fmt0": plain(0, 0, 3),
        "las12_fmt1": plain(2, 1, 4),
        "las12_fmt3": plain(2, 3, 2),
        "las13_fmt4": plain(3, 4, 2),
        "las14_fmt6_evlr": plain(4, 6, 3, True),
        "las14_fmt8": plain(4, 8, 2),
        "las14_fmt10": plain(4, 10, 1),
        "laz_pointwise_v1": laz(2, 0, [(6, 20, 1)], 1, [5], rnd, chunk=0),
        "laz_pointwise_v1_gps_rgb": laz(2, 3, [(6, 20, 1), (7, 8, 1), (8, 6, 1)], 1, [4], rnd, chunk=0),
        "laz_chunked_v2": laz(2, 1, [(6, 20, 2), (7, 8, 2)], 2, [1, 1, 1, 1, 1], rnd, chunk=1),
        "laz_chunked_v2_tail": laz(2, 1, [(6, 20, 2), (7, 8, 2)], 2, [2, 2, 1], rnd, chunk=2),
        "laz_chunked_v2_rgb_bytes": laz(2, 3, [(6, 20, 2), (7, 8, 2), (8, 6, 2), (0, 2, 2)], 2,
                                        [1, 1, 1], rnd, chunk=1),
        "laz_chunked_v2_variable": laz(2, 0, [(6, 20, 2)], 2, [1, 1, 3], rnd, chunk=0xFFFFFFFF),
        "laz_layered_v3": laz(4, 6, [P14], 3, [1, 3, 2], rnd, chunk=0xFFFFFFFF),
        "laz_layered_v3_fixed": laz(4, 6, [P14], 3, [2, 2, 2], rnd, chunk=2),
        "laz_layered_v3_rgbnir_bytes": laz(4, 8, [P14, (12, 8, 3), (14, 3, 3)], 3, [1, 4], rnd,
                                           chunk=0xFFFFFFFF),
        "laz_layered_v4_wave_bytes": laz(4, 9, [(10, 30, 4), (13, 29, 4), (14, 2, 4)], 3, [1, 3], rnd,
                                         chunk=0xFFFFFFFF),
        "copc": copc_file(rnd, [(0, 0, 0, 0, 3), (1, 0, 0, 0, 1), (1, 1, 1, 1, 2)]),
        "regress-huge-window": huge_window(),
    }


def huge_window():
    """Regression (review finding, fixed in las_reader.c): one chunk claiming 1 000 000
    points of 4030 bytes (POINT14 + 4000 extra bytes) in 20 070 bytes, within the chunk
    table's 64-points-a-byte rule. The reader used to reserve its window for the whole
    chunk, 4 GB (over libFuzzer's malloc limit); now it decodes it in 8 MiB slices and
    fails on the empty XY layer."""
    items = [(10, 30, 3), (14, 4000, 3)]
    n, nl = 1000000, layer_count(items)
    chunk = point(6, 1, 4000) + struct.pack("<I", n) + bytes(4 * nl)
    vl = vlr("laszip encoded", 22204, laszip_vlr(3, items, 0xFFFFFFFF))
    offset = HSIZE[4] + len(vl)
    data = struct.pack("<q", offset + 8 + len(chunk)) + chunk + chunk_table([(n, chunk)], True)
    return header(4, 6, 6 | 0x80, n, 1, offset, reclen=4030) + vl + data

# ---------------------------------------------------------------- fuzz_laz_chunk
# Layout numbers: must match the table in fuzz_laz_chunk.c.
CHUNK_LAYOUTS = [
    (0, [(6, 20, 1)]),
    (1, [(6, 20, 1), (7, 8, 1), (8, 6, 1), (0, 3, 1)]),
    (3, [(6, 20, 2)]),
    (1, [(6, 20, 2), (7, 8, 2)]),
    (3, [(6, 20, 2), (7, 8, 2), (8, 6, 2)]),
    (3, [(6, 20, 2), (7, 8, 2), (8, 6, 2), (0, 4, 2)]),
    (0, [(6, 20, 2), (0, 5, 2)]),
    (6, [(10, 30, 3)]),
    (7, [(10, 30, 3), (11, 6, 3)]),
    (8, [(10, 30, 3), (12, 8, 3), (14, 4, 3)]),
    (6, [(10, 30, 4)]),
    (7, [(10, 30, 4), (11, 6, 4)]),
    (8, [(10, 30, 4), (12, 8, 4), (14, 4, 4)]),
    (9, [(10, 30, 3), (11, 6, 3), (13, 29, 3)]),  # RGB14 in format 9: sizes only matter
    (10, [(10, 30, 4), (12, 8, 4), (13, 29, 4), (14, 2, 4)]),
    (6, [(10, 30, 3), (14, 1, 3)]),
]


def chunk_seeds(rnd):
    out = {}
    for i, (fmt, items) in enumerate(CHUNK_LAYOUTS):
        for n, skip in ((1, 0), (3, 1), (17, 2), (40, 3)):
            out[f"layout{i:02d}_n{n}"] = (bytes([i, skip]) + struct.pack("<H", n) +
                                         make_chunk(items, fmt, n, rnd))
    return out

# ---------------------------------------------------------------- fuzz_copc


def hier_entry(d, x, y, z, off, size, count):
    return struct.pack("<4iQii", d, x, y, z, off, size, count)


def copc_file(rnd, nodes, subpage=False, fmt=6, items=(P14,)):
    """nodes: (d, x, y, z, points); points 0 = an empty node. With subpage, node 1-1-0-0
    and its subtree go to a child page that the root page points to (key 1-1-0-0, -1)."""
    items = list(items)
    info = bytearray(160)
    laz_v = vlr("laszip encoded", 22204, laszip_vlr(3, items, 0xFFFFFFFF))
    vl_len = (54 + 160) + len(laz_v)
    offset = 375 + vl_len
    full = [n for n in nodes if n[4] > 0]
    chunks = [(n[4], make_chunk(items, fmt, n[4], rnd, i + 1)) for i, n in enumerate(full)]
    body = b"".join(d for _, d in chunks)
    table_off = offset + 8 + len(body)
    table = chunk_table(chunks, True)
    data = struct.pack("<q", table_off) + body + table
    evoff = offset + len(data)
    pos, where = offset + 8, {}
    for n, (_, d) in zip(full, chunks):
        where[n[:4]] = (pos, len(d))
        pos += len(d)
    root, child = [], []
    for n in nodes:
        off, size = where.get(n[:4], (0, 0))
        d, x, y, z = n[:4]
        below = d >= 1 and (x >> (d - 1), y >> (d - 1), z >> (d - 1)) == (1, 0, 0)
        (child if subpage and below else root).append(hier_entry(*n[:4], off, size, n[4]))
    page0 = evoff + 60  # the EVLR payload starts after its 60-byte header
    if child:
        root.append(hier_entry(1, 1, 0, 0, page0 + 32 * (len(root) + 1), 32 * len(child), -1))
    hier = b"".join(root) + b"".join(child)
    struct.pack_into("<5d", info, 0, 5.0, 5.0, 5.0, 5.0, 1.0)
    struct.pack_into("<QQdd", info, 40, page0, 32 * len(root), 0.0, 1.0)
    info_v = vlr("copc", 1, bytes(info))
    ev = evlr("copc", 1000, hier)
    npts = sum(n[4] for n in nodes)
    h = header(4, fmt, fmt | 0x80, npts, 2, offset, evoff, 1, rec_size(items),
               bounds=(10, 0, 10, 0, 10, 0), origin=(0.0, 0.0, 0.0))
    return h + info_v + laz_v + data + ev


def copc_seeds(rnd):
    return {
        "root_only": copc_file(rnd, [(0, 0, 0, 0, 4)]),
        "two_levels": copc_file(rnd, [(0, 0, 0, 0, 3), (1, 0, 0, 0, 1), (1, 1, 1, 1, 2)]),
        "empty_node": copc_file(rnd, [(0, 0, 0, 0, 2), (1, 0, 1, 0, 0), (1, 1, 0, 1, 1)]),
        "subpage": copc_file(rnd, [(0, 0, 0, 0, 1), (1, 1, 0, 0, 1), (2, 2, 1, 0, 3), (2, 3, 0, 1, 1)],
                             subpage=True),
        "rgb_fmt7": copc_file(rnd, [(0, 0, 0, 0, 2), (1, 0, 0, 1, 2)], fmt=7, items=(P14, (11, 6, 3))),
        "rgbnir_fmt8": copc_file(rnd, [(0, 0, 0, 0, 1), (1, 1, 1, 0, 3)], fmt=8,
                                 items=((10, 30, 4), (12, 8, 4), (14, 2, 4))),
    }

# ---------------------------------------------------------------- fuzz_crs
# Input format of fuzz_crs.c: byte 0 = flags (bit 0: LAS 1.4, bit 1: WKT bit), then
# records [u8 kind][u16 length][payload]; kinds 0 GeoKeys, 1 doubles, 2 ASCII,
# 3 LASF_Projection WKT, 4 liblas WKT, 5 another VLR.

WKT_LAMBERT = (
    'PROJCS["RGF93 / Lambert-93",GEOGCS["RGF93",DATUM["Reseau_Geodesique_Francais_1993",'
    'SPHEROID["GRS 1980",6378137,298.257222101]],PRIMEM["Greenwich",0],'
    'UNIT["degree",0.0174532925199433]],PROJECTION["Lambert_Conformal_Conic_2SP"],'
    'PARAMETER["standard_parallel_1",49],PARAMETER["standard_parallel_2",44],'
    'PARAMETER["latitude_of_origin",46.5],PARAMETER["central_meridian",3],'
    'PARAMETER["false_easting",700000],PARAMETER["false_northing",6600000],'
    'UNIT["metre",1],AUTHORITY["EPSG","2154"]]')
WKT_UTM_COMPOUND = (
    'COMPD_CS["ETRS89 / UTM 32N + DHHN2016",PROJCS["ETRS89 / UTM zone 32N",GEOGCS["ETRS89",'
    'DATUM["European_Terrestrial_Reference_System_1989",SPHEROID["GRS 1980",6378137,'
    '298.257222101]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],'
    'PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],'
    'PARAMETER["central_meridian",9],PARAMETER["scale_factor",0.9996],'
    'PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1],'
    'AUTHORITY["EPSG","25832"]],VERT_CS["DHHN2016 height",VERT_DATUM["Deutsches Haupthoehennetz 2016",2005],'
    'UNIT["metre",1],AUTHORITY["EPSG","7837"]]]')
WKT2_GEOG = ('GEOGCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,'
             '298.257223563]],CS[ellipsoidal,2],AXIS["latitude",north],AXIS["longitude",east],'
             'ANGLEUNIT["degree",0.0174532925199433],ID["EPSG",4326]]')


def crs_rec(kind, payload):
    return struct.pack("<BH", kind, len(payload)) + payload


def crs_seeds():
    d = lambda *v: struct.pack(f"<{len(v)}d", *v)
    return {
        "geokeys_3006": b"\0" + crs_rec(0, epsg_keys(3006)),
        "geokeys_feet_units": b"\0" + crs_rec(0, epsg_keys(32128, 9003)),
        "geokeys_vertical": b"\0" + crs_rec(0, geokeys([(1024, 0, 1, 1), (3072, 0, 1, 2154),
                                                       (4096, 0, 1, 5720), (4099, 0, 1, 9001)])),
        "geokeys_geographic": b"\0" + crs_rec(0, geokeys([(1024, 0, 1, 2), (2048, 0, 1, 4326)])),
        "geokeys_user_defined": b"\0" + crs_rec(0, geokeys([(1024, 0, 1, 1), (3072, 0, 1, 32767),
                                                           (3073, 34737, 25, 0), (3076, 0, 1, 9002)]))
        + crs_rec(1, d(0.3048)) + crs_rec(2, b"NAD83 / Texas Central|\0"),
        "geokeys_user_unit": b"\0" + crs_rec(0, geokeys([(1024, 0, 1, 1), (3072, 0, 1, 3006),
                                                        (3076, 0, 1, 32767), (3077, 34736, 1, 0)]))
        + crs_rec(1, d(0.5)),
        "wkt1": b"\3" + crs_rec(3, WKT_LAMBERT.encode() + b"\0"),
        "wkt1_compound": b"\3" + crs_rec(3, WKT_UTM_COMPOUND.encode()),
        "wkt2_geographic": b"\3" + crs_rec(3, WKT2_GEOG.encode()),
        "both_disagree": b"\1" + crs_rec(0, epsg_keys(25833)) + crs_rec(3, WKT_LAMBERT.encode()),
        "liblas_fallback": b"\0" + crs_rec(4, WKT_LAMBERT.encode()),
        "wkt_bit_no_wkt": b"\3" + crs_rec(0, epsg_keys(3006)) + crs_rec(5, b"other"),
    }

# ---------------------------------------------------------------- main


def write(target, seeds):
    out = os.path.join(HERE, "corpus", target)
    os.makedirs(out, exist_ok=True)
    for name in os.listdir(out):  # keep the committed reproducers
        if not name.startswith(("crash-", "regress-", "leak-", "oom-", "timeout-")):
            os.remove(os.path.join(out, name))
    for name, data in seeds.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(seeds)} seeds to {out}")


def main():
    write("fuzz_las_file", las_file_seeds(random.Random(1)))
    write("fuzz_laz_chunk", chunk_seeds(random.Random(2)))
    write("fuzz_copc", copc_seeds(random.Random(3)))
    write("fuzz_crs", crs_seeds())


if __name__ == "__main__":
    main()
