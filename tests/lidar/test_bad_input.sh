# tests/lidar/test_bad_input.sh: damaged LAS/LAZ files (made here in a temporary folder
# from the shared files) give exit 1 and a message naming the file and the problem,
# within a time limit, never a crash (exit > 128), for `info` and `points`.
. "$(dirname "$0")/../lib.sh"
need_shared
L=$SHARED/data/lidar

# expect_fail FILE PATTERN: both commands exit 1, stderr names FILE and matches PATTERN
expect_fail() {
  local f=$1 pat=$2 cmd rc
  for cmd in info points; do
    timeout 60 "$ISOHYP" $cmd "$f" >/dev/null 2>"$TMP/err"; rc=$?
    if [ $rc -ne 1 ]; then fail "$cmd $(basename "$f"): exit $rc, expected 1: $(head -c 300 "$TMP/err")"; continue; fi
    if ! grep -q -- "$f" "$TMP/err"; then fail "$cmd $(basename "$f"): message does not name the file: $(cat "$TMP/err")"; continue; fi
    if ! grep -qiE -- "$pat" "$TMP/err"; then fail "$cmd $(basename "$f"): message '$(cat "$TMP/err")' lacks /$pat/"; continue; fi
    pass
  done
}
# patch FILE OFFSET HEXBYTES
patch() { printf "$(echo "$3" | sed 's/../\\x&/g')" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none; }
# scramble FILE OFFSET COUNT: overwrite COUNT bytes with a fixed pseudo-random sequence
scramble() { python3 -c 'import random,sys; random.seed(7); sys.stdout.buffer.write(bytes(random.getrandbits(8) for _ in range(int(sys.argv[1]))))' "$3" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none; }

las=$L/lazperf_point10.las
laz=$L/lasR_bcts_1.laz
laz14=$L/pdal_las_with_several_extra_byte_bloc.laz

cp "$las" "$TMP/sig.las"; patch "$TMP/sig.las" 0 58595a5a
expect_fail "$TMP/sig.las" "signature"

head -c 100 "$las" > "$TMP/short_header.las"
expect_fail "$TMP/short_header.las" "truncated"

head -c $(( $(stat -c %s "$las") / 2 )) "$las" > "$TMP/half.las"
expect_fail "$TMP/half.las" "truncated"

cp "$las" "$TMP/reclen.las"; patch "$TMP/reclen.las" 105 0a00
expect_fail "$TMP/reclen.las" "shorter than point format"

cp "$las" "$TMP/count.las"; patch "$TMP/count.las" 107 ffffffff
expect_fail "$TMP/count.las" "truncated|points"

cp "$las" "$TMP/vlrs.las"; patch "$TMP/vlrs.las" 100 ffffff7f
expect_fail "$TMP/vlrs.las" "VLR"
# the message gives the header's counts, not those of a header already zeroed ("VLR 5 of 0
# ... (byte 0)"): lazperf_point10.las has 4 VLRs ending where the points start, byte 1207
cp "$las" "$TMP/vlr5.las"; patch "$TMP/vlr5.las" 100 05000000
expect_fail "$TMP/vlr5.las" "VLR 5 of 5 at byte 1207 runs past the start of the point data \(byte 1207\)"

cp "$las" "$TMP/version.las"; patch "$TMP/version.las" 24 0209
expect_fail "$TMP/version.las" "version"

: > "$TMP/empty.las"
expect_fail "$TMP/empty.las" "empty"

expect_fail "$TMP/does-not-exist.laz" "cannot open"

# LAZ: cut in the middle of a chunk
head -c $(( $(stat -c %s "$laz") * 6 / 10 )) "$laz" > "$TMP/cut.laz"
expect_fail "$TMP/cut.laz" "truncated|corrupt|chunk"
head -c $(( $(stat -c %s "$laz14") * 6 / 10 )) "$laz14" > "$TMP/cut14.laz"
expect_fail "$TMP/cut14.laz" "truncated|corrupt|chunk"

# LAZ: chunk table offset (the int64 at the start of the point data) past the end
off=$(od -An -tu4 -j96 -N4 "$laz" | tr -d ' ')
cp "$laz" "$TMP/table.laz"; patch "$TMP/table.laz" "$off" 00000000ffff0000
expect_fail "$TMP/table.laz" "chunk table"

# LAZ: corrupted compressed bytes in the first chunk (the raw first point is 28 bytes in)
cp "$laz" "$TMP/garbage.laz"
scramble "$TMP/garbage.laz" $((off + 8 + 28 + 500)) 4000
expect_fail "$TMP/garbage.laz" "corrupt"
cp "$laz14" "$TMP/garbage14.laz"
off14=$(od -An -tu4 -j96 -N4 "$laz14" | tr -d ' ')
scramble "$TMP/garbage14.laz" $((off14 + 8 + 100 + 2000)) 4000
expect_fail "$TMP/garbage14.laz" "corrupt"

# LAZ: absurd point count (LAS 1.2 legacy count)
cp "$laz" "$TMP/absurd.laz"; patch "$TMP/absurd.laz" 107 ffffffff
expect_fail "$TMP/absurd.laz" "points|count|chunk"
finish
