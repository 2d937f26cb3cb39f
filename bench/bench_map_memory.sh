#!/usr/bin/env bash
# bench/bench_map_memory.sh [BUILD] [BEFORE_ISOHYP]: peak RSS of `isohyp map` (method
# smooth, the default) against the area, on synthetic 0.5 m DEMs of 0.25, 1 and 4 km²
# (1000², 2000², 4000² cells, bench_mkdem), with the bytes a cell it comes to and the
# wall time. With BEFORE_ISOHYP (another build's binary, e.g. main's) both are measured
# side by side. Issue 12 item 7: the map held about 114 bytes a cell (the whole-DEM
# smoothing's scratch, about 100 bytes a cell); now a bounded working set (512² blocks)
# plus the DEM mosaic and the method's result (4 + 4 bytes a cell).
. "$(dirname "$0")/lib.sh"
bench_init
build=${1:-build}
before=${2:-}
printf '| area | cells | binary | peak RSS | bytes a cell | wall |\n|---|---|---|---|---|---|\n'
for n in 1000 2000 4000; do
  "$build/bench/bench_mkdem" "$tmp/d.tif" "$n" 0.5
  km2=$(awk -v n="$n" 'BEGIN{printf "%.2f", n*n*0.25/1e6}')
  for bin in ${before:+"$before"} "$build/isohyp"; do
    read -r w kib < <(wall_rss "$bin" map "$tmp/d.tif" --declination 0 -o "$tmp/m.omap")
    printf '| %s km² | %d² | %s | %.0f MiB | %.1f | %s s |\n' "$km2" "$n" "$bin" \
      "$(awk -v k="$kib" 'BEGIN{print k/1024}')" "$(awk -v k="$kib" -v n="$n" 'BEGIN{print k*1024/(n*n)}')" "$w"
  done
done
