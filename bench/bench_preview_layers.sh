#!/usr/bin/env bash
# bench/bench_preview_layers.sh [RUNS]: the preview round trip of `isohyp serve` with and
# without the base map's layers (bench/bench_preview_layers.mjs), on the 400 m x 400 m
# terrain of `isohyp demo` (1.6 million points; its 2 x 2 tiles are the whole test area),
# median of RUNS (default 5) parameter changes, and the ratios. Needs a build in build/
# (scripts/build.sh) and node. Not a test: timings on a shared machine are indications.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
./build/isohyp demo -o "$tmp/demo" > /dev/null
node bench/bench_preview_layers.mjs ./build/isohyp "$tmp/demo/demo.las" 1 1 "$runs"
