#!/usr/bin/env python3
"""Compares the summary.json of two sets of runs (OLD/NAME/summary.json vs NEW/NAME/summary.json)
with the given top-level keys removed from both, and the CSVs beside them byte for byte.
Used to prove that a change only ADDS keys before baselines/output_hashes.txt is re-recorded:
  for f in scenarios/*.yaml; do n=$(basename $f .yaml); OLD_BIN run $f -o old/$n --no-render; done
  (same with the new binary into new/)
  scripts/compare-summaries.py old new --ignore provenance mujoco_warnings physics_flags flagged
Exit 1 on any difference."""
import argparse
import filecmp
import json
import os
import sys

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
ap.add_argument("old")
ap.add_argument("new")
ap.add_argument("--ignore", nargs="*", default=["provenance"])
a = ap.parse_args()
bad = 0
names = sorted(n for n in os.listdir(a.old) if os.path.isfile(os.path.join(a.old, n, "summary.json")))
for n in names:
    o = json.load(open(os.path.join(a.old, n, "summary.json")))
    w = json.load(open(os.path.join(a.new, n, "summary.json")))
    added = sorted(set(w) - set(o))
    for k in a.ignore:
        o.pop(k, None)
        w.pop(k, None)
    same = o == w
    csvs = [f for f in ("state.csv", "telemetry.csv", "captures.csv")
            if os.path.exists(os.path.join(a.old, n, f)) or os.path.exists(os.path.join(a.new, n, f))]
    csv_same = all(os.path.exists(os.path.join(a.old, n, f)) and os.path.exists(os.path.join(a.new, n, f))
                   and filecmp.cmp(os.path.join(a.old, n, f), os.path.join(a.new, n, f), shallow=False)
                   for f in csvs)
    print(f"{n}: summary {'equal' if same else 'DIFFERENT'} without {a.ignore}; keys added {added}; "
          f"{len(csvs)} CSVs {'byte-identical' if csv_same else 'DIFFERENT'}")
    if not same:
        for k in sorted(set(o) | set(w)):
            if o.get(k) != w.get(k):
                print(f"    {k}: {o.get(k)!r} -> {w.get(k)!r}")
    bad += (not same) + (not csv_same)
print(f"{len(names)} scenarios, {bad} difference(s)")
sys.exit(1 if bad else 0)
