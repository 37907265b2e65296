#!/usr/bin/env python3
"""Peak resident memory of a lockstep `fssim twin` over SECONDS of simulated time (issue 26
item 3: the recording must not grow in memory with the run). The twin runs a testbed
(models/fss_marsman_nominal.yaml, a row every 10 steps) on loopback 127.77.0.0/24; this script
is its ground station: one velocity command to every link, then a `tick`, per ground-station
tick, and `stop` at the end. Prints the twin's peak RSS (getrusage of the child) and the size of
its recording.

    scripts/twin-rss.py build/fssim 60 out/rss60
    scripts/twin-rss.py build/fssim 600 out/rss600
"""
import os
import resource
import socket
import struct
import subprocess
import sys
import time

LINKS, GROUND, CONTROL = "127.77.0.1", "127.77.0.200", 4096


def main():
    binary, seconds, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    twin = subprocess.Popen([binary, "twin", "models/fss_marsman_nominal.yaml", "--lockstep",
                             "--no-vicon", "--links-base", LINKS, "--ground", GROUND, "-o", out],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((GROUND, 0))
    s.settimeout(0.1)
    for _ in range(100):  # until it answers hello
        s.sendto(b"hello", (LINKS, CONTROL))
        try:
            reply = s.recv(512).decode().split()
            break
        except socket.timeout:
            continue
    time.sleep(0.2)
    s.settimeout(0.05)
    try:
        while True:
            s.recv(512)
    except socket.timeout:
        pass
    links, dt, per_tick = int(reply[2]), float(reply[3]), int(reply[4])
    s.settimeout(10)
    ticks = round(seconds / (dt * per_tick))
    base = [int(p) for p in LINKS.split(".")]
    sent = 0
    for k in range(ticks):
        for i in range(links):
            addr = ".".join(map(str, base[:3] + [base[3] + i]))
            s.sendto(struct.pack("<f", 0.01 * ((k // 50) % 3 - 1)), (addr, 4097))
            sent += 1
        s.sendto(f"tick {k} {sent}".encode(), (LINKS, CONTROL))
        while not s.recv(512).startswith(b"done"):
            pass
    s.sendto(b"stop", (LINKS, CONTROL))
    twin.wait(60)
    rss_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    size = sum(os.path.getsize(os.path.join(out, f)) for f in os.listdir(out))
    print(f"{seconds:g} s simulated ({ticks} ticks, {sent} commands): peak RSS {rss_kib / 1024:.1f} MiB, "
          f"recording {size / 2**20:.1f} MiB, exit {twin.returncode}")


if __name__ == "__main__":
    main()
