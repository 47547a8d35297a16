"""python -m fovea.bench_reader: the Python counterpart of `fovea bench-reader`.

Observes the raw gaze stream for --seconds and prints one JSON line
{"n","p50_us","p90_us","p99_us","impl"} of publish stamp (h.t_host_ns) to the
moment the batch is in hand, after discarding the first 200 records (page
faults, cold caches), exactly like the C reader, so the two compare directly.
Modes: shm_wait (futex), shm_spin (busy poll), shm_paced (timer, then poll), udp (--port).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from . import protocol as P
from .client import Client
from .errors import FoveaError, FoveaTimeout
from .udp import UdpSubscriber

WARMUP = 200


def summary_us(lat_us: np.ndarray) -> dict:
    if len(lat_us) == 0:
        return {"n": 0, "p50_us": None, "p90_us": None, "p99_us": None}
    p = np.percentile(lat_us, [50, 90, 99])
    return {"n": int(len(lat_us)), "p50_us": round(float(p[0]), 2), "p90_us": round(float(p[1]), 2),
            "p99_us": round(float(p[2]), 2)}


def observe(mode: str, seconds: float, runtime_dir=None, port: int = P.UDP_DEFAULT_PORT) -> np.ndarray:
    parts = []
    end = time.monotonic_ns() + int(seconds * 1e9)
    if mode == "udp":
        with UdpSubscriber("127.0.0.1", port, ["gaze"]) as u:
            while time.monotonic_ns() < end:
                try:
                    _, b = u.recv(0.1)
                except FoveaTimeout:
                    continue
                parts.append(time.monotonic_ns() - b["h"]["t_host_ns"])
    else:
        with Client(runtime_dir) as c:
            r = c.reader("gaze")
            wait = {"shm_spin": r.wait_spin, "shm_paced": r.wait_paced}.get(mode, r.wait)
            while time.monotonic_ns() < end:
                if not wait(0.1):
                    continue
                t = time.monotonic_ns()
                b, _ = r.read_new(64)
                parts.append(t - b["h"]["t_host_ns"])
    if not parts:
        return np.empty(0)
    return np.concatenate(parts)[WARMUP:].astype(np.float64) * 1e-3


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fovea.bench_reader", description=__doc__.split("\n\n")[0])
    ap.add_argument("--mode", choices=["shm_wait", "shm_spin", "shm_paced", "udp"], default="shm_wait")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--runtime-dir", default=None)
    ap.add_argument("--port", type=int, default=P.UDP_DEFAULT_PORT)
    a = ap.parse_args(argv)
    try:
        lat = observe(a.mode, a.seconds, a.runtime_dir, a.port)
    except FoveaError as e:
        print(f"python -m fovea.bench_reader ({a.mode}): {e}", file=sys.stderr)
        return 1
    out = summary_us(lat)
    out["impl"] = f"python {sys.version.split()[0]}"
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
