#!/usr/bin/env bash
# bench/bench_relief.sh [RUNS] [FILE]: the cost of the relief layers (include/isohyp/relief.h:
# cliffs, boulders, north lines) on `isohyp map` of lasR_bcts_1.laz (default) or FILE:
# median wall time of RUNS runs (default 7) with the layers (the default) and with all of
# them off (--cliffs=off --boulders=off --north-lines=off: today's contour-only map), run
# alternately, the ratio of the medians, and the relief stage's own time as the command
# reports it. Not a test.
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-7}
f=${2:-$SHARED/data/lidar/lasR_bcts_1.laz}
wall() {
  python3 - "$@" <<'PY'
import subprocess, sys, time
t = time.monotonic()
r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
if r.returncode: sys.exit(r.stderr.decode())
print("%.4f" % (time.monotonic() - t))
PY
}
off=(--cliffs=off --boulders=off --north-lines=off)
for i in $(seq "$runs"); do
  wall ./build/isohyp map "$f" --declination 16 -o "$tmp/on.omap" >> "$tmp/on"
  wall ./build/isohyp map "$f" --declination 16 "${off[@]}" -o "$tmp/off.omap" >> "$tmp/off"
done
med() { sort -n "$1" | awk '{a[NR]=$1} END{print a[int((NR+1)/2)]}'; }
on=$(med "$tmp/on"); of=$(med "$tmp/off")
printf 'contour-only map: median %.3f s; with cliffs, boulders, north lines: median %.3f s; ratio %.3f (%d runs each)\n' \
  "$of" "$on" "$(awk -v a="$on" -v b="$of" 'BEGIN{print a/b}')" "$runs"
./build/isohyp map "$f" --declination 16 -o "$tmp/on.omap" 2>&1 | grep -E "times|cliffs"
