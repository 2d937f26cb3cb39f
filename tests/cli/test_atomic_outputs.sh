#!/usr/bin/env bash
# tests/cli/test_atomic_outputs.sh: a run's outputs are all-or-nothing (issue 12 item 5).
# - killed by SIGTERM or SIGHUP while its temporaries exist, `dem` (one GeoTIFF, or a
#   folder of tiles + VRT) and `map` leave no temporary and the old outputs unchanged;
# - a late output that fails (the --png into a missing folder, onto a folder, or a full
#   disk simulated by enospc_shim.so on the PNG) leaves the old .omap untouched, exit 1;
#   contours whose OUT fails leaves the old --tiles-dir index and writes no tile;
# - a stale temporary of a dead process next to an output is swept by the next run, and
#   a live process's or another output's is not.
source "$(dirname "$0")/../lib.sh"
need_shared
LAZ=$SHARED/data/lidar/lasR_bcts_1.laz
cd "$TMP"
cp "$LAZ" in.laz
D=(--declination 0)
# any temporary, in isohyp's naming or the names used before (*.partial-PID*, *.tmpPID)
leftovers() { find . -mindepth 1 \( -name '.*isohyp-*' -o -name '*partial*' -o -name '*.tmp*' \) | grep .; }
# run "$@" in the background; SIGNAL it as soon as a temporary exists; echo its exit code
kill_mid_way() {
  local sig=$1; shift
  "$ISOHYP" "$@" >/dev/null 2>run.err &
  local pid=$! seen=0
  for _ in $(seq 2000); do
    if leftovers >/dev/null; then kill -"$sig" $pid; seen=1; break; fi
    kill -0 $pid 2>/dev/null || break
    sleep 0.005
  done
  wait $pid
  local rc=$?
  [ $seen = 1 ] || echo "note: no temporary seen before the end of: $*" >&2
  echo $rc
}

# 1. signals
echo old-dem > d.tif
rc=$(kill_mid_way TERM dem in.laz -o d.tif --res 0.1 --tile 1024)
check [ "$rc" = 143 ]
check [ "$(cat d.tif)" = old-dem ]
check [ -z "$(leftovers)" ]

mkdir dd && echo old-vrt > dd/dem.vrt
rc=$(kill_mid_way HUP dem in.laz -o dd/ --res 0.1 --tile 512)
check [ "$rc" = 129 ]
check [ "$(cat dd/dem.vrt)" = old-vrt ]
check [ -z "$(leftovers)" ]

echo old-omap > out.omap && echo old-png > out.png
rc=$(kill_mid_way TERM map in.laz -o out.omap --png out.png --dpi 2400 --hillshade --dem out.tif "${D[@]}")
check [ "$rc" = 143 ]
check [ "$(cat out.omap)" = old-omap ]
check [ "$(cat out.png)" = old-png ]
check [ ! -e out.tif ]
check [ -z "$(leftovers)" ]

# 2. a late output fails: nothing replaced, exit 1
"$ISOHYP" map in.laz -o out.omap --png missing/out.png "${D[@]}" >/dev/null 2>run.err
check [ $? = 1 ]
check [ "$(cat out.omap)" = old-omap ]
mkdir png_dir
"$ISOHYP" map in.laz -o out.omap --geojson out.geojson --png png_dir "${D[@]}" >/dev/null 2>run.err
check [ $? = 1 ]
check [ "$(cat out.omap)" = old-omap ]
check [ ! -e out.geojson ]
SHIM=${IH_BUILD:?IH_BUILD names the build folder}/tests/libih_enospc_shim.so
if [ -f "$SHIM" ]; then
  IH_ENOSPC_MATCH=.png LD_PRELOAD=$SHIM "$ISOHYP" map in.laz -o out.omap --png out.png "${D[@]}" >/dev/null 2>run.err
  check [ $? = 1 ]
  check grep -q "PNG" run.err
  check [ "$(cat out.omap)" = old-omap ]
  check [ "$(cat out.png)" = old-png ]
else
  fail "$SHIM is not built"
fi
check [ -z "$(leftovers)" ]
# contours: the --tiles-dir tiles and tiles.tsv are committed with OUT, or not at all
mkdir td && echo old-index > td/tiles.tsv
"$ISOHYP" contours "$SHARED/data/dem/terra_elev.tif" -o missing/c.gpkg --tiles-dir td --tile 64 --overlap 8 >/dev/null 2>run.err
check [ $? = 1 ]
check [ "$(cat td/tiles.tsv)" = old-index ]
check [ -z "$(ls td | grep -v tiles.tsv)" ]
check "$ISOHYP" contours "$SHARED/data/dem/terra_elev.tif" -o c.gpkg --tiles-dir td --tile 64 --overlap 8
check [ "$(cat td/tiles.tsv)" != old-index ]
check [ -s td/tile_0000.geojson ]
check [ -z "$(leftovers)" ]

# 3. stale temporaries of a dead process are swept, others are kept
sh -c 'exit 0' & dead=$!; wait $dead
echo x > ".out.omap.isohyp-$dead-1.omap"
echo x > ".out.png.isohyp-$dead-7.png"
mkdir "dd/.tiles.isohyp-$dead-2" && echo x > "dd/.tiles.isohyp-$dead-2/tile_1_1.tif"
echo x > ".out.omap.isohyp-$$-1.omap"        # a live process (this shell)
echo x > ".other.omap.isohyp-$dead-1.omap"    # another output's
echo x > ".out.omap.isohyp-notapid"           # not isohyp's pattern
check "$ISOHYP" map in.laz -o out.omap --png out.png "${D[@]}"
check [ ! -e ".out.omap.isohyp-$dead-1.omap" ]
check [ ! -e ".out.png.isohyp-$dead-7.png" ]
check [ -e ".out.omap.isohyp-$$-1.omap" ]
check [ -e ".other.omap.isohyp-$dead-1.omap" ]
check [ -e ".out.omap.isohyp-notapid" ]
check grep -q openorienteering out.omap
check "$ISOHYP" dem in.laz -o dd/ >/dev/null 2>&1
check [ ! -e "dd/.tiles.isohyp-$dead-2" ]
check [ -s dd/dem.vrt ]
finish
