"""A scenario run from Python gives the arrays of the files `fssim run` writes (same scenario,
same seed), to the last bit; with output=... it writes the same bytes; finished runs are
read-only views."""

import csv
import io
import json
import time

import numpy as np
import pytest

import fssim
from conftest import scenario

SCENARIO = scenario("default.yaml")


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def read_csv(path):
    rows = list(csv.reader(io.StringIO(path.read_text())))
    return rows[0], rows[1:]


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_run")
    cli("run", SCENARIO, "-o", out)  # with the scenario's render request
    return out


@pytest.fixture(scope="module")
def py_run():
    return fssim.run(SCENARIO)  # in memory: nothing written


def test_state_equals_state_csv(cli_run, py_run):
    header, rows = read_csv(cli_run / "state.csv")
    assert header == py_run.state_columns
    ref = np.array([[float(x) for x in r] for r in rows])
    assert py_run.state.shape == ref.shape == (2001, len(header))
    assert np.array_equal(bits(py_run.state), bits(ref))
    cols = py_run.state_dict()
    for j, name in enumerate(header):
        assert np.array_equal(bits(cols[name]), bits(ref[:, j])), name


def test_telemetry_equals_telemetry_csv(cli_run, py_run):
    header, rows = read_csv(cli_run / "telemetry.csv")
    tm = py_run.telemetry
    assert header == list(tm)
    assert len(rows) == len(tm["t"]) > 0
    names = py_run.link_names
    assert np.array_equal(bits(tm["t"]), bits([float(r[0]) for r in rows]))
    assert [names[i] for i in tm["link"]] == [r[1] for r in rows]
    for j, key in enumerate(("position", "velocity", "torque", "checksum"), start=2):
        assert tm[key].dtype == np.float32  # as sent on the wire
        assert np.array_equal(tm[key], np.array([float(r[j]) for r in rows], dtype=np.float32))
    assert np.array_equal(tm["accepted"], [r[6] == "1" for r in rows])
    t_recv = [float(r[7]) if r[7] else -1.0 for r in rows]
    assert np.array_equal(bits(tm["t_received"]), bits(t_recv))


def test_captures_equal_captures_csv(cli_run, py_run):
    header, rows = read_csv(cli_run / "captures.csv")
    caps = py_run.captures
    assert header == list(caps)
    assert caps["label"] == [r[1] for r in rows]
    assert np.array_equal(caps["at_rest"], [r[2] == "1" for r in rows])
    for j, name in enumerate(header):
        if name in ("label", "at_rest"):
            continue
        assert np.array_equal(bits(caps[name]), bits([float(r[j]) for r in rows])), name


def test_summary_equals_summary_json(cli_run, py_run):
    assert py_run.summary == json.loads((cli_run / "summary.json").read_text())
    assert py_run.complete and py_run.t_end == 20.0 and py_run.steps == 20000
    d = py_run.to_dict()
    assert set(d) == {"state", "telemetry", "captures", "summary"}


def test_provenance_is_the_commands(cli):
    # The module and the command are one version on one MuJoCo (`fssim --version`); the git
    # revision is each target's last link, so it is not compared (rebuilding only one of them
    # after a commit is legitimate).
    p = fssim.provenance()
    assert p["fssim_version"] == fssim.__version__
    text = cli("--version").stdout.decode()
    assert text.startswith(f"fssim {p['fssim_version']} (git ")
    assert text.rstrip().endswith(f"MuJoCo {p['mujoco_version']}") and p["git_revision"]


def test_texts_are_the_files_bytes(cli_run, py_run):
    for name, text in (("state.csv", py_run.state_csv()), ("telemetry.csv", py_run.telemetry_csv()),
                       ("captures.csv", py_run.captures_csv()),
                       ("summary.json", py_run.summary_json())):
        assert text.encode() == (cli_run / name).read_bytes(), name


