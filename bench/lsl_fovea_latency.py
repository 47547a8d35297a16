#!/usr/bin/env python3
"""Fovea stream -> LSL outlet -> pylsl inlet, against a running fovead.
Prints one JSON line:
  {"via": "native"|"bridge", "n":.., "p50_us":.., "p99_us":.., "outlet_cpu_us_per_sample":.., ...}

--via native: `fovea lsl gaze` (C++, liblsl through dlopen, sessions/lsl).
--via bridge: the alternative design, a Python process reading the segment
with the fovea Python client and pushing with pylsl (vectorised: one
push_chunk per batch with per-sample time stamps).

The latency of a sample is the inlet's local_clock() on arrival minus the
sample's LSL time stamp, which is the record's t_host_ns (the tracker's
read time, CLOCK_MONOTONIC = LSL's clock): the same quantity the shm and UDP
phases of `fovea bench latency` measure. The outlet's CPU cost per sample is
its user+system time over the measured window divided by the samples it sent.
LSL stays on loopback (bench/lsl_latency.py's configuration).
"""

import argparse
import json
import multiprocessing as mp
import os
import pathlib
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from lsl_latency import percentile, write_loopback_config  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK  # utime, stime


def bridge_main(runtime_dir, name, cfg):
    """The Python bridge: fovea client -> pylsl outlet, every gaze record as 30 doubles."""
    os.environ["LSLAPICFG"] = cfg
    import numpy as np
    import pylsl

    import fovea

    c = fovea.Client(runtime_dir)
    c.subscribe("gaze")
    r = c.reader("gaze")
    info = pylsl.StreamInfo(name, "Gaze", 30, 0, pylsl.cf_double64, name)
    out = pylsl.StreamOutlet(info, chunk_size=0, max_buffered=60)
    while True:
        r.wait(100)
        b, _ = r.read_new()
        if len(b) == 0:
            continue
        h, e = b["h"], b["eye"]
        cols = [h["seq"], h["t_host_ns"], h["t_device_ns"], h["device_id"], h["flags"]]
        for k in range(2):
            for f in ("x_norm", "y_norm", "x_px", "y_px", "pupil_mm"):
                cols.append(e[f][:, k])
            for j in range(3):
                cols.append(e["pos_mm"][:, k, j])
            cols.append(e["distance_mm"][:, k])
            cols.append(e["raw"][:, k, 0])
            cols.append(e["raw"][:, k, 1])
            cols.append(e["valid"][:, k])
        cols.append(b["source_seq"])
        x = np.column_stack([np.asarray(v, dtype=np.float64) for v in cols])
        out.push_chunk(x, list(h["t_host_ns"] * 1e-9), True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runtime-dir", required=True)
    ap.add_argument("--via", choices=("native", "bridge"), required=True)
    ap.add_argument("--fovea", default=str(HERE.parent / "build" / "bin" / "fovea"))
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--warmup", type=float, default=0.5)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="fovea-lsl-") as tmp:
        session = f"fovea-bench-{os.getpid()}-{int(time.time() * 1e6)}"
        cfg = write_loopback_config(tmp, session)
        os.environ["LSLAPICFG"] = cfg
        import pylsl

        name = f"{session}.gaze"
        if a.via == "native":
            proc = subprocess.Popen([a.fovea, "lsl", "gaze", "--prefix", f"{session}.", "--runtime-dir",
                                     a.runtime_dir], stderr=subprocess.DEVNULL, env=dict(os.environ))
            pid, stop = proc.pid, proc.terminate
        else:
            ctx = mp.get_context("spawn")
            proc = ctx.Process(target=bridge_main, args=(a.runtime_dir, name, cfg), daemon=True)
            proc.start()
            pid, stop = proc.pid, proc.terminate
        try:
            found = pylsl.resolve_byprop("name", name, 1, 15.0)
            if not found:
                raise RuntimeError(f"could not resolve {name}")
            inlet = pylsl.StreamInlet(found[0], max_buflen=10, recover=False)
            inlet.open_stream(10.0)
            t_end_warm = time.monotonic() + a.warmup
            while time.monotonic() < t_end_warm:
                inlet.pull_chunk(timeout=0.05)
            cpu0, lat, seqs = cpu_seconds(pid), [], []
            t_end = time.monotonic() + a.seconds
            while time.monotonic() < t_end:
                sample, ts = inlet.pull_sample(timeout=0.5)
                now = pylsl.local_clock()
                if sample is not None:
                    lat.append((now - ts) * 1e6)
                    seqs.append(sample[0])
            cpu1 = cpu_seconds(pid)
        finally:
            stop()
            (proc.wait if a.via == "native" else proc.join)(5)
    lat.sort()
    n = len(lat)
    gaps = sum(1 for x, y in zip(seqs, seqs[1:]) if y != x + 1)
    r = lambda v: None if v is None else round(v, 1)  # noqa: E731
    print(json.dumps({"via": a.via, "n": n, "p50_us": r(percentile(lat, 50)), "p90_us": r(percentile(lat, 90)),
                      "p99_us": r(percentile(lat, 99)), "gaps": gaps,
                      "outlet_cpu_us_per_sample": r((cpu1 - cpu0) / n * 1e6) if n else None,
                      "impl": f"pylsl {pylsl.__version__}, liblsl {pylsl.library_version()}"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
