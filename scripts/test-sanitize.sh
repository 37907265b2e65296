#!/usr/bin/env bash
# Builds fssim with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/, gcc, RelWithDebInfo,
# undefined behaviour fatal) and runs the whole ctest suite under them. Leak reports are on, with
# scripts/lsan.supp suppressing Mesa's (OSMesa's) own allocations only. The Python tests run the
# instrumented module in the system interpreter with the ASan runtime preloaded (python/CMakeLists);
# the Slurm tests on the one-node cluster of scripts/slurm-ci.sh, as in scripts/test.sh. CI runs
# this after scripts/test.sh (.ci/run).
#   scripts/test-sanitize.sh            # everything
#   scripts/test-sanitize.sh -R Model   # extra arguments go to ctest (e.g. a subset)
#   FSSIM_TARGETS="test_model test_devices" scripts/test-sanitize.sh -R 'Model|Device'
# (FSSIM_JOBS: parallel jobs, default nproc; CMAKE_CXX_COMPILER_LAUNCHER=ccache is passed on.)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${FSSIM_JOBS:-$(nproc)}
# Also for the test discovery runs during the build.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFSSIM_SANITIZE=address,undefined \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DFSSIM_BUILD_TESTS=ON -DFSSIM_BUILD_BENCH=OFF ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER}
cmake --build build-asan -j"$jobs" ${FSSIM_TARGETS:+--target $FSSIM_TARGETS}
source scripts/slurm-ci.sh
trap slurm_ci_stop EXIT
slurm_ci_start
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 1800 "$@"
