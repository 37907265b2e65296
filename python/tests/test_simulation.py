"""fssim.Simulation over the step API: stepping, commands, reads as copies that a later step
does not change, telemetry datagrams as the links send them, momentum, determinism, errors."""

import struct
import threading
import time

import numpy as np
import pytest

import fssim
from conftest import model, scenario

EPS = np.finfo(float).eps


def test_open_step_and_time():
    sim = fssim.Simulation(scenario("default.yaml"))
    assert sim.time == 0.0 and sim.step_index == 0 and sim.runs_plan
    assert sim.total_steps == 20000 and sim.timestep == 0.001
    sim.step()
    assert sim.step_index == 1 and sim.time == 0.001
    sim.step(99)
    assert sim.step_index == 100
    assert sim.advance_to(0.5) == 400 and sim.time == 0.5
    assert sim.advance(0.25) == 250 and sim.step_index == 750


READS = {"q": "q", "qdot": "qdot", "qpos": "qpos", "qvel": "qvel", "tau": "output_torques",
         "torque_readings": "torque_readings", "momentum": "momentum", "com": "center_of_mass",
         "heard": "heard_positions"}


def getattr_read(sim, name):
    return getattr(sim, READS[name])


def test_reads_are_copies_a_later_step_does_not_change():
    sim = fssim.Simulation(scenario("default.yaml"))
    sim.advance_to(1.0)  # joint A is moving
    reads = {k: getattr_read(sim, k) for k in READS}
    base = sim.base
    snapshot = {k: v.copy() for k, v in reads.items()}
    base_p, base_w = base.p_I_B.copy(), base.omega_I.copy()
    sim.step(50)
    for k, v in reads.items():
        assert np.array_equal(v, snapshot[k]), k
    # Each read is a fresh array: two reads of the same quantity share no memory.
    for name in reads:
        assert not np.shares_memory(getattr_read(sim, name), getattr_read(sim, name)), name
    assert np.array_equal(base.p_I_B, base_p) and np.array_equal(base.omega_I, base_w)
    # ... while the simulation did move on.
    assert not np.array_equal(sim.q, snapshot["q"])
    assert sim.base.p_I_B[0] != base_p[0]
    # A BaseState is a snapshot: its arrays are read-only views of it.
    assert not base.p_I_B.flags.writeable
    a, b = base.p_I_B, base.p_I_B
    assert a is not b and np.shares_memory(a, b)


def test_velocity_command_moves_the_link_at_the_next_firmware_tick():
    sim = fssim.Simulation.from_testbed(model("fss_marsman_nominal.yaml"))
    assert sim.total_steps == -1 and not sim.runs_plan
    sim.send_velocity_command("B", 0.2)
    sim.advance(2.0)
    assert sim.q[1] > 0.2  # about 0.4 rad after the servo's rise
    assert abs(sim.q[0]) < 0.05 and abs(sim.q[2]) < 0.05
    with pytest.raises(IndexError):
        sim.send_velocity_command(9, 0.1)
    with pytest.raises(KeyError):
        sim.send_velocity_command("Z", 0.1)


def test_telemetry_datagrams_are_the_links_bytes():
    sim = fssim.Simulation(scenario("default.yaml"))
    emitted, received = [], []
    for _ in range(1500):
        sim.step()
        emitted += sim.emitted_telemetry
        received += sim.received_telemetry
    assert emitted and received
    for link, t_sent, data in emitted:
        assert isinstance(data, bytes) and len(data) == 16
        p, v, tq, chk = struct.unpack("<4f", data)
        # The link's float32 checksum: 100 - (T*100 + P*100 + V*100).
        f, h = np.float32, np.float32(100)
        assert f(chk) == h - (f(tq) * h + f(p) * h + f(v) * h)
    sent = {(l, t): struct.unpack("<4f", d) for l, t, d in emitted}
    for link, t_sent, t_recv, *values in received:
        assert t_recv >= t_sent
        assert tuple(values) == sent[(link, t_sent)]


