#!/usr/bin/env bash
# bench/bench_smooth.sh [RUNS]: ih_smooth_normals speed on the shared 1 m lidar DTM
# (../shared/data/dem/alsroads_j5gr_dtm_north.tif, 1000 x 1000): a 284 x 284 tile (256 plus
# overlap) on 1 thread with the default options, with 10 iterations, with WhiteboxTools'
# filter 11, and the whole grid on 1 thread and on all cores. Needs a build in build/
# (scripts/build.sh) and gdal_translate (to cut raw float32 windows into a temporary folder).
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-11}
dem=$SHARED/data/dem/alsroads_j5gr_dtm_north.tif
gdal_translate -q -of ENVI -ot Float32 -srcwin 300 300 284 284 "$dem" "$tmp/tile.raw"
gdal_translate -q -of ENVI -ot Float32 "$dem" "$tmp/full.raw"
b=./build/bench/bench_smooth
$b -r "$runs" -t 1 "$tmp/tile.raw" 284 284 1
$b -r "$runs" -t 1 -i 10 "$tmp/tile.raw" 284 284 1
$b -r "$runs" -t 1 -f 11 "$tmp/tile.raw" 284 284 1
$b -r "$runs" -t 1 -w "$tmp/tile.raw" 284 284 1
$b -r 3 -t 1 "$tmp/full.raw" 1000 1000 1
$b -r 3 -t 0 "$tmp/full.raw" 1000 1000 1
