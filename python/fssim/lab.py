"""fssim.lab: the lab side of a float, on the real network as on ``fssim twin``.

A ``LabClient`` sends the links their velocity commands (UDP, port 4097), receives and checks
their telemetry (16 bytes, checksum) and the Vicon Tracker stream, and records every datagram
with the kernel's receive timestamp (SO_TIMESTAMPNS) into a lab log folder (docs/LAB_LOGS.md).
The bytes are packed and unpacked by fssim's C++ codecs (the ones the twin and the reference
ground station use), never here.

    import fssim.lab as lab
    links = [("127.0.1.1", 4097), ("127.0.1.2", 4097), ("127.0.1.3", 4097), ("127.0.1.4", 4097)]
    with lab.LabClient("models/fss_marsman_nominal.yaml", links, ground="127.0.0.1",
                       vicon_source="127.0.1.1") as c:
        c.send_command(1, 0.2)               # link B, 0.2 rad/s
        c.run(5.0)                           # receive for 5 s
        print(c.telemetry[1])                # (position, velocity, torque) last heard from B
        c.save("out/float1")                 # datagrams.csv + manifest.json

Only the configured peers are heard: link k's telemetry port takes datagrams from link k's
address and port only, the Vicon port from ``vicon_source`` only; anything else is counted
(``refused``) and dropped. Each datagram is read into a buffer of fixed size (``TELEMETRY_BUFFER``,
``VICON_BUFFER`` bytes); a longer one is counted (``oversize``) and dropped. The log holds at most
``max_records`` datagrams (more are counted, ``dropped_full``).
"""

import math
import numbers
import os
import select
import socket
import struct
import time
from typing import NamedTuple

from . import _fssim

__all__ = ["LabClient", "Record", "decode_command", "decode_telemetry", "decode_vicon",
           "encode_command", "encode_telemetry", "layout", "read_log", "write_log"]

TELEMETRY_BUFFER = 64
VICON_BUFFER = 4 * _fssim._lab_vicon_max_datagram
_SOL_SOCKET, _SO_TIMESTAMPNS, _SCM_TIMESTAMPNS = _fssim._lab_timestamp_option
_TIMESPEC = struct.Struct("=qq")  # struct timespec on 64-bit Linux
_DRAIN = 256  # datagrams read per socket per poll at most

CLOCK_KERNEL = ("the kernel's receive timestamp (SO_TIMESTAMPNS, CLOCK_REALTIME) "
                "[ns since the Unix epoch]")
CLOCK_SENT = "CLOCK_REALTIME when the client sent it [ns since the Unix epoch]"

encode_command = _fssim._lab_encode_command
decode_command = _fssim._lab_decode_command
encode_telemetry = _fssim._lab_encode_telemetry
decode_telemetry = _fssim._lab_decode_telemetry
decode_vicon = _fssim._lab_decode_vicon
layout = _fssim._lab_layout


class Record(NamedTuple):
    """One datagram of a lab log (a row of datagrams.csv)."""
    t_ns: int
    stream: str  # "command", "telemetry" or "vicon"
    link: int  # 0-based; -1 for vicon
    src_addr: str
    src_port: int
    dst_addr: str
    dst_port: int
    payload: bytes


def write_log(folder, testbed, records, *, source, clock, checks=None, extra=None):
    """Writes a lab log folder atomically (the C++ writer: fssim/lab/lab_log.hpp)."""
    _fssim._lab_write_log(os.fspath(folder), str(testbed), source, dict(clock),
                          dict(checks or {}), dict(extra or {}), [tuple(r) for r in records])


def read_log(folder):
    """Reads a lab log folder: (manifest dict, [Record, ...]); fssim.InputError when it breaks
    the format (file, line, column)."""
    d = _fssim._lab_read_log(os.fspath(folder))
    return d["manifest"], [Record(*r) for r in d["records"]]


def _endpoint(e, what):
    addr, port = e
    socket.inet_aton(addr)  # raises OSError for a bad address
    if not 0 < int(port) < 65536:
        raise ValueError(f"{what}: port {port} is not 1..65535")
    return (addr, int(port))


def _kernel_time(ancdata):
    for level, kind, data in ancdata:
        if level == _SOL_SOCKET and kind == _SCM_TIMESTAMPNS and len(data) >= _TIMESPEC.size:
            sec, nsec = _TIMESPEC.unpack_from(data)
            return sec * 1_000_000_000 + nsec
    return None


