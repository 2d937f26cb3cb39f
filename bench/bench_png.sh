#!/usr/bin/env bash
# bench/bench_png.sh [RUNS] [FILE]: the cost of the map's picture (src/pipeline/map_render.c,
# `isohyp map --png`) on the full base map of lasR_bcts_1.laz (default) or FILE: median
# wall time of RUNS runs (default 5) without --png and with --png at the default 600 dpi,
# run alternately, the ratio of the medians, and the median of the picture stage's own
# time as the command reports it ("picture N s" of its times line), with the picture's
# pixels and bytes. Not a test.
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-5}
f=${2:-$SHARED/data/lidar/lasR_bcts_1.laz}
wall() { # wall time of the command; its stderr (the times line) appended to $tmp/err
  python3 - "$@" <<'PY'
import subprocess, sys, time
t = time.monotonic()
r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
if r.returncode: sys.exit(r.stderr.decode())
open(__import__("os").environ["ERRLOG"], "ab").write(r.stderr)
print("%.4f" % (time.monotonic() - t))
PY
}
export ERRLOG=$tmp/err
for i in $(seq "$runs"); do
  wall ./build/isohyp map "$f" --declination 16 -o "$tmp/off.omap" >> "$tmp/off"
  wall ./build/isohyp map "$f" --declination 16 -o "$tmp/on.omap" --png "$tmp/on.png" >> "$tmp/on"
done
med() { sort -n "$1" | awk '{a[NR]=$1} END{print a[int((NR+1)/2)]}'; }
grep -o 'picture [0-9.]*s' "$tmp/err" | tr -dc '0-9.\n' | awk 'NR%2==0' > "$tmp/pic"
on=$(med "$tmp/on"); of=$(med "$tmp/off"); pic=$(med "$tmp/pic")
size=$(python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(24); print("%d x %d px" % struct.unpack(">II", d[16:24]))' "$tmp/on.png")
printf 'base map without --png: median %.3f s; with --png (600 dpi, %s, %d KiB): median %.3f s; ratio %.3f; picture stage median %.2f s (%d runs each)\n' \
  "$of" "$size" "$(( $(stat -c %s "$tmp/on.png") / 1024 ))" "$on" "$(awk -v a="$on" -v b="$of" 'BEGIN{print a/b}')" "$pic" "$runs"
