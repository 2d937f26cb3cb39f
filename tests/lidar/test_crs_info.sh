# tests/lidar/test_crs_info.sh: `isohyp info` reports each shared file's CRS as
# ../shared/data/MANIFEST.tsv describes it (the GeoKey / WKT EPSG code and the units in
# its what_it_is column), with the precedence rule decided here from the file's own bytes
# (LAS version, global_encoding WKT bit), and a units warning where `projinfo` says the
# EPSG code's unit differs from the units the file states. Then: several files that
# disagree (a warning on stderr) or agree (none), --crs, and a file without CRS VLRs.
# Every .las and .laz file is checked.
. "$(dirname "$0")/../lib.sh"
need_shared
D=$SHARED/data/lidar
command -v python3 >/dev/null || { echo "FATAL: python3 is missing (scripts/install-deps.sh installs it)" >&2; exit 1; }

for f in "$D"/*.las "$D"/*.laz; do
  name=$(basename "$f")
  what=$(awk -F'\t' -v n="lidar/$name" '$1 == n { print $7 }' "$SHARED/data/MANIFEST.tsv")
  [ -n "$what" ] || { fail "$name: not in MANIFEST.tsv"; continue; }
  "$ISOHYP" info --json "$f" > "$TMP/info.json" 2> "$TMP/err" || { fail "$name: info failed: $(cat "$TMP/err")"; continue; }
  # the EPSG code's own unit, from projinfo (proj-bin), for the GeoKey code
  gk=$(printf '%s' "$what" | sed -n 's/.*CRS: GeoKey ProjectedCSType EPSG:\([0-9]*\).*/\1/p')
  gk_unit=""
  [ -n "$gk" ] && gk_unit=$(projinfo "EPSG:$gk" -o PROJ -q 2>/dev/null | sed -n 's/.*+units=\([^ ]*\).*/\1/p')
  out=$(python3 - "$f" "$what" "$TMP/info.json" "$gk_unit" <<'EOF'
import json, re, struct, sys
path, what, js, gk_unit = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
b = open(path, 'rb').read()
minor, ge = b[25], struct.unpack_from('<H', b, 6)[0]
hs, = struct.unpack_from('<H', b, 94); nv, = struct.unpack_from('<I', b, 100)
vl, pos = [], hs
for i in range(nv):
    uid = b[pos+2:pos+18].split(b'\0')[0].decode('latin1'); rid, ln = struct.unpack_from('<HH', b, pos+18)
    vl.append((uid, rid)); pos += 54 + ln
has_wkt = ('LASF_Projection', 2112) in vl
has_gk = ('LASF_Projection', 34735) in vl
crs = json.load(open(js))['crs']
bad = []
def need(cond, msg):
    if not cond: bad.append(msg)
m_gk = re.search(r'CRS: GeoKey ProjectedCSType EPSG:(\d+)', what)
m_wkt = re.search(r'(?:CRS: |; )WKT [^;|]*?EPSG:(\d+)', what)  # the first (horizontal) code
m_unit = re.search(r'units (m|ftUS|ft\(intl\));', what)
user_def = 'user-defined' in what
wkt_first = minor >= 4 and (ge & 0x10)
if not has_wkt and not has_gk:
    want_src = 'none'  # no CRS record at all (lastools_lake.laz, tudelft_ahn3_delft.laz)
elif has_wkt and (wkt_first or not has_gk or user_def):
    want_src = 'wkt'
else:
    want_src = 'geotiff' if has_gk else 'wkt'
need(crs['source'] == want_src, 'source %s, expected %s' % (crs['source'], want_src))
if want_src == 'geotiff' and m_gk:
    need(crs['declared_epsg'] == int(m_gk.group(1)), 'declared EPSG %s, MANIFEST GeoKey %s' % (crs['declared_epsg'], m_gk.group(1)))
if want_src == 'wkt' and m_wkt:
    need(crs['epsg'] == int(m_wkt.group(1)), 'EPSG %s, MANIFEST WKT %s' % (crs['epsg'], m_wkt.group(1)))
factor = {'m': 1.0, 'ftUS': 1200/3937, 'ft(intl)': 0.3048}
if m_unit:
    need(abs(crs['unit_to_metre'] - factor[m_unit.group(1)]) < 1e-12, 'unit %s (%s), MANIFEST units %s' % (crs['horizontal_unit'], crs['unit_to_metre'], m_unit.group(1)))
    gk_f = {'m': 1.0, 'us-ft': 1200/3937, 'ft': 0.3048}.get(gk_unit)
    if gk_f and abs(gk_f - factor[m_unit.group(1)]) > 1e-12:
        need(any('ProjLinearUnitsGeoKey' in w and 'EPSG:' + m_gk.group(1) in w for w in crs['warnings']),
             'EPSG:%s is in %s but the file in %s: no units warning' % (m_gk.group(1), gk_unit, m_unit.group(1)))
if has_wkt and has_gk and m_gk and m_wkt is None and not user_def:
    # a WKT without EPSG next to a GeoKey code (the both-VLRs file): they must be compared
    need(any('disagree' in w for w in crs['warnings']), 'no disagreement reported')
if want_src == 'none':
    need(crs['epsg'] is None, 'EPSG %s for a file without CRS records' % crs['epsg'])
    need(any('no coordinate reference system' in w for w in crs['warnings']), 'no warning that the file has no CRS')
for w in crs['warnings']:
    need(path in w, 'a warning does not name the file: ' + w)
print('; '.join(bad))
EOF
)
  if [ -z "$out" ]; then pass; else fail "$name: $out"; fi
