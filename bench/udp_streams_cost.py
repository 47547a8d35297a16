#!/usr/bin/env python3
"""What naming a stream costs a Python UDP client (docs/protocol.md §5.3):
fovea.udp_streams (the listing over UDP, paged) beside Client.streams() (the
segment), and opening a UdpSubscriber by a non-classic name (listing, then
handshake) beside one by a classic name (handshake only). Starts its own
fovead with a primary tracker and `--trackers` more, each with five derived
streams (7 + 1 + 6 per tracker streams: 26 for the default 3, two pages).
Prints one JSON object: per case p50_us, p99_us, n. Loopback only.

    FOVEA_BUILD_DIR=$PWD/build build/venv/bin/python bench/udp_streams_cost.py
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "clients" / "python"))
import fovea  # noqa: E402

DERIVED = '["gaze.filtered", "gaze.3d", "events", "metrics", "gaze.predicted"]'


def config(trackers):
    out = "[udp]\nport = 0\n"
    for k in range(trackers + 1):
        name = "main" if k == 0 else f"t{k}"
        out += (f'\n[[device]]\nname = "{name}"\ndriver = "synthetic"\nmode = "constant"\nrate_hz = 250\n'
                + (f"derived = {DERIVED}\n" if k else ""))
    return out


def timed(fn, n):
    ts = []
    for _ in range(n):
        t = time.perf_counter_ns()
        fn()
        ts.append((time.perf_counter_ns() - t) / 1000)
    ts.sort()
    return {"p50_us": round(ts[n // 2], 1), "p99_us": round(ts[min(n - 1, int(n * 0.99))], 1), "n": n}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trackers", type=int, default=3, help="trackers besides the primary one")
    ap.add_argument("-n", type=int, default=300, help="repetitions per case")
    args = ap.parse_args()
    fovead = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build")) / "bin" / "fovead"
    with tempfile.TemporaryDirectory() as tmp:
        run = pathlib.Path(tmp) / "run"
        run.mkdir()
        cfg = pathlib.Path(tmp) / "fovead.toml"
        cfg.write_text(config(args.trackers))
        proc = subprocess.Popen([str(fovead), "--config", str(cfg), "--runtime-dir", str(run)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            c = None
            for _ in range(250):
                try:
                    c = fovea.Client(str(run))
                    port = c.control({"cmd": "status"})["udp"]["port"]
                    break
                except fovea.FoveaError:
                    time.sleep(0.02)
            else:
                raise SystemExit("fovead did not start")
            out = {"streams": len(c.streams()), "trackers": args.trackers + 1}
            out["udp_streams"] = timed(lambda: fovea.udp_streams("127.0.0.1", port), args.n)
            out["client_streams"] = timed(c.streams, args.n)
            out["subscriber_by_name"] = timed(
                lambda: fovea.UdpSubscriber("127.0.0.1", port, ["gaze@t1"]).close(), args.n)
            out["subscriber_classic"] = timed(lambda: fovea.UdpSubscriber("127.0.0.1", port, ["gaze"]).close(), args.n)
            c.close()
            print(json.dumps(out))
        finally:
            proc.terminate()
            proc.wait()


if __name__ == "__main__":
    main()
