"""Slow and stuck readers: the writer's publish cadence (inter-record gaps of
t_host_ns, p99) with no reader, with 4 readers stopped by SIGSTOP in the
middle of their reads, and with 4 readers that sleep between reads."""

import os
import signal
import subprocess
import sys
import time

import fovea
from faultlib import ROOT, daemon, emit, pct, synthetic_config

RATE, SECONDS = 1000, 3.0

READER = """
import sys, time
sys.path.insert(0, {root!r})
import fovea
r = fovea.Client({rt!r}).reader("gaze")
while True:
    r.read_new(); r.latest(); time.sleep({sleep})
"""


def cadence(d):
    """p50/p99 of the gaps between consecutive records' t_host_ns over SECONDS."""
    r = fovea.Client(str(d.runtime)).reader("gaze")
    r.read_new()
    time.sleep(SECONDS)  # the ring (8192 slots) holds more than SECONDS at RATE
    recs, lost = r.read_new(max_records=100000)
    t = [int(x) for x in recs["h"]["t_host_ns"]]
    gaps = [(b - a) / 1e6 for a, b in zip(t, t[1:])]
    return {"records": len(t), "gap_p50_ms": round(pct(gaps, 50), 3), "gap_p99_ms": round(pct(gaps, 99), 3)}


def with_readers(d, sleep, stop):
    procs = [subprocess.Popen([sys.executable, "-c", READER.format(root=str(ROOT / "clients" / "python"),
                                                                  rt=str(d.runtime), sleep=sleep)])
             for _ in range(4)]
    time.sleep(0.5)
    if stop:
        for p in procs:
            os.kill(p.pid, signal.SIGSTOP)
    try:
        return cadence(d)
    finally:
        for p in procs:
            os.kill(p.pid, signal.SIGKILL)
            p.wait()


def main():
    with daemon(synthetic_config(RATE, udp=False)) as d:
        alone = cadence(d)
        stuck = with_readers(d, 0.001, True)
        slow = with_readers(d, 0.5, False)
    emit("slow or stuck reader", {"rate_hz": RATE, "seconds": SECONDS, "no_reader": alone,
                                  "four_readers_sigstopped": stuck, "four_readers_sleeping_0.5s": slow})


if __name__ == "__main__":
    main()
