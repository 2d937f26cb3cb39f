#!/usr/bin/env bash
# bench/bench_preview.sh [RUNS]: the preview round trip of `isohyp serve` after a parameter
# change, through its HTTP API (bench/bench_preview.mjs), on the shared 1 m DTM
# (../shared/data/dem/alsroads_j5gr_dtm_north.tif, tile 2,2 of its 5 x 5 tiles of 200 m:
# 601 x 601 cells) and on the same DTM resampled to the thesis's 0.5 m by gdal_translate
# (1201 x 1201 cells), for raw, smooth, naive and optimize. Needs a build in build/
# (scripts/build.sh), node and gdal_translate. Not a test: timings on a shared machine are
# indications only.
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-5}
dem=$SHARED/data/dem/alsroads_j5gr_dtm_north.tif
gdal_translate -q -tr 0.5 0.5 -r bilinear "$dem" "$tmp/dtm_0.5m.tif"
node bench/bench_preview.mjs ./build/isohyp "$dem" 2 2 "$runs"
node bench/bench_preview.mjs ./build/isohyp "$tmp/dtm_0.5m.tif" 2 2 "$runs"
