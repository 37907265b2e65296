#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang-14 (ASan + UBSan + libFuzzer) in build-fuzz/
# and runs each for SECONDS seconds (default 30) on its seed corpus (fuzz/corpus/NAME/, read
# only; new inputs go to build-fuzz/corpus/NAME/). A crash stops with the reproducer's path.
# An input taking more than 60 s (the reactionless seed plans for ~5 s under ASan) is a finding.
#   scripts/fuzz.sh              # every harness, 30 s each
#   scripts/fuzz.sh 600 testbed  # one harness, 10 minutes
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
names=("$@")
[[ ${#names[@]} -gt 0 ]] || names=(testbed scenario state_csv captures telemetry)
jobs=${FSSIM_JOBS:-$(nproc)}
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link -Wno-error=unused-private-field" \
  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link" \
  -DFSSIM_SANITIZE=address,undefined -DFSSIM_BUILD_FUZZ=ON \
  -DFSSIM_BUILD_TESTS=OFF -DFSSIM_BUILD_BENCH=OFF \
  ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER}
cmake --build build-fuzz -j"$jobs" --target "${names[@]/#/fuzz_}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for n in "${names[@]}"; do
  mkdir -p "build-fuzz/corpus/$n" "build-fuzz/crashes/$n"
  echo "== fuzz_$n: ${seconds} s"
  build-fuzz/fuzz/fuzz_"$n" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="build-fuzz/crashes/$n/" \
    "build-fuzz/corpus/$n" "fuzz/corpus/$n"
done
