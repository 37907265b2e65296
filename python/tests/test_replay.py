"""`fssim replay` on floats of `fssim twin` (docs/REPLAY.md): a float recorded by the Python lab
client, and the same float captured by tcpdump on the loopback interface and imported, replay
through the same model to residuals at round-off: the joints' telemetry bit for bit, the Vicon
poses to a few ulp of their millimetres. The clocks are estimated from the logs (the twin's
--speed from the links' tick lines, the Vicon lag and rate from the motion).

The ground station here answers each telemetry datagram of link B with its next command, as a
ground station closing its loop on the telemetry does: the command then reaches the twin well
inside the period before the next tick. A command sent within the tick's own processing time
(tens of microseconds between the twin reading its socket and its telemetry leaving) cannot be
placed from the log: docs/REPLAY.md, "Limits". Loopback only, bounded in time (1.5 simulated s
at speed 3)."""

import csv
import json
import math
import subprocess

from conftest import SOURCE_DIR
from test_lab import SPEED, TESTBED, need_capture, record_twin_float

VICON_ROUND_OFF = 1e-12  # [m, rad]: the mm of the Vicon stream x 1e-3


def answerer():
    """drive(client) for record_twin_float: link B's next command for each of its telemetry
    datagrams heard since the last call."""
    state = {"seen": 0, "sent": 0}

    def drive(client):
        client.poll(0.005)
        new = [r for r in client.records[state["seen"]:]
               if r.stream == "telemetry" and r.link == 1]
        state["seen"] = len(client.records)
        for _ in new:
            n = state["sent"]
            client.send_command(1, 0.3 * math.sin(0.5 * n) if n < 8 else 0.0)
            state["sent"] += 1
    return drive


def replay(fssim_binary, log, out):
    p = subprocess.run([fssim_binary, "replay", log, "-o", out], cwd=SOURCE_DIR,
                       capture_output=True)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    with open(out / "summary.json") as f:
        return json.load(f)


def check_round_off(summary, twin_dir):
    for name, r in summary["residuals"].items():
        assert r["all"]["n"] > 0, name
        limit = 0.0 if name.startswith("q") else VICON_ROUND_OFF
        assert r["all"]["max_abs"] <= limit, (name, r["all"])
    assert abs(summary["clocks"]["speed"] - SPEED) < 0.01 * SPEED
    assert {s["kind"] for s in summary["segments"]} == {"maneuvering", "coasting"}
    # The replay's firmware took what the twin's took.
    with open(twin_dir / "commands.csv") as f:
        taken = sum(1 for r in csv.DictReader(f) if r["status"] == "taken")
    assert summary["commands"]["taken"] == taken


def test_a_twin_float_replays_to_round_off_from_the_client_log_and_the_capture(fssim_binary,
                                                                               tmp_path):
    client_dir, twin_dir, pcap, why = record_twin_float(fssim_binary, tmp_path, capture=True,
                                                       drive=answerer())
    check_round_off(replay(fssim_binary, client_dir, tmp_path / "replay_client"), twin_dir)
    if pcap is None:
        need_capture(why)
    p = subprocess.run([fssim_binary, "log", "import", pcap, "--testbed", TESTBED, "-o",
                        tmp_path / "pcap"], cwd=SOURCE_DIR, capture_output=True)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    check_round_off(replay(fssim_binary, tmp_path / "pcap", tmp_path / "replay_pcap"), twin_dir)
