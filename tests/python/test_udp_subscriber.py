"""UdpSubscriber against a scripted peer on a real UDP socket: handshake,
lease renewal, loss from dgram_seq gaps, generation changes, malformed data."""

import select
import socket
import struct
import time

import pytest

import fovea
import fovea.protocol as P
from conftest import wait_until
from fake_segment import FakeSegment
from udp_peer import UdpPeer, peers

HDR = struct.Struct(P.DGRAM_HEADER.fmt)
ACK = struct.Struct(P.ACK_BODY.fmt)


class Peer(UdpPeer):
    """Answers SUBSCRIBE with ACK (or ERROR) and records every request."""

    def __init__(self, lease_ms=1000, refuse=None, generation=77):
        self.lease_ms, self.refuse, self.generation = lease_ms, refuse, generation
        self.requests = []  # (monotonic time, decoded datagram)
        super().__init__()

    def answer(self, d, data, addr):
        self.requests.append((time.monotonic(), d))
        self.client = addr
        if d["header"]["kind"] == P.DGRAM_SUBSCRIBE:
            kind = P.DGRAM_ERROR if self.refuse else P.DGRAM_ACK
            body = ACK.pack(d["subscribe"]["client_nonce"], self.lease_ms, self.refuse or 0)
            self.sock.sendto(HDR.pack(P.DGRAM_MAGIC, 1, 0, kind, 0, 0, 0, 0, self.generation, 0, 0) + body, addr)

    def data(self, dgram_seq, first_seq, count=1, generation=None, stream=0, record_size=None, extra=b""):
        recs = b"".join(FakeSegment.record(first_seq + i) for i in range(count))
        hdr = HDR.pack(P.DGRAM_MAGIC, 1, 0, P.DGRAM_DATA, 0, stream, record_size or P.GAZE_SAMPLE.size, count,
                       self.generation if generation is None else generation, dgram_seq, first_seq)
        self.sock.sendto(hdr + recs + extra, self.client)


@pytest.fixture
def peer():
    yield from peers(Peer)


def test_subscribe_carries_the_options(peer):
    p = peer(lease_ms=1500)
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze", "gaze.filtered"], max_rate_hz=120, batch=4,
                             lease_ms=3000) as u:
        assert u.lease_ms == 1500 and u.generation == 77
        sub = p.requests[0][1]["subscribe"]
        assert sub == {"stream_mask": 3, "max_rate_hz": 120, "batch": 4, "lease_ms": 3000,
                       "client_nonce": u.nonce}
    assert wait_until(lambda: p.requests[-1][1]["header"]["kind"] == P.DGRAM_UNSUBSCRIBE), \
        "closing did not unsubscribe"


def test_lease_is_renewed_at_half_the_granted_lease(peer):
    p = peer(lease_ms=1000)
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze"]) as u:
        t_ack = time.monotonic()

        def renewals():
            return [t - t_ack for t, d in list(p.requests[1:]) if d["header"]["kind"] == P.DGRAM_SUBSCRIBE]

        deadline = time.monotonic() + 5
        while len(renewals()) < 2 and time.monotonic() < deadline:
            with pytest.raises(fovea.FoveaTimeout):  # recv renews while it waits
                u.recv(0.1)
        r = renewals()
        assert len(r) >= 2, r  # due at ~0.5 s and ~1.0 s
        assert r[0] < 0.9, f"the first renewal came {r[0]:.3f} s after the ACK of a 1 s lease"
        assert r[1] - r[0] > 0.25, f"renewed again {r[1] - r[0]:.3f} s later, not half a lease"


def test_gaps_count_as_lost_and_generations_restart_the_count(peer):
    p = peer()
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze"]) as u:
        p.data(0, 100)
        p.data(1, 101, count=3)
        p.data(4, 110)  # dgram 2 and 3 never arrive
        sid, b = u.recv(1.0)
        assert sid == 0 and [int(s) for s in b["h"]["seq"]] == [100]
        _, b = u.recv(1.0)
        assert [int(s) for s in b["h"]["seq"]] == [101, 102, 103] and u.lost == 0
        _, b = u.recv(1.0)
        assert int(b["h"]["seq"][0]) == 110 and u.lost == 2
        p.data(0, 0, generation=78)  # daemon restarted: its sequences start over
        _, b = u.recv(1.0)
        assert u.generation == 78 and u.lost == 2


