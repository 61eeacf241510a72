#!/usr/bin/env bash
# A single-node SLURM cluster on this machine, from Debian's packages, to try the cluster path without a cluster.
#
#   tests/cluster/slurm_local.sh up      install slurm-wlm + munge if missing, write slurm.conf, start munged,
#                                        slurmctld and slurmd, wait until `sinfo` shows the node idle
#   tests/cluster/slurm_local.sh status  daemons and `sinfo`; exit 0 if the node is up (idle/mixed/allocated)
#   tests/cluster/slurm_local.sh down    stop the daemons this script started
#
# Idempotent: `up` on a running cluster only waits for the node; `down` on a stopped one does nothing.
# Runs as root; needs no systemd (the daemons are started directly and stopped by their pid files).
# One partition `local` (the default) holding this host with SLURM_LOCAL_CPUS CPUs (default 2) and 90% of its
# memory. No slurmdbd: accounting_storage/none, and job completions go to jobcomp/filetxt, which `sacct -c`
# reads back (state, node, elapsed time of finished jobs); running jobs are seen by `squeue`/`scontrol`.
# A slurm.conf not written by this script is never overwritten (this host may be a real cluster node).
set -euo pipefail

CONF=/etc/slurm/slurm.conf
MARK="# written by tests/cluster/slurm_local.sh"
RUN=/run/slurm-local               # pid files and the note of which daemons we started
LOG=/var/log/slurm
STATE=/var/lib/slurm
CPUS=${SLURM_LOCAL_CPUS:-2}
HOST=$(hostname -s)
WAIT_S=${SLURM_LOCAL_WAIT_S:-60}

die() { echo "slurm_local: $*" >&2; exit 1; }
running() { [[ -f $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

install() {
  local missing=()
  command -v munged >/dev/null || missing+=(munge)
  command -v slurmctld >/dev/null || missing+=(slurmctld)
  command -v slurmd >/dev/null || missing+=(slurmd)
  command -v sbatch >/dev/null || missing+=(slurm-client)
  ((${#missing[@]} == 0)) && return
  [[ $(id -u) == 0 ]] || die "needs root to install ${missing[*]}"
  echo "slurm_local: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null 2>&1 \
    || { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; } \
    || die "apt-get install ${missing[*]} failed"
}

write_conf() {
  local mem_mb
  mem_mb=$(awk '/^MemTotal:/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
  if [[ -f $CONF ]] && ! grep -qF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; not touching it"
  fi
  mkdir -p "$RUN" "$LOG" "$STATE/slurmctld" "$STATE/slurmd" "$(dirname "$CONF")"
  chown slurm:slurm "$LOG" "$STATE/slurmctld"
  cat >"$CONF.new" <<EOF
$MARK
ClusterName=local
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=$STATE/slurmctld
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldLogFile=$LOG/slurmctld.log
SlurmdLogFile=$LOG/slurmd.log
# a container without systemd/cgroup delegation: plain process tracking, no task confinement
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$LOG/jobcomp.log
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1024
SlurmdParameters=config_overrides
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2
MinJobAge=600
KillWait=5
InactiveLimit=0
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
  if [[ -f $CONF ]] && cmp -s "$CONF" "$CONF.new"; then
    rm "$CONF.new"
    return
  fi
  mv "$CONF.new" "$CONF"
  CHANGED=1
}

# no slurmctld on this host: no state (sinfo would wait MessageTimeout, 10 s, for an answer)
node_state() {
  running "$RUN/slurmctld.pid" || pgrep -x slurmctld >/dev/null || return 0
  sinfo -h -N -n "$HOST" -o %T 2>/dev/null | head -1 || true
}

up() {
  install
  CHANGED=0
  write_conf
  if ! running "$RUN/munged.pid"; then
    mkdir -p /run/munge && chown munge:munge /run/munge
    if ! munge -n </dev/null >/dev/null 2>&1; then  # no munged of anybody else answering
      [[ -s /etc/munge/munge.key ]] || { mungekey --create --force && chown munge:munge /etc/munge/munge.key; }
      runuser -u munge -- munged --pid-file=/run/munge/munged.pid
      cp /run/munge/munged.pid "$RUN/munged.pid"
    fi
  fi
  if ((CHANGED)); then  # a new slurm.conf: restart what runs on the old one
    stop slurmd slurmctld
  fi
  running "$RUN/slurmctld.pid" || slurmctld
  running "$RUN/slurmd.pid" || slurmd
  local deadline=$((SECONDS + WAIT_S)) state=""
  while ((SECONDS < deadline)); do
    state=$(node_state)
    case $state in
      idle|mixed|allocated) echo "slurm_local: node $HOST $state (partition local, $CPUS CPUs)"; return 0 ;;
      drain*|down*) scontrol update nodename="$HOST" state=resume 2>/dev/null || true ;;
    esac
    sleep 1
  done
  die "node $HOST not idle after ${WAIT_S} s (state: ${state:-no answer}); see $LOG/slurmctld.log and $LOG/slurmd.log"
}

stop() {  # stop <daemon>...: signal them all, then wait until each is gone (SIGKILL after 10 s)
  local pids=() d pid
  for d in "$@"; do
    if running "$RUN/$d.pid"; then pids+=("$(cat "$RUN/$d.pid")"); kill "${pids[-1]}"; fi
    rm -f "$RUN/$d.pid"
  done
  for pid in "${pids[@]}"; do
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
  done
  return 0
}

down() {
  if running "$RUN/slurmctld.pid"; then
    scancel --user="$(id -un)" 2>/dev/null || true
  fi
  stop slurmd slurmctld
  stop munged
  echo "slurm_local: down"
}

status() {
  for d in munged slurmctld slurmd; do
    if running "$RUN/$d.pid"; then echo "$d: running (pid $(cat "$RUN/$d.pid"))"; else echo "$d: not running"; fi
  done
  local state
  state=$(node_state)
  echo "node $HOST: ${state:-no answer from slurmctld}"
  [[ $state == idle || $state == mixed || $state == allocated ]]
}

case ${1:-} in
  up) up ;;
  down) down ;;
  status) status ;;
  *) echo "usage: $0 up|down|status" >&2; exit 2 ;;
esac
