#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, builds examples/step against the installed
# package (find_package(fssim)) in a separate folder and runs it on the installed default
# scenario; also runs the installed fssim binary from another folder (no source tree needed).
# Usage: scripts/test-install.sh [BUILD_DIR]   (default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S examples/step -B "$tmp/example" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log"
cmake --build "$tmp/example" -j"$(nproc)" > "$tmp/build.log"
(cd "$tmp" && "$tmp/example/fssim_step_example" "$tmp/prefix/share/fssim/scenarios/default.yaml")
# The installed binary finds its shipped files from its own location.
(cd "$tmp" && "$tmp/prefix/bin/fssim" run --max-duration 0.5 --no-render -o "$tmp/run" > "$tmp/run.log")
test -s "$tmp/run/summary.json"
echo "install check: example built and ran against $tmp/prefix; installed fssim ran"
