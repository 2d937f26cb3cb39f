#!/usr/bin/env bash
# tests/method/test_optimize_area.sh: optimize over a whole area is never worse than raw or
# smooth (issue 16, item 5; src/method/method_run.c, best_over_area), on sparse lidar: the
# ground points of ../shared/data/lidar/lasR_bcts_1.laz thinned to 4 % (tests/dem/
# thin_las.py, seed 1: about 0.045 points/m²), each set of contours of `isohyp contours`
# scored over the whole DEM by `isohyp score`, as `isohyp map` makes them.
#   - At a 0.5 m cell the unbounded optimiser's (--max-shift none) 256² windows' mosaic
#     with λ in every window scored 1.79 against smooth's 1.37 and raw's 1.65 (each
#     window's score pins its corners, which on sparse contours carry much of its
#     interpolation), and the check over the area kept smooth's. With the windows' λ
#     (λ·N/N_w, src/method/mosaic.c, area_lambda) the same mosaic scores 0.43: no fallback
#     (no "kept" message), and S ≤ 0.8 × min(raw, smooth). With the default bound
#     (max-shift I/4) optimize's S is ≤ min(raw, smooth) too.
#   - At the density's cell size (--res auto, 2.25 m: the file is one window) optimize
#     wins outright: S ≤ 0.8 × min(raw, smooth), with no fallback.
source "$(dirname "$0")/../lib.sh"
need_shared
THIN=$(dirname "$0")/../dem/thin_las.py
num() { sed -n "s/.*\"$1\":\([-0-9.eE+]*\).*/\1/p" | head -1; }
"$ISOHYP" points "$SHARED/data/lidar/lasR_bcts_1.laz" --class 2 >"$TMP/g.txt"
python3 "$THIN" "$TMP/t.las" --keep 0.04 --seed 1 <"$TMP/g.txt" >/dev/null
for res in 0.5 auto; do
  "$ISOHYP" dem "$TMP/t.las" -o "$TMP/d$res.tif" --res $res 2>/dev/null
  check test -s "$TMP/d$res.tif"
  for m in raw smooth optimize; do
    "$ISOHYP" contours "$TMP/d$res.tif" -o "$TMP/$m$res.geojson" --method $m >/dev/null 2>"$TMP/$m$res.err"
    "$ISOHYP" score "$TMP/d$res.tif" "$TMP/$m$res.geojson" --json >"$TMP/$m$res.json"
  done
  if [ "$res" = 0.5 ]; then # the unbounded search, which falls back here
    "$ISOHYP" contours "$TMP/d$res.tif" -o "$TMP/free$res.geojson" --method optimize --max-shift none >/dev/null 2>"$TMP/free$res.err"
    "$ISOHYP" score "$TMP/d$res.tif" "$TMP/free$res.geojson" --json >"$TMP/free$res.json"
  fi
  r=$(num S <"$TMP/raw$res.json"); s=$(num S <"$TMP/smooth$res.json"); o=$(num S <"$TMP/optimize$res.json")
  echo "res $res: S raw $r, smooth $s, optimize $o"
  if awk -v r="$r" -v s="$s" -v o="$o" 'BEGIN{b=r<s?r:s; exit !(o<=b*(1+1e-9))}'; then pass
  else fail "res $res: optimize $o worse than raw $r or smooth $s"; fi
done
f=$(num S <"$TMP/free0.5.json"); echo "res 0.5, max-shift none: S optimize $f"
if grep -q "kept" "$TMP/free0.5.err"; then fail "res 0.5, max-shift none: fell back: $(cat "$TMP/free0.5.err")"; else pass; fi
if awk -v r="$(num S <"$TMP/raw0.5.json")" -v s="$(num S <"$TMP/smooth0.5.json")" -v o="$f" 'BEGIN{b=r<s?r:s; exit !(o<=0.8*b)}'; then pass
else fail "res 0.5, max-shift none: optimize $f not 0.8 x the better of raw and smooth"; fi
if awk -v r="$(num S <"$TMP/rawauto.json")" -v s="$(num S <"$TMP/smoothauto.json")" -v o="$(num S <"$TMP/optimizeauto.json")" \
   'BEGIN{b=r<s?r:s; exit !(o<=0.8*b)}'; then pass; else fail "res auto: optimize not 0.8 x the better of raw and smooth"; fi
if grep -q "kept" "$TMP/optimizeauto.err"; then fail "res auto: fell back"; else pass; fi
finish
