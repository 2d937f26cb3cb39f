#!/usr/bin/env bash
# bench/bench_dem.sh [RUNS]: DEM gridding speed, isohyp dem (1 thread, 2 threads) against
# gdal_grid -a linear (Delaunay + linear interpolation, GDAL's fastest triangulating
# gridder) on the same ground points and the same 0.5 m grid, side by side in one run;
# medians of RUNS, printed as cells/s and ratios. The points are exported once with
# `isohyp points --class 2` (text, as gdal_grid reads them); isohyp's time includes
# decoding the LAZ, binning, ghost points and masks, gdal_grid's only its own work on
# the exported points.
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-5}
f=$SHARED/data/lidar/lasR_bcts_1.laz
./build/isohyp dem "$f" -o "$tmp/ref.tif" 2>/dev/null
read -r ox oy nx ny < <(gdalinfo "$tmp/ref.tif" | awk -F'[(,) ]+' '/^Origin/{ox=$3; oy=$4} /^Size is/{nx=$3; ny=$4} END{print ox, oy, nx, ny}')
x1=$(awk -v a="$ox" -v n="$nx" 'BEGIN{printf "%.3f", a + n * 0.5}')
y0=$(awk -v a="$oy" -v n="$ny" 'BEGIN{printf "%.3f", a - n * 0.5}')
{ echo "x,y,z"; ./build/isohyp points --class 2 "$f" | awk '{print $1","$2","$3}'; } > "$tmp/g.csv"
cat > "$tmp/g.vrt" <<VRT
<OGRVRTDataSource><OGRVRTLayer name="g"><SrcDataSource>$tmp/g.csv</SrcDataSource>
<GeometryType>wkbPoint</GeometryType><GeometryField encoding="PointFromColumns" x="x" y="y" z="z"/></OGRVRTLayer></OGRVRTDataSource>
VRT
median() { sort -n | awk '{a[NR]=$1} END{print a[int((NR+1)/2)]}'; }
timeit() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N); awk -v a="$t0" -v b="$t1" 'BEGIN{print b - a}'; }
t1=$(for i in $(seq "$runs"); do timeit ./build/isohyp dem "$f" --threads 1 -o "$tmp/a.tif"; done | median)
t2=$(for i in $(seq "$runs"); do timeit ./build/isohyp dem "$f" --threads 2 -o "$tmp/a.tif"; done | median)
tg=$(for i in $(seq "$runs"); do timeit gdal_grid -q -a linear -txe "$ox" "$x1" -tye "$y0" "$oy" -outsize "$nx" "$ny" -zfield z -l g "$tmp/g.vrt" "$tmp/g.tif"; done | median)
cells=$((nx * ny)); pts=$(($(wc -l < "$tmp/g.csv") - 1))
printf '%s: %d ground points, %d x %d cells at 0.5 m\n' "$(basename "$f")" "$pts" "$nx" "$ny"
printf '%-28s %9s %14s %8s\n' tool median_s cells_per_s ratio
for row in "gdal_grid -a linear:$tg" "isohyp dem, 1 thread:$t1" "isohyp dem, 2 threads:$t2"; do
  name=${row%%:*} t=${row##*:}
  printf '%-28s %9.3f %14.0f %8.2f\n' "$name" "$t" "$(awk -v c=$cells -v t=$t 'BEGIN{print c/t}')" "$(awk -v a=$tg -v t=$t 'BEGIN{print a/t}')"
done
echo "(ratio = gdal_grid time / this time; medians of $runs runs)"