def test_momentum_is_conserved_on_ideal_bearings():
    sim = fssim.Simulation(scenario("default.yaml"))
    worst = 0.0
    while sim.time < 5.0:
        sim.step(100)
        P, L = sim.momentum[:3], sim.momentum[3:]
        worst = max(worst, abs(P[0]), abs(P[1]), abs(L[2]))
    assert worst < 1e-11  # the README's figure for the default run


def test_mocap_capture():
    sim = fssim.Simulation(scenario("default.yaml"))
    sim.advance(0.1)
    c = sim.capture_mocap()
    assert c["base"].shape == (3,) and c["ee"].shape == (1, 3) and c["ee_names"] == ["D"]
    assert abs(c["base"][0]) < 0.01  # the marker near the table centre


def test_reset_is_deterministic_bit_for_bit():
    sim = fssim.Simulation(scenario("default.yaml"))
    sim.advance_to(2.0)
    first = (sim.qpos, sim.qvel, sim.torque_readings)
    sim.reset()
    assert sim.step_index == 0
    sim.advance_to(2.0)
    for a, b in zip(first, (sim.qpos, sim.qvel, sim.torque_readings)):
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64))


def test_end_of_scenario():
    sim = fssim.Simulation(scenario("default.yaml"))
    sim.end_after(10)
    sim.step(100)
    assert sim.finished and sim.step_index == 10
    with pytest.raises(RuntimeError, match="ended"):
        sim.integrate()


def test_bad_scenario_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ntestbed: models/fss_marsman_nominal.yaml\nduration: 1\n"
                   "timestpe: 0.001\n")
    with pytest.raises(fssim.InputError) as e:
        fssim.Simulation(str(bad))
    assert e.value.file == str(bad) and e.value.line == 4 and e.value.key == "timestpe"
    assert "did you mean 'timestep'" in str(e.value)


def test_long_calls_release_the_gil():
    sim = fssim.Simulation(scenario("default.yaml"))
    started = threading.Event()

    def work():
        started.set()
        sim.advance_to(20.0)

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    count, t0 = 0, time.perf_counter()
    while t.is_alive():
        count += 1
    wall = time.perf_counter() - t0
    t.join()
    assert sim.finished
    # The main thread ran all along (it would wait for the whole call if the GIL were held).
    assert wall > 0.02 and count > 1000, (count, wall)


def test_help_reads_well():
    doc = fssim.Simulation.__doc__
    assert "update_devices" in doc and "copies" in doc
    assert "firmware" in fssim.Simulation.send_velocity_command.__doc__


def _control_section(path):
    """The scenario's control: section as YAML data ({} without one)."""
    import yaml
    return yaml.safe_load(open(path)).get("control") or {}


def test_a_command_to_a_loop_owned_link_is_refused_in_every_shipped_closed_loop():
    # Every shipped scenario with closed loops, opened without its plan: the loops still run, a
    # command to a link one of them commands raises ValueError naming the link, any other link
    # takes it. Which links a loop owns is read back from the refusal (the scenario file does
    # not list the end-effector loop's links), and an end-effector or joint loop owns some.
    import glob, os
    paths = sorted(glob.glob(os.path.join(os.path.dirname(scenario("default.yaml")), "*.yaml")))
    checked = 0
    for path in paths:
        if "control:" not in open(path).read():
            continue
        sim = fssim.Simulation(path, run_plan=False)
        ctl = _control_section(path)
        owned = []
        for i, name in enumerate(sim.link_names):
            try:
                sim.send_velocity_command(name, 0.01)
            except ValueError as e:
                assert name in str(e) and "closed loop" in str(e), str(e)
                owned.append(name)
        jt = (ctl.get("joint_tracking") or {}).get("links") or []
        assert set(jt) <= set(owned), (path, jt, owned)
        if "end_effector" in ctl or "joint_tracking" in ctl:
            assert owned, path
        else:
            assert not owned, path  # station keeping commands thrusters only
        checked += 1
    assert checked >= 3
