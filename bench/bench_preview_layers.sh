#!/usr/bin/env bash
# bench/bench_preview_layers.sh [RUNS] [BASELINE]: the preview round trip of `isohyp serve` with and
# without the base map's layers (bench/bench_preview_layers.mjs), on the 400 m x 400 m
# terrain of `isohyp demo` (1.6 million points; its 2 x 2 tiles are the whole test area),
# median of RUNS (default 5) parameter changes, and the ratios. With BASELINE (another
# isohyp binary, e.g. a build of main), the same on the same demo with it first, then the
# two side by side: each case's median before and after, and after / before. Needs a build
# in build/ (scripts/build.sh) and node. Not a test: timings on a shared machine are
# indications.
. "$(dirname "$0")/lib.sh"
bench_init
runs=${1:-5}
base=${2:-}
./build/isohyp demo -o "$tmp/demo" > /dev/null
if [ -n "$base" ]; then
  echo "before: $base"
  BENCH_JSON="$tmp/before.json" node bench/bench_preview_layers.mjs "$base" "$tmp/demo/demo.las" 1 1 "$runs"
  echo "after: ./build/isohyp"
fi
BENCH_JSON="$tmp/after.json" node bench/bench_preview_layers.mjs ./build/isohyp "$tmp/demo/demo.las" 1 1 "$runs"
if [ -n "$base" ]; then
  node -e '
    const fs = require("fs"), [b, a] = process.argv.slice(1).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
    console.log("case          before ms   after ms   after/before   (layers ms before, after)");
    for (const r of a) {
      const o = b.find((x) => x.name === r.name);
      console.log(`  ${r.name.padEnd(12)} ${o.median.toFixed(0).padStart(8)} ${r.median.toFixed(0).padStart(10)} ${(r.median / o.median).toFixed(2).padStart(14)}   (${o.layers.toFixed(0)}, ${r.layers.toFixed(0)})`);
    }' "$tmp/before.json" "$tmp/after.json"
fi
