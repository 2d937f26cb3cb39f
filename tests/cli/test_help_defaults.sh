#!/usr/bin/env bash
# tests/cli/test_help_defaults.sh: the documentation cannot drift from the code: every
# default that `isohyp CMD --help` prints for every subcommand, and every default of
# GET /api/options, is the library's *_options_default() value (tests/cli/
# help_defaults.mjs, against tests/unit/test_library_defaults --print).
source "$(dirname "$0")/../lib.sh"
command -v node >/dev/null || { echo "FAIL: node is missing" >&2; exit 1; }
: "${IH_BUILD:?IH_BUILD must name the build folder}"
"$IH_BUILD/tests/test_library_defaults" --print >"$TMP/defaults.tsv"
check test -s "$TMP/defaults.tsv"
mkdir -p "$TMP/out"
timeout 60 node "$(dirname "$0")/help_defaults.mjs" "$ISOHYP" "$TMP/defaults.tsv" "$TMP/out"
check test $? -eq 0
finish
