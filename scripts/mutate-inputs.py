#!/usr/bin/env python3
"""Mutated-input campaign: N seeded mutations of the shipped testbeds, scenarios, a captures CSV
and command-line flags, each run through one fssim command (model, dynamics, run, render,
calibrate). Counts what must never happen on bad input:

  crash        killed by a signal, or an exit code other than 0, 1, 2
  hang         not finished within --timeout seconds
  exit1        exit 1 (1 is for failures of a run, not for bad input), except a run that
               started and stopped (diverged: "marked incomplete" / "run stopped")
  written      files left in the output folder after exit 2 ("nothing written")
  line0        a message with ":0:" (a line number that is not one)
  mj_stdout    MuJoCo's "WARNING" on stdout, or a MUJOCO_LOG.TXT in the working folder

Usage: scripts/mutate-inputs.py [-n 300] [--seed 1] [--bin build/fssim] [--timeout 60]
                                [--keep DIR] (the failing inputs and their output, for triage)
Exit status 1 when any count is non-zero. Runs one command at a time (the machine is shared).
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TESTBEDS = ["models/fss_marsman_nominal.yaml", "models/fss_marsman_branching.yaml",
            "models/fss_marsman_two_arm.yaml"]
SCENARIOS = ["scenarios/joint_B.yaml", "scenarios/default.yaml", "scenarios/bearing_contact.yaml",
             "scenarios/all_joints.yaml", "scenarios/reactionless_travel.yaml",
             "scenarios/two_arm_mirror.yaml"]
# Values put in place of a YAML value or a CSV cell.
NASTY = ["-1", "0", "1e308", "-1e308", "1e-9", "nan", ".nan", "inf", "-.inf", "''", "[]", "{}",
         "[1, 2]", "{a: 1}", "95", "-95", "1e7", "null", "~", "yes", "'on'", "x" * 300,
         "\"t\\\"><default/>\"", "'..'", "'.'", "\"bad\\xff\"", "[[1]]", "0x10", "-0", "2147483648",
         "9223372036854775808", "1e-300", "'a b'", "\"\\t\"", "*anchor", "&a 1", "!!binary aGk="]
FLAG_VALUES = ["nan", "inf", "-inf", "1;2", "", "1e308", "-1", "0", "1,2,3,4,5,6,7,8,9",
               "0.1,0.2", "abc", "1e-9", "99999999999", ",", "1,,2"]


def mutate_text(rng, text):
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        if not lines:
            break
        i = rng.randrange(len(lines))
        op = rng.random()
        if op < 0.45 and ":" in lines[i]:  # replace a value
            key, _, _ = lines[i].partition(":")
            lines[i] = key + ": " + rng.choice(NASTY)
        elif op < 0.6:
            del lines[i]
        elif op < 0.7:
            lines.insert(i, lines[i])
        elif op < 0.8:  # a number scaled
            lines[i] = re.sub(r"-?\d+(\.\d+)?", lambda m: repr(float(m.group()) * rng.choice(
                [-1, 0, 10, 1e6, 1e-6, 1.0001])), lines[i], count=1)
        elif op < 0.9:  # indentation broken
            lines[i] = " " * rng.randint(0, 5) + lines[i].lstrip()
        else:  # a byte
            if lines[i]:
                j = rng.randrange(len(lines[i]))
                raw = rng.choice([0, 9, 34, 39, 91, 123, 0xDCFF, 0xDCE9])  # 0xDCxx: raw byte xx
                lines[i] = lines[i][:j] + chr(raw) + lines[i][j + 1:]
    return "\n".join(lines)


def mutate_csv(rng, text):
    rows = [r.split(",") for r in text.strip().split("\n")]
    for _ in range(rng.randint(1, 4)):
        r = rng.randrange(len(rows))
        op = rng.random()
        if op < 0.6 and rows[r]:
            rows[r][rng.randrange(len(rows[r]))] = rng.choice(NASTY + ["", "1e-308", "-1e308"])
        elif op < 0.75:
            if rows[r]:
                del rows[r][rng.randrange(len(rows[r]))]
        elif op < 0.9 and len(rows) > 2:
            del rows[r]
        else:
            rows.insert(r, list(rows[r]))
    return "\n".join(",".join(c) for c in rows) + "\n"


def captures_seed(bin_path, work):
    """A captures CSV from the kinematic campaign (run once, unmutated)."""
    out = os.path.join(work, "seed_campaign")
    subprocess.run([bin_path, "run", os.path.join(ROOT, "scenarios/calibration_campaign.yaml"),
                    "--no-render", "-o", out], cwd=work, env=env_of(), capture_output=True,
                   timeout=900, check=True)
    return open(os.path.join(out, "captures.csv"), encoding="utf-8").read()


def env_of():
    e = dict(os.environ)
    e["FSSIM_DATA_DIR"] = ROOT
    return e


def make_case(rng, k, work, captures_text):
    """One mutated input: (kind, argv, output folder)."""
    d = os.path.join(work, f"case{k:04d}")
    os.makedirs(d)
    out = os.path.join(d, "out")
    kind = rng.choice(["model", "dynamics", "run", "render", "calibrate", "flags"])
    def write(name, text):
        p = os.path.join(d, name)
        with open(p, "w", encoding="utf-8", errors="surrogateescape") as f:
            f.write(text)
        return p
    if kind in ("model", "dynamics"):
        tb = write("tb.yaml", mutate_text(rng, open(os.path.join(ROOT, rng.choice(TESTBEDS))).read()))
        if kind == "model":
            extra = rng.choice([[], ["--bearing", "contact"], ["--format", "urdf"]])
            return kind, ["model", tb, "-o", os.path.join(out, "m.xml")] + extra, out
        return kind, ["dynamics", tb, "-o", os.path.join(out, "d.json")], out
    if kind in ("run", "render"):
        sc = write("sc.yaml", mutate_text(rng, open(os.path.join(ROOT, rng.choice(SCENARIOS))).read()))
        if kind == "run":
            return kind, ["run", sc, "--max-duration", "0.3", "--no-render", "-o", out], out
        return kind, ["render", sc, "--still", rng.choice(["0.1", "0.2", "-1", "1e9"]),
                      "--size", rng.choice(["160x120", "162x121", "0x0", "64x48"]), "-o", out], out
    if kind == "calibrate":
        cap = write("captures.csv", mutate_csv(rng, captures_text))
        return kind, ["calibrate", "kinematic", cap, "--testbed", "models/fss_marsman_nominal.yaml",
                      "-o", os.path.join(out, "cal.yaml")], out
    # Flags: a shipped input with a mutated flag value.
    choice = rng.randrange(5)
    v = rng.choice(FLAG_VALUES)
    if choice == 0:
        return "flags", ["dynamics", "models/fss_marsman_nominal.yaml", rng.choice(
            ["--q", "--qdot", "--base"]), v, "-o", os.path.join(out, "d.json")], out
    if choice == 1:
        return "flags", ["run", "scenarios/joint_B.yaml", "--max-duration", v, "--no-render",
                         "-o", out], out
    if choice == 2:
        return "flags", ["model", "models/fss_marsman_nominal.yaml", "--timestep", v, "-o",
                         os.path.join(out, "m.xml")], out
    if choice == 3:
        return "flags", ["render", "scenarios/joint_B.yaml", "--still", v, "-o", out], out
    return "flags", ["render", "scenarios/joint_B.yaml", "--still", "0.1", "--size",
                     rng.choice(["1x1", "100000x2", "axb", "64x48x3", v]), "-o", out], out


def files_in(path):
    n = 0
    for _, _, fs in os.walk(path):
        n += len(fs)
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("-n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "fssim"))
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--keep", default="", help="folder for the failing cases")
    a = ap.parse_args()
    bin_path = os.path.abspath(a.bin)
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="fssim_mutate_")
    counts = {k: 0 for k in ["crash", "hang", "exit1", "written", "line0", "mj_stdout"]}
    exits = {0: 0, 1: 0, 2: 0}
    per_kind = {}
    failures = []
    t0 = time.time()
    try:
        captures_text = captures_seed(bin_path, work)
        for k in range(a.n):
            kind, argv, out = make_case(rng, k, work, captures_text)
            case_dir = os.path.dirname(out)
            per_kind[kind] = per_kind.get(kind, 0) + 1
            try:
                p = subprocess.run([bin_path] + argv, cwd=case_dir, env=env_of(),
                                   capture_output=True, timeout=a.timeout)
                code, so, se = p.returncode, p.stdout.decode("utf-8", "replace"), \
                    p.stderr.decode("utf-8", "replace")
            except subprocess.TimeoutExpired:
                code, so, se = None, "", ""
            found = []
            if code is None:
                found.append("hang")
            elif code < 0 or code not in (0, 1, 2):
                found.append("crash")
            else:
                exits[code] += 1
            if code == 1 and not re.search(r"marked incomplete|run stopped|diverged", se):
                found.append("exit1")
            if code == 2 and files_in(out) > 0:
                found.append("written")
            if re.search(r":0:", se + so):
                found.append("line0")
            if "WARNING" in so or os.path.exists(os.path.join(case_dir, "MUJOCO_LOG.TXT")):
                found.append("mj_stdout")
            for f in found:
                counts[f] += 1
            if found:
                failures.append((k, kind, found, argv, (se or so).strip().splitlines()[-3:]))
                if a.keep:
                    shutil.copytree(case_dir, os.path.join(a.keep, os.path.basename(case_dir)),
                                    dirs_exist_ok=True)
            shutil.rmtree(case_dir, ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"mutate-inputs: {a.n} inputs, seed {a.seed}, {time.time() - t0:.0f} s; per command "
          + ", ".join(f"{k} {v}" for k, v in sorted(per_kind.items())))
    print("exit codes: " + ", ".join(f"{k}: {v}" for k, v in exits.items()))
    print("findings: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for k, kind, found, argv, tail in failures:
        print(f"  case {k} ({kind}) {'/'.join(found)}: fssim {' '.join(argv[:2])} ... :: "
              + " | ".join(tail))
    return 1 if any(counts.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
