#!/usr/bin/env bash
# bench/kp_run.sh KP_DIR INPUT OUT_DIR [--isohyp BIN]: Karttapullautin's whole run
# (`pullauta INPUT.xyz`: contours, knolls, vegetation, cliffs, rendering) on one lidar
# file, for measuring only (bench/bench_basemap_kp.sh, bench/compare_kp_vegetation.py,
# docs/basemap_vs_kp.md).
#
# KP_DIR holds pullauta.pl, the Perl Karttapullautin (version 20190203) of the public
# repository linville/kartta-pack, fetched by the user OUTSIDE the repository, with its
# Perl modules (see the header of bench/kp_contours.sh; this script never downloads it and
# the repository never holds it). pullauta.pl calls itself as `pullauta ...` for each
# step: a two-line `pullauta` wrapper (perl KP_DIR/pullauta.pl "$@") is put first on PATH
# in the work folder, and the Geo::ShapeFile stand-in of kp_contours.sh where Debian has no
# such module.
#
# KP reads LAS through LAStools' las2txt, which is not free software and not installed
# here; it also reads "xyzcnri" text (x y z class number_of_returns return_number
# intensity), which is what it gets: `isohyp points INPUT` (all classes) prints
# x y z class intensity return_number, without the number of returns of the pulse. That
# is rebuilt from the order of the records (LAS files keep a pulse's returns together, in
# order): a pulse is a run of return numbers 1, 2, 3, ...; every return of the run gets
# the run's length (on lasR_bcts_1.laz 95.5 % of the returns numbered 2 or more follow
# their predecessor; the rest start a run of their own). KP's default pullauta.ini
# (written by pullauta.pl on its first run) is used unchanged except waterclass=9, as in
# kp_contours.sh.
#
# Writes OUT_DIR/kp_work/ (KP's own folder: pullautus.png + .pgw, the rendered map;
# temp/vegetation.png + .pgw, its vegetation picture at 1 m a pixel, georeferenced by the
# world file in the file's CRS) and OUT_DIR/kp_time.tsv: CPU seconds (user + sys of KP's
# Perl processes and their children) and wall seconds of the KP run alone (not the
# export), and the seconds of the export.
set -euo pipefail
usage() { echo "usage: bench/kp_run.sh KP_DIR INPUT OUT_DIR [--isohyp BIN]" >&2; exit 2; }
[[ $# -ge 3 ]] || usage
kp=$1 input=$2 out=$3
shift 3
root=$(cd "$(dirname "$0")/.." && pwd)
isohyp=$root/build/isohyp
while [[ $# -gt 0 ]]; do
  case $1 in
    --isohyp) isohyp=$2; shift 2 ;;
    *) usage ;;
  esac
done
[[ -f $kp/pullauta.pl ]] || { echo "kp_run.sh: $kp/pullauta.pl not found (fetch linville/kartta-pack, see bench/kp_contours.sh)" >&2; exit 1; }
[[ -f $input ]] || { echo "kp_run.sh: $input: no such file" >&2; exit 1; }
[[ -x $isohyp ]] || { echo "kp_run.sh: $isohyp missing (--isohyp BIN)" >&2; exit 1; }
perl -MGD -MGD::Polyline -MConfig::Tiny -MFile::Touch -MIPC::System::Simple -MArchive::Zip -e1 2>/dev/null ||
  { echo "kp_run.sh: KP's Perl modules missing: apt-get install libgd-perl libconfig-tiny-perl libfile-touch-perl libipc-system-simple-perl libarchive-zip-perl" >&2; exit 1; }
kp=$(cd "$kp" && pwd)
input=$(cd "$(dirname "$input")" && pwd)/$(basename "$input")
mkdir -p "$out"
out=$(cd "$out" && pwd)
work=$out/kp_work
rm -rf "$work" && mkdir -p "$work/temp" "$work/bin"
printf '#!/bin/sh\nexec perl "%s/pullauta.pl" "$@"\n' "$kp" >"$work/bin/pullauta"
chmod +x "$work/bin/pullauta"
export PATH=$work/bin:$PATH
if ! perl -MGeo::ShapeFile -e1 2>/dev/null; then
  mkdir -p "$work/perl5lib/Geo"
  printf 'package Geo::ShapeFile; # stand-in: only pullauta.pl mtkshaperender uses it\n1;\n' >"$work/perl5lib/Geo/ShapeFile.pm"
  export PERL5LIB=$work/perl5lib${PERL5LIB:+:$PERL5LIB}
fi
TIMEFORMAT='%U %S %R'
# every return as xyzcnri, the pulse's number of returns from the runs of return numbers
te=$( { time {
  "$isohyp" points "$input" | awk '
    function flush(   k) { for (k = 1; k <= n; k++) print line[k], n, ret[k], inten[k]; n = 0 }
    { r = $6 + 0; if (r <= 1 || r != ret[n] + 1) flush()
      n++; line[n] = $1 " " $2 " " $3 " " $4; ret[n] = r; inten[n] = $5 }
    END { flush() }' >"$work/input.xyz"
} ; } 2>&1 )
npts=$(wc -l <"$work/input.xyz")
[[ $npts -ge 3 ]] || { echo "kp_run.sh: $input: $npts points" >&2; exit 1; }
cd "$work"
pullauta >kp.log 2>&1 || true # no command: writes the default pullauta.ini
sed -i 's/^# *waterclass=9/waterclass=9/' pullauta.ini
grep -q '^waterclass=9' pullauta.ini || { echo "kp_run.sh: could not set waterclass=9 in KP's pullauta.ini" >&2; exit 1; }
t=$( { time pullauta input.xyz >>kp.log 2>&1 ; } 2>&1 )
[[ -s pullautus.png && -s temp/vegetation.png ]] ||
  { echo "kp_run.sh: KP wrote no pullautus.png / temp/vegetation.png (see $work/kp.log)" >&2; exit 1; }
read -r u s w <<<"$t"
read -r _ _ ew <<<"$te"
cpu=$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.2f", u + s }')
printf 'points\tcpu_s\twall_s\texport_wall_s\n%s\t%s\t%s\t%s\n' "$npts" "$cpu" "$w" "$ew" >"$out/kp_time.tsv"
echo "kp_run.sh: $(basename "$input"): $npts points, KP's whole run in $cpu CPU-s ($w s wall; export $ew s): $work/pullautus.png" >&2
