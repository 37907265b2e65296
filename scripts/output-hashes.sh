#!/usr/bin/env bash
# SHA-256 of every output file (state.csv, telemetry.csv, captures.csv, summary.json) of every
# shipped scenario, run with `fssim run --no-render`. Prints one line "scenario/file hash".
# summary.json is hashed without its "provenance" object (fssim version, git revision, MuJoCo
# version), which changes with every commit; everything else must stay byte for byte.
# Usage: scripts/output-hashes.sh [FSSIM_BINARY]        (default build/fssim)
#        scripts/output-hashes.sh --check [FSSIM_BINARY] (compare with baselines/output_hashes.txt)
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
if [[ ${1:-} == --check ]]; then check=1; shift; fi
bin=${1:-build/fssim}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in scenarios/*.yaml; do
  name=$(basename "$f" .yaml)
  "$bin" run "$f" -o "$tmp/$name" --no-render > /dev/null
  for out in state.csv telemetry.csv captures.csv summary.json; do
    p="$tmp/$name/$out"
    [[ -f $p ]] || continue
    if [[ $out == summary.json ]]; then
      h=$(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); j.pop("provenance",None); sys.stdout.write(json.dumps(j,indent=2,sort_keys=True))' "$p" | sha256sum | cut -d' ' -f1)
    else
      h=$(sha256sum "$p" | cut -d' ' -f1)
    fi
    echo "$name/$out $h"
  done
done > "$tmp/hashes.txt"
if ((check)); then
  diff -u baselines/output_hashes.txt "$tmp/hashes.txt" && echo "output hashes: all $(wc -l < "$tmp/hashes.txt") equal"
else
  cat "$tmp/hashes.txt"
fi
