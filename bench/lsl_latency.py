#!/usr/bin/env python3
"""LSL reference latency: a pylsl outlet in one process, an inlet in another,
loopback only. Prints one JSON line:
  {"n":..,"p50_us":..,"p90_us":..,"p99_us":..,"impl":"pylsl <version>", ...}

Each sample is two doubles: pylsl.local_clock() at send time and a counter.
The inlet computes local_clock() - t_send on arrival (both processes read the
same CLOCK_MONOTONIC), drops the warm-up, and reports percentiles; "missing"
counts samples sent after the warm-up that never arrived.

Nothing leaves the machine: a temporary lsl_api.cfg (via LSLAPICFG, set before
liblsl loads) disables IPv6, resolves at machine scope with 127.0.0.1 as the
only multicast address and known peer, binds to 127.0.0.1 and uses a private
session id so that no other LSL program on the host is seen or disturbed.

`fovea bench latency` runs this with build/venv/bin/python.
"""

import argparse
import json
import multiprocessing as mp
import os
import statistics
import sys
import tempfile
import time

LSL_CFG = """[ports]
IPv6 = disable

[multicast]
ResolveScope = machine
ListenAddress = 127.0.0.1
MachineAddresses = {{127.0.0.1}}
AddressesOverride = {{127.0.0.1}}
TTLOverride = 0

[lab]
KnownPeers = {{127.0.0.1}}
SessionID = {session}

[log]
level = -2
"""

END = -1.0  # counter value of the end-of-run marker


def write_loopback_config(directory: str, session: str) -> str:
    path = os.path.join(directory, "lsl_api.cfg")
    with open(path, "w") as f:
        f.write(LSL_CFG.format(session=session))
    return path


def percentile(sorted_values, p):
    """Nearest-rank percentile of an ascending list."""
    if not sorted_values:
        return None
    k = max(0, min(len(sorted_values) - 1, int(round(p / 100 * len(sorted_values) + 0.5)) - 1))
    return sorted_values[k]


def outlet_main(cfg, name, rate, total_s, ready):
    """Pushes [local_clock(), counter] at rate Hz for total_s seconds, then END."""
    os.environ["LSLAPICFG"] = cfg
    import pylsl

    info = pylsl.StreamInfo(name, "fovea-bench", 2, rate, pylsl.cf_double64, name)
    outlet = pylsl.StreamOutlet(info, chunk_size=1, max_buffered=10)
    ready.set()
    if not outlet.wait_for_consumers(15.0):
        return
    time.sleep(0.2)  # let the inlet's receive thread settle
    period = 1.0 / rate
    start = pylsl.local_clock()
    k = 0
    n = int(total_s * rate)
    while k < n:
        due = start + k * period
        while True:  # sleep coarse, then spin the last 200 us for an even rate
            left = due - pylsl.local_clock()
            if left <= 0:
                break
            if left > 0.0003:
                time.sleep(left - 0.0002)
        outlet.push_sample([pylsl.local_clock(), float(k)], 0.0, True)
        k += 1
    for _ in range(5):  # the marker, repeated in case the inlet is slow to drain
        outlet.push_sample([pylsl.local_clock(), END], 0.0, True)
        time.sleep(0.05)
    time.sleep(0.5)


def run(seconds: float, rate: float, warmup: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="fovea-lsl-") as tmp:
        session = f"fovea-bench-{os.getpid()}-{int(time.time() * 1e6)}"
        cfg = write_loopback_config(tmp, session)
        os.environ["LSLAPICFG"] = cfg  # before pylsl loads liblsl in this process
        import pylsl

        ctx = mp.get_context("spawn")  # a fresh process: no liblsl threads forked
        ready = ctx.Event()
        child = ctx.Process(target=outlet_main, args=(cfg, session, rate, warmup + seconds, ready), daemon=True)
        child.start()
        try:
            if not ready.wait(15):
                raise RuntimeError("LSL outlet process did not start")
            found = pylsl.resolve_byprop("name", session, 1, 10.0)
            if not found:
                raise RuntimeError("could not resolve the LSL outlet over loopback")
            inlet = pylsl.StreamInlet(found[0], max_buflen=10, max_chunklen=1, recover=False)
            inlet.open_stream(10.0)
            skip = int(warmup * rate)
            lat_us, seen = [], 0
            sent_after_warmup = int(seconds * rate)
            deadline = time.monotonic() + warmup + seconds + 20
            while time.monotonic() < deadline:
                sample, _ts = inlet.pull_sample(timeout=2.0)
                now = pylsl.local_clock()
                if sample is None:
                    if not child.is_alive():
                        break
                    continue
                if sample[1] == END:
                    break
                if sample[1] >= skip:
                    lat_us.append((now - sample[0]) * 1e6)
                    seen += 1
            inlet.close_stream()
        finally:
            child.join(5)
            if child.is_alive():
                child.terminate()
        lat_us.sort()
        r = lambda v: None if v is None else round(v, 1)  # noqa: E731
        return {
            "n": len(lat_us),
            "p50_us": r(percentile(lat_us, 50)),
            "p90_us": r(percentile(lat_us, 90)),
            "p99_us": r(percentile(lat_us, 99)),
            "impl": f"pylsl {pylsl.__version__}",
            "liblsl": pylsl.library_version(),
            "rate_hz": rate,
            "seconds": seconds,
            "missing": max(0, sent_after_warmup - seen),
            "mean_us": r(statistics.fmean(lat_us)) if lat_us else None,
        }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="measured seconds (after the warm-up)")
    ap.add_argument("--rate", type=float, default=2000.0, help="samples per second")
    ap.add_argument("--warmup", type=float, default=0.5, help="seconds discarded at the start")
    a = ap.parse_args(argv)
    if a.seconds <= 0 or a.rate <= 0 or a.warmup < 0:
        ap.error("--seconds and --rate must be positive, --warmup non-negative")
    try:
        out = run(a.seconds, a.rate, a.warmup)
    except Exception as e:  # one JSON line either way: the CLI parses stdout
        print(json.dumps({"error": f"{type(e).__name__}: {e}"}))
        return 1
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
