# bench/lib.sh: sourced first by the bench scripts (bench/*.sh): strict mode, and
#   bench_init      the repository's root as the working folder (the scripts run
#                   ./build/isohyp), SHARED (the shared data: ../shared, or IH_SHARED) and
#                   a temporary folder $tmp removed on exit;
#   bench_options   the --NAME VALUE options of a script into its variables of those names;
#   wall_rss        one command's wall time and peak RSS;
#   median, max_rss_mib  over the lines wall_rss printed into a file.
set -euo pipefail
bench_init() {
  cd "$(dirname "$0")/.."
  SHARED=${IH_SHARED:-../shared}
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
}
bench_options() { # USAGE NAME... -- ARG...: each --NAME VALUE of ARG sets $NAME (a - in NAME
  # is a _ in the variable); anything else prints USAGE and exits 2
  local usage=$1 names=() n ok
  shift
  while [ "$1" != -- ]; do names+=("$1"); shift; done
  shift
  while [ $# -gt 0 ]; do
    ok=0
    for n in "${names[@]}"; do
      if [ "$1" = "--$n" ] && [ $# -ge 2 ]; then
        printf -v "${n//-/_}" '%s' "$2"
        ok=1
        shift 2
        break
      fi
    done
    [ $ok = 1 ] || { echo "$usage" >&2; exit 2; }
  done
}
wall_rss() { # COMMAND...: prints "wall_s peak_kib" of the command (stdout dropped; exits on failure)
  python3 - "$@" <<'PY'
import resource, subprocess, sys, time
t = time.monotonic()
r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
w = time.monotonic() - t
if r.returncode: sys.exit(r.stderr.decode())
print("%.3f %d" % (w, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss))
PY
}
median() { sort -n "$1" | awk '{a[NR]=$1} END{print a[int((NR+1)/2)]}'; } # FILE: of its first column
max_rss_mib() { sort -n -k2 "$1" | tail -1 | awk '{printf "%.0f", $2/1024}'; } # FILE: of its second column
