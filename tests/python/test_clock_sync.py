"""Clock sync (docs/sessions.md "Clock sync"), Python client against a real
fovead over real UDP: a client clock that is offset and drifting maps daemon
timestamps to itself within the bound it measured. Both clocks derive from
this host's CLOCK_MONOTONIC, so the truth is exact. Also: an asymmetric path
(a relay that delays only requests), a daemon that refuses the request, no
daemon, and a remote host in a network namespace over a veth pair."""

import json
import socket
import sys
import threading
import time

import pytest

import fovea
from fovea import clock as fclock

from conftest import ROOT, scripted_config


class SkewedClock:
    """local(t) = offset + t + t * ppm / 1e6 on CLOCK_MONOTONIC, exactly."""

    def __init__(self, offset_ns, ppm):
        self.offset_ns, self.ppm = offset_ns, ppm

    def at(self, mono_ns):
        return self.offset_ns + mono_ns + mono_ns * self.ppm // 1_000_000

    def __call__(self):
        return self.at(time.monotonic_ns())


def drift_from(seen):
    """Drift and its bound as docs/sessions.md defines them, from each run's
    own (offset, bound, reference time): the line through the offsets weighted
    by 1/u², and sum(w·|t − t̄|·u) / sum(w·(t − t̄)²). Exact integers first."""
    off0, ref0 = seen[-1][0], seen[-1][2]
    w = [1.0 / (u * u) for _, u, _ in seen]
    t = [float(ref - ref0) for _, _, ref in seen]
    o = [float(off - off0) for off, _, _ in seen]
    tm = sum(wi * ti for wi, ti in zip(w, t)) / sum(w)
    om = sum(wi * oi for wi, oi in zip(w, o)) / sum(w)
    stt = sum(wi * (ti - tm) ** 2 for wi, ti in zip(w, t))
    sto = sum(wi * (ti - tm) * (oi - om) for wi, ti, oi in zip(w, t, o))
    worst = sum(wi * abs(ti - tm) * u for wi, ti, (_, u, _) in zip(w, t, seen))
    return sto / stt * 1e6, worst / stt * 1e6


def check_runs(sync, clk, runs=5, gap_s=0.12):
    est = None
    seen = []
    for k in range(runs):
        if k:
            time.sleep(gap_s)
        est = sync.run()
        seen.append((est.offset_ns, est.uncertainty_ns, est.ref_daemon_ns))
        assert est.uncertainty_ns >= est.rtt_ns // 2
        # Half the round trip, widened for a client clock up to 0.1 % slow and
        # the daemon's time inside (under the 200 ms timeout: 100 us), no more.
        assert est.uncertainty_ns <= est.rtt_ns * (1 + 1e-3) / 2 + 100_002, f"bound wider than its round trip: {est}"
        assert est.uncertainty_ns < 50_000_000, f"round trip above 100 ms: {est}"
        for t in (est.ref_daemon_ns, time.monotonic_ns(), est.ref_daemon_ns - 200_000_000):
            err = sync.to_local(t) - clk.at(t)
            assert abs(err) <= sync.bound(t), f"run {k}: error {err} ns > bound {sync.bound(t)} ({est})"
            assert abs(sync.to_daemon(sync.to_local(t)) - t) <= 2
    assert est.drift_valid and est.runs == runs
    assert abs(est.drift_ppm + clk.ppm) <= est.drift_bound_ppm, est
    # Both follow from the runs' own reports, so neither can be inflated.
    drift, bound = drift_from(seen)
    assert est.drift_ppm == pytest.approx(drift, rel=1e-6, abs=1e-6), (est, drift)
    assert est.drift_bound_ppm == pytest.approx(bound, rel=1e-6), (est, bound)
    return est


@pytest.mark.parametrize("offset_ns,ppm", [(3_700_000_123, 400), (-1_760_000_000_000_000_000, -250)])
def test_offset_and_drift_within_the_measured_bound(fovead, offset_ns, ppm):
    d = fovead(scripted_config(100))
    clk = SkewedClock(offset_ns, ppm)
    with fovea.ClockSync(port=d.udp_port, clock=clk) as sync:
        check_runs(sync, clk)


