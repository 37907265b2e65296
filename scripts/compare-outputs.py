#!/usr/bin/env python3
"""Proves what changed in the shipped outputs between two fssim builds: runs every shipped
scenario (scenarios/*.yaml) with `fssim run --no-render` on both and compares the files column by
column. state.csv: every column of the old build must be in the new one with the same values,
row for row, byte for byte; the columns only the new build has are listed with where they were
inserted (after which old column). telemetry.csv and captures.csv must be byte-identical;
summary.json identical but for "provenance" (version, git revision).

Usage: scripts/compare-outputs.py OLD_FSSIM NEW_FSSIM [--expect-added COL_PATTERN ...]
                                  [--jobs N] [--keep DIR [--no-run]]
Exit 0 when the only differences are added state columns (matching every --expect-added regex,
when given), 1 otherwise. Prints a report per scenario and a summary."""

import argparse
import concurrent.futures as cf
import csv
import io
import json
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run(binary, scenario, out):
    subprocess.run([binary, "run", str(scenario), "-o", str(out), "--no-render"], cwd=ROOT,
                   check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def read_csv(path):
    rows = list(csv.reader(io.StringIO(path.read_text())))
    return rows[0], rows[1:]


def compare_state(old, new):
    """(problems, added) where added lists (column, after_column)."""
    ho, ro = read_csv(old)
    hn, rn = read_csv(new)
    problems = []
    if len(ro) != len(rn):
        problems.append(f"state.csv rows {len(ro)} -> {len(rn)}")
        return problems, []
    missing = [c for c in ho if c not in hn]
    if missing:
        problems.append(f"state.csv columns removed: {missing}")
    idx = {c: i for i, c in enumerate(hn)}
    for j, c in enumerate(ho):
        if c not in idx:
            continue
        k = idx[c]
        diff = [(a[j], b[k]) for a, b in zip(ro, rn) if a[j] != b[k]]
        if diff:
            try:
                big = max(abs(float(x) - float(y)) for x, y in diff)
                size = f", max |difference| {big:.3g}"
            except ValueError:
                size = ""
            problems.append(f"state.csv column {c}: {len(diff)} of {len(ro)} rows differ{size}")
    # Old columns keep their order in the new header.
    kept = [c for c in hn if c in ho]
    if kept != [c for c in ho if c in hn]:
        problems.append("state.csv: the old columns changed order")
    added = []
    prev = None  # the old column the new ones were inserted after
    for c in hn:
        if c in ho:
            prev = c
        else:
            added.append((c, prev))
    return problems, added


def summary_without_provenance(path):
    j = json.loads(path.read_text())
    j.pop("provenance", None)
    return j


def compare_scenario(old_dir, new_dir):
    problems, added = [], []
    for name in ("state.csv", "telemetry.csv", "captures.csv", "summary.json"):
        o, n = old_dir / name, new_dir / name
        if o.exists() != n.exists():
            problems.append(f"{name}: present in {'old' if o.exists() else 'new'} only")
            continue
        if not o.exists():
            continue
        if name == "state.csv":
            p, added = compare_state(o, n)
            problems += p
        elif name == "summary.json":
            a, b = summary_without_provenance(o), summary_without_provenance(n)
            if a != b:
                keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
                problems.append(f"summary.json keys differ: {keys}")
        elif o.read_bytes() != n.read_bytes():
            problems.append(f"{name} differs")
    return problems, added


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--expect-added", action="append", default=[],
                    help="regex every added column must match (several: any)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", help="keep the outputs in this folder")
    ap.add_argument("--no-run", action="store_true",
                    help="compare the outputs already in --keep (no runs)")
    a = ap.parse_args()
    tmp = pathlib.Path(a.keep) if a.keep else pathlib.Path(tempfile.mkdtemp())
    scenarios = sorted(ROOT.glob("scenarios/*.yaml"))
    with cf.ThreadPoolExecutor(a.jobs if not a.no_run else 1) as ex:
        if a.no_run:
            scenarios = [s for s in scenarios if (tmp / "new" / s.stem).exists()]
        else:
            list(ex.map(lambda job: run(*job),
                        [(b, s, tmp / tag / s.stem) for s in scenarios
                         for tag, b in (("old", a.old), ("new", a.new))]))
    ok = True
    all_added = set()
    for s in scenarios:
        problems, added = compare_scenario(tmp / "old" / s.stem, tmp / "new" / s.stem)
        for c, after in added:
            all_added.add(c)
            if a.expect_added and not any(re.fullmatch(p, c) for p in a.expect_added):
                problems.append(f"unexpected added column {c}")
        where = "; ".join(f"{', '.join(c for c, a2 in added if a2 == after)} inserted after {after}"
                          for after in dict.fromkeys(a2 for _, a2 in added)) or "none"
        print(f"{s.stem}: added state columns: {where}")
        for p in problems:
            print(f"  DIFFERS: {p}")
        ok &= not problems
    print(f"{len(scenarios)} scenarios; added columns: {len(all_added)}; "
          + ("the ONLY differences are the added columns" if ok else "OTHER DIFFERENCES (above)"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
