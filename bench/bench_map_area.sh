#!/usr/bin/env bash
# bench/bench_map_area.sh [--build B] [--scratch DIR] [--sizes "200 400 800 1600"]
#   [--density 2] [--runs 3] [--unit 1000] [--before BIN] [--compare templates]: peak RSS
#   and CPU of `isohyp map`
# against the area (issue 13, "peak memory stays flat as the area grows"), before and after
# side by side: the in-memory map (--map-unit none, the code path of every map before
# src/pipeline/map_units.c; or --before BIN, another build's isohyp, e.g. main's, run
# without the option) and the map in work units of --unit metres (the default map-unit),
# merged. Surveys: `isohyp demo --size S --density D` (kept in --scratch between runs).
# Medians of --runs runs (/usr/bin/time: user + system CPU, maximum resident set size).
# Both with --declination 0 and the default options otherwise (templates on: a map in
# units has its templates too, the merge's mosaics of the units', src/cluster/merge_rasters.c).
# --compare templates: instead, the map in units with templates on against
# --templates=off, peak RSS and wall time side by side (what the units' template GeoTIFFs
# and the merge's mosaics of them cost).
. "$(dirname "$0")/lib.sh"
build=build scratch= sizes="200 400 800 1600" density=2 runs=3 unit=1000 before= compare=
bench_options "$(sed -n '2,4p' "$0" | sed 's/^# //')" build scratch sizes density runs unit before compare -- "$@"
cd "$(dirname "$0")/.."
bin=$build/isohyp
command -v /usr/bin/time >/dev/null || { echo "bench_map_area.sh: /usr/bin/time is missing (Debian package time)" >&2; exit 1; }
[ -n "$scratch" ] || { scratch=$(mktemp -d); trap 'rm -rf "$scratch"' EXIT; }
mkdir -p "$scratch"
measure() { # OUT ARGS...: prints "cpu_s peak_kib wall_s" of one run
  local out=$1
  shift
  /usr/bin/time -f "%U %S %M %e" -o "$scratch/t" "$@" -o "$out" --declination 0 >"$scratch/log" 2>&1 ||
    { cat "$scratch/log" >&2; exit 1; }
  awk '{printf "%.2f %d %.2f\n", $1 + $2, $3, $4}' "$scratch/t"
}
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
if [ "$compare" = templates ]; then
  printf '| side | km² | units | templates off: peak RSS | on: peak RSS | ratio | off: wall s | on: wall s | ratio |\n'
  printf '|---|---|---|---|---|---|---|---|---|\n'
  for s in $sizes; do
    d=$scratch/demo_${s}_$density
    [ -f "$d/demo.las" ] || "$bin" demo -o "$d" --size "$s" --density "$density" >"$scratch/demo.log" 2>&1
    : >"$scratch/a" && : >"$scratch/b"
    for ((r = 0; r < runs; r++)); do
      measure "$scratch/m.omap" "$bin" map "$d/demo.las" --map-unit "$unit" --templates=off >>"$scratch/a"
      measure "$scratch/u.omap" "$bin" map "$d/demo.las" --map-unit "$unit" >>"$scratch/b"
    done
    grep -q "templates" "$scratch/log" || { echo "bench_map_area.sh: the run with templates wrote none" >&2; exit 1; }
    n=$(grep -o 'mapped in [0-9]* work units' "$scratch/log" | awk '{print $3}' || true)
    ma=$(cut -d' ' -f2 "$scratch/a" | median) wa=$(cut -d' ' -f3 "$scratch/a" | median)
    mb=$(cut -d' ' -f2 "$scratch/b" | median) wb=$(cut -d' ' -f3 "$scratch/b" | median)
    awk -v s="$s" -v ma="$ma" -v mb="$mb" -v wa="$wa" -v wb="$wb" -v n="${n:-1 (in memory)}" 'BEGIN {
      printf "| %d m | %.2f | %s | %.0f MiB | %.0f MiB | %.2f | %.2f | %.2f | %.2f |\n",
        s, s * s / 1e6, n, ma / 1024, mb / 1024, mb / ma, wa, wb, wb / wa }'
  done
  exit 0
fi
printf '| side | km² | in memory: peak RSS | in units: peak RSS | ratio | in memory: CPU-s | in units: CPU-s | ratio | units |\n'
printf '|---|---|---|---|---|---|---|---|---|\n'
for s in $sizes; do
  d=$scratch/demo_${s}_$density
  [ -f "$d/demo.las" ] || "$bin" demo -o "$d" --size "$s" --density "$density" >"$scratch/demo.log" 2>&1
  : >"$scratch/a" && : >"$scratch/b"
  for ((r = 0; r < runs; r++)); do
    if [ -n "$before" ]; then measure "$scratch/m.omap" "$before" map "$d/demo.las" >>"$scratch/a"
    else measure "$scratch/m.omap" "$bin" map "$d/demo.las" --map-unit none >>"$scratch/a"; fi
    measure "$scratch/u.omap" "$bin" map "$d/demo.las" --map-unit "$unit" >>"$scratch/b"
  done
  n=$(grep -o 'mapped in [0-9]* work units' "$scratch/log" | awk '{print $3}' || true)
  ca=$(cut -d' ' -f1 "$scratch/a" | median) ma=$(cut -d' ' -f2 "$scratch/a" | median)
  cb=$(cut -d' ' -f1 "$scratch/b" | median) mb=$(cut -d' ' -f2 "$scratch/b" | median)
  awk -v s="$s" -v ma="$ma" -v mb="$mb" -v ca="$ca" -v cb="$cb" -v n="${n:-1 (in memory)}" 'BEGIN {
    printf "| %d m | %.2f | %.0f MiB | %.0f MiB | %.2f | %.2f | %.2f | %.2f | %s |\n",
      s, s * s / 1e6, ma / 1024, mb / 1024, mb / ma, ca, cb, cb / ca, n }'
done
