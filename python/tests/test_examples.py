"""The examples in examples/python/ run as a new user would run them."""

import os
import subprocess
import sys

import matplotlib.image

import fssim
from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run_example(name, *args, cwd):
    # The package under test, wherever the example runs from.
    package_dir = os.path.dirname(os.path.dirname(os.path.abspath(fssim.__file__)))
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=package_dir)
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], cwd=cwd,
                       env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_drift_plot(tmp_path):
    out = run_example("drift_plot.py", "-o", tmp_path / "drift.png", cwd=tmp_path)
    img = matplotlib.image.imread(str(tmp_path / "drift.png"))
    assert img.shape[0] > 200 and img.shape[1] > 200
    assert "base drift" in out


def test_mass_monte_carlo(tmp_path):
    out = run_example("mass_monte_carlo.py", "--samples", "3", "--duration", "6", cwd=tmp_path)
    assert "3 samples" in out and "yaw" in out
