#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine for `fssim sweep --engine slurm` and the
# tests labelled `slurm`: munged (a key is created if there is none), slurmctld and slurmd with
# the project's own slurm.conf, everything under one folder ($FSSIM_SLURM_DIR, default
# /tmp/fssim-slurm). Run as root; needs no systemd. Idempotent: a cluster that is already up is
# left as it is. Waits until `sinfo` shows the node idle. Stop it with scripts/slurm-down.sh.
#
# Client commands (sbatch, squeue, sinfo, ...) find the cluster through $SLURM_CONF; when
# /etc/slurm/slurm.conf does not exist it is made a link to this cluster's file, so they also
# work without it. Ports: $FSSIM_SLURM_PORT (slurmctld, default 6817) and the next one (slurmd).
set -euo pipefail

DIR=${FSSIM_SLURM_DIR:-/tmp/fssim-slurm}
PORT=${FSSIM_SLURM_PORT:-6817}
CONF=$DIR/slurm.conf
HOST=$(hostname -s)
CPUS=$(nproc)
MUNGE_SOCKET=/run/munge/munge.socket.2

die() { echo "slurm-up: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || die "run as root (the daemons run as root here)"
for b in munged munge unmunge slurmctld slurmd sinfo scontrol; do
  command -v "$b" >/dev/null || die "'$b' not found: install munge and slurm-wlm (scripts/install-deps.sh)"
done

export SLURM_CONF=$CONF
mkdir -p "$DIR"/{state,spool,log}

# Already up? (our config, node answering)
if [[ -f $CONF ]] && sinfo -h -n "$HOST" -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
  echo "slurm-up: already running ($CONF)"
  echo "export SLURM_CONF=$CONF"
  exit 0
fi

# ---- munge: reuse a running munged, else start one (recorded as ours) -----------------------
if ! munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
  if [[ ! -s /etc/munge/munge.key ]]; then
    mkdir -p /etc/munge
    mungekey --create --keyfile=/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key 2>/dev/null || true
    chmod 0600 /etc/munge/munge.key
  fi
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  chmod 0755 /run/munge
  rm -f "$MUNGE_SOCKET" "$MUNGE_SOCKET.lock"
  if getent passwd munge >/dev/null; then
    runuser -u munge -- munged --socket="$MUNGE_SOCKET" --pid-file=/run/munge/munged.pid \
      --log-file=/var/log/munge/munged.log --seed-file=/var/lib/munge/munged.seed
  else
    munged --force --socket="$MUNGE_SOCKET" --pid-file=/run/munge/munged.pid \
      --log-file=/var/log/munge/munged.log --seed-file=/var/lib/munge/munged.seed
  fi
  echo /run/munge/munged.pid >"$DIR/munged.started"
  for _ in $(seq 50); do
    munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1 && break
    sleep 0.1
  done
  munge -n -S "$MUNGE_SOCKET" | unmunge -S "$MUNGE_SOCKET" >/dev/null || die "munged does not answer"
fi

# ---- slurm.conf: one node, this machine's CPUs ----------------------------------------------
cat >"$CONF" <<EOF
# Written by fssim scripts/slurm-up.sh: a single-node cluster on $HOST.
ClusterName=fssim
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
# Array tasks start as soon as CPUs free up (the default waits up to 3 s between batches).
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MaxArraySize=1001
InactiveLimit=0
KillWait=5
MinJobAge=300
SlurmdTimeout=300
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=fssim Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
if [[ ! -e /etc/slurm/slurm.conf ]]; then
  mkdir -p /etc/slurm
  ln -s "$CONF" /etc/slurm/slurm.conf
  echo /etc/slurm/slurm.conf >"$DIR/conf.linked"
fi

# ---- daemons --------------------------------------------------------------------------------
# Is the daemon of pid file $1 running as $2? (A pid file left by a machine restart may name an
# unrelated process now.)
pid_alive() {
  local pid
  [[ -f $1 ]] || return 1
  pid=$(cat "$1")
  [[ $pid =~ ^[0-9]+$ && $(cat "/proc/$pid/comm" 2>/dev/null) == "$2" ]]
}
pid_alive "$DIR/slurmctld.pid" slurmctld || slurmctld -f "$CONF"
for _ in $(seq 100); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
scontrol ping | grep -q UP || die "slurmctld did not come up (see $DIR/log/slurmctld.log)"
pid_alive "$DIR/slurmd.pid" slurmd || slurmd -f "$CONF"

# ---- wait for the node ----------------------------------------------------------------------
state=
for _ in $(seq 300); do
  state=$(sinfo -h -n "$HOST" -o %t 2>/dev/null || true)
  [[ $state == idle ]] && break
  # A node left down/drained by an earlier run of this cluster comes back.
  if [[ $state == down* || $state == drain* ]]; then
    scontrol update NodeName="$HOST" State=RESUME 2>/dev/null || true
  fi
  sleep 0.1
done
[[ $state == idle ]] || die "node $HOST is '$state', not idle (see $DIR/log/slurmd.log)"
echo "slurm-up: node $HOST idle, $CPUS CPUs ($CONF)"
echo "export SLURM_CONF=$CONF"
