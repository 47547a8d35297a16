"""Runs real fovead processes for the Python client tests: each in a private
runtime folder under tmp_path, stopped with SIGTERM at the end."""

import ctypes
import os
import pathlib
import shutil
import signal
import subprocess
import time
import tomllib

import pytest

import fovea

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))


def sanitized_build() -> bool:
    """True for a build made by make test-asan/test-tsan (its memory use is the sanitizer's)."""
    try:
        cache = (BUILD / "CMakeCache.txt").read_text()
    except OSError:
        return False
    return any(line.startswith("CMAKE_CXX_FLAGS:") and "-fsanitize" in line for line in cache.splitlines())
FOVEAD = BUILD / "bin" / "fovead"
_PR_SET_PDEATHSIG = 1
_prctl = ctypes.CDLL(None, use_errno=True).prctl  # resolved here: the child between fork and exec loads nothing


def die_with_parent() -> None:
    """preexec_fn: SIGTERM to the child when pytest dies, so a run killed
    mid-test leaves no fovead on sockets and ptys later tests reuse."""
    _prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def wait_until(pred, timeout=5.0, step=0.005):
    """Polls pred() until it is true or timeout seconds pass; returns its last
    value. What a test waits on, instead of sleeping and then asserting."""
    deadline = time.monotonic() + timeout
    while True:
        v = pred()
        if v or time.monotonic() >= deadline:
            return v
        time.sleep(step)

# The scripted tracker's script, shared with the C++ tests (tests/e2e/scripted.h).
SCRIPT = tomllib.loads((ROOT / "tests" / "data" / "scripted_tracker.toml").read_text())
TARGETS = tuple((t["x"], t["y"]) for t in SCRIPT["targets"])  # the scripted gaze path, normalized screen units


def scripted_config(rate_hz=500, dwell_ms=SCRIPT["dwell_ms"], extra=""):
    (ax, ay), (bx, by) = TARGETS
    return f"""[udp]
port = 0

[[device]]
name = "scripted"
driver = "synthetic"
mode = "scripted"
rate_hz = {rate_hz}
noise_deg = {SCRIPT["noise_deg"]}
blink_rate_hz = {SCRIPT["blink_rate_hz"]}
script = [{{x = {ax}, y = {ay}, dwell_ms = {dwell_ms}}}, {{x = {bx}, y = {by}, dwell_ms = {dwell_ms}}}]
{extra}
"""


class Daemon:
    """One fovead process. start() returns once its control socket answers."""

    def __init__(self, runtime_dir: pathlib.Path, config: str, log: pathlib.Path):
        self.runtime_dir = runtime_dir
        self.config_path = runtime_dir.parent / "fovead.toml"
        self.config_path.write_text(config)
        self.log = log
        self.proc = None

    def start(self, timeout=5.0):
        if not FOVEAD.exists():
            pytest.skip(f"{FOVEAD} not built (set FOVEA_BUILD_DIR or run cmake --build build)")
        logf = open(self.log, "ab")
        self.proc = subprocess.Popen([str(FOVEAD), "--config", str(self.config_path), "--runtime-dir",
                                      str(self.runtime_dir)], stdout=logf, stderr=subprocess.STDOUT,
                                     preexec_fn=die_with_parent)
        logf.close()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"fovead exited with {self.proc.returncode}: {self.log.read_text()}")
            try:
                with fovea.Client(str(self.runtime_dir)) as c:
                    self.status = c.control({"cmd": "status"})
                return self
            except fovea.FoveaError:
                time.sleep(0.02)
        raise AssertionError(f"fovead did not answer within {timeout} s: {self.log.read_text()}")

    @property
    def udp_port(self) -> int:
        return self.status["udp"]["port"]

    def status_now(self) -> dict:
        """The daemon's status answer now (self.status is the one at start)."""
        with fovea.Client(str(self.runtime_dir)) as c:
            return c.control({"cmd": "status"})

    def stop(self, sig=signal.SIGTERM, timeout=5.0) -> int:
        if self.proc is None or self.proc.poll() is not None:
            return self.proc.returncode if self.proc else 0
        self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"fovead ignored signal {sig} for {timeout} s")


@pytest.fixture
def runtime_dir(tmp_path):
    d = tmp_path / "run"
    d.mkdir()
    return d


@pytest.fixture
def seg(runtime_dir):
    """Factory: seg(**kw) lays out a FakeSegment (fake_segment.py) in the runtime folder; closed after the test."""
    from fake_segment import FakeSegment
    made = []

    def make(**kw):
        s = FakeSegment(runtime_dir, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()


@pytest.fixture
def fovead(tmp_path, runtime_dir):
    """Factory: fovead(config_text) starts a daemon in this test's runtime folder."""
    started = []

    def start(config=None):
        d = Daemon(runtime_dir, config or scripted_config(), tmp_path / "fovead.log")
        started.append(d)
        return d.start()

    yield start
    for d in started:
        d.stop()


class RemoteHost:
    """A network namespace behind a veth pair: a "remote host" at .2 that
    reaches this one at .1 (host_addr), bounded to the pair, removed after."""

    def __init__(self, ns: str, net: str):
        self.ns, self.host_addr, self.addr = ns, f"{net}.1", f"{net}.2"

    def run(self, argv, timeout=30):
        """argv run inside the namespace: the CompletedProcess (text)."""
        return subprocess.run(["ip", "netns", "exec", self.ns, *argv], capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def remote_host():
    if os.geteuid() != 0 or not shutil.which("ip"):
        pytest.skip("network namespaces need root and iproute2's ip")
    ns, tag = f"fovea-remote-{os.getpid()}", f"{os.getpid() % 100000}"
    host_if, ns_if = f"fra{tag}", f"frb{tag}"
    net = f"10.{200 + os.getpid() % 50}.{os.getpid() % 250}"

    def ip(*a, ok=False):
        r = subprocess.run(["ip", *a], capture_output=True, text=True, timeout=10)
        if r.returncode and not ok:
            raise RuntimeError(f"ip {' '.join(a)}: {r.stderr.strip()}")

    try:
        try:
            ip("netns", "add", ns)
        except RuntimeError as e:
            pytest.skip(f"network namespaces unavailable here: {e}")
        ip("link", "add", host_if, "type", "veth", "peer", "name", ns_if)
        ip("link", "set", ns_if, "netns", ns)
        ip("addr", "add", f"{net}.1/30", "dev", host_if)
        ip("link", "set", host_if, "up")
        ip("-n", ns, "addr", "add", f"{net}.2/30", "dev", ns_if)
        ip("-n", ns, "link", "set", ns_if, "up")
        yield RemoteHost(ns, net)
    finally:
        ip("netns", "del", ns, ok=True)
        ip("link", "del", host_if, ok=True)