def test_a_zero_timeout_takes_what_is_queued_without_blocking(peer):
    p = peer()
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze"]) as u:
        for k in range(3):
            p.data(k, 100 + k)
        time.sleep(0.2)  # all three are in the socket's queue
        got = [int(u.recv(0)[1]["h"]["seq"][0]) for _ in range(3)]
        assert got == [100, 101, 102]
        with pytest.raises(fovea.FoveaTimeout):
            u.recv(0)


def test_a_queued_datagram_is_taken_without_a_poll(peer):
    """recv tries the socket first and polls only when nothing is queued: a
    zero timeout never polls (one system call per datagram, not two)."""
    p = peer()
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze"]) as u:
        polls = []

        class CountingPoll:
            def __init__(self, real):
                self.real = real

            def poll(self, ms):
                polls.append(ms)
                return self.real.poll(ms)

        u._poll = CountingPoll(u._poll)
        for k in range(5):
            p.data(k, 100 + k)
        got, deadline = [], time.monotonic() + 10
        while len(got) < 5 and time.monotonic() < deadline:
            try:
                got.append(int(u.recv(0)[1]["h"]["seq"][0]))
            except fovea.FoveaTimeout:
                time.sleep(0.005)  # not arrived yet
        assert got == [100, 101, 102, 103, 104]
        assert polls == []
        p.data(5, 105)
        assert int(u.recv(10.0)[1]["h"]["seq"][0]) == 105  # a wait with a timeout still works


@pytest.mark.parametrize("kw,message", [
    ({"record_size": 100}, "record size 100"),
    ({"count": 2, "extra": b""}, "do not hold"),
    ({"extra": b"xx"}, "do not hold"),
    ({"stream": 42}, "stream 42"),
])
def test_malformed_data_raises_then_reception_goes_on(peer, kw, message):
    p = peer()
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze"]) as u:
        if kw.get("count") == 2:  # header says two records, body has one
            hdr = HDR.pack(P.DGRAM_MAGIC, 1, 0, P.DGRAM_DATA, 0, 0, P.GAZE_SAMPLE.size, 2, 77, 0, 0)
            p.sock.sendto(hdr + FakeSegment.record(0), p.client)
        else:
            p.data(0, 0, **kw)
        with pytest.raises(fovea.ProtocolError, match=message):
            u.recv(1.0)
        p.data(1, 1)
        _, b = u.recv(1.0)
        assert int(b["h"]["seq"][0]) == 1


def test_refused_subscription(peer):
    p = peer(refuse=P.DGRAM_ETOOMANY)
    with pytest.raises(fovea.DaemonError, match="status 2"):
        fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze"])


def test_nobody_listening():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    with pytest.raises(fovea.NoDaemonError, match="no answer"):
        fovea.UdpSubscriber("127.0.0.1", port, ["gaze"])


@pytest.mark.parametrize("streams", [[], [-1], [2**32], [True], [""], ["x" * 32], [1.5]])
def test_bad_streams(streams):
    """Refused before anything is sent (a name the daemon lacks is its to say: test_udp_streams.py)."""
    with pytest.raises(fovea.ArgumentError):
        fovea.UdpSubscriber("127.0.0.1", 1, streams)


def test_a_send_after_an_icmp_error_still_goes_out():
    """A request sent to a closed port leaves the socket's ICMP error pending,
    and Linux reports it at the next send: the shared exchange's send (used by
    the handshake, every renewal and the listing) retries it once, so the
    request goes out instead of raising, and arrives once the port is open."""
    from fovea.udp_exchange import send

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as port_owner:
        port_owner.bind(("127.0.0.1", 0))
        port = port_owner.getsockname()[1]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.connect(("127.0.0.1", port))
        sock.send(b"nobody")  # the port is closed: loopback queues the ICMP error
        # The precondition of the test: the error is pending (poll reports it without taking it).
        poller = select.poll()
        poller.register(sock, select.POLLERR)
        assert wait_until(lambda: any(ev & select.POLLERR for _, ev in poller.poll(0)), timeout=5), \
            "the ICMP error never became pending: the retry is not exercised"
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as listener:
            listener.bind(("127.0.0.1", port))
            listener.settimeout(2)
            send(sock, b"again")
            assert listener.recv(64) == b"again"
