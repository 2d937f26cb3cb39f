#!/usr/bin/env bash
# bench/bench_cluster.sh [--scratch DIR] [--isohyp BIN] [--unit M] [--sizes "0.05 0.25 1"]
#                        [--densities "5 15"] [--methods "smooth optimize"] [--no-shared]
# Cost per km² of a region run through work units (issue 14, "Figures"): for each survey,
# `isohyp plan --unit M --method X` (M default 1000 m, as isohyp plan's; the map's defaults
# otherwise: every base map layer),
# the units run wave by wave with `xargs -P 2 isohyp run --threads 1` (as docs/cluster.md
# shows for one machine without Slurm), then `isohyp merge -o map.omap`. Surveys: the
# shared lasR_bcts_1.laz and `isohyp demo` tiles of the given sizes (km², square) and
# densities (points per m², all returns). Prints per survey and method: area (the input's
# header bounds), units, CPU-s of the units (sum of unit.json cpu_s), of plan and merge
# (/usr/bin/time user + sys), CPU-s per km² (units only and all), the median and maximum
# unit.json peak_rss_kib, wall seconds. The issue's goals: <= 25 CPU-s per km² at 15
# points per m² for smooth with its base map layers, linear in area, peak memory per unit
# flat and below 1 GiB.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
scratch= bin=$here/../build/isohyp unit=1000 sizes="0.05 0.25" dens="5 15" methods="smooth optimize" shared=1
while [ $# -gt 0 ]; do
  case $1 in
    --scratch) scratch=$2; shift 2 ;;
    --isohyp) bin=$2; shift 2 ;;
    --unit) unit=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --densities) dens=$2; shift 2 ;;
    --methods) methods=$2; shift 2 ;;
    --no-shared) shared=0; shift ;;
    *) echo "usage: $0 [--scratch DIR] [--isohyp BIN] [--unit M] [--sizes S] [--densities D] [--methods M] [--no-shared]" >&2; exit 2 ;;
  esac
done
[ -n "$scratch" ] || scratch=$(mktemp -d)
mkdir -p "$scratch"
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
cpu() { # COMMAND...: runs it, prints its user + sys CPU seconds
  /usr/bin/time -f '%U %S' -o "$scratch/time.txt" "$@" >>"$scratch/log.txt" 2>&1
  awk '{print $1 + $2}' "$scratch/time.txt"
}
surveys=()
if [ "$shared" = 1 ]; then
  f=$here/../../shared/data/lidar/lasR_bcts_1.laz
  [ -f "$f" ] && surveys+=("lasR_bcts_1=$(cd "$(dirname "$f")" && pwd)/lasR_bcts_1.laz")
fi
for s in $sizes; do
  side=$(python3 -c "import math; print(round(math.sqrt($s * 1e6), 1))")
  for d in $dens; do
    dd=$scratch/demo_${s}_$d
    [ -f "$dd/demo.las" ] || "$bin" demo -o "$dd" --size "$side" --density "$d" >"$scratch/demo.log" 2>&1
    surveys+=("demo_${s}km2_${d}ppm2=$dd/demo.las")
  done
done
printf '%-22s %-8s %8s %5s %9s %7s %7s %10s %10s %9s %9s %7s\n' survey method km2 units unit_cpu plan merge cpu/km2 all/km2 rss_med rss_max wall_s
for sv in "${surveys[@]}"; do
  name=${sv%%=*} file=${sv#*=}
  for m in $methods; do
    d=$scratch/run_${name}_$m
    rm -rf "$d"; mkdir -p "$d"
    t0=$(date +%s.%N)
    pc=$(cpu "$bin" plan "$file" -o "$d/plan.json" --unit "$unit" --method "$m")
    for w in 0 1 2 3; do
      n=$(python3 -c "import json,sys; print(sum(u['wave'] == $w for u in json.load(open(sys.argv[1]))['units']))" "$d/plan.json")
      [ "$n" -gt 0 ] && seq 0 $((n - 1)) | xargs -P 2 -I{} "$bin" run "$d/plan.json" --wave $w --array-index {} --threads 1 >>"$scratch/log.txt" 2>&1
    done
    mc=$(cpu "$bin" merge "$d/plan.json" -o "$d/map.omap")
    t1=$(date +%s.%N)
    python3 - "$d/plan.json" "$name" "$m" "$pc" "$mc" "$t0" "$t1" <<'EOF'
import json, os, sys, statistics
plan_path, name, method, pc, mc, t0, t1 = sys.argv[1:]
p = json.load(open(plan_path)); pd = os.path.dirname(plan_path)
b = [min(i["bounds"][0] for i in p["inputs"]), min(i["bounds"][1] for i in p["inputs"]),
     max(i["bounds"][2] for i in p["inputs"]), max(i["bounds"][3] for i in p["inputs"])]
km2 = (b[2] - b[0]) * (b[3] - b[1]) / 1e6
js = [json.load(open(os.path.join(pd, u["dir"], "unit.json"))) for u in p["units"]]
cpu = sum(j["cpu_s"] for j in js)
rss = [j["peak_rss_kib"] / 1024 for j in js]
allc = cpu + float(pc) + float(mc)
print("%-22s %-8s %8.3f %5d %9.1f %7.2f %7.2f %10.1f %10.1f %8.0fM %8.0fM %7.1f" % (
    name, method, km2, len(js), cpu, float(pc), float(mc), cpu / km2, allc / km2,
    statistics.median(rss), max(rss), float(t1) - float(t0)))
EOF
  done
done