def test_output_writes_the_same_files(cli_run, tmp_path):
    run = fssim.run(SCENARIO, output=tmp_path)
    names = sorted(p.name for p in cli_run.iterdir())
    assert names == sorted(p.name for p in tmp_path.iterdir())
    assert "top_t20.000.png" in names
    for name in names:
        assert (tmp_path / name).read_bytes() == (cli_run / name).read_bytes(), name
    assert sorted(map(str, run.files)) == sorted(str(tmp_path / n) for n in names)


def test_no_render_and_max_duration(cli, tmp_path):
    cli("run", SCENARIO, "-o", tmp_path / "cli", "--no-render", "--max-duration", "1.5")
    fssim.run(SCENARIO, output=tmp_path / "py", render=False, max_duration=1.5)
    for name in ("state.csv", "telemetry.csv", "captures.csv", "summary.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert not list((tmp_path / "py").glob("*.png"))


def test_same_seed_same_numbers_other_seed_other_noise():
    campaign = fssim.load_scenario(scenario("calibration_campaign_kinematic.yaml"))  # VICON noise
    a, b = (fssim.run(campaign, max_duration=20.0) for _ in range(2))
    c = fssim.run(campaign.with_seed(campaign.seed + 1), max_duration=20.0)
    assert a.captures_csv() == b.captures_csv()
    assert not np.array_equal(a.captures["base_x"], c.captures["base_x"])


def test_finished_run_arrays_are_read_only_views(py_run):
    state = py_run.state
    assert not state.flags.writeable
    with pytest.raises(ValueError):
        state[0, 0] = 1.0
    t = py_run.column("t")
    assert np.shares_memory(state, t) and np.shares_memory(state, py_run.state)
    assert np.array_equal(t, state[:, 0])
    assert np.may_share_memory(py_run.telemetry["t"], py_run.telemetry["position"])  # one log
    with pytest.raises(IndexError):
        py_run.column("no_such_column")


def test_views_keep_the_run_alive():
    state = fssim.run(SCENARIO, max_duration=0.2).state
    import gc
    gc.collect()
    assert state.shape[0] == 21 and state[-1, 0] == pytest.approx(0.2, abs=1e-12)


def test_simulation_run_is_fssim_run(py_run):
    sim = fssim.Simulation(SCENARIO)
    assert np.array_equal(bits(sim.run().state), bits(py_run.state))


def test_an_output_that_is_a_file_is_refused_before_the_run(tmp_path):
    # `fssim run -o FILE` exits 2 up front; fssim.run(output=FILE) raised a raw RuntimeError
    # from create_directories after the whole run. Now an InputError naming `output`, before.
    f = tmp_path / "a_file"
    f.write_text("keep me\n")
    for out in (f, f / "inside"):
        t0 = time.monotonic()
        with pytest.raises(fssim.InputError) as e:
            fssim.run(scenario("default.yaml"), output=out)
        assert e.value.key == "output" and "existing file" in str(e.value)
        assert time.monotonic() - t0 < 5.0  # refused, not run (the run takes longer)
    assert f.read_text() == "keep me\n"
    res = fssim.run(scenario("default.yaml"), max_duration=0.01)
    with pytest.raises(fssim.InputError) as e:
        res.write(f)
    assert e.value.key == "dir"


def test_a_shortened_runs_write_names_the_stills_past_its_end(tmp_path):
    # A still at 0.9 s of a run cut at 0.5 s: the write draws the 0.2 s one and says which it
    # left out, once per write (a second write does not repeat the first's notices).
    from pathlib import Path
    models = (Path(scenario("default.yaml")).parent.parent / "models").resolve()
    f = tmp_path / "short.yaml"
    f.write_text(
        f"testbed: {models / 'fss_marsman_nominal.yaml'}\nduration: 1\n"
        "render:\n  - {kind: still, name: top, times: [0.2, 0.9], camera: top,"
        " width: 160, height: 120}\n")
    res = fssim.run(f, max_duration=0.5)
    res.write(tmp_path / "a")
    first = list(res.notices)
    assert any("t = 0.9 s past the run's end (0.5 s): not drawn" in n for n in first), first
    assert (tmp_path / "a" / "top_t0.200.png").exists()
    res.write(tmp_path / "b")
    assert list(res.notices) == first
