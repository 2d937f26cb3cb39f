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
mapper_check() { # FILE PNG: check_omap.sh's exit (once more on its timeout, 3), run from /;
  # its output in PNG.log
  local rc
  (cd / && bash "$TOOLS/check_omap.sh" "$1" "$2" 40) > "$2.log" 2>&1; rc=$?
  [ $rc -eq 3 ] && { (cd / && bash "$TOOLS/check_omap.sh" "$1" "$2" 60) > "$2.log" 2>&1; rc=$?; }
  echo $rc
}
mapper_templates_shown() { # MAP.omap N: a copy of MAP with its N templates all shown
  # (MAP.all.omap, left there) opens in Mapper and each is loaded. A template Mapper cannot
  # read is reported by GDAL on Mapper's stderr (its error dialog comes too late for
  # check_omap.sh's window watch), so the load is judged by check_omap.sh's exit and by that
  # stderr. Counts its passes and fails.
  local all=${1%.omap}.all.omap rc
  case $all in /*) ;; *) all=$PWD/$all ;; esac # check_omap.sh runs from /
  sed 's|<ref template="\([0-9]*\)" opacity="1"/>|<ref template="\1" visible="true" opacity="0.5"/>|g' "$1" > "$all"
  check [ "$(grep -o 'visible="true" opacity="0.5"' "$all" | wc -l)" = "$2" ]
  rc=$(mapper_check "$all" "$all.png")
  [ "$rc" = 0 ] && pass || { fail "check_omap.sh of $1 with every template shown: exit $rc"; cat "$all.png.log" >&2; }
  check grep -q "^mapper stderr:" "$all.png.log"
  grep -q "ERROR" "$all.png.log" && { fail "Mapper reported an error loading a template of $1"; cat "$all.png.log" >&2; } || pass
}
PASS=0; FAIL=0
pass() { PASS=$((PASS+1)); }
fail() { FAIL=$((FAIL+1)); echo "FAIL: $*" >&2; }
check() { if "$@"; then pass; else fail "$*"; fi; }
finish() { echo "$PASS passed, $FAIL failed"; [ "$FAIL" -eq 0 ]; exit $?; }
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
