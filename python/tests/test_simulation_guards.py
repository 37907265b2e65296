"""fssim.Simulation refuses what would crash it or give wrong physics: a second thread's call while
one is inside a long call (SimulationBusyError), commands the link's decoder refuses on the wire,
step/advance/run/end_after arguments that cannot be done, wrong argument types (TypeError naming
the argument); Ctrl-C stops a long step; MuJoCo's warnings never reach the terminal."""

import math
import os
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import fssim
from conftest import SOURCE_DIR, model, scenario

TRIALS = 10  # collisions tried per reproduction (each a few tens of ms)


def bits(a):
    return np.asarray(a).view(np.uint64).tolist()


def test_reset_while_another_thread_steps_is_refused_not_a_crash():
    sim = fssim.Simulation(scenario("default.yaml"))
    ref = fssim.Simulation(scenario("default.yaml"))
    ref.step(200)
    refused = 0
    for _ in range(TRIALS):
        sim.reset()
        t = threading.Thread(target=sim.step, args=(200,))
        t.start()
        while t.is_alive():
            try:
                sim.reset()
            except fssim.SimulationBusyError as e:
                assert "Simulation.reset refused" in str(e) and "Simulation.step" in str(e)
                refused += 1
        t.join()
        if sim.step_index == 200:  # the last reset came before the thread's step(200)
            assert bits(sim.qpos) == bits(ref.qpos)
    assert refused > 0


