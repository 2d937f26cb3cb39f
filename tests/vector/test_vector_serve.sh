#!/usr/bin/env bash
# tests/vector/test_vector_serve.sh: `isohyp serve --vector FILE` (tests/vector/serve_vector.mjs:
# the option in GET /api/options and in the command line, file names refused from requests),
# and an unreadable vector file stops the server before it starts (exit 1, the file named).
. "$(dirname "$0")/../lib.sh"
command -v node >/dev/null || { echo "FAIL: node is missing" >&2; exit 1; }
HERE=$(cd "$(dirname "$0")" && pwd)
"$ISOHYP" demo -o "$TMP/demo" --size 100 --density 2 >/dev/null 2>&1
check test -s "$TMP/demo/demo.las"
mkdir -p "$TMP/out"
timeout 60 node "$HERE/serve_vector.mjs" "$ISOHYP" "$TMP/demo/demo.las" "$HERE/demo.osm" "$TMP/out"
check test $? -eq 0
printf 'not vector data\n' >"$TMP/junk.gpkg"
timeout 20 "$ISOHYP" serve "$TMP/demo/demo.las" --port 0 --out "$TMP/out2" --vector "$TMP/junk.gpkg" >/dev/null 2>"$TMP/err"
rc=$?
cat "$TMP/err"
check [ $rc -eq 1 ]
check grep -qF "$TMP/junk.gpkg" "$TMP/err"
finish
