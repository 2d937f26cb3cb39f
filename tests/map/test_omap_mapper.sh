# tests/map/test_omap_mapper.sh: the .omap writer against the real client, OpenOrienteering
# Mapper 0.9.5 (Debian openorienteering-mapper, run under Xvfb by the scripts in
# ../shared/tools/mapper). Four sample maps (tests/unit/test_omap.c --samples: EPSG:3006 at
# 1:15000, EPSG:25832 at 1:10000, EPSG:2271 in US survey feet at 1:15000, and one with
# Mapper's own ISOM 2017-2 set as the user's symbol set; every built-in symbol, Bezier
# contours, rings with holes, rotated points) must
#   - open without a warning or error dialog (check_omap.sh exit 0),
#   - be re-saved by Mapper (roundtrip_omap.sh exit 0) with the same georeferencing
#     (scale factors, declination, grivation, reference points, CRS), the same symbol
#     count and every object's type, symbol, rotation and coordinates unchanged
#     (compare_omap.py),
#   - and, for the built-in symbol set, come back element for element and attribute for
#     attribute identical (the colours and symbol definitions included), i.e. Mapper
#     neither repaired nor normalised anything.
# Skips (77) where Mapper, Xvfb, xdotool or ImageMagick are missing, unless CI=true.
. "$(dirname "$0")/../lib.sh"
need_mapper import /usr/bin/python3
: "${IH_BUILD:?IH_BUILD must name the build folder}"
check "$IH_BUILD/tests/test_omap" --samples "$TMP"

# Element-by-element comparison (attributes as sets, text stripped).
same_xml() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys, difflib, xml.etree.ElementTree as ET
def canon(e, d=0):
    t = (e.text or '').strip()
    out = ['  ' * d + e.tag.split('}')[-1] + ' ' + repr(sorted(e.attrib.items())) + ' ' + repr(t)]
    for c in e: out += canon(c, d + 1)
    return out
a, b = (canon(ET.parse(f).getroot()) for f in sys.argv[1:3])
diff = list(difflib.unified_diff(a, b, lineterm='', n=0))
print('\n'.join(diff[:40]))
sys.exit(1 if diff else 0)
PY
}

for m in sweref_15000 utm32_10000 paftus_15000 usersym_15000; do
  f=$TMP/$m.omap
  if [ ! -s "$f" ]; then fail "$m: not written"; continue; fi
  # the two scripts run side by side (each has its own X server; mostly they wait), the
  # second a moment later. Exit 3 is the harness's "timeout / Mapper never came up" (on a
  # loaded machine Xvfb can take longer to start than the scripts wait), not a verdict on
  # the file: such a run is repeated once, alone. Warnings (1) and errors (2) count.
  bash "$TOOLS/check_omap.sh" "$f" "$TMP/$m.png" 30 > "$TMP/$m.check" 2>&1 &
  cpid=$!
  sleep 1
  out=$(bash "$TOOLS/roundtrip_omap.sh" "$f" "$TMP/${m}_resaved.omap" 2>&1); rc=$?
  wait $cpid; crc=$?
  if [ $crc -eq 3 ]; then
    echo "NOTE: $m: check_omap.sh timed out, once more" >&2
    bash "$TOOLS/check_omap.sh" "$f" "$TMP/$m.png" 30 > "$TMP/$m.check" 2>&1; crc=$?
  fi
  if [ $rc -eq 3 ]; then
    echo "NOTE: $m: roundtrip_omap.sh timed out, once more" >&2
    out=$(bash "$TOOLS/roundtrip_omap.sh" "$f" "$TMP/${m}_resaved.omap" 2>&1); rc=$?
  fi
  [ $crc -eq 0 ] && pass || { fail "$m: check_omap.sh exit $crc"; cat "$TMP/$m.check" >&2; }
  if [ $rc -ne 0 ]; then fail "$m: roundtrip_omap.sh exit $rc"; echo "$out" >&2; continue; fi
  pass
  out=$(/usr/bin/python3 "$TOOLS/compare_omap.py" "$f" "$TMP/${m}_resaved.omap" 2>&1) \
    && pass || { fail "$m: Mapper changed the map"; echo "$out" >&2; }
  if [ "$m" != usersym_15000 ]; then
    out=$(same_xml "$f" "$TMP/${m}_resaved.omap" 2>&1) \
      && pass || { fail "$m: Mapper re-saved it differently"; echo "$out" >&2; }
  fi
done
finish
