"""fovea.ClockSync: map the daemon's timestamps (CLOCK_MONOTONIC ns of its
host, in every record header) to this client's clock, for a client on another
host, by NTP-style exchanges over UDP (docs/protocol.md section 5.2, as LSL's
time correction does). The same method as libfovea's fovea_clock_sync,
implemented independently:

    sync = fovea.ClockSync("10.0.0.5", port)
    est = sync.run()                    # 8 exchanges, the least-delayed one kept
    t_local = sync.to_local(rec["h"]["t_host_ns"])
    est.offset_ns, est.uncertainty_ns   # daemon - local, true within +-uncertainty

Each run's best exchange bounds the offset by half its round trip; runs spread
over time give the drift by a line fit weighted 1/bound^2, with a worst-case
bound. Rerun every few seconds to minutes.
"""

from __future__ import annotations

import math
import secrets
import select
import socket
import struct
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable, Deque, Optional

from . import protocol as P
from .errors import ArgumentError, DaemonError, NoDaemonError, NoDataError

_HDR = struct.Struct(P.DGRAM_HEADER.fmt)
_TIME = struct.Struct(P.TIME_BODY.fmt)
_RATE_MAX = P.CLOCK_DRIFT_MAX_PPM * 1e-6
_MIN_DRIFT_SPAN_NS = 100_000_000


@dataclass(frozen=True)
class ClockPoint:
    """One run's result: offset (daemon - local) at daemon time ref, true within +-bound."""
    ref_daemon_ns: int
    offset_ns: int
    bound_ns: int
    rtt_ns: int


@dataclass(frozen=True)
class ClockEstimate:
    offset_ns: int          # daemon - local at ref_daemon_ns
    uncertainty_ns: int     # |true offset - offset_ns| <= this at ref_daemon_ns
    rtt_ns: int             # round trip of the exchange used
    ref_daemon_ns: int
    drift_ppm: float = 0.0  # d(offset)/dt; 0 while unknown
    drift_bound_ppm: float = 0.0
    drift_valid: bool = False
    runs: int = 1
    answered: int = 0

    def to_local(self, t_daemon_ns: int) -> int:
        dt = t_daemon_ns - self.ref_daemon_ns
        return t_daemon_ns - self.offset_ns - round(self.drift_ppm * 1e-6 * dt)

    def to_daemon(self, t_local_ns: int) -> int:
        x = t_local_ns - self.ref_daemon_ns + self.offset_ns
        return self.ref_daemon_ns + round(x / (1.0 - self.drift_ppm * 1e-6))

    def bound(self, t_daemon_ns: int) -> int:
        """Bound on to_local's error at daemon time t (the drift, while unknown,
        assumed below CLOCK_DRIFT_MAX_PPM)."""
        rate = self.drift_bound_ppm * 1e-6 if self.drift_valid else _RATE_MAX
        return self.uncertainty_ns + math.ceil(rate * abs(t_daemon_ns - self.ref_daemon_ns)) + 1


