"""UDP subscriptions from another host prove their address first (issue 11,
docs/protocol.md §5.1): a real fovead bound to every address, subscribers on
this machine's non-loopback address (as a lab PC would be). A subscriber that
never answers the CHALLENGE stands for a forged source address: the forger
cannot see the challenge either."""

import socket
import struct
import time

import pytest

import fovea
import fovea.protocol as P
from conftest import scripted_config, wait_until

HDR = struct.Struct(P.DGRAM_HEADER.fmt)
SUB = struct.Struct(P.SUBSCRIBE_BODY.fmt)


def lan_address():
    """This host's address on a non-loopback interface (no packet is sent)."""
    for probe in ("192.0.2.1", "10.255.255.254", "8.8.8.8"):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.connect((probe, 9))
            addr = s.getsockname()[0]
        except OSError:
            continue
        finally:
            s.close()
        if not addr.startswith("127."):
            return addr
    return None


LAN = lan_address()
needs_lan = pytest.mark.skipif(LAN is None, reason="no non-loopback IPv4 address on this machine")


def lan_daemon(fovead):
    return fovead(scripted_config().replace("port = 0", 'port = 0\nbind = "0.0.0.0"'))


def subscribe_1_0(mask=1, nonce=99, lease_ms=60000):
    return HDR.pack(P.DGRAM_MAGIC, 1, 0, P.DGRAM_SUBSCRIBE, 0, 0, 0, 0, 0, 0, 0) + SUB.pack(mask, 0, 1, lease_ms, nonce)


def udp_status(runtime_dir):
    with fovea.Client(str(runtime_dir)) as c:
        return c.control({"cmd": "status"})["udp"]


@needs_lan
def test_unproven_subscribes_get_a_challenge_no_data_and_no_table_entry(fovead, runtime_dir):
    d = lan_daemon(fovead)
    forged = []
    for _ in range(70):  # more than the 64-entry table
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind((LAN, 0))
        s.settimeout(1.0)
        s.sendto(subscribe_1_0(), (LAN, d.udp_port))
        forged.append(s)
    reply, _ = forged[0].recvfrom(2048)
    dg = P.decode_datagram(reply)
    assert dg["header"]["kind"] == P.DGRAM_CHALLENGE
    assert len(reply) <= len(subscribe_1_0())  # nothing to amplify
    assert udp_status(runtime_dir)["subscribers"] == 0
    forged[0].settimeout(0.5)
    with pytest.raises(socket.timeout):  # no data streams to an address that never proved itself
        while True:
            more, _ = forged[0].recvfrom(2048)
            assert P.decode_datagram(more)["header"]["kind"] == P.DGRAM_CHALLENGE
    for s in forged:
        s.close()
    # The table is still free for a client that proves its address.
    with fovea.UdpSubscriber(host=LAN, port=d.udp_port, streams=["gaze"]) as sub:
        assert sub.cookie is not None
        sid, recs = sub.recv(timeout=2.0)
        assert sid == P.STREAM_GAZE and len(recs) >= 1


@needs_lan
def test_a_forged_unsubscribe_kicks_nobody(fovead, runtime_dir):
    d = lan_daemon(fovead)
    with fovea.UdpSubscriber(host=LAN, port=d.udp_port, streams=["gaze"]) as sub:
        sub.recv(timeout=2.0)
        # The forger knows the victim's address and port but not its cookie.
        bad = udp_status(runtime_dir)["bad_datagrams"]
        sub.sock.send(HDR.pack(P.DGRAM_MAGIC, 1, 0, P.DGRAM_UNSUBSCRIBE, 0, 0, 0, 0, 0, 0, 0))
        assert wait_until(lambda: udp_status(runtime_dir)["bad_datagrams"] == bad + 1), "the forgery was not seen"
        t_end = time.monotonic() + 0.5
        got = 0
        while time.monotonic() < t_end:
            got += len(sub.recv(timeout=2.0)[1])
        assert got > 0 and udp_status(runtime_dir)["subscribers"] == 1
    # The real unsubscribe (with the cookie) is honoured.
    assert wait_until(lambda: udp_status(runtime_dir)["subscribers"] == 0), udp_status(runtime_dir)


def test_loopback_1_0_subscriber_needs_no_cookie(fovead, runtime_dir):
    d = fovead()
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.settimeout(2.0)
    s.sendto(subscribe_1_0(lease_ms=2000), ("127.0.0.1", d.udp_port))
    kinds = set()
    t_end = time.monotonic() + 2.0
    while P.DGRAM_DATA not in kinds and time.monotonic() < t_end:
        kinds.add(P.decode_datagram(s.recvfrom(2048)[0])["header"]["kind"])
    assert P.DGRAM_ACK in kinds and P.DGRAM_DATA in kinds and P.DGRAM_CHALLENGE not in kinds
    s.close()


@needs_lan
def test_one_address_cannot_take_the_whole_subscriber_table(fovead, runtime_dir):
    """Every socket of one program (every local user: they share 127.0.0.1)
    takes at most [udp] max_per_host entries; another host still gets in."""
    d = fovead(scripted_config().replace("port = 0", 'port = 0\nbind = "0.0.0.0"\nmax_subscribers = 8\n'
                                                     'max_per_host = 3'))
    port = d.status["udp"]["port"]
    held = []
    try:
        for _ in range(3):
            held.append(fovea.UdpSubscriber("127.0.0.1", port, streams=["gaze"]))
        with pytest.raises(fovea.DaemonError, match="status 2"):
            fovea.UdpSubscriber("127.0.0.1", port, streams=["gaze"])
        assert udp_status(runtime_dir)["subscribers"] == 3, "the refused one holds no entry"
        # From this machine's LAN address: another source, with a table entry of its own.
        with fovea.UdpSubscriber(LAN, port, streams=["gaze"]) as other:
            sid, recs = other.recv(timeout=2.0)
            assert sid == 0 and len(recs) > 0
            assert udp_status(runtime_dir)["subscribers"] == 4
        for h in held:  # the first three keep their data
            assert len(h.recv(timeout=2.0)[1]) > 0
    finally:
        for h in held:
            h.close()
