#!/usr/bin/env bash
# bench/bench_refresh.sh [--runs N] [--build DIR] [--file PATH] [--layers "vegetation contours ..."]
# `isohyp map --layers L` on an existing map (issue 13 item 7; src/pipeline/map_refresh.c)
# against the full run it saves, side by side, medians of N (default 5) interleaved runs:
#   full   `isohyp map FILE -o m.omap --geojson m.geojson` (every layer, the templates);
#   L      the same command with `--layers L` on that map (its objects, GeoJSON features
#          and templates of L regenerated, the rest kept), for each L of --layers
#          (default: vegetation contours water cliffs buildings "contours,cliffs,boulders").
# Each run under /usr/bin/time -v: wall seconds, CPU seconds (user + sys), peak RSS.
# Printed: the medians and each refresh's ratio to the full run, by wall and by CPU (on a
# shared machine the CPU seconds are the fairer measure; the load average is printed).
# FILE defaults to ../shared/data/lidar/lasR_bcts_1.laz (issue 13's speed file). Runs with
# nice -n 10; nothing is written in the repository (a temporary folder).
. "$(dirname "$0")/lib.sh"
root=$(cd "$(dirname "$0")/.." && pwd)
runs=5 build=$root/build file=$root/../shared/data/lidar/lasR_bcts_1.laz
layers="vegetation contours water cliffs buildings contours,cliffs,boulders"
bench_options "$(sed -n '2p' "$0" | sed 's/^# //')" runs build file layers -- "$@"
build=$(cd "$build" && pwd)
isohyp=$build/isohyp
[[ -x $isohyp ]] || { echo "bench_refresh.sh: $isohyp missing: bash scripts/build.sh build" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "bench_refresh.sh: /usr/bin/time (GNU time) missing" >&2; exit 1; }
[[ -r $file ]] || { echo "bench_refresh.sh: $file cannot be read" >&2; exit 1; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
measure() { # REC CMD...: appends "wall_s cpu_s peak_kib" to REC
  local rec=$1; shift
  nice -n 10 /usr/bin/time -v -o "$tmp/time.txt" "$@" >/dev/null 2>"$tmp/err.txt" ||
    { cat "$tmp/err.txt" >&2; echo "bench_refresh.sh: failed: $*" >&2; exit 1; }
  awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); w = 0; for (i = 1; i <= n; i++) w = w * 60 + t[i] }
              /User time/ { u = $2 } /System time/ { s = $2 } /Maximum resident/ { m = $2 }
              END { printf "%.3f %.3f %d\n", w, u + s, m }' "$tmp/time.txt" >>"$rec"
}
med() { sort -n -k"$2" "$1" | awk -v k="$2" '{ a[NR] = $k } END { print a[int((NR + 1) / 2)] }'; }
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores; runs $runs; $(basename "$file")"
MAP=("$isohyp" map "$file" --declination 0)
mkdir "$tmp/full" "$tmp/ref"
"${MAP[@]}" -o "$tmp/ref/m.omap" --geojson "$tmp/ref/m.geojson" >/dev/null 2>&1 # the map refreshed
for r in $(seq "$runs"); do
  measure "$tmp/full.rec" "${MAP[@]}" -o "$tmp/full/m.omap" --geojson "$tmp/full/m.geojson"
  for L in $layers; do
    measure "$tmp/$L.rec" "${MAP[@]}" -o "$tmp/ref/m.omap" --geojson "$tmp/ref/m.geojson" --layers "$L"
  done
done
fw=$(med "$tmp/full.rec" 1) fc=$(med "$tmp/full.rec" 2)
printf '%-34s %9s %9s %9s %11s %10s\n' "run" "wall s" "CPU s" "peak MiB" "wall/full" "CPU/full"
for L in full $layers; do
  w=$(med "$tmp/$L.rec" 1) c=$(med "$tmp/$L.rec" 2) m=$(sort -n -k3 "$tmp/$L.rec" | tail -1 | awk '{ printf "%.0f", $3 / 1024 }')
  name=$L; [[ $L == full ]] || name="--layers $L"
  awk -v n="$name" -v w="$w" -v c="$c" -v m="$m" -v fw="$fw" -v fc="$fc" \
    'BEGIN { printf "%-34s %9.3f %9.3f %9s %11.2f %10.2f\n", n, w, c, m, w / fw, c / fc }'
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