def exchange_point(t0: int, t1: int, t2: int, t3: int) -> Optional[ClockPoint]:
    """offset ((t1 - t0) + (t2 - t3)) / 2 at the daemon's midpoint, bound half
    the round trip (widened for clock rates up to CLOCK_DRIFT_MAX_PPM apart);
    None for an impossible exchange (a clock that stepped back)."""
    proc = t2 - t1
    rtt = (t3 - t0) - proc
    if proc < 0 or rtt < 0:
        return None
    twice = (t1 - t0) + (t2 - t3)
    offset = twice // 2 if twice >= 0 else -(-twice // 2)  # truncated toward zero, as in C
    bound = math.ceil(0.5 * rtt * (1 + _RATE_MAX) + 0.5 * _RATE_MAX * proc) + 1
    return ClockPoint(t1 + proc // 2, offset, bound, rtt)


def fit(runs, answered: int = 0) -> ClockEstimate:
    """The estimate of a history of runs (newest last): the newest run's offset;
    drift by weighted least squares once the runs span 100 ms, with the
    worst-case bound sum(w |t - tm| bound) / sum(w (t - tm)^2)."""
    last = runs[-1]
    base = dict(offset_ns=last.offset_ns, uncertainty_ns=last.bound_ns, rtt_ns=last.rtt_ns,
                ref_daemon_ns=last.ref_daemon_ns, runs=len(runs), answered=answered)
    if len(runs) < 2 or last.ref_daemon_ns - runs[0].ref_daemon_ns < _MIN_DRIFT_SPAN_NS:
        return ClockEstimate(**base)
    w = [1.0 / (p.bound_ns * p.bound_ns) for p in runs]
    t = [float(p.ref_daemon_ns - last.ref_daemon_ns) for p in runs]
    o = [float(p.offset_ns - last.offset_ns) for p in runs]
    sw = sum(w)
    tm = sum(wi * ti for wi, ti in zip(w, t)) / sw
    om = sum(wi * oi for wi, oi in zip(w, o)) / sw
    stt = sum(wi * (ti - tm) ** 2 for wi, ti in zip(w, t))
    if stt <= 0:
        return ClockEstimate(**base)
    sto = sum(wi * (ti - tm) * (oi - om) for wi, ti, oi in zip(w, t, o))
    worst = sum(wi * abs(ti - tm) * p.bound_ns for wi, ti, p in zip(w, t, runs))
    return ClockEstimate(**base, drift_ppm=sto / stt * 1e6, drift_bound_ppm=worst / stt * 1e6, drift_valid=True)


class ClockSync:
    """Clock sync against the daemon at host:port. clock: the local clock to
    map to, a callable returning int ns (default time.monotonic_ns, which is
    CLOCK_MONOTONIC on Linux)."""

    def __init__(self, host: str = "127.0.0.1", port: int = P.UDP_DEFAULT_PORT, probes: int = 8,
                 interval_s: float = 0.002, timeout_s: float = 0.2, history: int = 32,
                 clock: Callable[[], int] = time.monotonic_ns):
        if not isinstance(probes, int) or not 1 <= probes <= 1000:
            raise ArgumentError(f"probes must be an integer in 1..1000, not {probes!r}")
        if not isinstance(history, int) or history < 1:
            raise ArgumentError(f"history must be a positive integer, not {history!r}")
        self.host, self.port = host, port or P.UDP_DEFAULT_PORT
        self.probes, self.interval_s, self.timeout_s = probes, interval_s, timeout_s
        self.clock = clock
        self.nonce = secrets.randbits(64)
        self.runs: Deque[ClockPoint] = deque(maxlen=history)
        self._estimate: Optional[ClockEstimate] = None
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.connect((host, self.port))
        except OSError as e:
            self.sock.close()
            raise NoDaemonError(f"clock sync: udp {host}:{self.port}: {e.strerror or e}") from None

    def close(self) -> None:
        self.sock.close()

    def __enter__(self) -> "ClockSync":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _probe(self) -> Optional[ClockPoint]:
        """One request and its reply; late replies to earlier requests are skipped."""
        t0 = self.clock()
        hdr = _HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, 1, P.DGRAM_TIME_REQUEST, 5, 0, 0, 0, 0, 0, 0)
        try:
            self.sock.send(hdr + _TIME.pack(self.nonce, t0, 0, 0))
        except OSError:
            return None  # ICMP port unreachable from an earlier try
        until = time.monotonic() + self.timeout_s
        while (left := until - time.monotonic()) > 0:
            if not select.select([self.sock], [], [], left)[0]:
                continue
            try:
                data = self.sock.recv(P.DGRAM_MAX)
            except ConnectionRefusedError:
                continue
            t3 = self.clock()
            try:
                d = P.decode_datagram(data)
            except Exception:
                continue  # not a datagram of ours: skipped
            kind = d["header"]["kind"]
            if kind == P.DGRAM_ERROR:
                raise DaemonError(f"the daemon at {self.host}:{self.port} refused the clock-sync request "
                                  f"(a daemon before clock sync?)")
            if kind != P.DGRAM_TIME_REPLY:
                continue
            b = d["time"]
            if b["client_nonce"] != self.nonce or b["t0_client_ns"] != t0:
                continue
            return exchange_point(t0, b["t1_daemon_ns"], b["t2_daemon_ns"], t3)
        return None

    def run(self) -> ClockEstimate:
        """One run of exchanges: the updated estimate. NoDaemonError when nothing answered."""
        best, answered = None, 0
        for k in range(self.probes):
            if k:
                time.sleep(self.interval_s)
            p = self._probe()
            if p is None:
                continue
            answered += 1
            if best is None or p.rtt_ns < best.rtt_ns:
                best = p
        if best is None:
            raise NoDaemonError(f"no clock-sync reply from a Fovea daemon at {self.host}:{self.port} "
                                f"({self.probes} tries of {self.timeout_s * 1000:g} ms)")
        self.runs.append(best)
        self._estimate = fit(self.runs, answered)
        return self._estimate

    @property
    def estimate(self) -> ClockEstimate:
        if self._estimate is None:
            raise NoDataError("no clock-sync run has succeeded yet")
        return self._estimate

    def to_local(self, t_daemon_ns: int) -> int:
        return self.estimate.to_local(t_daemon_ns)

    def to_daemon(self, t_local_ns: int) -> int:
        return self.estimate.to_daemon(t_local_ns)

    def bound(self, t_daemon_ns: int) -> int:
        return self.estimate.bound(t_daemon_ns)
