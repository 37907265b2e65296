"""Shared fixtures of the Python tests (run by ctest with PYTHONPATH=build/python,
FSSIM_DATA_DIR=<source tree>, FSSIM_BINARY=<the fssim command>; docs/PYTHON.md)."""

import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("FSSIM_DATA_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))


def model(name):
    return str(SOURCE_DIR / "models" / name)


def scenario(name):
    return str(SOURCE_DIR / "scenarios" / name)


@pytest.fixture(scope="session")
def fssim_binary():
    path = os.environ.get("FSSIM_BINARY")
    if not path or not os.path.exists(path):
        pytest.fail("FSSIM_BINARY must name the fssim command (ctest sets it)")
    return path


@pytest.fixture(scope="session")
def cli(fssim_binary):
    """Runs `fssim ARGS...` from the source tree; returns the CompletedProcess (checked)."""
    def run(*args, check=True):
        p = subprocess.run([fssim_binary, *map(str, args)], cwd=SOURCE_DIR, capture_output=True)
        if check and p.returncode != 0:
            raise AssertionError(f"fssim {' '.join(map(str, args))} exited {p.returncode}:\n"
                                 + p.stderr.decode(errors="replace"))
        return p
    return run
