#!/usr/bin/env bash
# tests/map/test_map_units_notes.sh: a map in work units says what its units' runs said
# (src/pipeline/map_units.c gather_notes; issue 13 "a file without non-ground returns
# gives a map without vegetation and says so"). The `isohyp demo` survey (300 m, 2 points
# per m²) with its ground and water returns only (classes 2 and 9, the rest of the records
# dropped here with Python's struct, LAS 1.2 §2.5), mapped with --map-unit 250 (4 units)
# and in memory (--map-unit none): both maps are made, neither has a vegetation area
# (401-410 in the GeoJSON), and both say "no returns above the ground", once; the whole
# demo in units has vegetation and no such note (the note only when every unit had none),
# and its summary's objects by ISOM code are those of its .omap.
. "$(dirname "$0")/../lib.sh"
command -v python3 >/dev/null || { fail "python3 is missing"; finish; }
cd "$TMP"
check "$ISOHYP" demo -o demo --size 300 --density 2 >/dev/null
check python3 - demo/demo.las ground.las <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
off, rl, n = struct.unpack_from("<I", b, 96)[0], struct.unpack_from("<H", b, 105)[0], struct.unpack_from("<I", b, 107)[0]
assert b[104] == 1 and rl == 28
keep = [b[off + i * rl: off + (i + 1) * rl] for i in range(n) if b[off + i * rl + 15] & 31 in (2, 9)]
h = bytearray(b[:off])
struct.pack_into("<I", h, 107, len(keep))
by_return = [0] * 5
for r in keep:
    by_return[min(r[14] & 7, 5) - 1] += 1
struct.pack_into("<5I", h, 111, *by_return)
open(sys.argv[2], "wb").write(bytes(h) + b"".join(keep))
PY
OPTS=(--declination 0 --templates=off --threads 2)
vegareas() { python3 -c "import json,sys; print(sum(1 for f in json.load(open(sys.argv[1]))['features'] if f['properties']['code'] in [str(c) for c in range(401,411)]))" "$1"; }
for mu in 250 none; do
  "$ISOHYP" map ground.las -o g$mu.omap --geojson g$mu.geojson --map-unit $mu "${OPTS[@]}" >out$mu.txt 2>&1
  check [ $? -eq 0 ]
  [ "$mu" = 250 ] && check grep -q "mapped in 4 work units" out$mu.txt
  check [ "$(grep -c 'no returns above the ground.*the map has no vegetation' out$mu.txt)" -eq 1 ]
  check [ "$(vegareas g$mu.geojson)" -eq 0 ]
done
"$ISOHYP" map demo/demo.las -o d.omap --geojson d.geojson --map-unit 250 "${OPTS[@]}" >outd.txt 2>&1
check [ $? -eq 0 ]
check grep -q "mapped in 4 work units" outd.txt
check [ "$(grep -c 'no returns above the ground' outd.txt)" -eq 0 ]
check [ "$(vegareas d.geojson)" -gt 0 ]
# the merged objects by ISOM code that the summary prints, against the .omap's objects
# counted here by their symbols' codes (the north lines, 601, apart)
check python3 - d.omap "$(sed -n 's/.*objects by ISOM code: //p' outd.txt)" <<'PY'
import collections, sys, xml.etree.ElementTree as ET
NS = "{http://openorienteering.org/apps/mapper/xml/v2}"
root = ET.parse(sys.argv[1]).getroot()
code = {s.get("id"): s.get("code") for s in root.iter(NS + "symbol") if s.get("id") is not None}
objs = [o for part in root.iter(NS + "part") for o in part.iter(NS + "object")]  # the map's, not the symbols'
have = collections.Counter(code[o.get("symbol")] for o in objs if code[o.get("symbol")] != "601")
said = {c: int(n) for c, n in (kv.split() for kv in sys.argv[2].split(", "))} if sys.argv[2] else {}
assert said and said == dict(have), (said, dict(have))
print("objects by code as printed:", sys.argv[2])
PY
finish
