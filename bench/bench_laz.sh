#!/usr/bin/env bash
# bench/bench_laz.sh [RUNS]: LAZ decoding speed, isohyp (1 thread, all threads) and npm
# laz-perf side by side in one run on the largest shared LAZ files; prints the medians
# and the ratios isohyp / laz-perf. Needs a release build in build/ (scripts/build.sh)
# and node + npm (laz-perf is installed from the npm registry into build/bench-node/).
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-5}
files=("$SHARED/data/lidar/lasR_bcts_2.laz" "$SHARED/data/lidar/lasR_bcts_1.laz"
       "$SHARED/data/lidar/pdal_las_with_several_extra_byte_bloc.laz"
       "$SHARED/data/lidar/pdal_autzen_trim.laz")
nodedir=build/bench-node
if [ ! -d "$nodedir/node_modules/laz-perf" ]; then
  mkdir -p "$nodedir"
  cp "$SHARED/tools/oracle/package.json" "$SHARED/tools/oracle/package-lock.json" "$nodedir/"
  chmod u+w "$nodedir"/*.json
  (cd "$nodedir" && npm ci --silent >/dev/null)
fi
ours=$(./build/bench/bench_laz_decode -r "$runs" "${files[@]}")
theirs=$(NODE_PATH="$nodedir/node_modules" node bench/lazperf_decode.js "$runs" "${files[@]}")
echo "$ours"
echo "$theirs"
echo
printf '%-45s %10s %10s %10s %8s %8s\n' file "lazperf" "isohyp-1" "isohyp-N" "ratio-1" "ratio-N"
for f in "${files[@]}"; do
  lp=$(echo "$theirs" | awk -v f="$f" '$1==f {split($5,a,"="); print a[2]}')
  o1=$(echo "$ours" | awk -v f="$f" '$1==f && $2=="threads=1" {split($5,a,"="); print a[2]}')
  oN=$(echo "$ours" | awk -v f="$f" '$1==f && $2!="threads=1" {split($5,a,"="); print a[2]}')
  oN=${oN:-$o1}
  printf '%-45s %10s %10s %10s %8.2f %8.2f\n' "$(basename "$f")" "$lp" "$o1" "$oN" \
    "$(awk -v a="$o1" -v b="$lp" 'BEGIN{print a/b}')" "$(awk -v a="$oN" -v b="$lp" 'BEGIN{print a/b}')"
done
echo "(M points/s, median of $runs runs; ratio = isohyp / laz-perf)"
