# tests/lib.sh: sourced by the shell tests. Finds the shared data and the tools a test
# needs (each: skip with 77 when it is missing, fail when CI=true) and the isohyp binary
# ($ISOHYP, set by ctest). IH_SHARED names another shared folder (../shared by default).
set -u
: "${ISOHYP:?ISOHYP must name the isohyp binary}"
SHARED=${IH_SHARED:-$(dirname "$0")/../../../shared}
missing() { # WHAT [HINT]: what the test needs is not there: skip (77), or fail when CI=true
  local hint=${2:+ ($2)}
  if [ "${CI:-}" = true ]; then echo "FATAL: $1 is missing and CI=true$hint" >&2; exit 1; fi
  echo "SKIP: $1 is missing$hint" >&2; exit 77
}
need_shared() { [ -d "$SHARED/data" ] || missing "shared data $SHARED"; }
need_tool() { # TOOL...: each on PATH (or an executable path)
  local t
  for t in "$@"; do command -v "$t" >/dev/null 2>&1 || missing "$t" "scripts/install-deps.sh installs it"; done
}
need_python() { # WHAT CODE: /usr/bin/python3 runs CODE (an import), e.g. python3-gdal
  /usr/bin/python3 -c "$2" 2>/dev/null || missing "$1" "scripts/install-deps.sh installs it"
}
need_mapper() { # [TOOL...]: the shared data, TOOLS (its tools/mapper: check_omap.sh), and
  # OpenOrienteering Mapper with Xvfb and xdotool to open a map in it, and the TOOLs named
  need_shared
  TOOLS=$(cd "$SHARED/tools/mapper" 2>/dev/null && pwd) || TOOLS=$SHARED/tools/mapper
  need_tool Mapper Xvfb xdotool "$@"
}
PASS=0; FAIL=0
pass() { PASS=$((PASS+1)); }
fail() { FAIL=$((FAIL+1)); echo "FAIL: $*" >&2; }
check() { if "$@"; then pass; else fail "$*"; fi; }
finish() { echo "$PASS passed, $FAIL failed"; [ "$FAIL" -eq 0 ]; exit $?; }
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
