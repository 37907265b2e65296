"""fssim from Python: the digital twin of the NPS Floating Spacecraft Simulator (FSS).

An air-bearing base on a granite table (x, y, yaw) carrying arms of MARSMAN links, simulated
in MuJoCo through emulated devices (servo loops, 10 Hz firmware, UDP telemetry, torque
sensors, motion capture), beside an analytic floating-base model. The same library as the
``fssim`` command, with numpy arrays instead of files. Guide: docs/PYTHON.md; conventions
(frames, ordering, units): docs/NOTATION.md.

Quick start::

    import fssim
    tb = fssim.load_testbed("models/fss_marsman_nominal.yaml")
    st = tb.dynamics(q=[0.1, 0.2, 0.3, 0.4], qdot=[0, 0.1, 0, 0])   # H0, H0m, Hm, C, ...
    run = fssim.run("scenarios/default.yaml")                       # whole scenario, in memory
    x, y = run.column("base_x"), run.column("base_y")
    sim = fssim.Simulation("scenarios/default.yaml", run_plan=False) # step it yourself
    sim.send_velocity_command("B", 0.2); sim.advance(1.0); print(sim.q, sim.base.yaw)

Shipped files (models/, scenarios/) are found from any folder: a relative path that does
not exist from the current folder is looked up in ``data_dirs()`` ($FSSIM_DATA_DIR, the
installed package's own copy, or the source tree above a build tree).

Errors: bad input raises ``InputError`` (a ValueError) with ``.file``, ``.line``, ``.key`` and
the message the command prints; other failures raise ValueError/IndexError/RuntimeError with
the C++ message. Long calls (runs, steps in bulk, calibrations, renders) release the GIL.
"""

from ._fssim import (  # noqa: F401  (the public API)
    AnalyticState,
    BaseState,
    Comparison,
    InputError,
    Link,
    RunResult,
    Scenario,
    Simulation,
    SimulationBusyError,
    Testbed,
    UndeterminedError,
    __version__,
    calibrate_design,
    calibrate_dynamic,
    calibrate_kinematic,
    compare,
    data_dirs,
    data_file,
    default_scenario,
    provenance,
    reactionless,
)
from . import _fssim

__all__ = [
    "AnalyticState", "BaseState", "Comparison", "InputError", "Link", "RunResult", "Scenario",
    "Simulation", "SimulationBusyError", "Testbed", "UndeterminedError", "calibrate_design",
    "calibrate_dynamic", "calibrate_kinematic", "compare", "data_dirs", "data_file", "default_scenario", "dynamics",
    "load_scenario", "load_testbed", "provenance", "reactionless", "run",
]


def load_testbed(path):
    """Loads and validates a testbed file (models/*.yaml) into an ``fssim.Testbed``.

    A relative path not found from the current folder is looked up in the data folders.
    Raises ``fssim.InputError`` (file, line, key) for a bad file.
    """
    return Testbed(data_file(path))


def load_scenario(path):
    """Loads and validates a scenario file (scenarios/*.yaml) into an ``fssim.Scenario``."""
    return Scenario(path)


def dynamics(testbed, q=None, qdot=None, base=None, bearing=None, base_twist=None):
    """The analytic model at one state, as ``fssim dynamics`` computes it.

    testbed: an ``fssim.Testbed`` or a testbed path. q, qdot: joint positions and rates (n,)
    (default zeros); base: x, y, yaw or x, y, z, qw, qx, qy, qz (default 0, 0, 0); bearing:
    'ideal' | 'contact' | 'free' (default: the file's); base_twist: t0 = [omega_0; rdot_0] in I
    (default: the twist of zero momentum). Returns an ``fssim.AnalyticState`` whose H0, H0m,
    Hm, C, momentum, base_twist_from_momentum, com, ... are numpy arrays equal to the numbers
    of ``fssim dynamics`` at the same state.
    """
    if not isinstance(testbed, Testbed):
        testbed = load_testbed(testbed)
    return testbed.dynamics(q=q, qdot=qdot, base=base, bearing=bearing, base_twist=base_twist)


def run(scenario=None, *, output=None, render=True, max_duration=0.0, state_every=0,
        progress=False):
    """Runs a whole scenario (default: ``default_scenario()``) and returns an ``fssim.RunResult``.

    scenario: a path or an ``fssim.Scenario``. Without ``output`` nothing is written: the
    state, telemetry, captures and summary are in the result as numpy arrays and dicts. With
    ``output`` (a folder) the run writes the files of ``fssim run -o output`` byte for byte:
    state.csv, telemetry.csv, captures.csv, summary.json and, with ``render`` (``fssim run``'s
    default; ``render=False`` is ``--no-render``), the scenario's render requests.
    max_duration > 0 shortens the run [s]; state_every > 0 overrides the scenario's row stride.
    A diverging run is returned with ``complete == False`` and ``error`` set (files kept).
    """
    if output is not None:
        _fssim._check_output_folder(output, "output")  # before the run, as `fssim run -o`
    sim = Simulation(default_scenario() if scenario is None else scenario)
    result = sim.run(max_duration=max_duration, state_every=state_every, progress=progress)
    if output is not None:
        result.write(output, render=render, progress=progress)
    return result


def _run_to_dict(self):
    """Everything the run recorded: {"state": {column: array}, "telemetry": {column: array},
    "captures": {column: array or list}, "summary": dict} (the four output files' contents)."""
    return {"state": self.state_dict(), "telemetry": self.telemetry, "captures": self.captures,
            "summary": self.summary}


RunResult.to_dict = _run_to_dict
