#!/usr/bin/env bash
# tests/method/test_optimize_goal.sh: the optimiser's goal (issue 5) end to end through the
# command line on real terrain: four 256 x 256 tiles of the shared 1 m DTM resampled to
# 0.5 m (gdal_translate, bilinear), contours at 5 m by `isohyp contours --method smooth`
# and `--method optimize`, each scored by `isohyp score` from the written GeoJSON (so the
# figures come from the file, not from the optimiser's own bookkeeping). At least 3 of the
# 4 tiles must reach S <= 0.8 x smooth's S with an mse no worse than smooth's; all 4 must
# score below smooth. bench/quality.sh checks the same goal on every tile.
source "$(dirname "$0")/../lib.sh"
need_shared
ok=0 below=0
for win in "0 0" "128 0" "256 128" "384 256"; do
  set -- $win
  T=$TMP/t_$1_$2.tif
  gdal_translate -q -srcwin "$1" "$2" 128 128 -tr 0.5 0.5 -r bilinear \
    "$SHARED/data/dem/alsroads_j5gr_dtm_north.tif" "$T"
  for m in smooth optimize; do
    "$ISOHYP" contours "$T" --method "$m" --interval 5 -o "$TMP/$m.geojson" >/dev/null 2>&1
    check test $? -eq 0
    "$ISOHYP" score "$T" "$TMP/$m.geojson" --interval 5 --json >"$TMP/$m.json"
    check test $? -eq 0
  done
  r=$(python3 - "$TMP/smooth.json" "$TMP/optimize.json" <<'PY'
import json, sys
s, o = (json.load(open(f)) for f in sys.argv[1:3])
goal = o["S"] <= 0.8 * s["S"] and o["mse"] <= s["mse"]
print(f"{int(goal)} {int(o['S'] < s['S'])} smooth S {s['S']:.4f} mse {s['mse']:.4f}, "
      f"optimize S {o['S']:.4f} mse {o['mse']:.4f} ({o['S'] / s['S']:.2f}x)")
PY
)
  echo "tile $1,$2: ${r#* * }"
  ok=$((ok + ${r%% *}))
  r=${r#* }
  below=$((below + ${r%% *}))
done
check test "$ok" -ge 3
check test "$below" -eq 4
finish
