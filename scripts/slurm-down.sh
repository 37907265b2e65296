#!/usr/bin/env bash
# Stops the single-node cluster of scripts/slurm-up.sh: cancels its jobs, stops slurmd and
# slurmctld, stops munged if slurm-up.sh started it, removes the /etc/slurm/slurm.conf link it
# made, and deletes its folder ($FSSIM_SLURM_DIR, default /tmp/fssim-slurm). Idempotent.
set -euo pipefail

DIR=${FSSIM_SLURM_DIR:-/tmp/fssim-slurm}
CONF=$DIR/slurm.conf
[[ -d $DIR ]] || { echo "slurm-down: nothing to stop ($DIR does not exist)"; exit 0; }
export SLURM_CONF=$CONF

# Stops the daemon named in pid file $1 when it is still that daemon ($2, its /proc comm: a pid
# file left by a machine restart may name an unrelated process now): TERM, then KILL after 5 s.
stop_pid() {
  local f=$1 name=$2 pid
  [[ -f $f ]] || return 0
  pid=$(cat "$f")
  if [[ $pid =~ ^[0-9]+$ ]] && [[ $(cat "/proc/$pid/comm" 2>/dev/null) == "$name" ]]; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

if [[ -f $CONF ]] && command -v scancel >/dev/null; then
  timeout 10 scancel --full --quiet --partition=fssim 2>/dev/null || true
fi
stop_pid "$DIR/slurmd.pid" slurmd
stop_pid "$DIR/slurmctld.pid" slurmctld
if [[ -f $DIR/munged.started ]]; then
  stop_pid "$(cat "$DIR/munged.started")" munged
fi
if [[ -f $DIR/conf.linked ]]; then
  link=$(cat "$DIR/conf.linked")
  [[ -L $link && $(readlink "$link") == "$CONF" ]] && rm -f "$link"
fi
rm -rf "$DIR"
echo "slurm-down: stopped"
