#!/usr/bin/env python3
"""Monte Carlo over link mass: how much the base drift of a scenario depends on the links'
masses.

Each sample draws every link's mass from a normal distribution around its nominal value
(relative sigma --sigma, inertia scaled with it: the same shape, uniform density), runs the
scenario on that testbed in memory and keeps the base drift from its summary. Prints the
nominal drift and the spread over the samples.

    PYTHONPATH=build/python python3 examples/python/mass_monte_carlo.py --samples 20
"""

import argparse

import numpy as np

import fssim


def drift(scenario, duration):
    """Base drift (x, y [m], yaw [rad]) of one run of `scenario`."""
    run = fssim.run(scenario, max_duration=duration, state_every=100)
    d = run.summary["base"]["drift"]
    return np.array([d["x"], d["y"], d["yaw"]])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="scenarios/default.yaml")
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--sigma", type=float, default=0.05, help="relative mass sigma")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=0.0, help="shorten each run [s]")
    args = ap.parse_args()

    scenario = fssim.load_scenario(args.scenario)
    nominal = scenario.testbed
    rng = np.random.default_rng(args.seed)
    samples = []
    for k in range(args.samples):
        tb = nominal
        for link in nominal.links:
            f = 1.0 + args.sigma * rng.standard_normal()
            tb = tb.with_link(link.name, mass=f * link.mass, inertia=f * link.inertia)
        samples.append(drift(scenario.with_testbed(tb), args.duration))
        print(f"  sample {k + 1:3d}: link masses {[round(L.mass, 4) for L in tb.links]} kg")
    samples = np.array(samples)
    ref = drift(scenario, args.duration)
    mm, deg = 1e3, 180.0 / np.pi
    print(f"{scenario.name}, {args.samples} samples, link masses +-{100 * args.sigma:g} % (1 sigma):")
    for i, (name, unit, scale) in enumerate((("x", "mm", mm), ("y", "mm", mm),
                                             ("yaw", "deg", deg))):
        print(f"  base drift {name:3s}: nominal {ref[i] * scale:+.4f} {unit}, "
              f"mean {samples[:, i].mean() * scale:+.4f}, std {samples[:, i].std(ddof=1) * scale:.4f}")


if __name__ == "__main__":
    main()