done

# several files: a disagreement is reported on stderr, agreement is silent
"$ISOHYP" info "$D/lazperf_point10.las" "$D/lasR_Topography.las" > /dev/null 2> "$TMP/err"
check grep -q "do not share one CRS.*lazperf_point10.las.*EPSG:26910.*lasR_Topography.las.*EPSG:2949" "$TMP/err"
"$ISOHYP" info "$D/pdal_autzen_trim.las" "$D/pdal_autzen_trim_7.las" > /dev/null 2> "$TMP/err"
check test ! -s "$TMP/err"
# a file in US survey feet against one in metres
"$ISOHYP" info "$D/lazrs_point-version-1-point-wise.las" "$D/lazperf_point10.las" > /dev/null 2> "$TMP/err"
check grep -q "do not share one CRS" "$TMP/err"

# --crs
"$ISOHYP" info --json --crs EPSG:2154 "$D/lazperf_point10.las" "$D/lasR_Topography.las" > "$TMP/user.json" 2> "$TMP/err"
check python3 -c 'import json,sys
for l in open(sys.argv[1]):
    c = json.loads(l)["crs"]
    assert c["source"] == "user" and c["epsg"] == 2154 and c["unit_to_metre"] == 1, c
    assert any("--crs EPSG:2154 replaces" in w for w in c["warnings"]), c["warnings"]' "$TMP/user.json"
check test ! -s "$TMP/err"
"$ISOHYP" info --crs EPSG:99999 "$D/lazperf_point10.las" > /dev/null 2> "$TMP/err"
check test $? -eq 2
check grep -q "EPSG:99999" "$TMP/err"

# text output of the US-feet file
"$ISOHYP" info "$D/lazrs_point-version-1-point-wise.las" > "$TMP/text"
check grep -q "CRS  *EPSG:2271 .*US survey foot" "$TMP/text"
check grep -q "CRS as declared  *EPSG:32128" "$TMP/text"
check grep -q "CRS warning .*ProjLinearUnitsGeoKey says US survey foot" "$TMP/text"

# a file whose CRS VLRs are renamed away has no CRS, and says so naming the file
python3 - "$D/lazperf_point10.las" "$TMP/nocrs.las" <<'EOF'
import struct, sys
b = bytearray(open(sys.argv[1], 'rb').read())
hs, = struct.unpack_from('<H', b, 94); nv, = struct.unpack_from('<I', b, 100)
pos = hs
for i in range(nv):
    b[pos+2:pos+18] = b'renamed'.ljust(16, b'\0')
    pos += 54 + struct.unpack_from('<H', b, pos+20)[0]
open(sys.argv[2], 'wb').write(b)
EOF
"$ISOHYP" info --json "$TMP/nocrs.las" > "$TMP/nocrs.json"
check python3 -c 'import json,sys
c = json.load(open(sys.argv[1]))["crs"]
assert c["source"] == "none" and c["epsg"] is None, c
assert any(sys.argv[2] in w and "no coordinate reference system" in w for w in c["warnings"]), c' "$TMP/nocrs.json" "$TMP/nocrs.las"
"$ISOHYP" info "$TMP/nocrs.las" "$D/lazperf_point10.las" > "$TMP/text" 2> "$TMP/err"
check grep -q "CRS  *none" "$TMP/text"
check grep -q "do not share one CRS" "$TMP/err"
# --crs answers the missing CRS without a warning
"$ISOHYP" info --json --crs EPSG:26910 "$TMP/nocrs.las" > "$TMP/nocrs.json"
check python3 -c 'import json,sys
c = json.load(open(sys.argv[1]))["crs"]
assert c["source"] == "user" and c["epsg"] == 26910 and c["warnings"] == [], c' "$TMP/nocrs.json"
finish
