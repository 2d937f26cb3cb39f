#!/usr/bin/env bash
# bench/quality.sh [--scratch DIR] [--update-doc] [bench_quality options...]: the quality
# experiment of the contour methods (docs/quality.md). --update-doc replaces the summary in
# docs/quality.md (between its quality-summary markers) with this run's. Builds the 0.5 m DEMs it needs into the scratch folder
# (default ${TMPDIR:-/tmp}/isohyp-quality; never the repository), then runs
# BUILD/bench/bench_quality on all of them and prints the Markdown summary (also in
# SCRATCH/out/summary.md; per tile: out/quality.csv, out/quality_tiles.md, out/png/).
#
#   lidar, `isohyp dem --res 0.5` from ../shared/data/lidar/:
#     lasR_bcts_1.laz, lasR_bcts_2.laz, lidR_Topography.laz   (metres)
#     pdal_las_with_several_extra_byte_bloc.laz                (EPSG:2154, metres)
#   left out: lidR_Megaplot.laz (height-normalised: its ground points are all at z = 0, so
#     the DEM is flat and has no contour), pdal_autzen_trim.* (US feet), and the small files
#     (laspy_*, lasrs_*, lazperf_*, lazrs_*: smaller than one 128 m tile, or no ground class
#     as pdal_lone-star.copc.laz);
#   the shared 1 m DTM alsroads_j5gr_dtm_north.tif resampled to 0.5 m with GDAL bilinear
#     (as bench/bench_score.c does).
# PNGs: every tile of the lidar DEMs, every 4th tile of the DTM (bench_quality's --png-all:
# every tile). Other options go to bench_quality (--methods, --intervals, --max-tiles, --jobs,
# ...). BUILD defaults to build/ (bash scripts/build.sh build).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
scratch=${TMPDIR:-/tmp}/isohyp-quality
update_doc=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --scratch) scratch=$2; shift 2 ;;
    --update-doc) update_doc=1; shift ;;
    *) break ;;
  esac
done
lidar=$root/../shared/data/lidar
dtm=$root/../shared/data/dem/alsroads_j5gr_dtm_north.tif
for exe in "$build/isohyp" "$build/bench/bench_quality"; do
  [[ -x $exe ]] || { echo "quality.sh: $exe missing: bash scripts/build.sh $build" >&2; exit 1; }
done
[[ -d $lidar && -f $dtm ]] || { echo "quality.sh: ../shared/data not found next to $root" >&2; exit 1; }
mkdir -p "$scratch/dem"
specs=()
for pair in lasR_bcts_1:lasR_bcts_1 lasR_bcts_2:lasR_bcts_2 lidR_Topography:lidR_Topography \
            pdal_extra_bytes:pdal_las_with_several_extra_byte_bloc; do
  name=${pair%%:*} file=${pair#*:}
  out=$scratch/dem/$name.tif
  if [[ ! -s $out ]]; then
    echo "quality.sh: isohyp dem $file.laz --res 0.5" >&2
    "$build/isohyp" dem "$lidar/$file.laz" -o "$out" --res 0.5 --threads 2 >&2
  fi
  specs+=("$name=$out@1")
done
out=$scratch/dem/alsroads_dtm.tif
if [[ ! -s $out ]]; then
  echo "quality.sh: gdal_translate -tr 0.5 0.5 -r bilinear $(basename "$dtm")" >&2
  gdal_translate -q -tr 0.5 0.5 -r bilinear "$dtm" "$out.partial.tif"
  mv "$out.partial.tif" "$out"
fi
specs+=("alsroads_dtm=$out@4")
rm -rf "$scratch/out" # no PNGs of an earlier run with other options
"$build/bench/bench_quality" --out "$scratch/out" "$@" "${specs[@]}"
if [[ $update_doc == 1 ]]; then
  doc=$root/docs/quality.md
  awk -v sum="$scratch/out/summary.md" '
    /<!-- quality-summary:end -->/ { while ((getline l < sum) > 0) print l; skip = 0 }
    !skip { print }
    /<!-- quality-summary:begin -->/ { skip = 1; print "" }' "$doc" >"$doc.partial"
  mv "$doc.partial" "$doc"
  echo "quality.sh: summary written into $doc" >&2
fi
echo "quality.sh: results in $scratch/out (summary.md, quality.csv, quality_tiles.md, png/)" >&2
