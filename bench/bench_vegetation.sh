#!/usr/bin/env bash
# bench/bench_vegetation.sh [RUNS]: the cost of the base-map layers (src/vegetation,
# src/buildings) on lasR_bcts_1.laz (0.53 M points): `isohyp map` with --vegetation=off
# --buildings=off (the contour-only map) and with both on (the default; this file has no
# class 6, so the building stage only reads it), interleaved RUNS times (default 7);
# median wall time of each, their ratio (issue 13's goal: the full base map at most 2x the
# contour-only map), peak RSS, and the stage times of one run with vegetation.
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-7}
f=$SHARED/data/lidar/lasR_bcts_1.laz
for i in $(seq "$runs"); do
  wall_rss ./build/isohyp map "$f" --declination 16 --vegetation=off --buildings=off -o "$tmp/off.omap" >>"$tmp/off"
  wall_rss ./build/isohyp map "$f" --declination 16 -o "$tmp/on.omap" >>"$tmp/on"
done
off=$(median "$tmp/off"); on=$(median "$tmp/on")
printf 'contour-only map (layers off):       median %.3f s wall, peak RSS %s MiB\n' "$off" "$(max_rss_mib "$tmp/off")"
printf 'with vegetation, buildings (default): median %.3f s wall, peak RSS %s MiB\n' "$on" "$(max_rss_mib "$tmp/on")"
awk -v a="$on" -v b="$off" 'BEGIN { printf "ratio with / without: %.2f (%d runs each, interleaved)\n", a / b, '"$runs"' }'
./build/isohyp map "$f" --declination 16 -o "$tmp/on.omap" 2>&1 >/dev/null | grep times
