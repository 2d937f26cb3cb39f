#!/usr/bin/env bash
# scripts/slurm-local.sh start|stop|status|env: a single-node Slurm on this machine's
# loopback, for CI and the tests that submit jobs (tests/cluster/, docs/cluster.md).
#
#   start   munged, slurmctld and slurmd (Debian bookworm's munge and slurm-wlm 22.05, see
#           scripts/install-deps.sh) with a one-node slurm.conf: this machine's CPUs (nproc)
#           and 90 % of its memory, proctrack/linuxproc, task/none, select/cons_tres
#           (cores and memory), no accounting; a partition "debug"; job credentials that
#           expire after 15 s, not 120, which is also how long a requeued job waits
#           before it starts again (slurm.conf(5), AuthInfo cred_expire). Its own munge key and
#           socket, state, spool and logs all in one folder, $ISOHYP_SLURM_DIR (default
#           /tmp/isohyp-slurm), so nothing of a system Slurm or munge is touched. Ports
#           16817/16818 (slurmctld/slurmd), or the next free pair. Returns once the node is
#           idle (at most 30 s). A running healthy instance is left as it is; leftovers of a
#           dead one (stale pid files, processes, state) are cleared first.
#   stop    cancels the jobs, stops the daemons (and job steps they left), removes the folder.
#   status  exit 0 and the node's state when it answers, 1 otherwise.
#   env     prints `export SLURM_CONF=...`, the setting that points sbatch, squeue,
#           scontrol etc. at this instance: eval "$(bash scripts/slurm-local.sh env)".
#
# Its processes are found by the variable ISOHYP_SLURM_LOCAL=FOLDER in their environment
# (the daemons are started with it, slurmstepd inherits it), not by pid files alone: a
# pid file of a killed run may name some other process by now. Runs as root (the daemons'
# SlurmUser is the user who starts them).
set -euo pipefail
DIR=${ISOHYP_SLURM_DIR:-/tmp/isohyp-slurm}
CONF=$DIR/slurm.conf
SOCK=$DIR/munge/munge.socket
TAG="ISOHYP_SLURM_LOCAL=$DIR"
export SLURM_CONF=$CONF

say() { echo "slurm-local: $*" >&2; }

# pids of the processes that carry our tag (daemons and the job steps they started)
our_pids() {
  local f pid
  for f in $(grep -lzxF -- "$TAG" /proc/[0-9]*/environ 2>/dev/null); do
    pid=${f#/proc/}; pid=${pid%/environ}
    [ "$pid" = $$ ] || echo "$pid"
  done
  return 0
}

# TCP ports something listens on (IPv4 and IPv6), from /proc/net/tcp*
listening_ports() {
  local f sl local_addr rem st rest
  for f in /proc/net/tcp /proc/net/tcp6; do
    [ -r "$f" ] || continue
    while read -r sl local_addr rem st rest; do
      [ "$st" = 0A ] && echo $((16#${local_addr##*:}))
    done < <(tail -n +2 "$f")
  done
  return 0
}

healthy() { # slurmctld answers and the node is up
  [ -f "$CONF" ] || return 1
  timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP' || return 1
  local st
  st=$(timeout 5 sinfo -h -N -o %t 2>/dev/null | head -n 1)
  case "$st" in idle*|mix*|alloc*|comp*) return 0 ;; *) return 1 ;; esac
}

kill_ours() { # TERM, then KILL after 5 s, every tagged process
  local pids t
  pids=$(our_pids)
  [ -n "$pids" ] || return 0
  kill -TERM $pids 2>/dev/null || true
  for t in $(seq 50); do
    pids=$(our_pids)
    [ -n "$pids" ] || return 0
    sleep 0.1
  done
  say "killing what did not stop: $pids"
  kill -KILL $pids 2>/dev/null || true
  sleep 0.2
}

do_stop() {
  if [ -f "$CONF" ] && timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'; then
    local jobs t
    jobs=$(timeout 5 squeue -h -o %A 2>/dev/null || true)
    if [ -n "$jobs" ]; then
      timeout 10 scancel $jobs 2>/dev/null || true
      for t in $(seq 50); do
        [ -z "$(timeout 5 squeue -h -o %A 2>/dev/null)" ] && break
        sleep 0.2
      done
    fi
  fi
  local ports="" t
  [ -f "$CONF" ] && ports=$(sed -n 's/^Slurm\(ctld\|d\)Port=//p' "$CONF" | tr '\n' ' ')
  kill_ours
  for t in $(seq 50); do # until the ports are closed, so that a new start may have them
    local used p busy=""
    used=" $(listening_ports | tr '\n' ' ') "
    for p in $ports; do case "$used" in *" $p "*) busy=1 ;; esac; done
    [ -z "$busy" ] && break
    sleep 0.1
  done
  rm -rf "$DIR"
}

