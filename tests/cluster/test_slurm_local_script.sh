#!/usr/bin/env bash
# tests/cluster/test_slurm_local_script.sh: scripts/slurm-local.sh on an instance of its own
# (ISOHYP_SLURM_DIR in this test's temporary folder, so that the instance CI started for
# the other tests is left alone): start and stop each within 30 s; a second start leaves a
# healthy instance as it is; after its daemons were killed (kill -9, pid files left
# behind and overwritten) start clears the leftovers and comes back; a port in use moves
# it to the next free pair; stop cancels a running job and leaves no process of it. A job
# submitted to it runs and writes its file. Needs root and Debian's slurm-wlm and munge:
# skipped without them, failed when CI=true.
source "$(dirname "$0")/../lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
SL=$HERE/../../scripts/slurm-local.sh
if [ "$(id -u)" -ne 0 ] || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  missing "root, slurm-wlm or munge" "scripts/install-deps.sh"
fi
export ISOHYP_SLURM_DIR=$TMP/slurm
export SLURM_CONF=$ISOHYP_SLURM_DIR/slurm.conf
TAG=ISOHYP_SLURM_LOCAL=$ISOHYP_SLURM_DIR
HOLDER=""
trap 'bash "$SL" stop 2>/dev/null; [ -n "$HOLDER" ] && kill "$HOLDER" 2>/dev/null; rm -rf "$TMP"' EXIT
ours() { grep -lzxF -- "$TAG" /proc/[0-9]*/environ 2>/dev/null | wc -l; }
timed() { # LIMIT_S COMMAND...: run it, fail when it takes longer than LIMIT_S
  local limit=$1 t0 rc
  shift
  t0=$(date +%s.%N)
  "$@"
  rc=$?
  check python3 -c "import sys; sys.exit(0 if $(date +%s.%N) - $t0 <= $limit else 1)"
  return $rc
}
job() { # NAME: a job writes its id into TMP/NAME (sbatch --wait)
  timeout 60 sbatch --wait -o /dev/null --wrap "echo \$SLURM_JOB_ID >'$TMP/$1'" >/dev/null
  check test -s "$TMP/$1"
}

# ---- start, status, a second start, a job
timed 30 bash "$SL" start >"$TMP/env" 2>"$TMP/start.err"
check test $? -eq 0
check grep -qx "export SLURM_CONF=$SLURM_CONF" "$TMP/env"
check bash "$SL" status 2>/dev/null
check test "$(ours)" -ge 3 # munged, slurmctld, slurmd
check grep -q " CPUs=$(nproc) " "$SLURM_CONF"
timed 5 bash "$SL" start 2>"$TMP/again.err" >/dev/null
check grep -q 'already running' "$TMP/again.err"
job one

# ---- the daemons killed, their pid files left and one pointing elsewhere: start recovers
kill -9 "$(cat "$ISOHYP_SLURM_DIR/slurmctld.pid")" "$(cat "$ISOHYP_SLURM_DIR/slurmd.pid")"
echo $$ >"$ISOHYP_SLURM_DIR/slurmd.pid" # a pid that is alive and not a daemon: left alone
sleep 0.5
bash "$SL" status 2>/dev/null
check test $? -ne 0
timed 30 bash "$SL" start >/dev/null 2>"$TMP/restart.err"
check test $? -eq 0
check bash "$SL" status 2>/dev/null
job two

# ---- its ports taken by someone else: the next free pair
port=$(sed -n 's/^SlurmctldPort=//p' "$SLURM_CONF")
bash "$SL" stop 2>/dev/null
python3 -c 'import socket, sys, time
s = socket.socket(); s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
for i in range(50):
    try:
        s.bind(("0.0.0.0", int(sys.argv[1]))); break
    except OSError:
        time.sleep(0.1)
s.listen(); open(sys.argv[2], "w").close(); time.sleep(120)' "$port" "$TMP/holding" &
HOLDER=$!
for i in $(seq 100); do [ -e "$TMP/holding" ] && break; sleep 0.1; done
check test -e "$TMP/holding"
timed 30 bash "$SL" start >/dev/null 2>"$TMP/port.err"
check test $? -eq 0
newport=$(sed -n 's/^SlurmctldPort=//p' "$SLURM_CONF")
check test "$newport" != "$port"
check test "$newport" != $((port + 1))
job three
kill "$HOLDER"; HOLDER=""

# ---- stop with a job running: the job's processes go too
jid=$(sbatch --parsable -o /dev/null --wrap 'sleep 300')
for i in $(seq 100); do [ "$(squeue -h -j "$jid" -o %T)" = RUNNING ] && break; sleep 0.2; done
check test "$(squeue -h -j "$jid" -o %T)" = RUNNING
timed 30 bash "$SL" stop 2>/dev/null
check test "$(ours)" -eq 0
check test ! -e "$ISOHYP_SLURM_DIR"
# the job's sleep is gone (its environment names this instance's slurm.conf)
left=0
for p in $(pgrep -x sleep); do
  grep -qzxF -- "SLURM_CONF=$SLURM_CONF" "/proc/$p/environ" 2>/dev/null && left=$((left + 1))
done
check test "$left" -eq 0
bash "$SL" status 2>/dev/null
check test $? -ne 0
finish
