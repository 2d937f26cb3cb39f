#!/usr/bin/env bash
# bench/bench_basemap_kp.sh [--runs N] [--kp KP_DIR] [--build DIR] [--files "lasR_bcts_1 ..."]
#                           [--sizes "200 400 800"] [--density D] [--no-memory]
# Issue 13's speed goals, side by side in one run, medians of N runs (default 3):
#   A. `isohyp map` contour-only: the map as it was before the base-map layers, every layer
#      of the options table that issue 13 added turned off (--vegetation=off
#      --buildings=off --water=off --cliffs=off --boulders=off --templates=off);
#   B. `isohyp map` full base map, the defaults (vegetation, buildings, water, cliffs,
#      boulders, north lines, templates);
#   C. Karttapullautin's whole run (bench/kp_run.sh: `pullauta input.xyz`, its default
#      pullauta.ini; the xyzcnri text export from `isohyp points` is made once beforehand by
#      bench/kp_run.sh, which also runs KP once as a warm-up, and is not timed, as KP would
#      get it from las2txt) when --kp KP_DIR names a folder with
#      pullauta.pl (linville/kartta-pack, fetched outside the repository; never committed).
# A, B and C run interleaved (A B C A B C ...) on each file of ../shared/data/lidar (default
# lasR_bcts_1; issue 13 names it), each under /usr/bin/time -v: wall seconds, CPU seconds
# (user + sys, of every process and thread: KP's Perl steps are child processes that
# pullauta waits for, so they count), peak RSS (the largest single process). Printed: the
# medians and the ratios B / A (goal <= 2) and C / B (goal >= 10), by wall and by CPU. On
# a machine shared with other work the wall times carry the load of the others (printed:
# the load average before and after); the CPU seconds do not and are the fairer measure
# there, with isohyp's threads counted.
# Then, unless --no-memory: peak RSS and wall time of B against the area, on demo surveys
# (`isohyp demo --size S --density D`, default sides 200, 400, 800 m at 4 points/m²,
# all returns), one run each: issue 13's "peak memory stays flat as the area grows".
# Runs with nice -n 10. Nothing is written in the repository (a temporary folder).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
runs=3 kp="" build=$root/build files="lasR_bcts_1" sizes="200 400 800" density=4 memory=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --kp) kp=$(cd "$2" && pwd); shift 2 ;;
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --files) files=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --density) density=$2; shift 2 ;;
    --no-memory) memory=0; shift ;;
    *) sed -n '2,3p' "$0" | sed 's/^# //' >&2; exit 2 ;;
  esac
done
isohyp=$build/isohyp
[[ -x $isohyp ]] || { echo "bench_basemap_kp.sh: $isohyp missing: bash scripts/build.sh build" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "bench_basemap_kp.sh: /usr/bin/time (GNU time) missing" >&2; exit 1; }
shared=$root/../shared/data/lidar
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
N="nice -n 10"
OFF=(--vegetation=off --buildings=off --water=off --cliffs=off --boulders=off --templates=off)
# one measured command: appends "wall_s cpu_s peak_kib" to the file $1
measure() {
  local rec=$1; shift
  $N /usr/bin/time -v -o "$tmp/time.txt" "$@" >/dev/null 2>"$tmp/err.txt" ||
    { cat "$tmp/err.txt" >&2; echo "bench_basemap_kp.sh: failed: $*" >&2; exit 1; }
  awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); w = 0; for (i = 1; i <= n; i++) w = w * 60 + t[i] }
              /User time/ { u = $2 } /System time/ { s = $2 } /Maximum resident/ { m = $2 }
              END { printf "%.3f %.3f %d\n", w, u + s, m }' "$tmp/time.txt" >>"$rec"
}
med() { sort -n -k"$2" "$1" | awk -v k="$2" '{ a[NR] = $k } END { print a[int((NR + 1) / 2)] }'; }
maxrss() { sort -n -k3 "$1" | tail -1 | awk '{ printf "%.0f", $3 / 1024 }'; }
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores; runs $runs"
for name in $files; do
  f=$shared/$name.laz
  [[ -f $f ]] || f=$shared/$name.las
  [[ -f $f ]] || { echo "bench_basemap_kp.sh: $shared/$name.la[sz] not found" >&2; exit 1; }
  d=$tmp/$name && mkdir -p "$d"
  if [[ -n $kp ]]; then # KP's input once, and its work folder (kp_run.sh writes both)
    bash "$root/bench/kp_run.sh" "$kp" "$f" "$d/kp" --isohyp "$isohyp" 2>"$d/kp_prep.log" ||
      { cat "$d/kp_prep.log" >&2; exit 1; }
    kpw=$d/kp/kp_work
  fi
  for i in $(seq "$runs"); do
    measure "$d/A" "$isohyp" map "$f" --declination 16 "${OFF[@]}" -o "$d/a.omap"
    measure "$d/B" "$isohyp" map "$f" --declination 16 -o "$d/b.omap"
    if [[ -n $kp ]]; then
      (cd "$kpw" && rm -rf temp pullautus*.png pullautus*.pgw && mkdir temp &&
        export PATH=$kpw/bin:$PATH PERL5LIB=$kpw/perl5lib${PERL5LIB:+:$PERL5LIB} && measure "$d/C" pullauta input.xyz)
    fi
  done
  pts=$("$isohyp" info "$f" 2>/dev/null | awk '/^  points/ { print $2 }')
  echo "== $name ($pts points)"
  printf '  %-34s %9s %9s %9s\n' "median of $runs" "wall s" "CPU s" "peak MiB"
  for k in A B ${kp:+C}; do
    case $k in A) l="isohyp map, contour-only" ;; B) l="isohyp map, full base map" ;; C) l="Karttapullautin, whole run" ;; esac
    printf '  %-34s %9s %9s %9s\n' "$l" "$(med "$d/$k" 1)" "$(med "$d/$k" 2)" "$(maxrss "$d/$k")"
  done
  awk -v aw="$(med "$d/A" 1)" -v ac="$(med "$d/A" 2)" -v bw="$(med "$d/B" 1)" -v bc="$(med "$d/B" 2)" \
    'BEGIN { printf "  full / contour-only: %.2f by wall, %.2f by CPU (goal <= 2)\n", bw / aw, bc / ac }'
  if [[ -n $kp ]]; then
    awk -v bw="$(med "$d/B" 1)" -v bc="$(med "$d/B" 2)" -v cw="$(med "$d/C" 1)" -v cc="$(med "$d/C" 2)" \
      'BEGIN { printf "  Karttapullautin / full base map: %.1f by wall, %.1f by CPU (goal >= 10)\n", cw / bw, cc / bc }'
  fi
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
if [[ $memory == 1 ]]; then
  echo "== full base map against the area (isohyp demo surveys, $density points/m², one run each)"
  printf '  %8s %10s %9s %9s %9s\n' "side m" "points" "wall s" "CPU s" "peak MiB"
  for s in $sizes; do
    $N "$isohyp" demo -o "$tmp/demo$s" --size "$s" --density "$density" >/dev/null 2>&1 ||
      { echo "bench_basemap_kp.sh: isohyp demo --size $s failed" >&2; exit 1; }
    measure "$tmp/M$s" "$isohyp" map "$tmp/demo$s/demo.las" --declination 0 -o "$tmp/m$s.omap"
    pts=$("$isohyp" info "$tmp/demo$s/demo.las" 2>/dev/null | awk '/^  points/ { print $2 }')
    read -r w c k <"$tmp/M$s"
    printf '  %8s %10s %9s %9s %9.0f\n' "$s" "$pts" "$w" "$c" "$((k / 1024))"
  done
fi
