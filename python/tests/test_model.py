"""Testbeds from Python: loading, the MJCF and URDF of `fssim model` byte for byte, edited
copies, and bad input as fssim.InputError with file, line and key."""

import glob
import os
import pathlib

import numpy as np
import pytest

import fssim
from conftest import SOURCE_DIR, model

TESTBEDS = sorted(glob.glob(str(SOURCE_DIR / "models" / "*.yaml")))


def test_testbed_attributes():
    tb = fssim.load_testbed(model("fss_marsman_nominal.yaml"))
    assert tb.link_names == ["A", "B", "C", "D"]
    assert tb.num_links == 4
    assert tb.total_mass == pytest.approx(tb.base_mass + sum(L.mass for L in tb.links), rel=1e-15)
    L = tb.links[1]
    assert L.name == "B" and L.joint == "revolute" and L.parent == 0
    assert L.inertia.shape == (3, 3) and np.array_equal(L.inertia, L.inertia.T)
    assert tb.link_index("C") == 2
    with pytest.raises(KeyError):
        tb.link_index("Z")


@pytest.mark.parametrize("path", TESTBEDS, ids=os.path.basename)
@pytest.mark.parametrize("bearing", ["ideal", "contact", "free"])
def test_mjcf_is_the_commands(cli, path, bearing):
    tb = fssim.load_testbed(path)
    out = cli("model", path, "--bearing", bearing).stdout.decode()
    assert tb.mjcf(bearing=bearing) == out


def test_committed_models_are_current():
    for path in TESTBEDS:
        xml = pathlib.Path(path).with_suffix(".xml")
        assert fssim.load_testbed(path).mjcf(bearing="ideal") == xml.read_text()


def test_write_mjcf_options(cli, tmp_path):
    path = model("fss_marsman_two_arm.yaml")
    tb = fssim.load_testbed(path)
    tb.write_mjcf(tmp_path / "m.xml", bearing="contact", integrator="implicit", timestep=0.002)
    cli("model", path, "--bearing", "contact", "--integrator", "implicit", "--timestep", "0.002",
        "-o", tmp_path / "cli.xml")
    assert (tmp_path / "m.xml").read_bytes() == (tmp_path / "cli.xml").read_bytes()


@pytest.mark.parametrize("path", TESTBEDS, ids=os.path.basename)
@pytest.mark.parametrize("base", ["root", "fixed", "floating", "planar"])
def test_urdf_is_the_commands(cli, path, base):
    tb = fssim.load_testbed(path)
    out = cli("model", path, "--format", "urdf", "--base", base).stdout.decode()
    assert tb.urdf(base=base) == out


def test_write_urdf(cli, tmp_path):
    path = model("fss_marsman_branching.yaml")
    fssim.load_testbed(path).write_urdf(tmp_path / "p.urdf", base="floating")
    cli("model", path, "--format", "urdf", "--base", "floating", "-o", tmp_path / "c.urdf")
    assert (tmp_path / "p.urdf").read_bytes() == (tmp_path / "c.urdf").read_bytes()


def test_bad_options_are_value_errors():
    tb = fssim.load_testbed(model("fss_marsman_nominal.yaml"))
    with pytest.raises(ValueError, match="unknown bearing model 'wet'"):
        tb.mjcf(bearing="wet")
    with pytest.raises(ValueError):
        tb.urdf(base="sideways")


def test_with_link_copies_and_checks():
    tb = fssim.load_testbed(model("fss_marsman_nominal.yaml"))
    heavy = tb.with_link("B", mass=2 * tb.links[1].mass, inertia=2 * tb.links[1].inertia)
    assert heavy.links[1].mass == 2 * tb.links[1].mass
    assert tb.links[1].mass != heavy.links[1].mass  # the original is unchanged
    assert heavy.total_mass == pytest.approx(tb.total_mass + tb.links[1].mass, rel=1e-14)
    # The analytic model sees the change: Hm(B, B) grows.
    assert heavy.dynamics().Hm[1, 1] > tb.dynamics().Hm[1, 1]
    with pytest.raises(ValueError, match="B"):
        tb.with_link(1, mass=-1.0)


def test_input_error_names_file_line_and_key(tmp_path, cli):
    text = pathlib.Path(model("fss_marsman_nominal.yaml")).read_text()
    assert "timestep: 0.001" in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("timestep: 0.001", "timestep: -0.001"))
    with pytest.raises(fssim.InputError) as e:
        fssim.load_testbed(str(bad))
    assert isinstance(e.value, ValueError)
    assert e.value.file == str(bad)
    assert e.value.key == "timestep"
    line = 1 + text.splitlines().index(next(l for l in text.splitlines() if l.startswith("timestep")))
    assert e.value.line == line
    # The message is the command's (exit code 2).
    p = cli("model", bad, check=False)
    assert p.returncode == 2
    assert str(e.value) in p.stderr.decode()


def test_help_reads_well():
    doc = fssim.Testbed.__doc__ + fssim.Testbed.dynamics.__doc__ + fssim.Testbed.mjcf.__doc__
    assert "NOTATION" in doc and "bearing" in doc
