#!/usr/bin/python3
"""tests/map/compare_isom.py OURS.omap MAPPER_SET.omap SCALE_FACTOR

Compares the symbols of a map written with isohyp's built-in ISOM 2017-2 set (OURS) with
the symbols of the same codes in OpenOrienteering Mapper's ISOM 2017-2 set file, by what
they draw: colours as CMYK, line widths, dash and gap lengths, cliff-tag spacing, dot
radii, and the extent (bounding box) of every point-symbol element, per part of combined
symbols. Lengths are compared to 2 um (x SCALE_FACTOR: 1 at 1:15000, 1.5 at 1:10000),
element extents to 10 um (x factor), CMYK to 0.001. The differences listed in KNOWN are
expected (reason given) and must be present; anything else is reported. Exit 1 on a
mismatch. Python standard library only."""
import sys, xml.etree.ElementTree as ET

NS = '{http://openorienteering.org/apps/mapper/xml/v2}'
# code -> (feature, reason): features where isohyp follows the specification and
# Mapper's set does not.
KNOWN = {
    ('103.1', 'elem0.bbox'): 'slope line 0.4 mm beyond a 0.10 mm form line = 0.45 mm from its '
                             'centre; Mapper keeps 0.47 (its issue #1810)',
}

def load(path):
    root = ET.parse(path).getroot()
    colors = [c for c in root.find(NS + 'colors').findall(NS + 'color')]
    cmyk = [tuple(float(c.get(k)) for k in 'cmyk') for c in colors]
    syms = next(root.iter(NS + 'symbols')).findall(NS + 'symbol')
    by_id = {s.get('id'): s for s in syms}
    by_code = {}
    for s in syms:
        by_code.setdefault(s.get('code'), s)
    return cmyk, by_id, by_code

def coords(obj):
    c = obj.find(NS + 'coords')
    pts = []
    if c.text and c.text.strip():
        for p in c.text.split(';'):
            p = p.split()
            if len(p) >= 2:
                pts.append((int(p[0]), int(p[1])))
    else:  # .xmap style
        pts = [(int(e.get('x')), int(e.get('y'))) for e in c.findall(NS + 'coord')]
    return pts

def feats(sym, cmyk, by_id, pre=''):
    out = []
    t = sym.get('type')
    col = lambda i: cmyk[int(i)] if int(i) >= 0 else None
    if t == '2':
        ls = sym.find(NS + 'line_symbol')
        out += [(pre + 'color', 'cmyk', col(ls.get('color'))), (pre + 'width', 'len', int(ls.get('line_width')))]
        if ls.get('dashed') == 'true':
            out += [(pre + 'dash', 'len', int(ls.get('dash_length'))), (pre + 'gap', 'len', int(ls.get('break_length')))]
        for tag in ('start_symbol', 'mid_symbol', 'end_symbol'):
            e = ls.find(NS + tag)
            if e is not None:
                out += feats(e.find(NS + 'symbol'), cmyk, by_id, pre + tag + '.')
        if ls.find(NS + 'mid_symbol') is not None:
            out += [(pre + 'spacing', 'len', int(ls.get('segment_length'))),
                    (pre + 'end_length', 'len', int(ls.get('end_length')))]
    elif t == '4':
        a = sym.find(NS + 'area_symbol')
        out += [(pre + 'fill', 'cmyk', col(a.get('inner_color'))), (pre + 'patterns', 'int', int(a.get('patterns')))]
    elif t == '1':
        ps = sym.find(NS + 'point_symbol')
        out.append((pre + 'rotatable', 'int', ps.get('rotatable') == 'true'))
        if int(ps.get('inner_color')) >= 0:
            out += [(pre + 'dot_radius', 'len', int(ps.get('inner_radius'))), (pre + 'dot_color', 'cmyk', col(ps.get('inner_color')))]
        for i, el in enumerate(ps.findall(NS + 'element')):
            out += feats(el.find(NS + 'symbol'), cmyk, by_id, pre + 'elem%d.' % i)
            pts = coords(el.find(NS + 'object'))
            xs, ys = [p[0] for p in pts], [p[1] for p in pts]
            out.append((pre + 'elem%d.bbox' % i, 'box', (min(xs), min(ys), max(xs), max(ys))))
    elif t == '16':
        parts = []
        for p in sym.find(NS + 'combined_symbol').findall(NS + 'part'):
            s = p.find(NS + 'symbol') if p.get('private') == 'true' else by_id[p.get('symbol')]
            parts.append(s)
        parts.sort(key=lambda s: s.get('type'))
        for s in parts:
            out += feats(s, cmyk, by_id, pre + 'type%s.' % s.get('type'))
    return out

def main():
    ours, theirs, f = load(sys.argv[1]), load(sys.argv[2]), float(sys.argv[3])
    bad = 0
    seen_known = set()
    for code, s in ours[2].items():
        # helper symbols (101.2, the base map's contours) are not ISOM symbols: Mapper's
        # ISOM sets have none to compare with; they must be non-printing and hidden
        if s.get('is_helper_symbol') == 'true':
            if s.get('is_hidden') != 'true':
                print(f'{code}: a helper symbol that is not hidden'); bad += 1
            else:
                print(f'{code}: helper symbol (non-printing, hidden), not in ISOM: skipped')
            continue
        # Mapper's sets code the plain north line 601.1 (601.2-601.4: pattern, blue)
        m = theirs[2].get({'601': '601.1'}.get(code, code))
        if m is None:
            print(f'{code}: not in Mapper\'s set'); bad += 1; continue
        a = {k: (kind, v) for k, kind, v in feats(s, *ours[:2])}
        b = {k: (kind, v) for k, kind, v in feats(m, *theirs[:2])}
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                print(f'{code} {k}: only in {"ours" if k in a else "Mapper"}'); bad += 1; continue
            kind, va = a[k]; vb = b[k][1]
            if kind == 'cmyk':
                same = (va is None and vb is None) or (va is not None and vb is not None and all(abs(x - y) <= 0.001 for x, y in zip(va, vb)))
            elif kind == 'len':
                same = abs(va - vb) <= 2 * f
            elif kind == 'box':
                same = all(abs(x - y) <= 10 * f for x, y in zip(va, vb))
            else:
                same = va == vb
            if (code, k) in KNOWN:
                seen_known.add((code, k))
                status = 'known difference (' + KNOWN[(code, k)] + ')'
                if same:
                    print(f'{code} {k}: expected to differ but agrees: {va}'); bad += 1
                else:
                    print(f'{code} {k}: ours {va}, Mapper {vb}: {status}')
                continue
            if not same:
                print(f'{code} {k}: ours {va}, Mapper {vb}'); bad += 1
    for key in KNOWN:
        if key not in seen_known:
            print(f'{key}: the known difference was not examined'); bad += 1
    print(f'{len(ours[2])} symbols compared, {bad} unexpected differences')
    sys.exit(1 if bad else 0)

main()
