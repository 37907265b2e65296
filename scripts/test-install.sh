#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, builds examples/step against the installed
# package (find_package(fssim)) in a separate folder and runs it on the installed default
# scenario; also runs the installed fssim binary from another folder (no source tree needed),
# and, when the build tree has the Python module, imports the installed package from another
# folder (PYTHONPATH = its site-packages under the prefix, no FSSIM_DATA_DIR) and runs the
# default scenario with it.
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
python_note=""
if compgen -G "$build/python/fssim/_fssim*.so" > /dev/null; then
  init=$(find "$tmp/prefix" -path '*/fssim/__init__.py' -print -quit)
  test -n "$init" || { echo "install check: the Python package was not installed" >&2; exit 1; }
  site=$(dirname "$(dirname "$init")")
  py=$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' "$build/CMakeCache.txt")
  (cd "$tmp" && env -u FSSIM_DATA_DIR PYTHONPATH="$site" "${py:-python3}" -c "
import fssim, pathlib
r = fssim.run(max_duration=0.5)
assert r.complete and pathlib.Path(fssim.__file__).parent == pathlib.Path('$site/fssim'), r
assert r.state.shape[0] > 0
")
  python_note="; installed Python package ran from $site"
fi
echo "install check: example built and ran against $tmp/prefix; installed fssim ran$python_note"
