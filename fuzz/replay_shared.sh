# fuzz/replay_shared.sh FUZZER SHARED [lidar|omap]: run a fuzz target once on every
# shared lidar file (default) or every OpenOrienteering Mapper file of data/omap/ (read in
# place). Skips (77) when the shared folder is missing, fails when CI=true.
set -u
fuzzer=$1 shared=$2 kind=${3:-lidar}
shopt -s nullglob
if [ "$kind" = omap ]; then
  files=("$shared"/data/omap/*.omap "$shared"/data/omap/*.xmap)
else
  files=("$shared"/data/lidar/*.las "$shared"/data/lidar/*.laz)
fi
if [ ${#files[@]} -eq 0 ]; then
  [ "${CI:-}" = true ] && { echo "FATAL: $shared/data/$kind missing and CI=true" >&2; exit 1; }
  echo "SKIP: $shared/data/$kind missing" >&2; exit 77
fi
exec "$fuzzer" -rss_limit_mb=2048 "${files[@]}"
