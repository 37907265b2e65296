#!/usr/bin/env bash
# Builds the fssim command (build/) and runs the main job: the default scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFSSIM_BUILD_TESTS=OFF -DFSSIM_BUILD_BENCH=OFF
cmake --build build -j"$(nproc)" --target fssim
build/fssim run "$@"
