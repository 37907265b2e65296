#!/usr/bin/env bash
# Regenerates the pictures of the README and docs/ from the shipped scenarios (offscreen, OSMesa):
#   renders/nominal_oblique.png  default.yaml, oblique camera, at the largest excursion
#   renders/nominal_top.png      default.yaml, top camera, at the run's end (trails of the loop)
#   renders/station_keeping.png  station_keeping.yaml, oblique, plumes of the firing thrusters
# 480x360 stills (the granite's grains do not compress well) so the repository stays small.
# (docs/viewer_*.png are screenshots of the browser viewer, not made by this script.)
# Usage: scripts/render-pictures.sh [FSSIM_BINARY]        (default build/fssim)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/fssim}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
size=480x360
"$bin" run scenarios/default.yaml -o "$tmp/default" --no-render > /dev/null
"$bin" run scenarios/station_keeping.yaml -o "$tmp/sk" --no-render > /dev/null
still() {  # SCENARIO_DIR SCENARIO CAMERA NAME: the auto stills of a recorded run
  "$bin" render "scenarios/$2.yaml" --states "$1/state.csv" --still auto --camera "$3" \
    --size "$size" --name "$4" -o "$1" > /dev/null
}
still "$tmp/default" default oblique oblique
still "$tmp/default" default top top
still "$tmp/sk" station_keeping oblique oblique
# The largest excursion is the first auto still, the run's end the last.
first() { ls "$1"/"$2"_t*.png | sort -V | head -1; }
last() { ls "$1"/"$2"_t*.png | sort -V | tail -1; }
cp "$(first "$tmp/default" oblique)" renders/nominal_oblique.png
cp "$(last "$tmp/default" top)" renders/nominal_top.png
# Station keeping: the largest drift is where the thrusters work hardest.
cp "$(first "$tmp/sk" oblique)" renders/station_keeping.png
ls -l renders/*.png
