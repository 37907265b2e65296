"""`fssim replay` on floats of `fssim twin` (docs/REPLAY.md): the float recorded by the Python lab
client, and the same float captured by tcpdump on the loopback interface and imported, replay
through the same model to residuals at round-off: the joints' telemetry bit for bit, the Vicon
poses to a few ulp of their millimetres. The clocks are estimated from the logs: the twin's
--speed from the links' tick lines. The recording is test_lab.py's (a real-time twin at speed 3,
1.5 simulated s, link B commanded every 0.1 simulated s)."""

import csv
import json
import subprocess

from conftest import SOURCE_DIR
from test_lab import SPEED, need_capture, record_twin_float

VICON_ROUND_OFF = 1e-12  # [m, rad]: the mm of the Vicon stream x 1e-3


def replay(fssim_binary, log, out):
    p = subprocess.run([fssim_binary, "replay", log, "-o", out], cwd=SOURCE_DIR,
                       capture_output=True)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    with open(out / "summary.json") as f:
        return json.load(f)


def check_round_off(summary, twin_dir):
    res = summary["residuals"]
    for name, r in res.items():
        assert r["all"]["n"] > 0, name
        limit = 0.0 if name.startswith("q") else VICON_ROUND_OFF
        assert r["all"]["max_abs"] <= limit, (name, r["all"])
    assert abs(summary["clocks"]["speed"] - SPEED) < 0.01 * SPEED
    # The replay fed the links what the twin received (the others never reached it).
    with open(twin_dir / "commands.csv") as f:
        taken = sum(1 for r in csv.DictReader(f) if r["status"] == "taken")
    assert summary["commands"]["fed"] == taken


def test_a_twin_float_replays_to_round_off_from_the_client_log_and_the_capture(fssim_binary,
                                                                               tmp_path):
    client_dir, twin_dir, pcap, why = record_twin_float(fssim_binary, tmp_path, capture=True)
    check_round_off(replay(fssim_binary, client_dir, tmp_path / "replay_client"), twin_dir)
    if pcap is None:
        need_capture(why)
    p = subprocess.run([fssim_binary, "log", "import", pcap, "--testbed",
                        "models/fss_marsman_nominal.yaml", "-o", tmp_path / "pcap"],
                       cwd=SOURCE_DIR, capture_output=True)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    check_round_off(replay(fssim_binary, tmp_path / "pcap", tmp_path / "replay_pcap"), twin_dir)
