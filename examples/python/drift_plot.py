#!/usr/bin/env python3
"""Base drift of the default scenario, plotted into a PNG.

Each joint of the arm moves out to 30 deg and back in turn (scenarios/default.yaml). Total
momentum stays zero all along, yet the base ends the loop displaced and turned: the system is
non-holonomic. This runs the scenario in memory (nothing else is written) and plots the base's
x, y, yaw and the joint angles over time.

    PYTHONPATH=build/python python3 examples/python/drift_plot.py -o drift.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fssim  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="drift.png", help="PNG to write")
    ap.add_argument("--scenario", default="scenarios/default.yaml", help="scenario to run")
    args = ap.parse_args()

    run = fssim.run(args.scenario)  # the state, telemetry and captures, as numpy arrays
    t = run.column("t")
    x = (run.column("base_x") - run.column("base_x")[0]) * 1e3  # [mm]
    y = (run.column("base_y") - run.column("base_y")[0]) * 1e3
    yaw = np.degrees(run.column("base_yaw") - run.column("base_yaw")[0])

    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 7), constrained_layout=True)
    ax[0].plot(t, x, label="x")
    ax[0].plot(t, y, label="y")
    ax[0].set_ylabel("base position [mm]")
    ax[0].legend()
    ax[1].plot(t, yaw, color="C2")
    ax[1].set_ylabel("base yaw [deg]")
    for name in run.link_names:
        ax[2].plot(t, np.degrees(run.column("q_" + name)), label=name)
    ax[2].set_ylabel("joint angle [deg]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(ncol=len(run.link_names))
    fig.suptitle(f"{run.scenario.name}: base drift at zero momentum")
    fig.savefig(args.output, dpi=100)
    print(f"base drift after {run.t_end:g} s: x {x[-1]:+.3f} mm, y {y[-1]:+.3f} mm, "
          f"yaw {yaw[-1]:+.4f} deg (plot: {args.output})")


if __name__ == "__main__":
    main()
