#!/usr/bin/env bash
# Builds fssim in Release (build/) and runs the whole GoogleTest suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
# Sizes first (no build needed): the check itself on its fixture, then files over 450 lines and
# functions over 80 in sim/ and python/src/ fail the run (scripts/check-sizes.py).
python3 scripts/tests/check_sizes_test.py
python3 scripts/check-sizes.py sim python/src
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFSSIM_BUILD_TESTS=ON -DFSSIM_BUILD_BENCH=ON
cmake --build build -j"$(nproc)"
# The Slurm tests run on a one-node cluster started here and stopped on exit (scripts/slurm-ci.sh);
# without one they skip, and a banner says why.
source scripts/slurm-ci.sh
trap slurm_ci_stop EXIT
slurm_ci_start
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
# The installed package: examples/step built against it in a separate folder.
scripts/test-install.sh build
