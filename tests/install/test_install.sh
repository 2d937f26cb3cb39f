#!/usr/bin/env bash
# tests/install/test_install.sh: `cmake --install` of this build into a temporary prefix
# outside the source tree puts bin/isohyp and share/isohyp/WMM2025.COF there, and the
# installed binary, run from outside the tree, works on its own: `isohyp demo` and
# `isohyp magnetic` (the same figures as the build tree's binary). It must read the
# coefficients installed beside it (<bin>/../share/isohyp, src/cli/cli_wmm.c), not the
# shared data the build's IH_SOURCE_DIR points at: with the installed copy made unreadable
# as a model, `magnetic` has to fail and name the installed model.
. "$(dirname "$0")/../lib.sh"
need_shared
: "${IH_BUILD:?IH_BUILD must name the build folder}"
PREFIX=$TMP/prefix
if ! cmake --install "$IH_BUILD" --prefix "$PREFIX" >"$TMP/install.log" 2>&1; then
  cat "$TMP/install.log" >&2; fail "cmake --install"; finish
fi
BIN=$PREFIX/bin/isohyp
COF=$PREFIX/share/isohyp/WMM2025.COF
check test -x "$BIN"
check test -f "$COF"
check cmp -s "$COF" "$SHARED/data/wmm/WMM2025.COF"
case "$PREFIX" in "${IH_SOURCE:-/nonexistent}"/*) fail "prefix $PREFIX inside the source tree" ;; esac

cd "$TMP"
env -u ISOHYP_WMM "$BIN" --version >"$TMP/version.txt" 2>&1 || fail "isohyp --version"
check grep -q '^isohyp [0-9]' "$TMP/version.txt"

# magnetic: the installed binary and the build's agree, and both succeed
args=(magnetic 57.7 12.0 --date 2026-01-01 --json)
if env -u ISOHYP_WMM "$BIN" "${args[@]}" >"$TMP/installed.json" 2>"$TMP/installed.err"; then pass
else cat "$TMP/installed.err" >&2; fail "installed isohyp magnetic"; fi
env -u ISOHYP_WMM "$ISOHYP" "${args[@]}" --wmm "$SHARED/data/wmm/WMM2025.COF" >"$TMP/build.json" 2>/dev/null
check cmp -s "$TMP/installed.json" "$TMP/build.json"
check grep -q '"declination"' "$TMP/installed.json"

# demo: a map from the built-in synthetic tile, the declination from the installed model
if env -u ISOHYP_WMM "$BIN" demo -o "$TMP/demo" --size 200 >"$TMP/demo.out" 2>"$TMP/demo.err"; then pass
else cat "$TMP/demo.out" "$TMP/demo.err" >&2; fail "installed isohyp demo"; fi
check test -s "$TMP/demo/demo.omap"
check test -s "$TMP/demo/demo.png"
if grep -q "declination is set to 0" "$TMP/demo.err"; then fail "demo did not find the installed model"; else pass; fi

# --vector: the mapping table (data/vector_mapping.tsv) is compiled into the binary, so the
# installed one, run from outside the tree, maps the OSM test file's features on the demo
cp "$(dirname "$0")/../vector/demo.osm" "$TMP/v.osm"
if (cd "$TMP" && env -u ISOHYP_WMM "$BIN" map demo/demo.las -o v.omap --vector v.osm >v.out 2>v.err); then pass
else cat "$TMP/v.out" "$TMP/v.err" >&2; fail "installed isohyp map --vector"; fi
check grep -qE ': [1-9][0-9]* objects from the vector data' "$TMP/v.out"

# the installed copy is the one read: broken, magnetic fails and says it was the installed one
echo "not a WMM coefficient file" >"$COF"
if env -u ISOHYP_WMM "$BIN" "${args[@]}" >/dev/null 2>"$TMP/broken.err"; then
  fail "magnetic succeeded with a broken installed model (it read another file)"
else
  check grep -q "installed model" "$TMP/broken.err"
fi
finish