def test_two_threads_stepping_one_simulation_never_mix():
    ref = fssim.Simulation(scenario("default.yaml"))
    expected = {0: bits(ref.qpos)}
    for k in (500, 1000):
        ref.step(500)
        expected[k] = bits(ref.qpos)
    sim = fssim.Simulation(scenario("default.yaml"))
    refusals = 0
    for _ in range(TRIALS):
        sim.reset()
        gate = threading.Barrier(2)
        errors = []

        def work():
            gate.wait()
            try:
                sim.step(500)
            except fssim.SimulationBusyError:
                errors.append(1)

        threads = [threading.Thread(target=work) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        # Each call either ran whole or was refused: the state is that of 500 or 1000 steps.
        assert sim.step_index == 1000 - 500 * len(errors)
        assert bits(sim.qpos) == expected[sim.step_index]
        refusals += len(errors)
    assert refusals <= TRIALS


# Every call that reads or changes the state, with arguments that are valid when it is free.
CALLS = {
    "step()": lambda s: s.step(),
    "step(n)": lambda s: s.step(1),
    "advance": lambda s: s.advance(0.001),
    "advance_to": lambda s: s.advance_to(1e-3),
    "update_devices": lambda s: s.update_devices(),
    "integrate": lambda s: s.integrate(),
    "reset": lambda s: s.reset(),
    "end_after": lambda s: s.end_after(10**9),
    "send_velocity_command": lambda s: s.send_velocity_command("B", 0.1),
    "capture_mocap": lambda s: s.capture_mocap(),
    "run": lambda s: s.run(max_duration=0.01),
    "repr": repr,
}
for _name in ("base", "q", "qdot", "qpos", "qvel", "output_torques", "torque_readings",
              "emitted_telemetry", "received_telemetry", "heard_positions", "momentum",
              "center_of_mass", "time", "step_index", "total_steps", "finished", "diverged",
              "error"):
    CALLS[_name] = (lambda n: lambda s: getattr(s, n))(_name)


def test_every_call_is_refused_while_another_thread_is_inside_step():
    sim = fssim.Simulation.from_testbed(model("fss_marsman_nominal.yaml"))
    t0 = time.perf_counter()
    sim.step(200)
    per_step = (time.perf_counter() - t0) / 200
    n = max(2000, int(0.5 / per_step))  # about 0.5 s of stepping
    ref = fssim.Simulation.from_testbed(model("fss_marsman_nominal.yaml"))
    ref.step(200 + n)
    t = threading.Thread(target=sim.step, args=(n,))
    t.start()
    deadline = time.monotonic() + 5.0
    while True:  # until the thread is inside step(n)
        try:
            sim.time
        except fssim.SimulationBusyError:
            break
        assert time.monotonic() < deadline
    for name, call in CALLS.items():
        with pytest.raises(fssim.SimulationBusyError):
            call(sim)
        assert t.is_alive(), f"step(n) ended before the check of {name}: make n larger"
    # What never changes may be read meanwhile.
    assert sim.num_links == 4 and sim.link_names[1] == "B" and sim.timestep == 0.001
    t.join()
    # None of the refused calls touched the state.
    assert sim.step_index == 200 + n
    assert bits(sim.qpos) == bits(ref.qpos)
    for call in CALLS.values():  # ... and each works again once the simulation is free
        call(sim)


def test_velocity_commands_the_wire_refuses_are_refused():
    sim = fssim.Simulation.from_testbed(model("fss_marsman_nominal.yaml"))
    tb = sim.testbed
    servo_limit = (2**31 - 1) * 0.1 / 624339.0  # the driver's 32-bit velocity register [rad/s]
    assert 343.9 < servo_limit < 344.0
    for v in (math.nan, math.inf, -math.inf, 1e308, 344.0, -344.0):
        with pytest.raises(ValueError, match="rad_per_s") as e:
            sim.send_velocity_command("B", v)
        assert "decoder refuses" in str(e.value)
    sim.send_velocity_command("B", 0.2)  # a real command still goes through
    sim.advance(0.2)
    assert not sim.diverged and sim.q[1] > 0.0
    assert tb.name


def test_arguments_that_cannot_be_done_raise():
    sim = fssim.Simulation(scenario("default.yaml"))
    with pytest.raises(ValueError, match="n = -1"):
        sim.step(-1)
    for bad in (math.nan, math.inf, -1.0):
        with pytest.raises(ValueError, match="seconds"):
            sim.advance(bad)
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match="advance_to: t"):
            sim.advance_to(bad)
    for kw in ({"max_duration": -1.0}, {"max_duration": math.nan}, {"state_every": -1}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            sim.run(**kw)
    assert sim.step_index == 0  # nothing ran
    sim.step(500)
    with pytest.raises(ValueError, match="steps = 100 is before the current step 500"):
        sim.end_after(100)
    assert sim.total_steps == 20000
    sim.end_after(510)
    assert sim.step(20) == 10 and sim.finished
    with pytest.raises(RuntimeError, match="ended"):
        sim.step(5)
    with pytest.raises(RuntimeError, match="ended"):
        sim.advance(0.1)
    assert sim.step(0) == 0 and sim.advance(0.0) == 0


def diverging_simulation():
    # A NaN initial angle: MuJoCo warns at the first step (NaN joint acceleration).
    return fssim.Simulation.from_testbed(model("fss_marsman_nominal.yaml"),
                                         q_initial=[0.0, math.nan, 0.0, 0.0])


def test_stepping_a_diverged_simulation_raises():
    sim = diverging_simulation()
    with pytest.raises(RuntimeError, match="diverged"):
        sim.step(5)
    assert sim.diverged and sim.step_index == 1
    for call in (lambda: sim.step(5), sim.step, lambda: sim.advance(1.0),
                 lambda: sim.advance_to(2.0)):
        with pytest.raises(RuntimeError, match="diverged"):
            call()
    assert sim.step_index == 1


def test_wrong_types_raise_type_errors_naming_the_argument():
    tb = fssim.load_testbed(model("fss_marsman_nominal.yaml"))
    sim = fssim.Simulation.from_testbed(tb)
    cases = [
        (lambda: fssim.Simulation(123), "scenario: expected an fssim.Scenario or a path, got int"),
        (lambda: fssim.Simulation.from_testbed(1.5), "testbed: expected an fssim.Testbed"),
        (lambda: fssim.Simulation.from_testbed(tb, q_initial="abc"), "q_initial: expected"),
        (lambda: sim.send_velocity_command(1.5, 0.1), "link: expected a link name"),
        (lambda: sim.send_velocity_command([1], 0.1), "link: expected a link name"),
        (lambda: sim.send_velocity_command("B", "fast"), "rad_per_s"),
        (lambda: sim.step("10"), "n: int"),
        (lambda: tb.with_link(None, mass=1.0), "link: expected a link name"),
        (lambda: fssim.compare(42), "scenario: expected"),
        (lambda: fssim.calibrate_kinematic(42, tb), "captures: expected"),
        (lambda: sim.render(64, 48, camera=7), "camera: expected"),
    ]
    for call, text in cases:
        with pytest.raises(TypeError) as e:
            call()
        assert text in str(e.value), (text, str(e.value))
        assert "Unable to cast" not in str(e.value)


def run_python(code, cwd, timeout):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in
                                        env.get("PYTHONPATH", "").split(os.pathsep) if p)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_ctrl_c_stops_a_long_step_and_advance_inf_is_refused(tmp_path):
    code = f"""
        import math, os, signal, threading, time, fssim
        sim = fssim.Simulation.from_testbed({model("fss_marsman_nominal.yaml")!r})
        try:
            sim.advance(math.inf)
        except ValueError as e:
            print("refused:", e)
        threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        try:
            sim.step(10**12)
        except KeyboardInterrupt:
            print("interrupted after", sim.step_index, "steps in", time.monotonic() - t0, "s")
    """
    p = run_python(code, tmp_path, timeout=30)
    assert p.returncode == 0, p.stderr
    assert "refused: advance: seconds = inf is not finite" in p.stdout
    words = p.stdout.split("interrupted after")[1].split()
    assert int(words[0]) > 0 and float(words[3]) < 5.0, p.stdout


def test_mujoco_warnings_are_not_printed(tmp_path):
    code = f"""
        import math, fssim
        sim = fssim.Simulation.from_testbed({model("fss_marsman_nominal.yaml")!r},
                                            q_initial=[0.0, math.nan, 0.0, 0.0])
        try:
            sim.step()
        except RuntimeError as e:
            print("raised:", e)
    """
    p = run_python(code, tmp_path, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "raised:" in p.stdout and "MuJoCo warning" in p.stdout
    assert "WARNING" not in p.stdout and "WARNING" not in p.stderr, (p.stdout, p.stderr)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert SOURCE_DIR.exists()
