#!/usr/bin/env bash
# Stops the single-node cluster of scripts/slurm-up.sh: cancels its jobs, stops slurmd and
# slurmctld, stops munged if slurm-up.sh started it, removes the /etc/slurm/slurm.conf link it
# made, and deletes its folder ($FSSIM_SLURM_DIR, default /tmp/fssim-slurm). Idempotent.
set -euo pipefail

DIR=${FSSIM_SLURM_DIR:-/tmp/fssim-slurm}
CONF=$DIR/slurm.conf
[[ -d $DIR ]] || { echo "slurm-down: nothing to stop ($DIR does not exist)"; exit 0; }
export SLURM_CONF=$CONF

# Stops the process named in pid file $1 (TERM, then KILL after 5 s).
stop_pid() {
  local f=$1 pid
  [[ -f $f ]] || return 0
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

if [[ -f $CONF ]] && command -v scancel >/dev/null; then
  timeout 10 scancel --full --quiet --partition=fssim 2>/dev/null || true
fi
stop_pid "$DIR/slurmd.pid"
stop_pid "$DIR/slurmctld.pid"
if [[ -f $DIR/munged.started ]]; then
  stop_pid "$(cat "$DIR/munged.started")"
fi
if [[ -f $DIR/conf.linked ]]; then
  link=$(cat "$DIR/conf.linked")
  [[ -L $link && $(readlink "$link") == "$CONF" ]] && rm -f "$link"
fi
rm -rf "$DIR"
echo "slurm-down: stopped"
