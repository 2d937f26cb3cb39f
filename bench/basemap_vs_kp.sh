#!/usr/bin/env bash
# bench/basemap_vs_kp.sh KP_DIR [--build DIR] [--scratch DIR] [--img DIR] [--files "lasR_bcts_1 ..."]
# The figures of docs/basemap_vs_kp.md (issue 13, "Real shared lidar", forest): for each
# forest file of ../shared/data/lidar (default lasR_bcts_1, lasR_bcts_2, lasR_bcts_3 where
# present, lidR_Megaplot),
#   1. Karttapullautin's whole run (bench/kp_run.sh; KP_DIR holds pullauta.pl of
#      linville/kartta-pack, fetched outside the repository, measuring only), reused when
#      SCRATCH/NAME/kp_work/temp/vegetation.png is already there;
#   2. `isohyp map FILE --scale 10000 --png ... --dpi 600` (KP renders at 600 dpi at
#      1:10000 too, pullautus.png), all other options the defaults;
#   3. bench/compare_kp_vegetation.py on the two: IoU and agreement of green and yellow,
#      one row a file in SCRATCH/agreement.csv, the full printout in SCRATCH/NAME/compare.txt
#      and a difference picture;
#   4. IMG/basemap_vs_kp_NAME.png: isohyp's picture | KP's pullautus.png | KP's
#      vegetation.png | the difference picture, each scaled to 300 px high (ImageMagick's
#      convert), labelled, as a palette PNG (well under 300 KB).
# IMG defaults to docs/img of the repository; SCRATCH to ${TMPDIR:-/tmp}/isohyp-basemap-kp.
. "$(dirname "$0")/lib.sh"
root=$(cd "$(dirname "$0")/.." && pwd)
[[ $# -ge 1 && $1 != -* ]] || { sed -n '2p' "$0" | sed 's/^# //' >&2; exit 2; }
kp=$1; shift
build=$root/build scratch=${TMPDIR:-/tmp}/isohyp-basemap-kp img=$root/docs/img files=""
bench_options "$(sed -n '2p' "$0" | sed 's/^# //')" build scratch img files -- "$@"
isohyp=$build/isohyp
[[ -x $isohyp ]] || { echo "basemap_vs_kp.sh: $isohyp missing: bash scripts/build.sh build" >&2; exit 1; }
command -v convert >/dev/null || { echo "basemap_vs_kp.sh: ImageMagick's convert missing" >&2; exit 1; }
/usr/bin/python3 -c 'from osgeo import gdal; import numpy' 2>/dev/null ||
  { echo "basemap_vs_kp.sh: python3-gdal and python3-numpy missing" >&2; exit 1; }
shared=$root/../shared/data/lidar
if [[ -z $files ]]; then
  for n in lasR_bcts_1 lasR_bcts_2 lasR_bcts_3 lidR_Megaplot; do [[ -f $shared/$n.laz ]] && files+=" $n"; done
fi
mkdir -p "$scratch" "$img"
scratch=$(cd "$scratch" && pwd)
rm -f "$scratch/agreement.csv"
for n in $files; do
  f=$shared/$n.laz d=$scratch/$n
  mkdir -p "$d"
  veg=$d/kp_work/temp/vegetation.png
  [[ -s $veg ]] || nice -n 10 bash "$root/bench/kp_run.sh" "$kp" "$f" "$d" --isohyp "$isohyp"
  nice -n 10 "$isohyp" map "$f" --scale 10000 --png "$d/iso.png" --dpi 600 -o "$d/iso.omap" 2>"$d/iso.log" ||
    { cat "$d/iso.log" >&2; exit 1; }
  /usr/bin/python3 "$root/bench/compare_kp_vegetation.py" "$d/iso.omap" "$veg" --name "$n" \
    --diff "$d/diff.png" --csv "$scratch/agreement.csv" | tee "$d/compare.txt"
  lab() { convert "$1" -resize x300 -background white -gravity north -splice 0x18 \
            -font DejaVu-Sans -pointsize 13 -annotate +0+2 "$2" "$3"; }
  lab "$d/iso.png" "isohyp map --png" "$d/p1.png"
  lab "$d/kp_work/pullautus.png" "Karttapullautin" "$d/p2.png"
  convert "$veg" -filter point -resize x300 "$d/v.png"
  lab "$d/v.png" "KP vegetation.png" "$d/p3.png"
  convert "$d/diff.png" -filter point -resize x300 "$d/g.png"
  lab "$d/g.png" "wide reading: green, yellow" "$d/p4.png"
  convert "$d/p1.png" "$d/p2.png" "$d/p3.png" "$d/p4.png" -bordercolor white -border 4 +append \
    -colors 128 PNG8:"$img/basemap_vs_kp_$n.png"
  echo "basemap_vs_kp.sh: $img/basemap_vs_kp_$n.png ($(stat -c %s "$img/basemap_vs_kp_$n.png") bytes)" >&2
done
echo "basemap_vs_kp.sh: $scratch/agreement.csv" >&2
