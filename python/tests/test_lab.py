"""fssim.lab and `fssim log import` on a float of `fssim twin` (docs/LAB_LOGS.md): the Python lab
client records the twin's telemetry and Vicon stream while it commands the links, tcpdump
captures the same float on the loopback interface, and `fssim log import` reads the capture. Both
logs hold the same datagrams (payload bytes and addresses equal, in order per stream), their
telemetry decodes to the twin's own telemetry.csv, and the commands to the twin's commands.csv.
Loopback only (a random 127.X.Y.0/24 block), bounded in time (the twin runs 1.5 simulated s at
speed 3). tcpdump needs capture rights (root): without them the capture half skips, saying so,
except under FSSIM_REQUIRE_SERVICES=1 (CI), where that is a failure."""

import csv
import math
import os
import random
import shutil
import signal
import socket
import subprocess
import time

import numpy as np
import pytest

import fssim
import fssim.lab as lab
from conftest import SOURCE_DIR, model

TESTBED = "models/fss_marsman_nominal.yaml"
DURATION = 1.5  # simulated [s]
SPEED = 3


def loopback_block():
    x, y = random.randrange(20, 240), random.randrange(256)
    return f"127.{x}.{y}", f"127.{x}.{y}.200"


def link_endpoints(prefix, n):
    return [(f"{prefix}.{1 + k}", 4097) for k in range(n)]


def plain_env():
    """The environment without the sanitizer runtime the ASan suite preloads into Python:
    tcpdump is not built with it (its exit would be judged by the leak checker)."""
    drop = ("LD_PRELOAD", "ASAN_OPTIONS", "LSAN_OPTIONS", "UBSAN_OPTIONS")
    return {k: v for k, v in os.environ.items() if k not in drop}


