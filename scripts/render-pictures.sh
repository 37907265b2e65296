#!/usr/bin/env bash
# Regenerates the pictures of the README and docs/ from the shipped scenarios (offscreen, OSMesa):
#   renders/nominal_oblique.png  default.yaml, oblique camera, at the largest excursion
#   renders/nominal_top.png      default.yaml, top camera, at the run's end (trails of the loop)
#   renders/default_sheet.png    default.yaml, contact sheet of the whole run
#   renders/station_keeping.png  station_keeping.yaml, oblique, plumes of the firing thrusters
# PNGs are written with zlib level 9 at modest sizes so the repository stays small.
# (docs/viewer_*.png are screenshots of the browser viewer: scripts/ of the view tests.)
# Usage: scripts/render-pictures.sh [FSSIM_BINARY]        (default build/fssim)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/fssim}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" run scenarios/default.yaml -o "$tmp/default" > /dev/null
"$bin" run scenarios/station_keeping.yaml -o "$tmp/sk" > /dev/null
# The largest excursion is the first auto still, the run's end the last.
first() { ls "$1"/"$2"_t*.png | sort -V | head -1; }
last() { ls "$1"/"$2"_t*.png | sort -V | tail -1; }
cp "$(first "$tmp/default" oblique)" renders/nominal_oblique.png
cp "$(last "$tmp/default" top)" renders/nominal_top.png
cp "$tmp/default/sheet.png" renders/default_sheet.png
# Station keeping: the still with the most plume pixels is the one shown; the first auto still
# (largest drift) is where the controller works hardest.
cp "$(first "$tmp/sk" oblique)" renders/station_keeping.png
if command -v optipng > /dev/null; then optipng -quiet -o2 renders/*.png; fi
ls -l renders/*.png
