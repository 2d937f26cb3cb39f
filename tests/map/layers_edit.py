#!/usr/bin/env python3
"""tests/map/layers_edit.py MAP.omap OUT.omap: a mapper's edits, as a script (for
tests/map/test_map_layers.sh): draws two objects by hand, a pit (112, a symbol no isohyp
layer writes) and a footpath (505, of the vector layer), and moves the first contour (101)
5 mm east on the paper. Prints the moved contour's new <coords> text. The rest of the file
is left byte for byte as it was (text edits, no re-serialisation)."""
import re
import sys

src, dst = sys.argv[1:3]
s = open(src, encoding='utf-8').read()
ids = {m.group(2): m.group(1) for m in re.finditer(r'<symbol [^>]*?id="(\d+)" code="([^"]+)"', s)}
for need in ('101', '112', '505'):
    if need not in ids:
        sys.exit(f'{src}: no symbol {need}')
# the first contour, moved 5 mm (5000 µm) east
m = re.search(r'(<object type="1" symbol="%s"><coords count="\d+">)([^<]*)(</coords>)' % ids['101'], s)
if not m:
    sys.exit(f'{src}: no contour object')
def shift(text):
    out = []
    for v in text.split(';'):
        if not v.strip():
            continue
        p = v.split()
        p[0] = str(int(p[0]) + 5000)
        out.append(' '.join(p))
    return ';'.join(out) + ';'
moved = shift(m.group(2))
s = s[:m.start(2)] + moved + s[m.end(2):]
hand = ('<object type="0" symbol="%s"><coords count="1">1000 -2000;</coords></object>\n'
        '<object type="1" symbol="%s"><coords count="3">-6000 3000;-2000 5000;4000 2000 16;</coords>'
        '<pattern rotation="0"><coord x="0" y="0"/></pattern></object>\n') % (ids['112'], ids['505'])
i = s.index('</objects>')
s = s[:i] + hand + s[i:]
n = int(re.search(r'<objects count="(\d+)"', s).group(1))
s = re.sub(r'<objects count="\d+"', '<objects count="%d"' % (n + 2), s, count=1)
open(dst, 'w', encoding='utf-8').write(s)
print(moved)
