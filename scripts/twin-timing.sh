#!/usr/bin/env bash
# Measures the live twin in real time (docs/TWIN.md): `fssim twin` on the nominal testbed and the
# reference ground station replaying the default plan (--repeat), two processes on this machine,
# for DURATION simulated seconds at K times real time. Prints the machine, the load average
# before, during (min/max of 10 s samples) and after, and the figures both sides measured:
#   twin:           lag behind the wall clock per 10 s window (first and last), telemetry send
#                   lateness, command arrival -> firmware tick, CPU % of one core;
#   ground station: per link telemetry period and jitter |period - 100 ms / K| from kernel
#                   receive timestamps, gaps; motion-capture jitter.
# Usage: scripts/twin-timing.sh [DURATION_S=600] [SPEED=1] [OUT=out/twin_timing] [RT_PRIORITY=0]
#   RT_PRIORITY > 0 runs the twin under SCHED_FIFO at that priority (fssim twin --rt-priority).
# Environment: FSSIM (default build/fssim), TWIN_NET (a 127.X.Y prefix, default 127.0.9).
set -euo pipefail
cd "$(dirname "$0")/.."
dur=${1:-600}
speed=${2:-1}
out=${3:-out/twin_timing}
rt=${4:-0}
bin=${FSSIM:-build/fssim}
net=${TWIN_NET:-127.0.9}
mkdir -p "$out"
rm -f "$out/load.txt"

echo "machine: $(nproc) cores,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(date -u +%F)"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
# The twin runs 2 s of wall time longer than the ground station, which starts after it.
twin_dur=$(awk -v d="$dur" -v k="$speed" 'BEGIN { print d + 2 * k }')
rt_flag=()
if [[ $rt -gt 0 ]]; then rt_flag=(--rt-priority "$rt"); fi
"$bin" twin models/fss_marsman_nominal.yaml --speed "$speed" --duration "$twin_dur" "${rt_flag[@]}" \
  --links-base "$net.1" --ground "$net.200" -o "$out/twin" >"$out/twin.txt" 2>&1 &
twin_pid=$!
(while kill -0 "$twin_pid" 2>/dev/null; do
  cut -d' ' -f1 /proc/loadavg >>"$out/load.txt"
  sleep 10
done) &
sampler_pid=$!
"$bin" groundstation scenarios/default.yaml --twin "$net.1" --listen "$net.200" --speed "$speed" \
  --duration "$dur" --repeat -o "$out/gs" >"$out/gs.txt" 2>&1
wait "$twin_pid"
wait "$sampler_pid" || true
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "load average during (1 min, every 10 s): min $(sort -g "$out/load.txt" | head -1)," \
  "max $(sort -g "$out/load.txt" | tail -1)"
echo "--- twin ($out/twin/twin.json)"
grep -v "wrote" "$out/twin.txt" | grep -v "^fssim twin: links" || true
# Lag per 10 s window of wall time, the first half of the run against the second (growth shows
# as a larger second half); the last window is partial and left out.
awk '/"lag_windows"/ { on = 1 } on && /max_ms/ { gsub(/[",]/, ""); m[++n] = $2 }
     on && /mean_ms/ { gsub(/[",]/, ""); a[++na] = $2 }
     on && /^  \]/ { on = 0 }
     END { if (n < 3) exit
           h = int((n - 1) / 2)
           for (i = 1; i < n; i++) { k = i <= h ? 1 : 2; s[k] += a[i]; c[k]++; if (m[i] > x[k]) x[k] = m[i] }
           printf "  lag per 10 s window (%d): first half mean %.3f ms, max %.3f ms; second half mean %.3f ms, max %.3f ms\n", n - 1, s[1] / c[1], x[1], s[2] / c[2], x[2] }' \
  "$out/twin/twin.json"
echo "--- ground station ($out/gs/groundstation.json)"
grep -v "wrote" "$out/gs.txt" || true
