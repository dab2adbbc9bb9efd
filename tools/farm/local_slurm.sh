#!/usr/bin/env bash
# A private single-node Slurm cluster on localhost, for trc's farm test and
# farm benchmark: munged, slurmctld and slurmd with their own config, keys,
# sockets, ports and state under DIR, so nothing of the machine's own Slurm
# (if any) is touched.
#
#   local_slurm.sh start DIR [--install]   start it; prints `export SLURM_CONF=...`
#   local_slurm.sh stop DIR                cancel its jobs, stop the daemons, remove DIR
#
# Exit codes of start: 0 up; 77 Slurm cannot be started here (the reason on
# stderr: not root, packages missing without --install, daemons not up).
set -uo pipefail

cmd=${1:-}
dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop DIR [--install]" >&2; exit 2; }

skip() { echo "local_slurm: cannot start Slurm here: $*" >&2; exit 77; }

stop() {
  [ -d "$dir" ] || return 0
  if [ -f "$dir/slurm.conf" ]; then
    SLURM_CONF="$dir/slurm.conf" scancel --quiet --full --user "$(id -un)" 2>/dev/null || true
  fi
  local pids=()
  for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
    [ -f "$pidfile" ] && pids+=("$(cat "$pidfile" 2>/dev/null)")
  done
  [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -rf "$dir"
}

free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 20000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then echo "$p"; return 0; fi
  done
  return 1
}

start() {
  [ "$(id -u)" = 0 ] || skip "needs root (slurmd runs jobs as their user)"
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null ||
     ! command -v sbatch >/dev/null; then
    if [ "${3:-}" = "--install" ]; then
      # The package lists may be stale or absent on a fresh machine: update once on failure.
      { DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge ||
        { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge; }; } \
        >"${TMPDIR:-/tmp}/trc_slurm_install.log" 2>&1 ||
        skip "apt-get install slurm-wlm munge failed (see ${TMPDIR:-/tmp}/trc_slurm_install.log)"
    else
      skip "slurm-wlm and munge are not installed (pass --install)"
    fi
  fi
  rm -rf "$dir"
  mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"
  chmod 700 "$dir/munge"
  head -c 1024 /dev/urandom >"$dir/munge/munge.key"
  chmod 600 "$dir/munge/munge.key"
  munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" ||
    skip "munged did not start (see $dir/log/munged.log)"
  local host ctl_port d_port
  host=$(hostname -s)
  ctl_port=$(free_port) && d_port=$(free_port) || skip "no free port"
  # linuxproc/task none: no cgroups needed. The scheduler runs on every event
  # (batch_sched_delay=0), so array tasks start as soon as a CPU is free.
  cat >"$dir/slurm.conf" <<EOF
ClusterName=trclocal
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0,bf_interval=1
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=trc Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld || skip "slurmctld did not start (see $dir/log/slurmctld.log)"
  slurmd || skip "slurmd did not start (see $dir/log/slurmd.log)"
  for _ in $(seq 100); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      echo "export SLURM_CONF=$dir/slurm.conf"
      return 0
    fi
    sleep 0.2
  done
  skip "the node did not come up (see $dir/log/slurmctld.log, $dir/log/slurmd.log)"
}

case "$cmd" in
  start) start "$@" ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop DIR [--install]" >&2; exit 2 ;;
esac
