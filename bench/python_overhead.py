#!/usr/bin/env python3
"""Overhead of the Python module, each figure beside its C++ reference in the same run.

1. step(): a Python loop of N Simulation.step() calls against the module's C++ loop of the same
   N steps (fssim._fssim._bench_cxx_steps: Simulation::step() in a C++ for loop), on the same
   simulation reset before each repetition. Target: at most 2 us more per step.
2. A whole scenario: fssim.run(scenario, output=DIR, render=False) in this process against the
   `fssim run SCENARIO -o DIR --no-render` command (a process), both writing the same files;
   and a Python script doing the same (interpreter start and import included) against it.
   Target: within 5 %.

Repetitions are interleaved in a seeded random order and medians are compared (the machine is
shared: single runs move by +-20 %); the load average is printed with the figures.

    PYTHONPATH=build/python python3 bench/python_overhead.py [--reps 9] [--fssim build/fssim]
"""

import argparse
import os
import pathlib
import random
import statistics
import subprocess
import sys
import tempfile
import time

import fssim
from fssim import _fssim

ROOT = pathlib.Path(__file__).resolve().parents[1]


def python_steps(sim, n):
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step()
    return time.perf_counter() - t0


def cxx_steps(sim, n):
    t0 = time.perf_counter()
    _fssim._bench_cxx_steps(sim, n)
    return time.perf_counter() - t0


def bench_steps(scenario, n, reps, rng):
    sim = fssim.Simulation(scenario)
    n = min(n, sim.total_steps)
    times = {"python": [], "cxx": []}
    jobs = [k for k in times for _ in range(reps)]
    rng.shuffle(jobs)
    for k in jobs:
        sim.reset()
        times[k].append((python_steps if k == "python" else cxx_steps)(sim, n) / n)
    return n, {k: statistics.median(v) for k, v in times.items()}


def bench_scenario(scenario, fssim_bin, reps, rng, work):
    def in_process():
        t0 = time.perf_counter()
        fssim.run(scenario, output=work / "py", render=False)
        return time.perf_counter() - t0

    def script():
        code = f"import fssim; fssim.run({str(scenario)!r}, output={str(work / 'pys')!r}, render=False)"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        return time.perf_counter() - t0

    def command():
        t0 = time.perf_counter()
        subprocess.run([fssim_bin, "run", str(scenario), "-o", str(work / "cli"), "--no-render"],
                       check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - t0

    runs = {"python": in_process, "script": script, "cli": command}
    times = {k: [] for k in runs}
    jobs = [k for k in runs for _ in range(reps)]
    rng.shuffle(jobs)
    for k in jobs:
        times[k].append(runs[k]())
    for name in ("state.csv", "telemetry.csv", "captures.csv", "summary.json"):
        same = (work / "py" / name).read_bytes() == (work / "cli" / name).read_bytes()
        assert same, f"{name} differs between Python and the command"
    return {k: statistics.median(v) for k, v in times.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "default.yaml"))
    ap.add_argument("--steps", type=int, default=20000, help="steps per step() repetition")
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fssim", default=os.environ.get("FSSIM_BINARY", str(ROOT / "build" / "fssim")))
    args = ap.parse_args()
    rng = random.Random(args.seed)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    n, st = bench_steps(args.scenario, args.steps, args.reps, rng)
    d = (st["python"] - st["cxx"]) * 1e6
    print(f"step(), {n} steps x {args.reps} reps, medians per step:")
    print(f"  Python loop of sim.step()   {st['python'] * 1e6:8.3f} us")
    print(f"  C++ loop of step() (module) {st['cxx'] * 1e6:8.3f} us")
    print(f"  overhead {d:+.3f} us per step (ratio {st['python'] / st['cxx']:.3f}; "
          f"target <= 2 us: {'met' if d <= 2.0 else 'NOT met'})")

    with tempfile.TemporaryDirectory(prefix="fssim_pybench_") as tmp:
        sc = bench_scenario(args.scenario, args.fssim, args.reps, rng, pathlib.Path(tmp))
    print(f"whole scenario ({pathlib.Path(args.scenario).name}, files written, no render), "
          f"{args.reps} reps, medians:")
    print(f"  fssim.run() in Python       {sc['python'] * 1e3:8.1f} ms")
    print(f"  python3 -c 'fssim.run()'    {sc['script'] * 1e3:8.1f} ms (interpreter + import)")
    print(f"  fssim run (the command)     {sc['cli'] * 1e3:8.1f} ms (process)")
    for k in ("python", "script"):
        r = sc[k] / sc["cli"]
        print(f"  {k:6s}/command {r:.3f} ({100 * (r - 1):+.1f} %; target within 5 %: "
              f"{'met' if r <= 1.05 else 'NOT met'})")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