show_logs() {
  local f
  for f in "$DIR"/log/*.log; do
    [ -f "$f" ] || continue
    echo "---- ${f#"$DIR"/} (last lines)" >&2
    tail -n 15 "$f" >&2
  done
}

do_start() {
  local cmd
  for cmd in munged slurmctld slurmd sbatch scontrol sinfo squeue scancel; do
    command -v "$cmd" >/dev/null || { say "$cmd is missing: install munge and slurm-wlm (bash scripts/install-deps.sh)"; exit 1; }
  done
  [ "$(id -u)" -eq 0 ] || { say "must run as root (slurmd starts the jobs' processes)"; exit 1; }
  if healthy; then
    say "already running ($CONF)"
    return 0
  fi
  local t0=$SECONDS
  do_stop # whatever a dead instance left: processes, state, pid files
  mkdir -p "$DIR"/state "$DIR"/spool "$DIR"/log "$DIR"/munge
  chmod 0755 "$DIR"
  chmod 0700 "$DIR"/munge
  head -c 1024 /dev/urandom >"$DIR"/munge/munge.key
  chmod 0400 "$DIR"/munge/munge.key

  # two free ports in a row from 16817
  local used p ctld=""
  used=" $(listening_ports | tr '\n' ' ') "
  for p in $(seq 16817 2 16897); do
    case "$used" in *" $p "*|*" $((p + 1)) "*) continue ;; esac
    ctld=$p; break
  done
  [ -n "$ctld" ] || { say "no free pair of ports from 16817 to 16898"; exit 1; }

  local host cpus mem_kib mem
  host=$(hostname -s)
  cpus=$(nproc)
  mem_kib=$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)
  mem=$((mem_kib / 1024 * 9 / 10))
  cat >"$CONF" <<EOF
# slurm.conf of scripts/slurm-local.sh: one node, this machine, on loopback
ClusterName=isohyp-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld
SlurmdPort=$((ctld + 1))
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK,cred_expire=15
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
SchedulerParameters=sched_min_interval=100000
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=3600
KillWait=2
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
MaxArraySize=1001
DefMemPerCPU=$(( mem / cpus < 1024 ? mem / cpus : 1024 ))
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

  env "$TAG" munged --force --key-file="$DIR"/munge/munge.key --socket="$SOCK" \
    --pid-file="$DIR"/munge/munged.pid --log-file="$DIR"/log/munged.log \
    --seed-file="$DIR"/munge/munged.seed ||
    { say "munged did not start"; show_logs; do_stop; exit 1; }
  env "$TAG" slurmctld -f "$CONF" -i ||
    { say "slurmctld did not start"; show_logs; do_stop; exit 1; }
  env "$TAG" slurmd -f "$CONF" ||
    { say "slurmd did not start"; show_logs; do_stop; exit 1; }
  local i
  for i in $(seq 300); do
    if healthy; then
      say "up in $((SECONDS - t0)) s: node $host, $cpus CPUs, $mem MiB, ports $ctld/$((ctld + 1)), $DIR"
      echo "export SLURM_CONF=$CONF"
      return 0
    fi
    sleep 0.1
  done
  say "the node did not come up within 30 s"
  timeout 5 sinfo -N -l >&2 || true
  show_logs
  do_stop
  exit 1
}

case "${1:-}" in
  start) do_start ;;
  stop)
    t0=$SECONDS
    do_stop
    say "stopped in $((SECONDS - t0)) s"
    ;;
  status)
    if healthy; then
      timeout 5 sinfo -h -N -o 'node %N: %t, %c CPUs, %m MiB' >&2
      exit 0
    fi
    say "not running ($DIR)"
    exit 1
    ;;
  env)
    [ -f "$CONF" ] || { say "not running ($DIR): bash scripts/slurm-local.sh start"; exit 1; }
    echo "export SLURM_CONF=$CONF"
    ;;
  *)
    echo "usage: bash scripts/slurm-local.sh start|stop|status|env" >&2
    exit 2
    ;;
esac
