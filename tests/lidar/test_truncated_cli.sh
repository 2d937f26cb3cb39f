# tests/lidar/test_truncated_cli.sh: `isohyp dem` on a lidar file that is truncated while
# it reads it fails with exit 1 and "FILE changed or was truncated while reading" (the
# reader used to die of SIGBUS, exit 135). The cut is made at a fixed point of the read
# by the LD_PRELOAD library tests/lidar/truncate_shim.c, not by a racing process: the
# first read at or past byte 1000000 of the copy of lasR_bcts_1.laz (2.2 MB) cuts it to
# 1000000 bytes. The same run without the cut succeeds (the control).
. "$(dirname "$0")/../lib.sh"
need_shared
shim=$IH_BUILD/tests/libih_truncate_shim.so
[ -f "$shim" ] || { echo "FATAL: $shim is not built" >&2; exit 1; }
for f in lasR_bcts_1.laz lasR_Topography.las; do
  cp "$SHARED/data/lidar/$f" "$TMP/$f"
  timeout 120 "$ISOHYP" dem "$TMP/$f" -o "$TMP/ok.tif" >/dev/null 2>"$TMP/err"; rc=$?
  check [ $rc -eq 0 ]
  [ $rc -eq 0 ] || echo "control $f: exit $rc: $(head -c 300 "$TMP/err")" >&2
  IH_TRUNCATE_PATH=$TMP/$f IH_TRUNCATE_AT=1000000 LD_PRELOAD=$shim \
    timeout 120 "$ISOHYP" dem "$TMP/$f" -o "$TMP/cut.tif" >/dev/null 2>"$TMP/err"; rc=$?
  if [ $rc -ne 1 ]; then fail "$f truncated mid-read: exit $rc, expected 1: $(head -c 300 "$TMP/err")"
  elif ! grep -qF "$TMP/$f changed or was truncated while reading" "$TMP/err"; then
    fail "$f truncated mid-read: message '$(cat "$TMP/err")' lacks 'FILE changed or was truncated while reading'"
  else pass; fi
  check [ "$(stat -c %s "$TMP/$f")" -eq 1000000 ]
  check [ ! -e "$TMP/cut.tif" ]
done
finish
