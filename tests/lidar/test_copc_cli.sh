# tests/lidar/test_copc_cli.sh: `isohyp info` and `isohyp points --box/--depth` on the
# shared COPC files. info: node count and points per level as MANIFEST.tsv says
# (65 nodes / 1065 points; 15 nodes / 518862 points). points: a box covering the whole
# octree gives exactly the reference decoder's text (EXPECTED.tsv, sorted); a smaller
# box gives exactly the full decode filtered by that box (awk); --depth N gives a subset
# of the points, level 0 as many as info says.
. "$(dirname "$0")/../lib.sh"
need_shared
D=$SHARED/data/lidar
for spec in "laspy_simple.copc.laz 65 1065" "pdal_lone-star.copc.laz 15 518862"; do
  set -- $spec
  f=$D/$1
  "$ISOHYP" info --json "$f" > "$TMP/info.json" || { fail "$1: info failed"; continue; }
  read -r nodes total l0 box <<EOF
$(python3 -c 'import json,sys
d = json.load(open(sys.argv[1])); c = d["copc"]; h = c["halfsize"]; x, y, z = c["center"]
print(c["nodes"], sum(c["points_per_level"]), c["points_per_level"][0],
      "%.6f,%.6f,%.6f,%.6f" % (x - h - 1, y - h - 1, x + h + 1, y + h + 1))' "$TMP/info.json")
EOF
  check test "$nodes" = "$2"
  check test "$total" = "$3"
  sha=$(awk -F'\t' -v n="$1" '$1 == n { print $3 }' "$D/EXPECTED.tsv")
  got=$("$ISOHYP" points "$f" --box "$box" | LC_ALL=C sort | sha256sum | cut -c1-64)
  check test "$got" = "$sha"
  # a box over part of the data: the same points as filtering the full decode
  read -r x0 y0 x1 y1 <<EOF
$(python3 -c 'import json,sys
b = json.load(open(sys.argv[1]))["bounds"]; (a, c, _), (e, g, _) = b["min"], b["max"]
print(a + 0.2 * (e - a), c + 0.3 * (g - c), a + 0.55 * (e - a), c + 0.6 * (g - c))' "$TMP/info.json")
EOF
  "$ISOHYP" points "$f" | awk -v x0="$x0" -v y0="$y0" -v x1="$x1" -v y1="$y1" \
    '$1 >= x0 && $1 <= x1 && $2 >= y0 && $2 <= y1' | LC_ALL=C sort > "$TMP/want"
  "$ISOHYP" points "$f" --box "$x0,$y0,$x1,$y1" | LC_ALL=C sort > "$TMP/got"
  check test -s "$TMP/want"
  check cmp -s "$TMP/want" "$TMP/got"
  # depth limits
  n0=$("$ISOHYP" points "$f" --depth 0 | wc -l)
  check test "$n0" -eq "$l0"
  "$ISOHYP" points "$f" --box "$x0,$y0,$x1,$y1" --depth 1 | LC_ALL=C sort > "$TMP/d1"
  check test "$(LC_ALL=C comm -23 "$TMP/d1" "$TMP/got" | wc -l)" -eq 0
done
finish