class LabClient:
    """The ground station's sockets for one float of ``testbed`` (see the module's text).

    links: link k's (address, command port), one per link of the testbed. ground: this
    machine's address the links and Vicon send to; telemetry_port: link k's telemetry arrives
    on telemetry_port + 10 k; vicon_source: the Vicon host's address (None: no Vicon socket);
    vicon_port: where the Tracker stream arrives.
    """

    def __init__(self, testbed, links, *, ground="127.0.0.1", telemetry_port=25010,
                 vicon_source=None, vicon_port=51001, max_records=1_000_000):
        self.layout = layout(str(testbed))
        self.testbed = str(testbed)
        names = self.layout["links"]
        if len(links) != len(names):
            raise ValueError(f"links: {len(links)} endpoints for the {len(names)} links "
                             f"({', '.join(names)}) of {testbed}")
        self.links = [_endpoint(e, f"links[{k}]") for k, e in enumerate(links)]
        self.vicon_source = vicon_source
        self.max_records = int(max_records)
        self.records = []
        self.telemetry = [None] * len(names)  # last (position, velocity, torque) that checked
        self.counts = {"refused": {}, "oversize": {}, "bad_telemetry": {}, "dropped_full": 0,
                       "no_kernel_timestamp": 0}
        self._socks = []  # (socket, stream, link, buffer size)
        try:
            for k in range(len(names)):
                self._socks.append((self._bound(ground, telemetry_port + 10 * k), "telemetry",
                                    k, TELEMETRY_BUFFER))
            if vicon_source is not None:
                socket.inet_aton(vicon_source)
                self._socks.append((self._bound(ground, vicon_port), "vicon", -1, VICON_BUFFER))
            self._cmd = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._cmd.bind((ground, 0))
        except BaseException:
            self.close()
            raise

    @staticmethod
    def _bound(addr, port):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.setsockopt(_SOL_SOCKET, _SO_TIMESTAMPNS, 1)
            s.setblocking(False)
            s.bind((addr, port))
        except BaseException:
            s.close()
            raise
        return s

    def close(self):
        for s, *_ in self._socks:
            s.close()
        self._socks = []
        if getattr(self, "_cmd", None) is not None:
            self._cmd.close()
            self._cmd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _keep(self, record):
        if len(self.records) >= self.max_records:
            self.counts["dropped_full"] += 1
            return False
        self.records.append(record)
        return True

    def send_command(self, link, rad_per_s):
        """Sends link `link` (0-based) the velocity command `rad_per_s` [rad/s]; recorded with
        the time it was sent."""
        if isinstance(link, bool) or not isinstance(link, numbers.Integral) \
                or not 0 <= int(link) < len(self.links):
            raise ValueError(f"link {link!r}: the testbed's links are 0 to {len(self.links) - 1}")
        link = int(link)
        limit = self.layout["max_command"][link]
        if isinstance(rad_per_s, (bool, str, bytes)) or not isinstance(rad_per_s, numbers.Real) \
                or not math.isfinite(rad_per_s) or abs(rad_per_s) > limit:
            raise ValueError(f"rad_per_s {rad_per_s!r}: a finite velocity of at most {limit:.2f} "
                             "rad/s in magnitude (the firmware's velocity register)")
        payload = encode_command(float(rad_per_s))
        t_ns = time.time_ns()
        self._cmd.sendto(payload, self.links[link])
        src = self._cmd.getsockname()
        dst = self.links[link]
        self._keep(Record(t_ns, "command", link, src[0], src[1], dst[0], dst[1], payload))

    def _peer_ok(self, stream, link, addr):
        if stream == "telemetry":
            return addr == self.links[link]
        return addr[0] == self.vicon_source

    def _receive(self, sock, stream, link, size):
        """One datagram of `sock`; False when none is waiting."""
        try:
            data, anc, flags, addr = sock.recvmsg(size, socket.CMSG_SPACE(_TIMESPEC.size))
        except BlockingIOError:
            return False
        key = self.layout["links"][link] if stream == "telemetry" else "vicon"
        if not self._peer_ok(stream, link, addr):
            self.counts["refused"][key] = self.counts["refused"].get(key, 0) + 1
            return True
        if flags & socket.MSG_TRUNC:
            self.counts["oversize"][key] = self.counts["oversize"].get(key, 0) + 1
            return True
        t_ns = _kernel_time(anc)
        if t_ns is None:
            self.counts["no_kernel_timestamp"] += 1
            t_ns = time.time_ns()
        local = sock.getsockname()
        if self._keep(Record(t_ns, stream, link, addr[0], addr[1], local[0], local[1], data)) \
                and stream == "telemetry":
            decoded = decode_telemetry(data)
            if decoded is None:
                self.counts["bad_telemetry"][key] = self.counts["bad_telemetry"].get(key, 0) + 1
            else:
                self.telemetry[link] = decoded
        return True

    def poll(self, timeout_s):
        """Waits up to `timeout_s` [s] for datagrams and reads what has arrived; returns how
        many datagrams were read (heard or refused)."""
        ready, _, _ = select.select([s for s, *_ in self._socks], [], [], max(0.0, timeout_s))
        n = 0
        for sock, stream, link, size in self._socks:
            if sock not in ready:
                continue
            for _ in range(_DRAIN):
                if not self._receive(sock, stream, link, size):
                    break
                n += 1
        return n

    def run(self, duration_s, idle_s=None, on_tick=None, tick_s=0.1):
        """Receives for `duration_s` [s] (wall clock), or until nothing arrived for `idle_s`
        [s]; calls on_tick(client) every `tick_s` [s] (to send commands)."""
        start = time.monotonic()
        last_heard = start
        next_tick = start
        while True:
            now = time.monotonic()
            if now - start >= duration_s or (idle_s is not None and now - last_heard >= idle_s):
                return
            if on_tick is not None and now >= next_tick:
                on_tick(self)
                next_tick += tick_s
            wait = min(start + duration_s, next_tick if on_tick else start + duration_s) - now
            if self.poll(min(max(wait, 0.0), 0.05)):
                last_heard = time.monotonic()

    def save(self, folder, extra=None):
        """Writes the recording as a lab log folder (docs/LAB_LOGS.md)."""
        peers = {"links": [f"{a}:{p}" for a, p in self.links], "vicon_source": self.vicon_source}
        write_log(folder, self.testbed, self.records, source="fssim.lab client",
                  clock={"command": CLOCK_SENT, "telemetry": CLOCK_KERNEL, "vicon": CLOCK_KERNEL},
                  checks={"client": self.counts}, extra={"peers": peers, **(extra or {})})
