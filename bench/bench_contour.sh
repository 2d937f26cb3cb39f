#!/usr/bin/env bash
# bench/bench_contour.sh [BUILD_DIR] [N]: contour extraction, `isohyp contours` against
# `gdal_contour`, end to end (read the GeoTIFF, contour, write GeoJSON), on an N x N
# (default 4096) synthetic 1 m DEM made by bench_mkdem, same levels (every 5 m), no
# simplification on either side (gdal_contour has none), then isohyp's default
# --simplify 0.1 for reference. Each run 3 times, alternating; the median wall time and
# Mpixel/s are printed. The same with GeoPackage output (written through OGR by both).
# Then bench_contour_stages times isohyp's stages and compares its
# simplifier with GEOS's. A quick check: the machine may be shared, the figures are
# indications, not measurements under quiet conditions.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
n=${2:-4096}
isohyp=$build/isohyp
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bench/bench_mkdem" "$work/dem.tif" "$n"
t() { local s e; s=$(date +%s.%N); "$@" >/dev/null 2>&1; e=$(date +%s.%N); awk -v a="$s" -v b="$e" 'BEGIN{print b - a}'; }
calc() { awk "BEGIN{print $1}"; }
median() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
a=(); b=(); c=(); d=(); e=()
for k in 1 2 3; do
  rm -f "$work"/*.geojson "$work"/*.gpkg
  a+=("$(t "$isohyp" contours "$work/dem.tif" -o "$work/i.geojson" --method raw --interval 5 --simplify 0)")
  b+=("$(t gdal_contour -q -i 5 -a level -f GeoJSON "$work/dem.tif" "$work/g.geojson")")
  c+=("$(t "$isohyp" contours "$work/dem.tif" -o "$work/s.geojson" --method raw --interval 5)")
  d+=("$(t "$isohyp" contours "$work/dem.tif" -o "$work/i.gpkg" --method raw --interval 5 --simplify 0)")
  e+=("$(t gdal_contour -q -i 5 -a level -f GPKG "$work/dem.tif" "$work/g.gpkg")")
done
ta=$(median "${a[@]}"); tb=$(median "${b[@]}"); tc=$(median "${c[@]}")
td=$(median "${d[@]}"); te=$(median "${e[@]}")
mp=$(calc "$n * $n / 1000000")
printf 'DEM %sx%s, interval 5 m, GeoJSON out, median of 3 (wall):\n' "$n" "$n"
printf '  isohyp contours --simplify 0  %7.2f s  %6.1f Mpixel/s  (%s features)\n' "$ta" \
  "$(calc "$mp / $ta")" "$(ogrinfo -ro -so -al "$work/i.geojson" | sed -n 's/Feature Count: //p')"
printf '  gdal_contour                  %7.2f s  %6.1f Mpixel/s  (%s features)\n' "$tb" \
  "$(calc "$mp / $tb")" "$(ogrinfo -ro -so -al "$work/g.geojson" | sed -n 's/Feature Count: //p')"
printf '  isohyp contours (eps 0.1)     %7.2f s  %6.1f Mpixel/s\n' "$tc" "$(calc "$mp / $tc")"
printf '  speed-up, no simplification: %.1fx\n' "$(calc "$tb / $ta")"
printf 'GeoPackage out (OGR for both), median of 3:\n'
printf '  isohyp contours --simplify 0  %7.2f s  %6.1f Mpixel/s\n' "$td" "$(calc "$mp / $td")"
printf '  gdal_contour                  %7.2f s  %6.1f Mpixel/s\n' "$te" "$(calc "$mp / $te")"
printf '  speed-up: %.1fx\n' "$(calc "$te / $td")"
echo
"$build/bench/bench_contour_stages" "$work/dem.tif" 5 0.1 "$work"