class DelayingRelay:
    """UDP relay on loopback that holds each request for delay_s before passing
    it on and passes replies at once: a path whose delays are asymmetric."""

    def __init__(self, daemon_port, delay_s):
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.bind(("127.0.0.1", 0))
        self.back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.back.connect(("127.0.0.1", daemon_port))
        self.port = self.front.getsockname()[1]
        self.delay_s, self.client, self.stop = delay_s, None, False
        self.threads = [threading.Thread(target=f, daemon=True) for f in (self._up, self._down)]
        for t in self.threads:
            t.start()

    def _up(self):
        self.front.settimeout(0.1)
        while not self.stop:
            try:
                data, self.client = self.front.recvfrom(2048)
            except socket.timeout:
                continue
            time.sleep(self.delay_s)
            self.back.send(data)

    def _down(self):
        self.back.settimeout(0.1)
        while not self.stop:
            try:
                data = self.back.recv(2048)
            except (socket.timeout, ConnectionRefusedError):
                continue
            self.front.sendto(data, self.client)

    def close(self):
        self.stop = True
        for t in self.threads:
            t.join()
        self.front.close()
        self.back.close()


def test_an_asymmetric_path_errs_by_half_the_asymmetry_and_stays_within_the_bound(fovead):
    d = fovead(scripted_config(100))
    relay = DelayingRelay(d.udp_port, 0.004)
    try:
        clk = SkewedClock(-5_000_000_000, 150)
        with fovea.ClockSync(port=relay.port, clock=clk, probes=4, timeout_s=1.0) as sync:
            est = check_runs(sync, clk, runs=3, gap_s=0.1)
            # The 4 ms held upstream biases the offset by about 2 ms, always the same way;
            # the round trip includes those 4 ms, so the bound covers it.
            err = sync.to_local(est.ref_daemon_ns) - clk.at(est.ref_daemon_ns)
            assert est.uncertainty_ns >= 2_000_000
            assert 0 < -err <= sync.bound(est.ref_daemon_ns), (err, est)
    finally:
        relay.close()


def test_a_daemon_that_refuses_the_request_is_named():
    srv = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    srv.bind(("127.0.0.1", 0))

    def answer():  # a daemon before clock sync: ERROR, status 3, for an unknown kind
        data, peer = srv.recvfrom(2048)
        h = fovea.protocol.encode_datagram({"header": dict(
            magic=fovea.protocol.DGRAM_MAGIC, version=1, minor=1, kind=fovea.protocol.DGRAM_ERROR, header_words=5,
            stream_id=0, record_size=0, count=0, generation=0, dgram_seq=0, first_seq=0),
            "ack": dict(client_nonce=0, lease_ms=0, status=3)})
        srv.sendto(h, peer)

    t = threading.Thread(target=answer, daemon=True)
    t.start()
    with fovea.ClockSync(port=srv.getsockname()[1]) as sync:
        with pytest.raises(fovea.DaemonError, match="refused the clock-sync request"):
            sync.run()
        with pytest.raises(fovea.NoDataError):
            sync.estimate
    t.join()
    srv.close()


def test_no_daemon_is_an_error_naming_the_address():
    with fovea.ClockSync(port=9, probes=2, timeout_s=0.05) as sync:
        with pytest.raises(fovea.NoDaemonError, match="127.0.0.1:9"):
            sync.run()


def test_exchange_arithmetic_against_hand_computed_values():
    # Daemon 1000 ns ahead, 30 ns up, 50 ns down, 7 ns inside the daemon.
    p = fclock.exchange_point(t0=0, t1=1030, t2=1037, t3=87)
    assert p.rtt_ns == 80 and p.offset_ns == 990  # error (30 - 50) / 2 = -10
    assert abs(p.offset_ns - 1000) <= p.bound_ns and p.bound_ns == 42
    assert fclock.exchange_point(0, 10, 5, 20) is None  # daemon time ran backwards


NETNS_CLIENT = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
import fovea
offset, ppm = 2_000_000_000, 300
clk = lambda: offset + time.monotonic_ns() + time.monotonic_ns() * ppm // 1_000_000
out = []
with fovea.ClockSync(sys.argv[2], int(sys.argv[3]), clock=clk) as s:
    for k in range(3):
        time.sleep(0.1 if k else 0)
        e = s.run()
        t = e.ref_daemon_ns
        out.append(dict(err=s.to_local(t) - (offset + t + t * ppm // 1_000_000), bound=s.bound(t), rtt=e.rtt_ns))
print(json.dumps(out))
"""


def test_remote_host_in_a_network_namespace(fovead, remote_host):
    """The daemon in this namespace, the client in another behind a veth pair."""
    h = remote_host
    d = fovead(scripted_config(100).replace("[udp]\nport = 0", f'[udp]\nbind = "{h.host_addr}"\nport = 0'))
    r = h.run([sys.executable, "-c", NETNS_CLIENT, str(ROOT / "clients" / "python"), h.host_addr, str(d.udp_port)])
    assert r.returncode == 0, r.stderr
    for run in json.loads(r.stdout):
        assert abs(run["err"]) <= run["bound"], run
