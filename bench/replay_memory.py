#!/usr/bin/env python3
"""Replay memory and throughput against the length of the recording (docs/benchmarks.md "Replay memory").

For each length, writes a Fovea recording of 2 kHz gaze + 100 Hz head with the codec's own writer
(`xdf_fixture session`), then:
  replay: `fovea replay FILE --fast --paused --keep`: peak RSS (VmHWM) of fovea and of its replay daemon,
          and the raw gaze published per second of play (no subscribers);
  derived: fovead with the file as its xdf_replay device and every derived stream subscribed (as
          `fovea bench sessions`' replay_fast): samples/s and the daemon's VmHWM.
Prints one JSON object. --build DIR picks the fovea/fovead to measure (e.g. an older build, for a
before/after in the same run); xdf_fixture always comes from --fixture-build (default: --build).

  build/venv/bin/python bench/replay_memory.py --seconds 30,240,480 [--build build] [--tmp /tmp]
"""

import argparse
import json
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "clients" / "python"))
import fovea  # noqa: E402

DERIVED = ("gaze.filtered", "gaze.3d", "events", "metrics", "gaze.predicted")


def vm_hwm_mb(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmHWM:"):
            return round(int(line.split()[1]) / 1024, 1)
    return None


def client(rt, timeout=60):
    deadline = time.monotonic() + timeout
    while True:
        try:
            return fovea.Client(str(rt))
        except fovea.FoveaError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.02)


def device_message(c):
    return c.control({"cmd": "devices"})["devices"][0]["message"]


def play(c):
    """Starts a paused replay and waits for its end: (gaze published, seconds)."""
    while device_message(c) != 'paused: send "play"':
        time.sleep(0.005)
    t = time.monotonic()
    c.control({"cmd": "device", "name": "replay", "send": "play"})
    while device_message(c) != "replay finished":
        time.sleep(0.002)
    wall = time.monotonic() - t
    return {s["name"]: s["published"] for s in c.streams()}["gaze"], wall


def replay(bin_dir, path, work, tag):
    rt = work / f"rt-replay-{tag}"  # a fresh runtime folder: no stale segment of the last run to attach to
    t = time.monotonic()
    p = subprocess.Popen([str(bin_dir / "fovea"), "replay", str(path), "--fast", "--paused", "--keep",
                          "--runtime-dir", str(rt)], stderr=subprocess.DEVNULL)
    c = client(rt)
    ready = time.monotonic() - t
    daemon = int(open(f"/proc/{p.pid}/task/{p.pid}/children").read().split()[0])
    n, wall = play(c)
    out = {"gaze": n, "ready_s": round(ready, 3), "play_s": round(wall, 3), "samples_per_s": round(n / wall),
           "fovea_peak_rss_mb": vm_hwm_mb(p.pid), "fovead_peak_rss_mb": vm_hwm_mb(daemon)}
    c.close()
    p.send_signal(signal.SIGINT)
    p.wait(timeout=60)
    return out


def derived(bin_dir, path, work, tag):
    cfg = work / "derived.toml"
    cfg.write_text(f'[udp]\nport = 0\n\n[[device]]\nname = "replay"\ndriver = "xdf_replay"\npaused = true\n'
                   f'speed = 0\npath = "{path}"\n')
    rt = work / f"rt-derived-{tag}"
    p = subprocess.Popen([str(bin_dir / "fovead"), "--config", str(cfg), "--runtime-dir", str(rt), "--quiet"])
    c = client(rt)
    for s in DERIVED:
        c.subscribe(s)
    n, wall = play(c)
    out = {"gaze": n, "play_s": round(wall, 3), "samples_per_s": round(n / wall),
           "fovead_peak_rss_mb": vm_hwm_mb(p.pid)}
    c.close()
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=60)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", default="30,240,480", help="recording lengths, comma-separated")
    ap.add_argument("--rate", type=float, default=2000)
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--fixture-build", default=None)
    ap.add_argument("--tmp", default=tempfile.gettempdir())
    a = ap.parse_args()
    bin_dir = pathlib.Path(a.build) / "bin"
    fixture = pathlib.Path(a.fixture_build or a.build) / "bin" / "xdf_fixture"
    runs = []
    with tempfile.TemporaryDirectory(dir=a.tmp, prefix="fovea-replay-memory-") as d:
        work = pathlib.Path(d)
        for secs in (float(s) for s in a.seconds.split(",")):
            path = work / "session.xdf"
            subprocess.run([str(fixture), "session", str(path), str(secs), str(a.rate)], check=True)
            runs.append({"seconds": secs, "file_mb": round(path.stat().st_size / 1e6, 1),
                         "replay": replay(bin_dir, path, work, secs), "derived": derived(bin_dir, path, work, secs)})
            path.unlink()
    print(json.dumps({"build": str(bin_dir), "rate_hz": a.rate, "runs": runs,
                      "date": time.strftime("%Y-%m-%d", time.gmtime()), "host_cpus": os.cpu_count()}, indent=1))


if __name__ == "__main__":
    main()
