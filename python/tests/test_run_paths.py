"""Every shipped scenario (scenarios/*.yaml, globbed: later scenarios are covered without
touching this file) records the same run whichever path runs it: `fssim run`, `fssim twin
--lockstep --no-plan` commanded by `fssim groundstation --lockstep` over loopback UDP, and
Python's fssim.run give byte-identical state.csv, telemetry.csv, captures.csv and summary.json
(docs/SIMULATION.md, "One recorder"). Runs are shortened to SECONDS of simulated time."""

import random
import re
import subprocess

import pytest

import fssim
from conftest import SOURCE_DIR

SECONDS = 1.5  # simulated; every scenario's t = 0 captures and first commands fall inside
FILES = ("state.csv", "telemetry.csv", "captures.csv", "summary.json")
SCENARIOS = sorted(SOURCE_DIR.glob("scenarios/*.yaml"))


def without_git_revision(text):
    """The module and the command are each their target's last link (test_run.py,
    test_provenance_is_the_commands): their git revisions may differ; all else may not."""
    return re.sub(rb'"git_revision": "[^"]*"', b'"git_revision": ""', text)


def loopback_block():
    """A random 127.X.Y.0/24 block: links from .1, the ground station at .200."""
    x, y = random.randrange(20, 240), random.randrange(256)
    return f"127.{x}.{y}.1", f"127.{x}.{y}.200"


def twin_and_groundstation(fssim_binary, path, out, attempts=3):
    """The twin in the background, the ground station in the foreground; both must exit 0."""
    for _ in range(attempts):
        links, ground = loopback_block()
        twin = subprocess.Popen(
            [fssim_binary, "twin", path, "--lockstep", "--no-plan", "--duration", str(SECONDS),
             "--links-base", links, "--ground", ground, "-o", out / "twin"],
            cwd=SOURCE_DIR, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        try:
            gs = subprocess.run(
                [fssim_binary, "groundstation", path, "--lockstep", "--duration", str(SECONDS),
                 "--twin", links, "--listen", ground, "-o", out / "gs"],
                cwd=SOURCE_DIR, capture_output=True, timeout=120)
            twin_log = twin.communicate(timeout=60)[0].decode(errors="replace")
        finally:
            if twin.poll() is None:
                twin.kill()
                twin.wait()
        if twin.returncode == 2 and "in use" in twin_log:
            continue  # another test's block: draw again
        assert gs.returncode == 0, gs.stderr.decode(errors="replace")
        assert twin.returncode == 0, twin_log
        return
    pytest.fail("no free loopback block for the twin")


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_path_records_the_same_bytes(cli, fssim_binary, tmp_path, path):
    cli("run", path, "--no-render", "--max-duration", SECONDS, "-o", tmp_path / "run")
    twin_and_groundstation(fssim_binary, path, tmp_path)
    fssim.run(str(path), output=tmp_path / "py", render=False, max_duration=SECONDS)
    written = [n for n in FILES if (tmp_path / "run" / n).exists()]  # outputs: {telemetry: no}...
    assert "summary.json" in written
    for name in FILES:
        for path in ("py", "twin"):
            assert (tmp_path / path / name).exists() == (name in written), f"{path} {name}"
    for name in written:
        ref = (tmp_path / "run" / name).read_bytes()
        py = (tmp_path / "py" / name).read_bytes()
        if name == "summary.json":
            py, ref_py = without_git_revision(py), without_git_revision(ref)
        else:
            ref_py = ref
        assert py == ref_py, f"fssim.run {name}"
        assert (tmp_path / "twin" / name).read_bytes() == ref, f"fssim twin {name}"
    # The run did something: rows beyond the first.
    if "state.csv" in written:
        assert len((tmp_path / "run" / "state.csv").read_text().splitlines()) > 2
