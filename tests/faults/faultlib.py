"""Shared parts of the fault-injection scripts (docs/reliability.md): a real
fovead in a private runtime folder, clients, percentiles, JSON output. Each
script prints one JSON object; run_all.py runs them all."""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(ROOT / "clients" / "python"))
os.environ.setdefault("FOVEA_BUILD_DIR", str(BUILD))

import fovea  # noqa: E402

FOVEAD = BUILD / "bin" / "fovead"
SIM = BUILD / "bin" / "fovea-sim"


def synthetic_config(rate_hz=500, udp=True, extra=""):
    return f"""[udp]
enabled = {"true" if udp else "false"}
port = 0

[[device]]
name = "synthetic"
driver = "synthetic"
rate_hz = {rate_hz}
{extra}
"""


class Daemon:
    """One fovead; start() returns once its control socket answers."""

    def __init__(self, config: str, workdir: pathlib.Path):
        self.dir = workdir
        self.runtime = workdir / "run"
        self.runtime.mkdir(exist_ok=True)
        self.config = workdir / "fovead.toml"
        self.config.write_text(config)
        self.log = workdir / "fovead.log"
        self.proc = None

    def start(self, timeout=10.0):
        logf = open(self.log, "ab")
        self.proc = subprocess.Popen([str(FOVEAD), "--config", str(self.config), "--runtime-dir", str(self.runtime)],
                                     stdout=logf, stderr=subprocess.STDOUT)
        logf.close()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"fovead exited {self.proc.returncode}: {self.log.read_text()[-2000:]}")
            try:
                with fovea.Client(str(self.runtime)) as c:
                    self.status = c.control({"cmd": "status"})
                return self
            except fovea.FoveaError:
                time.sleep(0.01)
        raise RuntimeError("fovead did not answer")

    def kill(self, sig=signal.SIGKILL):
        self.proc.send_signal(sig)
        if sig in (signal.SIGKILL, signal.SIGTERM):
            self.proc.wait(10)

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGCONT)
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@contextlib.contextmanager
def daemon(config: str):
    with tempfile.TemporaryDirectory(prefix="fovea-fault-") as d:
        dm = Daemon(config, pathlib.Path(d))
        try:
            yield dm.start()
        finally:
            dm.stop()


def pct(values, q):
    """q-th percentile (nearest rank) of values; None if empty."""
    v = sorted(values)
    if not v:
        return None
    k = min(len(v) - 1, max(0, int(round(q / 100 * (len(v) - 1)))))
    return v[k]


def summary_ms(values_s):
    """median and p99 in ms of a list of seconds."""
    return {"n": len(values_s), "median_ms": round(pct(values_s, 50) * 1000, 2) if values_s else None,
            "p99_ms": round(pct(values_s, 99) * 1000, 2) if values_s else None}


def emit(name: str, result: dict) -> None:
    result = {"fault": name, "date": time.strftime("%Y-%m-%d", time.gmtime()), **result}
    print(json.dumps(result))
