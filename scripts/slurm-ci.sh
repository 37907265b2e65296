# Sourced by scripts/test.sh: a Slurm cluster for the tests labelled `slurm` (the slurm engine of
# `fssim sweep`, tests/cli/cmd_sweep_test.cpp).
#
# slurm_ci_start: uses a cluster that already answers `sinfo` (left running), else starts the
#   one-node cluster of scripts/slurm-up.sh (as root, no systemd needed; slurm-up.sh waits, at
#   most 30 s, until the node is idle) and stops it again at slurm_ci_stop. Either way it exports
#   FSSIM_SLURM_REQUIRED=1, so a Slurm test that then finds no cluster fails instead of skipping.
#   When no cluster can be had (Slurm packages missing, not root, slurm-up.sh failed) it says why
#   in a banner; the Slurm tests then skip.
# slurm_ci_stop: stops the cluster slurm_ci_start started; repeats the banner when there was none.

SLURM_CI_STARTED=0
SLURM_CI_NOTE=

slurm_ci_banner() {
  [[ -n $SLURM_CI_NOTE ]] || return 0
  {
    echo "################################################################################"
    echo "## THE SLURM TESTS ARE SKIPPED (ctest label 'slurm'): $SLURM_CI_NOTE"
    echo "################################################################################"
  } >&2
}

slurm_ci_answers() { sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; }

slurm_ci_start() {
  local dir=${FSSIM_SLURM_DIR:-/tmp/fssim-slurm} log
  if command -v sinfo >/dev/null && slurm_ci_answers; then
    echo "slurm-ci: a Slurm cluster answers sinfo: the Slurm tests use it"
    export FSSIM_SLURM_REQUIRED=1
    return 0
  fi
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v munged >/dev/null; then
    SLURM_CI_NOTE="Slurm is not installed (slurm-wlm, munge: scripts/install-deps.sh)"
  elif [[ $(id -u) -ne 0 ]]; then
    SLURM_CI_NOTE="not root: scripts/slurm-up.sh starts the daemons as root"
  else
    log=$(mktemp)
    if scripts/slurm-up.sh >"$log" 2>&1; then
      cat "$log"
      export SLURM_CONF=$dir/slurm.conf FSSIM_SLURM_REQUIRED=1
      SLURM_CI_STARTED=1
    else
      cat "$log" >&2
      SLURM_CI_NOTE="scripts/slurm-up.sh failed: $(tail -n 1 "$log")"
      scripts/slurm-down.sh >/dev/null 2>&1 || true
    fi
    rm -f "$log"
  fi
  slurm_ci_banner
}

slurm_ci_stop() {
  if [[ $SLURM_CI_STARTED == 1 ]]; then
    scripts/slurm-down.sh || true
    SLURM_CI_STARTED=0
  fi
  slurm_ci_banner
}
