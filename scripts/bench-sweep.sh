#!/usr/bin/env bash
# Sweep scaling, by hand (not a test): the 40 cases of studies/bench_sweep.yaml (about 1 s each)
# on the local engine with 1 and with 2 workers, and on Slurm when a cluster answers (start one
# with scripts/slurm-up.sh), each into a fresh folder; REPEATS rounds, interleaved. Prints each
# wall time (from the command's start to its table), the load before each run, and:
#   - scaling: T(2 workers) / T(1 worker)              target <= 0.55 on this 2-core machine
#   - Slurm overhead per case: (T(slurm) - T(2 workers)) x C / N, as a share of the mean case
#     time T(1 worker) / N, with C the CPUs both use and N the cases  target <= 10 % for 1 s cases
# and checks that every run's results.csv is byte-identical.
# Usage: scripts/bench-sweep.sh [REPEATS]   (FSSIM=build/fssim SWEEP=studies/bench_sweep.yaml)
set -euo pipefail
cd "$(dirname "$0")/.."
FSSIM=${FSSIM:-build/fssim}
SWEEP=${SWEEP:-studies/bench_sweep.yaml}
REPEATS=${1:-1}
CPUS=$(nproc)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
slurm=0
if sinfo -h -o %t 2>/dev/null | grep -qE 'idle|mix|alloc'; then slurm=1; fi
echo "machine: $CPUS CPUs,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(date -u +%F)"
echo "sweep: $SWEEP; slurm: $([[ $slurm == 1 ]] && echo up || echo 'not up (skipped)')"

calc() { awk "BEGIN { print $* }"; }

# run NAME ARGS...: wall seconds of `fssim sweep SWEEP ARGS -o tmp/NAME`.
run() {
  local name=$1; shift
  local load start end
  load=$(cut -d' ' -f1 /proc/loadavg)
  start=$(date +%s.%N)
  "$FSSIM" sweep "$SWEEP" --no-figures -o "$tmp/$name" "$@" >"$tmp/$name.log" 2>&1 \
    || { echo "fssim sweep failed:"; cat "$tmp/$name.log"; exit 1; }
  end=$(date +%s.%N)
  echo "$(calc "$end - $start") $load"
}

declare -a T1 T2 TS
for r in $(seq "$REPEATS"); do
  read -r t1 l1 < <(run "w1_$r" --workers 1)
  read -r t2 l2 < <(run "w2_$r" --workers 2)
  printf 'round %d: 1 worker %.2f s (load %s), 2 workers %.2f s (load %s)' "$r" "$t1" "$l1" "$t2" "$l2"
  T1+=("$t1"); T2+=("$t2")
  if [[ $slurm == 1 ]]; then
    read -r ts ls < <(run "s_$r" --engine slurm)
    printf ', slurm %.2f s (load %s)' "$ts" "$ls"
    TS+=("$ts")
    cmp -s "$tmp/w1_$r/results.csv" "$tmp/s_$r/results.csv" || { echo; echo "slurm table differs"; exit 1; }
  fi
  echo
  cmp -s "$tmp/w1_$r/results.csv" "$tmp/w2_$r/results.csv" || { echo "tables differ"; exit 1; }
done
n=$(($(wc -l <"$tmp/w1_1/results.csv") - 1))
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
m1=$(median "${T1[@]}"); m2=$(median "${T2[@]}")
echo "cases: $n; tables byte-identical across runs"
printf 'median: 1 worker %.2f s (%.3f s/case), 2 workers %.2f s: ratio %.3f (target <= 0.55)\n' \
  "$m1" "$(calc "$m1 / $n")" "$m2" "$(calc "$m2 / $m1")"
if [[ $slurm == 1 ]]; then
  ms=$(median "${TS[@]}")
  c=$((CPUS < 2 ? CPUS : 2))
  per=$(calc "($ms - $m2) * $c / $n")
  printf 'slurm %.2f s: overhead %.3f s per case = %.1f %% of a %.2f s case (target <= 10 %%)\n' \
    "$ms" "$per" "$(calc "100 * $per / ($m1 / $n)")" "$(calc "$m1 / $n")"
fi
