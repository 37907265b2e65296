"""compare, calibrate (kinematic, dynamic, design) and reactionless from Python return the
numbers of the JSON reports their `fssim` subcommands write, for the same inputs."""

import json

import numpy as np
import pytest

import fssim
from conftest import model, scenario


def load(path):
    return json.loads(path.read_text())


# The calibration's standard deviations come from Ceres' dense-SVD covariance, whose last bits
# depend on where the heap puts its work arrays: the C++ code called twice in one process gives
# sigma values one or two ulp apart (seen: 0.00018412719306228601 and ...626). They are compared
# within this relative tolerance; every other number of a report is compared exactly.
SIGMA_REL = 64 * np.finfo(float).eps


def assert_same_report(a, b, path="report"):
    """a == b, except numbers under a "sigma" key, equal within SIGMA_REL."""
    assert type(a) is type(b), f"{path}: {a!r} != {b!r}"
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            if k == "sigma" and isinstance(a[k], float):
                assert a[k] == pytest.approx(b[k], rel=SIGMA_REL, abs=0), f"{path}.{k}"
            else:
                assert_same_report(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_report(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def test_compare_equals_compare_json(cli, tmp_path):
    path = scenario("joint_B.yaml")
    cli("compare", path, "-o", tmp_path / "cli", "--no-plots", "--max-duration", "4")
    c = fssim.compare(path, max_duration=4.0, output=tmp_path / "py")
    assert c.report == load(tmp_path / "cli" / "compare.json")
    for name in ("compare.json", "compare.csv", "compare.gp"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    # The trajectories behind it, as arrays: the report's figures come from them.
    assert c.sim.shape == (len(c.t), 3) and set(c.tracks) >= {"analytic", "frozen"}
    a = c.report["predictions"]["analytic"]
    assert list(c.tracks["analytic"][-1]) == [a["end"]["x"], a["end"]["y"], a["end"]["yaw"]]
    err = np.hypot(*(c.tracks["analytic"][:, :2] - c.sim[:, :2]).T).max()
    assert err == pytest.approx(a["max_pos"], rel=1e-12)
    assert err < 1e-9  # analytic and MuJoCo agree (ideal bearings)
    assert not c.sim.flags.writeable and "analytic" in c.table


@pytest.fixture(scope="module")
def kinematic_campaign(cli, tmp_path_factory):
    """The first 150 s of the shipped kinematic campaign (captures at rest, VICON noise), run
    by the command and by Python."""
    out = tmp_path_factory.mktemp("kin")
    path = scenario("calibration_campaign_kinematic.yaml")
    cli("run", path, "-o", out, "--no-render", "--max-duration", "150")
    return out / "captures.csv", fssim.run(path, max_duration=150.0)


def test_calibrate_kinematic_equals_the_report(cli, kinematic_campaign, tmp_path):
    caps, run = kinematic_campaign
    nominal, truth = model("fss_marsman_nominal.yaml"), model("fss_marsman_calibrated.yaml")
    cli("calibrate", "kinematic", caps, "--testbed", nominal, "--truth", truth,
        "--json", tmp_path / "cli.json")
    ref = load(tmp_path / "cli.json")
    rep = fssim.calibrate_kinematic(str(caps), nominal, truth=truth, output=tmp_path / "kin.yaml",
                                    json=tmp_path / "py.json")
    assert_same_report(rep, ref)
    assert_same_report(load(tmp_path / "py.json"), ref)
    assert rep["kind"] == "kinematic" and rep["observations"] > 5
    # The calibrated testbed loads and carries the estimates.
    kin = fssim.load_testbed(str(tmp_path / "kin.yaml"))
    assert kin.links[0].length == pytest.approx(rep["parameters"][0]["estimate"], rel=1e-12)
    # From the run in memory: the same captures, the same figures (only the input's name differs).
    mem = fssim.calibrate_kinematic(run, nominal, truth=truth)
    assert mem["input"].endswith("captures.csv")
    assert_same_report({**mem, "input": ""}, {**ref, "input": ""})


def test_calibrate_dynamic_equals_the_report(cli, tmp_path):
    path = scenario("calibration_campaign_dynamic.yaml")
    cli("run", path, "-o", tmp_path, "--no-render")
    caps = tmp_path / "captures.csv"
    tb = model("fss_marsman_calibrated.yaml")
    cli("calibrate", "dynamic", caps, "--testbed", tb, "--json", tmp_path / "cli.json")
    rep = fssim.calibrate_dynamic(str(caps), tb)
    assert_same_report(rep, load(tmp_path / "cli.json"))
    assert rep["kind"] == "dynamic"


def test_calibrate_design_equals_the_report(cli, tmp_path):
    tb = model("fss_marsman_nominal.yaml")
    cli("calibrate", "design", "--testbed", tb, "--captures", "12", "--seed", "3",
        "--candidates", "400", "--json", tmp_path / "cli.json")
    rep = fssim.calibrate_design(tb, captures=12, seed=3, candidates=400,
                                 output=tmp_path / "design.yaml")
    assert rep == load(tmp_path / "cli.json")
    assert len(rep["poses_deg"]) == 12
    assert fssim.load_scenario(str(tmp_path / "design.yaml")).duration > 0  # runnable
    with pytest.raises(fssim.InputError) as e:
        fssim.calibrate_design(tb, captures=0)
    assert e.value.key == "captures"


def test_undetermined_calibration_raises(tmp_path):
    caps = tmp_path / "one.csv"
    run = fssim.run(scenario("calibration_campaign_kinematic.yaml"), max_duration=20.0)
    caps.write_text(run.captures_csv())
    with pytest.raises(fssim.UndeterminedError) as e:
        fssim.calibrate_kinematic(str(caps), model("fss_marsman_nominal.yaml"))
    assert isinstance(e.value, ValueError) and e.value.params


def test_reactionless_equals_reactionless_json(cli, tmp_path):
    path = scenario("reactionless_travel.yaml")
    cli("reactionless", path, "-o", tmp_path / "cli", "--no-render")
    rep = fssim.reactionless(path, output=tmp_path / "py")
    assert rep == load(tmp_path / "cli" / "reactionless.json")
    for name in ("reactionless.json", "reactionless/state.csv", "naive/state.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    # In memory, nothing written: the same figures.
    assert fssim.reactionless(path) == rep
