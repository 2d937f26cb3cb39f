#!/usr/bin/env python3
"""tests/map/layers_check.py BEFORE.omap AFTER.omap FRESH.omap LAYERCODES: the refresh of
`isohyp map --layers` (src/pipeline/map_refresh.c) judged with Python's own XML parser
(xml.etree, canonical XML of each object), for tests/map/test_map_layers.sh.

LAYERCODES: the ISOM codes of the regenerated layers, comma-separated ("401,...,410").
  - every object of BEFORE whose symbol's code is not in LAYERCODES is in AFTER, in the
    same order, its canonical XML identical but for the symbol id (mapped by code: AFTER
    may be a file Mapper saved with ids of its own);
  - AFTER's objects of those codes are FRESH's (a full run with the new options) object
    for object, in order: the refresh gives what a new map would;
  - they differ from BEFORE's (the options changed them);
  - the georeferencing, colours, symbols and templates of BEFORE are AFTER's, unchanged.
Prints a summary line; exit 1 with the first difference."""
import sys
import xml.etree.ElementTree as ET

NS = '{http://openorienteering.org/apps/mapper/xml/v2}'


def load(path):
    root = ET.parse(path).getroot()
    codes = {s.get('id'): s.get('code') for s in root.iter(NS + 'symbol') if s.get('id') is not None}
    objs = []
    for o in root.find('.//' + NS + 'parts').iter(NS + 'object'):  # not the symbols' own elements
        code = codes.get(o.get('symbol'))
        o = ET.fromstring(ET.tostring(o))
        o.attrib.pop('symbol', None)
        objs.append((code, ET.canonicalize(ET.tostring(o, encoding='unicode'), strip_text=True)))
    return root, objs


def part(root, tag):
    e = root.find('.//' + NS + tag)
    return ET.canonicalize(ET.tostring(e, encoding='unicode'), strip_text=True) if e is not None else None


before_p, after_p, fresh_p, codes_arg = sys.argv[1:5]
named = set(codes_arg.split(','))
rb, before = load(before_p)
ra, after = load(after_p)
rf, fresh = load(fresh_p)
bad = []
kb = [o for o in before if o[0] not in named]
ka = [o for o in after if o[0] not in named]
if kb != ka:
    i = next((k for k in range(min(len(kb), len(ka))) if kb[k] != ka[k]), min(len(kb), len(ka)))
    bad.append(f'kept objects differ: {len(kb)} before, {len(ka)} after; first at {i}: '
               f'{kb[i][1][:160] if i < len(kb) else None} | {ka[i][1][:160] if i < len(ka) else None}')
na = [o for o in after if o[0] in named]
nf = [o for o in fresh if o[0] in named]
nb = [o for o in before if o[0] in named]
if na != nf:
    bad.append(f'regenerated objects are not the fresh run\'s: {len(na)} against {len(nf)}')
if na == nb:
    bad.append('the regenerated objects are the old ones: the option changed nothing')
if not na:
    bad.append('no regenerated objects')
for tag in ('georeferencing', 'colors', 'symbols', 'templates'):
    if part(rb, tag) != part(ra, tag):
        bad.append(f'<{tag}> changed')
cnt = ra.find('.//' + NS + 'parts/' + NS + 'part/' + NS + 'objects')
if cnt is not None and int(cnt.get('count')) != len(list(cnt.iter(NS + 'object'))):
    bad.append('the <objects count> is not the number of objects')
print(f'kept {len(ka)} objects, regenerated {len(nb)} -> {len(na)} ({len(nf)} in the fresh map)')
if bad:
    print('\n'.join(bad))
    sys.exit(1)