def start_tcpdump(pcap, ground):
    """tcpdump on lo for the block's traffic, once it listens; or (None, why not)."""
    exe = shutil.which("tcpdump") or ("/usr/bin/tcpdump" if os.path.exists("/usr/bin/tcpdump")
                                      else None)
    if exe is None:
        return None, "tcpdump is not installed (Debian package tcpdump)"
    p = subprocess.Popen([exe, "-i", "lo", "-s", "0", "-U", "-n", "-w", str(pcap),
                          f"udp and host {ground}"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, env=plain_env())
    deadline = time.monotonic() + 5.0
    line = b""
    while time.monotonic() < deadline:
        line = p.stderr.readline()
        if b"listening on" in line or not line:
            break
    if b"listening on" not in line:
        p.kill()
        err = line + p.stderr.read()
        p.wait()
        return None, "tcpdump cannot capture on lo: " + err.decode(errors="replace").strip()
    return p, ""


def captured(exe, pcap):
    """Packets tcpdump has written to `pcap` so far (read back by tcpdump itself)."""
    p = subprocess.run([exe, "-r", str(pcap), "-n", "-q"], capture_output=True, env=plain_env())
    return p.stdout.count(b"\n")


def stop_tcpdump(dump, pcap, packets, limit_s=10.0):
    """SIGINT once the capture holds `packets` (tcpdump drops what its kernel buffer still holds
    when it stops: on a loaded machine the float's last datagrams), or after limit_s [s]."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline and captured(dump.args[0], pcap) < packets:
        time.sleep(0.1)
    dump.send_signal(signal.SIGINT)
    dump.wait(5)


def need_capture(why):
    # FSSIM_REQUIRE_SERVICES says the packages are installed (CI): a missing tcpdump is then a
    # failure. A tcpdump that is installed but may not capture (no CAP_NET_RAW in a container) is
    # the machine's limit, not fssim's: the capture half is skipped with tcpdump's reason.
    if os.environ.get("FSSIM_REQUIRE_SERVICES") and "not installed" in why:
        pytest.fail(why + " (FSSIM_REQUIRE_SERVICES is set)")
    pytest.skip(why)


def record_twin_float(fssim_binary, out, capture, drive=None):
    """The twin in the background, the client recording and commanding link B (on its own
    0.1 / SPEED s timer, or as drive(client) does, called while the twin runs); returns the
    client's log folder, the twin's folder and the capture (or None, why)."""
    prefix, ground = loopback_block()
    pcap = out / "float.pcap"
    dump, why = start_tcpdump(pcap, ground) if capture else (None, "not asked")
    links = link_endpoints(prefix, 4)
    sent = [0]

    def command(c):
        c.send_command(1, 0.3 * math.sin(0.5 * sent[0]))
        sent[0] += 1

    twin = None
    heard = 0
    try:
        with lab.LabClient(TESTBED, links, ground=ground, vicon_source=links[0][0]) as client:
            twin = subprocess.Popen(
                [fssim_binary, "twin", TESTBED, "--duration", str(DURATION), "--speed",
                 str(SPEED), "--links-base", links[0][0], "--ground", ground, "-o", out / "twin"],
                cwd=SOURCE_DIR, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            deadline = time.monotonic() + 20.0
            while twin.poll() is None and time.monotonic() < deadline:
                if drive is None:
                    client.run(0.2, on_tick=command, tick_s=0.1 / SPEED)
                else:
                    drive(client)
            while client.poll(0.3):  # what is still in the sockets
                pass
            assert twin.wait(5) == 0, twin.stdout.read().decode(errors="replace")
            client.save(out / "client")
            heard = len(client.records)  # each was on the wire once
    finally:
        if twin is not None and twin.poll() is None:
            twin.kill()
            twin.wait()
        if dump is not None:
            stop_tcpdump(dump, pcap, heard)
    return out / "client", out / "twin", (pcap if dump is not None else None), why


def streams(records):
    """(stream, link) -> [(payload, src, dst), ...] in record order."""
    out = {}
    for r in records:
        out.setdefault((r.stream, r.link), []).append(
            (r.payload, (r.src_addr, r.src_port), (r.dst_addr, r.dst_port)))
    return out


def accepted_telemetry(twin_dir):
    """Per link name, the float32 (position, velocity, torque) the twin put on the wire."""
    out = {}
    with open(twin_dir / "telemetry.csv") as f:
        for row in csv.DictReader(f):
            if row["accepted"] == "1":
                out.setdefault(row["link"], []).append(
                    tuple(np.float32(float(row[c])) for c in ("position", "velocity", "torque")))
    return out


def check_against_twin(records, twin_dir):
    """The log's telemetry decodes to the twin's recording, its commands are the twin's."""
    names = ["A", "B", "C", "D"]
    truth = accepted_telemetry(twin_dir)
    for k, name in enumerate(names):
        got = [lab.decode_telemetry(r.payload) for r in records
               if r.stream == "telemetry" and r.link == k]
        assert got and None not in got
        got = [tuple(np.float32(v) for v in t) for t in got]
        # The client binds before the twin starts: it hears every datagram the twin sent.
        assert got == truth[name], name
    with open(twin_dir / "commands.csv") as f:
        received = [np.float32(float(r["value"])) for r in csv.DictReader(f) if r["link"] == "B"]
    sent = [np.float32(lab.decode_command(r.payload)) for r in records if r.stream == "command"]
    assert sent and all(r.link == 1 for r in records if r.stream == "command")
    # Those sent before the twin bound its ports or after it stopped are lost: the twin received
    # a contiguous run of the log's commands, in order.
    assert len(received) >= 0.5 * DURATION / 0.1  # sent every 0.1 simulated s
    assert any(sent[i:i + len(received)] == received for i in range(len(sent)))


def test_a_twin_float_recorded_by_the_client_and_captured_by_tcpdump(fssim_binary, tmp_path):
    client_dir, twin_dir, pcap, why = record_twin_float(fssim_binary, tmp_path, capture=True)
    manifest, records = lab.read_log(client_dir)
    assert manifest["source"] == "fssim.lab client"
    assert manifest["links"] == ["A", "B", "C", "D"]
    assert manifest["vicon_objects"] == ["base", "D_ee"]
    assert manifest["git_revision"] == fssim.provenance()["git_revision"]
    assert manifest["checks"]["client"]["refused"] == {}
    vicon = [lab.decode_vicon(r.payload) for r in records if r.stream == "vicon"]
    assert len(vicon) >= 0.9 * 100 * DURATION and None not in vicon
    assert [o[0] for o in vicon[0][1]] == ["base", "D_ee"]
    assert all(b[0] == a[0] + 1 for a, b in zip(vicon, vicon[1:]))  # no frame lost or repeated
    check_against_twin(records, twin_dir)
    if pcap is None:
        need_capture(why)
    p = subprocess.run([fssim_binary, "log", "import", pcap, "--testbed", TESTBED, "-o",
                        tmp_path / "pcap"], cwd=SOURCE_DIR, capture_output=True)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    pmanifest, precords = lab.read_log(tmp_path / "pcap")
    assert pmanifest["source"] == "pcap"
    assert streams(precords) == streams(records)
    check_against_twin(precords, twin_dir)


def test_the_client_hears_only_its_peers_and_bounds_each_datagram(tmp_path):
    prefix, ground = loopback_block()
    links = link_endpoints(prefix, 4)
    with lab.LabClient(TESTBED, links, ground=ground, vicon_source=links[0][0]) as c:
        good = lab.encode_telemetry(0.25, -0.5, 0.125)
        link_b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        link_b.bind(links[1])
        neighbour = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        neighbour.bind((f"{prefix}.77", 0))
        link_b.sendto(good, (ground, 25020))
        neighbour.sendto(good, (ground, 25020))        # a neighbour: not link B
        link_b.sendto(good, (ground, 25010))           # link B on link A's port
        link_b.sendto(b"x" * 60000, (ground, 25020))   # oversize
        vicon = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        vicon.bind((links[0][0], 0))
        vicon.sendto(b"y" * 5000, (ground, 51001))     # oversize
        neighbour.sendto(b"z" * 155, (ground, 51001))  # not the Vicon host
        for s in (link_b, neighbour, vicon):
            s.close()
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline and c.poll(0.1):
            pass
        assert [(r.stream, r.link, r.payload) for r in c.records] == [("telemetry", 1, good)]
        assert c.records[0].t_ns > 0
        assert c.counts["no_kernel_timestamp"] == 0
        assert c.telemetry[1] == (0.25, -0.5, 0.125)
        assert c.counts["refused"] == {"B": 1, "A": 1, "vicon": 1}
        assert c.counts["oversize"] == {"B": 1, "vicon": 1}
        c.save(tmp_path / "log")
    manifest, records = lab.read_log(tmp_path / "log")
    assert records == [lab.Record(*tuple(c.records[0]))]
    assert manifest["checks"]["client"]["refused"] == {"B": 1, "A": 1, "vicon": 1}
    assert manifest["checks"]["links"]["B"]["telemetry"] == 1


def test_a_log_of_another_testbed_is_refused(tmp_path):
    with pytest.raises(ValueError, match="links: 3 endpoints for the 4 links"):
        lab.LabClient(TESTBED, link_endpoints("127.0.9", 3))
    bad = lab.Record(0, "telemetry", 4, "127.0.0.1", 1, "127.0.0.1", 2, b"")
    with pytest.raises(ValueError, match="link is not one of the testbed's"):
        lab.write_log(tmp_path / "x", model("fss_marsman_nominal.yaml"), [bad], source="t",
                      clock={})
    assert not (tmp_path / "x").exists()


def test_a_command_to_a_link_the_testbed_lacks_is_refused_before_it_is_sent():
    prefix, ground = loopback_block()
    links = link_endpoints(prefix, 4)
    with lab.LabClient(TESTBED, links, ground=ground, vicon_source=links[0][0]) as c:
        for bad in (-1, 4, 1.0, True):
            with pytest.raises(ValueError, match="links are 0 to 3"):
                c.send_command(bad, 0.1)
        # What the firmware's velocity register cannot hold never leaves (343.96 rad/s with the
        # default servo parameters, as Simulation.send_velocity_command refuses).
        for bad in (float("nan"), float("inf"), -1e6, 344.0, "0.5", None):
            with pytest.raises(ValueError, match="rad_per_s"):
                c.send_command(1, bad)
        assert c.records == []
        c.send_command(np.int64(1), 343.0)  # a numpy index and a command inside the limit
        assert [(r.stream, r.link) for r in c.records] == [("command", 1)]
