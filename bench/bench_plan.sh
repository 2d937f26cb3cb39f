#!/usr/bin/env bash
# bench/bench_plan.sh [--scratch DIR] [--isohyp BIN]: planning from headers (issue 14,
# "Planning 10,000 units from headers takes seconds"). Writes a synthetic catalogue of
# 10,000 small LAS 1.2 files (tests/cluster/mklas_header.py: a 100 x 100 grid of abutting
# 100 m tiles in EPSG:26910, 4 points each, with a GeoKey CRS VLR), then times
# `isohyp plan DIR -o PLAN.json` with --unit 100 (10,000 units) and --unit 1000 (100 units),
# 3 runs each, and prints the medians side by side with their ratio. The files are read
# from the page cache after the first run (a cold cluster file system is slower: the first
# run is printed too).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
scratch=; bin=$here/../build/isohyp
while [ $# -gt 0 ]; do
  case $1 in
    --scratch) scratch=$2; shift 2 ;;
    --isohyp) bin=$2; shift 2 ;;
    *) echo "usage: $0 [--scratch DIR] [--isohyp BIN]" >&2; exit 2 ;;
  esac
done
[ -n "$scratch" ] || scratch=$(mktemp -d)
mkdir -p "$scratch"
cat_dir=$scratch/catalogue
if [ "$(ls "$cat_dir" 2>/dev/null | wc -l)" -ne 10000 ]; then
  rm -rf "$cat_dir"
  python3 "$here/../tests/cluster/mklas_header.py" --grid "$cat_dir" 26910 100 100 100
fi
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
run() { # unit -> seconds of each of 3 runs
  for r in 1 2 3; do
    rm -f "$scratch/PLAN.json"
    s=$(date +%s.%N)
    "$bin" plan "$cat_dir" -o "$scratch/PLAN.json" --unit "$1" --res 1 >/dev/null
    e=$(date +%s.%N)
    python3 -c "print($e - $s)"
  done
}
t100=$(run 100); t1000=$(run 1000)
n100=$("$bin" plan "$cat_dir" -o "$scratch/PLAN.json" --unit 100 --res 1 | sed -E 's/.*: ([0-9]+) units.*/\1/')
m100=$(echo "$t100" | median); m1000=$(echo "$t1000" | median)
printf "files  unit_m  units  first_s  median_s  (3 runs)\n"
printf "10000  100     %-6s %-8.3f %.3f\n" "$n100" "$(echo "$t100" | head -1)" "$m100"
printf "10000  1000    %-6s %-8.3f %.3f\n" 100 "$(echo "$t1000" | head -1)" "$m1000"
python3 -c "print('ratio 10,000 units / 100 units: %.2f; %.1f µs per file (10,000 units); PLAN.json %d bytes' % ($m100 / $m1000, 1e6 * $m100 / 10000, $(stat -c %s "$scratch/PLAN.json")))"
