#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying the sharded benchmark (scripts/bench-slurm.sh)
# the way a cluster runs it, without a cluster.
#
#   bash scripts/slurm-local.sh          start it (installs slurm-wlm and munge with apt when missing)
#   bash scripts/slurm-local.sh --stop   stop exactly the daemons it started (by their pid files)
#
# Everything lives in one folder, $TLO2M_SLURM_DIR (default /tmp/tlo2m-slurm): a munge key and
# munged's socket, slurm.conf for this host with its cores and memory, the controller's state,
# slurmd's spool, the daemons' logs and pid files. No systemd, nothing in /etc: the client
# commands find the cluster through SLURM_CONF, which the script prints:
#
#   export SLURM_CONF=/tmp/tlo2m-slurm/slurm.conf
#
# The daemons run as the calling user (SlurmUser, SlurmdUser), so jobs run as that user too.
set -euo pipefail

DIR="${TLO2M_SLURM_DIR:-/tmp/tlo2m-slurm}"
CONF="$DIR/slurm.conf"
MUNGE_SOCKET="$DIR/munge/munge.socket.2"

log() { echo "slurm-local: $*" >&2; }

# Ends the process of a pid file if it is still the daemon it names, and waits for it to go.
stop_pid() {
  local file="$1" name="$2" pid
  [ -f "$file" ] || return 0
  pid="$(cat "$file")"
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && grep -q "$name" "/proc/$pid/comm" 2>/dev/null; then
    kill "$pid"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then kill -9 "$pid"; fi
    log "stopped $name (pid $pid)"
  fi
  rm -f "$file"
}

if [ "${1:-}" = "--stop" ]; then
  stop_pid "$DIR/slurmd.pid" slurmd
  stop_pid "$DIR/slurmctld.pid" slurmctld
  stop_pid "$DIR/munged.pid" munged
  exit 0
fi
if [ $# -gt 0 ]; then
  echo "usage: bash scripts/slurm-local.sh [--stop]" >&2
  exit 2
fi

# The packages: Debian's slurm-wlm (controller, node daemon, clients) and munge.
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  log "installing slurm-wlm and munge"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

# A cluster of ours already up: nothing to do.
if [ -f "$DIR/slurmctld.pid" ] && kill -0 "$(cat "$DIR/slurmctld.pid")" 2>/dev/null; then
  log "already running; export SLURM_CONF=$CONF"
  echo "export SLURM_CONF=$CONF"
  exit 0
fi

mkdir -p "$DIR"/{munge,state,spool,logs}
chmod 700 "$DIR/munge"
USER_NAME="$(id -un)"
NODE="$(hostname -s)"
CPUS="$(nproc)"
# What slurmd will report, less a little, so that the node is not drained for too little memory.
MEM_MB="$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.95 }' /proc/meminfo)"

# munge: a fresh key, and munged on a socket of our own.
if [ ! -f "$DIR/munge/munge.key" ]; then
  dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$DIR/munge/munge.key"
fi
FORCE=()
[ "$(id -u)" -eq 0 ] && FORCE=(--force)
munged "${FORCE[@]}" --key-file="$DIR/munge/munge.key" --socket="$MUNGE_SOCKET" \
  --pid-file="$DIR/munged.pid" --log-file="$DIR/logs/munged.log" --seed-file="$DIR/munge/munged.seed"

cat >"$CONF" <<EOF
# Written by scripts/slurm-local.sh: a one-node cluster on $NODE.
ClusterName=tlo2m-local
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=$USER_NAME
SlurmdUser=$USER_NAME
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
SlurmctldPort=${TLO2M_SLURMCTLD_PORT:-6817}
SlurmdPort=${TLO2M_SLURMD_PORT:-6818}
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/logs/slurmctld.log
SlurmdLogFile=$DIR/logs/slurmd.log
# No cgroups in a container: processes are tracked through /proc, tasks are not bound.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
# Failed jobs may be requeued (scripts/bench-slurm.sh retries a failed shard once).
JobRequeue=1
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

export SLURM_CONF="$CONF"
slurmctld -f "$CONF"
slurmd -f "$CONF"

# Up when sinfo shows the node idle.
for _ in $(seq 60); do
  state="$(sinfo -h -n "$NODE" -o %T 2>/dev/null || true)"
  if [ "$state" = "idle" ]; then
    log "up: node $NODE idle with $CPUS CPUs, $MEM_MB MB; export SLURM_CONF=$CONF"
    echo "export SLURM_CONF=$CONF"
    exit 0
  fi
  sleep 1
done
log "the node did not come up idle (state: ${state:-none}); the logs:"
tail -n 20 "$DIR/logs/slurmctld.log" "$DIR/logs/slurmd.log" >&2 || true
bash "$0" --stop
exit 1
