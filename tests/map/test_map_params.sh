#!/usr/bin/env bash
# tests/map/test_map_params.sh: `isohyp map` takes its tunable parameters from the one
# options table (include/isohyp/options.h), as the web app does: every parameter its
# --help lists is accepted at its default and at both ends of its range, refused (exit 2,
# a message naming it and its range) just beyond, and the old flags still work
# (--form-lines as a bare flag, --knolls MIN,MAX, --method naive|optimize now parsed).
# Parsing only: the input does not exist, so an accepted command fails later with exit 1.
source "$(dirname "$0")/../lib.sh"
help=$("$ISOHYP" map --help)
check [ $? -eq 0 ]
run() { "$ISOHYP" map "$TMP/none.laz" -o "$TMP/x.omap" "$@" >/dev/null 2>"$TMP/err"; echo $?; }
n=0
while read -r name min max def; do
  n=$((n + 1))
  other=()  # the two knoll areas are also checked against each other: widen the other one
  [ "$name" = knoll-min ] && other=(--knoll-max "$max")
  [ "$name" = knoll-max ] && other=(--knoll-min "$min")
  [ "$name" = intensity-min ] && other=(--intensity-max "$max") # (intensity-max >= intensity-min too)
  [ "$name" = intensity-max ] && other=(--intensity-min "$min")
  [ "$(run "--$name" "$def")" = 1 ] && pass || fail "--$name $def (its default) refused: $(cat "$TMP/err")"
  for v in "$min" "$max"; do
    [ "$(run "${other[@]}" "--$name" "$v")" = 1 ] && pass || fail "--$name $v (in range) refused: $(cat "$TMP/err")"
  done
  beyond=$(awk -v m="$max" 'BEGIN { printf "%.15g", m * 1.5 + 1 }')
  rc=$(run "--$name" "$beyond")
  if [ "$rc" = 2 ] && grep -q -- "$name" "$TMP/err" && grep -q -- "$max" "$TMP/err"; then pass
  else fail "--$name $beyond: exit $rc, $(cat "$TMP/err")"; fi
done < <(sed -n 's/^  --\([a-z-]*\) [XN] .*(\([-0-9.e+]*\)\.\.\([-0-9.e+]*\)[^,]*, default \([-0-9.e+]*\))$/\1 \2 \3 \4/p' <<<"$help")
check [ "$n" -ge 10 ]   # interval, iterations, naive-steps, optimize-*, basemap, knolls, bezier, res, lambda
for args in "--form-lines" "--form-lines=off" "--form-lines=on" "--knolls 5,200" "--method naive" \
            "--method optimize" "--method raw" "--scale 10000" "--res 1"; do
  # shellcheck disable=SC2086
  [ "$(run $args)" = 1 ] && pass || fail "$args refused: $(cat "$TMP/err")"
done
for args in "--form-lines=maybe" "--knolls 200,5" "--method best" "--scale 12000"; do
  # shellcheck disable=SC2086
  [ "$(run $args)" = 2 ] && pass || fail "$args accepted"
done
finish
