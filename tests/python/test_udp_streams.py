"""The stream table over UDP (docs/protocol.md §5.3) from the Python client:
the codec of kinds 10 and 11, fovea.udp_streams paging against a real
fovead with more streams than one reply holds, raw requests of several
lengths (a reply is never longer than its request), malformed requests, and
UdpSubscriber by stream name, across a restart that renumbers the streams."""

import collections
import json
import math
import socket
import struct
import sys
import threading
import time

import pytest

import fovea
import fovea.protocol as P
from fake_segment import FakeSegment
from udp_peer import UdpPeer, peers

HDR = struct.Struct(P.DGRAM_HEADER.fmt)
BODY = struct.Struct(P.STREAMS_BODY.fmt)
ENTRY = struct.Struct(P.STREAM_ENTRY.fmt)
ACK = struct.Struct(P.ACK_BODY.fmt)
DERIVED = '["gaze.filtered", "gaze.3d", "events", "metrics", "gaze.predicted"]'
X = {"main": 0.5, "a": 0.35, "hmd": 0.2, "b": 0.7, "c": 0.9}  # each tracker's constant gaze (to 0.01): who sent a record


def tracker(name, derived=True):
    return (f'\n[[device]]\nname = "{name}"\ndriver = "synthetic"\nmode = "constant"\nx = {X[name]}\ny = 0.5\n'
            f'rate_hz = 250\nnoise_deg = 0\nblink_rate_hz = 0\n' + (f"derived = {DERIVED}\n" if derived else ""))


def config(names=("main", "hmd", "b", "c"), port=0):
    """The first tracker is primary (the classic streams); each other one has
    gaze@NAME and its five derived streams."""
    return f"[udp]\nport = {port}\n" + "".join(tracker(n, k > 0) for k, n in enumerate(names))


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def header(kind, minor=1):
    return HDR.pack(P.DGRAM_MAGIC, 1, minor, kind, 5 if minor else 0, 0, 0, 0, 0, 0, 0)


def body(nonce, first=0, total=0, count=0, entry_size=0):
    return BODY.pack(nonce, first, total, count, entry_size, 0, 0)


def request(nonce=7, first=0, length=P.DGRAM_MAX, minor=1):
    d = header(P.DGRAM_STREAMS_REQUEST, minor) + body(nonce, first)
    return d + bytes(length - len(d))


def ask(port, data):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.settimeout(5.0)
        s.sendto(data, ("127.0.0.1", port))
        return s.recv(65536)


def udp_status(runtime_dir):
    with fovea.Client(str(runtime_dir)) as c:
        return c.control({"cmd": "status"})["udp"]


def eventually(check, timeout=5.0):
    deadline = time.monotonic() + timeout
    while not check():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


# ---------------------------------------------------------------- the codec

def entry(i, name):
    return {"name": name, "stream_id": i, "record_type": P.REC_GAZE, "record_size": P.GAZE_SAMPLE.size,
            "flags": P.STREAM_ACTIVE}


def reply_dict(count, total=30, first=0, entry_size=P.STREAM_ENTRY.size):
    return {"header": P.decode(P.DGRAM_HEADER, header(P.DGRAM_STREAMS_REPLY)),
            "streams": {"client_nonce": 9, "first": first, "total": total, "count": count,
                        "entry_size": entry_size, "reserved16": 0, "reserved": 0},
            "entries": [entry(first + i, f"s{first + i}") for i in range(count)]}


def test_codec_round_trips_request_and_reply():
    raw = request(nonce=5, first=23, length=200)
    d = P.decode_datagram(raw)
    assert d["streams"] == {"client_nonce": 5, "first": 23, "total": 0, "count": 0, "entry_size": 0,
                            "reserved16": 0, "reserved": 0}
    assert d["padding"] == 200 - P.streams_request_len(0)
    assert P.encode_datagram(d) == raw
    rep = reply_dict(3)
    raw = P.encode_datagram(rep)
    assert len(raw) == P.streams_request_len(3)
    assert P.decode_datagram(raw) == rep


def test_codec_refuses_a_reply_whose_entries_do_not_fit_and_1_0_headers():
    raw = P.encode_datagram(reply_dict(3))
    with pytest.raises(fovea.ProtocolError, match="says 3 entries"):
        P.decode_datagram(raw[:-1])
    for kind in (P.DGRAM_STREAMS_REQUEST, P.DGRAM_STREAMS_REPLY):
        with pytest.raises(fovea.ProtocolError, match="1.0 datagram of kind"):
            P.decode_datagram(header(kind, minor=0) + body(1))
    with pytest.raises(fovea.ProtocolError, match="STREAMS body is 23 bytes"):
        P.decode_datagram(header(P.DGRAM_STREAMS_REQUEST) + bytes(23))
    with pytest.raises(fovea.ProtocolError, match="entry_size 40"):
        P.decode_datagram(P.encode_datagram(reply_dict(0, entry_size=40)))


def test_codec_reads_the_known_prefix_of_longer_entries():
    """A later minor may lengthen the entries (entry_size), never the body."""
    rep = reply_dict(3, entry_size=P.STREAM_ENTRY.size + 16)
    raw = P.encode_datagram(rep)
    assert len(raw) == P.streams_request_len(0) + 3 * (P.STREAM_ENTRY.size + 16)
    assert P.decode_datagram(raw)["entries"] == rep["entries"]


def test_listing_of_a_malformed_reply_is_a_protocol_error():
    """A peer whose reply claims more entries than it carries."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as peer:
        peer.bind(("127.0.0.1", 0))

        def answer():
            data, addr = peer.recvfrom(2048)
            nonce = BODY.unpack_from(data, HDR.size)[0]
            bad = header(P.DGRAM_STREAMS_REPLY) + body(nonce, 0, 30, 5, ENTRY.size) + ENTRY.pack(b"gaze", 0, 1, 136, 1)
            peer.sendto(bad, addr)

        t = threading.Thread(target=answer, daemon=True)
        t.start()
        with pytest.raises(fovea.ProtocolError, match="says 5 entries"):
            fovea.udp_streams(port=peer.getsockname()[1])
        t.join()


@pytest.mark.parametrize("timeout", [0, -1, "1", None, True])
def test_listing_refuses_a_bad_timeout(timeout):
    with pytest.raises(fovea.ArgumentError, match="timeout"):
        fovea.udp_streams("127.0.0.1", 1, timeout=timeout)


def test_listing_with_nobody_there_names_host_and_port():
    port = free_udp_port()
    with pytest.raises(fovea.NoDaemonError, match=f"127.0.0.1:{port}"):
        fovea.udp_streams("127.0.0.1", port, timeout=0.05)


class TablePeer(UdpPeer):
    """A scripted daemon: lists `tables[generation]` (name -> id; the ids
    between are streams "otherN"), ACKs (or,
    for an id its table lacks, ERRORs) each subscribe in the current
    generation, and records the ids subscribed. Sends data only when told."""

    def __init__(self, tables, generation=1, restarts_mid_listing=0, refuse_listing=False):
        self.tables, self.generation = tables, generation
        self.restarts_mid_listing = restarts_mid_listing  # times to "restart" right after a first page
        self.refuse_listing = refuse_listing  # answer listings as a daemon before them does: ERROR 3
        self.pages = 0
        self.subscribed = []  # (generation, ids) of each subscribe
        super().__init__()

    def hdr(self, kind, sid=0, count=0, size=0, seq=0):
        return HDR.pack(P.DGRAM_MAGIC, 1, 1, kind, 5 if kind != P.DGRAM_DATA else 6, sid, size, count,
                        self.generation, seq, seq)

    def answer(self, d, data, addr):
        named = {i: n for n, i in self.tables[self.generation].items()}
        table = [(named.get(i, f"other{i}"), i) for i in range(max(named) + 1)]  # ids are dense
        kind = d["header"]["kind"]
        if kind == P.DGRAM_STREAMS_REQUEST and self.refuse_listing:
            self.sock.sendto(self.hdr(P.DGRAM_ERROR) + ACK.pack(0, 0, P.DGRAM_EBADREQUEST), addr)
        elif kind == P.DGRAM_STREAMS_REQUEST:
            b = d["streams"]
            page = [(n, i) for n, i in table if i >= b["first"]][:P.streams_fit(len(data))]
            out = self.hdr(P.DGRAM_STREAMS_REPLY) + body(b["client_nonce"], b["first"], len(table), len(page),
                                                      ENTRY.size)
            out += b"".join(ENTRY.pack(n.encode(), i, P.REC_GAZE, P.GAZE_SAMPLE.size, 1) for n, i in page)
            # Counted and "restarted" before the reply leaves: the client may
            # return (and the test read pages) the moment it arrives.
            self.pages += 1
            if b["first"] == 0 and self.restarts_mid_listing:
                self.restarts_mid_listing -= 1
                self.generation += 1
            self.sock.sendto(out, addr)
        elif kind == P.DGRAM_SUBSCRIBE:
            self.client = addr
            ids = d["stream_ids"]
            self.subscribed.append((self.generation, ids))
            ok = set(ids) <= {i for _, i in table}
            ack = ACK.pack(d["subscribe"]["client_nonce"], 1000, 0 if ok else P.DGRAM_EBADSTREAM)
            self.sock.sendto(self.hdr(P.DGRAM_ACK if ok else P.DGRAM_ERROR) + ack, addr)

    def data(self, sid, x, seq):
        rec = FakeSegment.record(seq, x)  # eye x_norm: who sent it
        ext = struct.pack("<II", P.REC_GAZE, 0)
        self.sock.sendto(self.hdr(P.DGRAM_DATA, sid, 1, len(rec), seq) + ext + rec, self.client)


@pytest.fixture
def table_peer():
    yield from peers(TablePeer)


OLD = {"gaze": 0, "gaze@hmd": 8}
NEW = {"gaze": 0, "gaze@a": 8, "gaze@hmd": 14}  # a tracker added before hmd took its id


def test_a_restart_between_pages_starts_the_listing_over(table_peer):
    p = table_peer({1: {"gaze": 0, "gaze@hmd": 30}, 2: {"gaze": 0, "gaze@hmd": 28}}, restarts_mid_listing=1)
    got = fovea.udp_streams("127.0.0.1", p.port)
    assert got.generation == 2 and len(got) == 29 and got[28]["name"] == "gaze@hmd"
    assert [s["id"] for s in got] == list(range(29))
    assert p.pages == 4  # gen 1 from 0, gen 2 from 23 (abandoned), then gen 2 from 0 and from 23


def test_a_daemon_restarting_during_every_listing_is_given_up_on(table_peer):
    p = table_peer(collections.defaultdict(lambda: {"gaze": 0, "gaze@hmd": 30}), restarts_mid_listing=100)
    with pytest.raises(fovea.NoDaemonError, match=f"127.0.0.1:{p.port}: the daemon restarted during each of 4"):
        fovea.udp_streams("127.0.0.1", p.port)
    assert p.pages == 8  # four listings, each abandoned at its second page


def test_a_refused_listing_is_a_daemon_error(table_peer):
    p = table_peer({1: OLD}, refuse_listing=True)
    with pytest.raises(fovea.DaemonError, match="refused the stream listing .status 3"):
        fovea.udp_streams("127.0.0.1", p.port)


def received(sub, n, timeout=3.0):
    out = []
    deadline = time.monotonic() + timeout
    while len(out) < n and time.monotonic() < deadline:
        try:
            sid, recs = sub.recv(timeout=0.2)
        except fovea.FoveaTimeout:
            continue
        out += [(sid, float(r["eye"][0]["x_norm"])) for r in recs]
    return out


def test_data_of_a_new_generation_is_never_given_an_old_id(table_peer):
    """The race a real daemon rarely shows: the restarted daemon's data for
    hmd's old id (now gaze@a's) arrives before the subscriber has listed again."""
    p = table_peer({1: OLD, 2: NEW})
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze@hmd"]) as sub:
        assert p.subscribed == [(1, [8])]
        p.data(8, 0.2, 1)
        assert received(sub, 1) == [(8, pytest.approx(0.2))]
        p.generation = 2
        p.data(8, 0.35, 1)  # gaze@a's: dropped; the subscriber lists again and resubscribes
        with pytest.raises(fovea.FoveaTimeout):
            sub.recv(timeout=0.5)
        assert p.subscribed[-1] == (2, [14])
        p.data(8, 0.35, 2)  # still in flight under the old subscription: dropped
        p.data(14, 0.2, 3)
        assert received(sub, 1) == [(14, pytest.approx(0.2))]
        assert sub.stream_ids == [14] and sub.stream_names == {14: "gaze@hmd"} and sub.generation == 2


def test_an_error_to_the_renewal_of_a_renumbered_daemon_resolves_again(table_peer):
    """A restarted daemon with fewer streams refuses hmd's old id (status 1,
    stamped with its generation): the subscriber lists again instead of
    waiting for data that never comes."""
    p = table_peer({1: {"gaze": 0, "gaze@x": 8, "gaze@hmd": 9}, 2: {"gaze": 0, "gaze@hmd": 8}})
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze@hmd"], lease_ms=1000) as sub:
        p.generation = 2
        deadline = time.monotonic() + 5.0
        while p.subscribed[-1] != (2, [8]) and time.monotonic() < deadline:
            with pytest.raises(fovea.FoveaTimeout):
                sub.recv(timeout=0.2)  # the renewal at half the lease meets the new daemon
        assert p.subscribed[-2:] == [(2, [9]), (2, [8])]
        p.data(8, 0.2, 1)
        assert received(sub, 1) == [(8, pytest.approx(0.2))]


def test_a_name_gone_after_a_restart_is_said_once(table_peer):
    p = table_peer({1: OLD, 2: {"gaze": 0}})
    with fovea.UdpSubscriber("127.0.0.1", p.port, ["gaze@hmd"]) as sub:
        p.generation = 2
        p.data(8, 0.35, 1)
        with pytest.raises(fovea.ArgumentError, match=r"no stream named 'gaze@hmd' \(it has: gaze\)"):
            sub.recv(timeout=2.0)
        p.data(8, 0.35, 2)
        with pytest.raises(fovea.FoveaTimeout):
            sub.recv(timeout=0.3)


# ------------------------------------------------------- against fovead

def test_listing_over_udp_equals_the_segment_paged(fovead, runtime_dir):
    d = fovead(config())
    with fovea.Client(str(runtime_dir)) as c:
        shm = c.streams()
        gen = c.generation
    assert len(shm) > P.STREAMS_PER_DGRAM, "the configuration must need more than one page"
    before = udp_status(runtime_dir)["streams_replies"]
    udp = fovea.udp_streams("127.0.0.1", d.udp_port)
    keys = ("id", "name", "record_type", "record_size", "known_size", "known")
    assert [{k: s[k] for k in keys} for s in udp] == [{k: s[k] for k in keys} for s in shm]
    assert udp.generation == gen
    assert {"gaze@hmd", "gaze.filtered@c", "gaze.predicted@b"} <= {s["name"] for s in udp}
    assert udp[0]["active"] and udp[[s["name"] for s in udp].index("gaze@hmd")]["active"]
    pages = math.ceil(len(shm) / P.STREAMS_PER_DGRAM)
    # Each page is answered once unless a try timed out on this loaded machine.
    assert eventually(lambda: udp_status(runtime_dir)["streams_replies"] - before >= pages)


def test_a_reply_is_never_longer_than_its_request(fovead, runtime_dir):
    d = fovead(config())
    total = len(fovea.udp_streams("127.0.0.1", d.udp_port))
    before = udp_status(runtime_dir)["streams_replies"]
    asked = 0
    for length, first in [(64, 0), (65, 0), (111, 0), (112, 0), (159, 3), (160, 3), (600, 20), (1200, 0),
                          (1200, total - 2), (1500, 0), (1200, total + 5)]:
        raw = ask(d.udp_port, request(nonce=length, first=first, length=length))
        asked += 1
        assert len(raw) <= length
        rep = P.decode_datagram(raw)
        b = rep["streams"]
        want = min(max(total - first, 0), P.streams_fit(min(length, P.DGRAM_MAX)))
        assert (b["client_nonce"], b["first"], b["total"], b["count"]) == (length, min(first, total), total, want)
        assert [e["stream_id"] for e in rep["entries"]] == list(range(min(first, total), min(first, total) + want))
        assert len(raw) == P.streams_request_len(want)
    assert P.streams_fit(64) == 0  # the shortest request learns the total alone
    assert eventually(lambda: udp_status(runtime_dir)["streams_replies"] - before == asked)


def test_malformed_requests_get_error_3_and_the_daemon_serves_on(fovead, runtime_dir):
    d = fovead(config())
    before = udp_status(runtime_dir)["bad_datagrams"]
    for bad in (header(P.DGRAM_STREAMS_REQUEST, minor=0) + body(1) + bytes(100),
                header(P.DGRAM_STREAMS_REQUEST) + bytes(16),
                header(P.DGRAM_STREAMS_REQUEST) + bytes(P.STREAMS_BODY.size - 1)):
        rep = P.decode_datagram(ask(d.udp_port, bad))
        assert rep["header"]["kind"] == P.DGRAM_ERROR and rep["ack"]["status"] == P.DGRAM_EBADREQUEST
    # Shorter than the 56-byte error: counted, not answered (no reply outgrows its request). The
    # daemon answers in order, so the first reply is the good request's sent after it.
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.settimeout(5.0)
        s.sendto(header(P.DGRAM_STREAMS_REQUEST) + bytes(15), ("127.0.0.1", d.udp_port))
        s.sendto(request(nonce=42, length=64), ("127.0.0.1", d.udp_port))
        rep = P.decode_datagram(s.recv(65536))
        assert rep["header"]["kind"] == P.DGRAM_STREAMS_REPLY and rep["streams"]["client_nonce"] == 42, rep
    assert eventually(lambda: udp_status(runtime_dir)["bad_datagrams"] - before == 4)
    assert len(fovea.udp_streams("127.0.0.1", d.udp_port)) > P.STREAMS_PER_DGRAM


def hmd_records(sub, sid, n=20, timeout=5.0):
    """n records of stream sid (others, e.g. a renumbered id's, are counted apart)."""
    got, other = [], []
    deadline = time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        try:
            s, recs = sub.recv(timeout=max(0.01, deadline - time.monotonic()))
        except fovea.FoveaTimeout:
            break
        (got if s == sid else other).extend(recs)
    return got, other


def device_id(runtime_dir, name):
    with fovea.Client(str(runtime_dir)) as c:
        return next(dv["id"] for dv in c.control({"cmd": "devices"})["devices"] if dv["name"] == name)


def test_subscribing_by_name_delivers_that_devices_records(fovead, runtime_dir):
    d = fovead(config())
    with fovea.Client(str(runtime_dir)) as c:
        sid = c.stream("gaze@hmd")
        with fovea.UdpSubscriber("127.0.0.1", d.udp_port, ["gaze@hmd"]) as sub:
            assert sub.stream_ids == [sid] and sub.stream_names == {sid: "gaze@hmd"} and sub.minor == 1
            got, other = hmd_records(sub, sid)
        shm_latest = c.reader("gaze@hmd").latest()
    assert len(got) >= 20 and not other
    assert {int(r["h"]["device_id"]) for r in got} == {int(shm_latest["h"]["device_id"])}
    assert {int(r["h"]["device_id"]) for r in got} == {device_id(runtime_dir, "hmd")}
    assert all(r["eye"][0]["x_norm"] == pytest.approx(X["hmd"], abs=0.01) for r in got)


def test_an_unknown_name_names_the_daemons_streams(fovead):
    d = fovead(config())
    with pytest.raises(fovea.ArgumentError, match=r"no stream named 'gaze@nope'.*gaze@hmd"):
        fovea.UdpSubscriber("127.0.0.1", d.udp_port, ["gaze", "gaze@nope"])


def test_all_classic_names_need_no_listing(fovead, runtime_dir):
    d = fovead(config())
    before = udp_status(runtime_dir)["streams_replies"]
    with fovea.UdpSubscriber("127.0.0.1", d.udp_port, ["gaze", "gaze.filtered"]) as sub:
        assert sub.minor == 0 and sub.stream_ids == [0, 1]
        sid, recs = sub.recv(timeout=5.0)
        assert sid in (0, 1) and len(recs) >= 1
    assert udp_status(runtime_dir)["streams_replies"] == before


def test_a_restart_that_renumbers_the_streams_is_followed(fovead, runtime_dir):
    port = free_udp_port()
    d = fovead(config(("main", "hmd"), port=port))
    with fovea.UdpSubscriber("127.0.0.1", port, ["gaze@hmd"], lease_ms=1000) as sub:
        old_id = sub.stream_ids[0]
        got, other = hmd_records(sub, old_id, n=5)
        assert len(got) == 5 and not other
        d.stop()
        # The same port; a tracker before hmd takes hmd's old ids.
        fovead(config(("main", "a", "hmd"), port=port))
        with fovea.Client(str(runtime_dir)) as c:
            new_id = c.stream("gaze@hmd")
            assert c.stream("gaze@a") == old_id
        assert new_id != old_id
        hmd_dev = device_id(runtime_dir, "hmd")
        meanwhile = []  # whatever arrives until the subscriber has the new id: the old daemon's last, or nothing
        deadline = time.monotonic() + 10.0
        while sub.stream_ids != [new_id] and time.monotonic() < deadline:
            try:
                meanwhile.extend(sub.recv(timeout=0.5)[1])
            except fovea.FoveaTimeout:
                pass
        assert sub.stream_ids == [new_id] and sub.stream_names == {new_id: "gaze@hmd"}
        got, other = hmd_records(sub, new_id, n=20)
    assert len(got) == 20 and not other
    assert {int(r["h"]["device_id"]) for r in got} == {hmd_dev}
    # Never a record of gaze@a (now at hmd's old id) passed off as hmd's.
    assert all(r["eye"][0]["x_norm"] == pytest.approx(X["hmd"], abs=0.01) for r in got + meanwhile)


def test_listing_and_naming_from_another_address(fovead, runtime_dir):
    """As from a lab PC: the listing needs no proven address (its reply
    amplifies nothing); the subscription by name then answers the challenge."""
    from test_hostile_udp import LAN
    if LAN is None:
        pytest.skip("no non-loopback IPv4 address on this machine")
    d = fovead(config().replace("port = 0", 'port = 0\nbind = "0.0.0.0"'))
    with fovea.Client(str(runtime_dir)) as c:
        sid = c.stream("gaze@hmd")
        names = [s["name"] for s in c.streams()]
    assert [s["name"] for s in fovea.udp_streams(LAN, d.udp_port)] == names
    with fovea.UdpSubscriber(LAN, d.udp_port, ["gaze@hmd"]) as sub:
        assert sub.cookie is not None and sub.stream_ids == [sid]
        got, other = hmd_records(sub, sid, n=5)
    assert len(got) == 5 and not other
    assert all(r["eye"][0]["x_norm"] == pytest.approx(X["hmd"], abs=0.01) for r in got)


REMOTE_CLIENT = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import fovea
host, port = sys.argv[2], int(sys.argv[3])
names = [s["name"] for s in fovea.udp_streams(host, port)]
with fovea.UdpSubscriber(host, port, ["gaze@hmd"]) as sub:
    xs = []
    while len(xs) < 5:
        sid, batch = sub.recv(5.0)
        xs += [float(x) for x in batch["eye"][:, 0]["x_norm"]]
    print(json.dumps({"names": names, "ids": sub.stream_ids, "cookie": sub.cookie is not None, "x": xs}))
"""


def test_a_remote_host_lists_and_subscribes_by_name(fovead, runtime_dir, remote_host):
    """From another host (a network namespace behind a veth pair): the C CLI
    (fovea streams / fovea tail --udp) and the Python client list the streams
    and subscribe to gaze@hmd by name; the daemon asks them to prove their
    address (§5.1), the listing needs no proof."""
    from conftest import BUILD, ROOT
    h = remote_host
    d = fovead(config(("main", "hmd")).replace("port = 0", f'port = 0\nbind = "{h.host_addr}"'))
    where = f"{h.host_addr}:{d.udp_port}"
    with fovea.Client(str(runtime_dir)) as c:
        local = [s["name"] for s in c.streams()]
        sid = c.stream("gaze@hmd")
    fovea_cli = str(BUILD / "bin" / "fovea")
    r = h.run([fovea_cli, "streams", "--udp", where, "--json"])
    assert r.returncode == 0, r.stderr
    assert [s["name"] for s in json.loads(r.stdout)["streams"]] == local
    assert d.status_now()["udp"]["challenges_sent"] == 0, "the listing needs no cookie"
    r = h.run([fovea_cli, "tail", "gaze@hmd", "--udp", where, "--json", "--count", "5", "--seconds", "10"])
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(rows) == 5 and all(row["stream"] == "gaze@hmd" for row in rows)
    assert all(row["left"]["x_norm"] == pytest.approx(X["hmd"], abs=0.01) for row in rows)
    r = h.run([sys.executable, "-c", REMOTE_CLIENT, str(ROOT / "clients" / "python"), h.host_addr, str(d.udp_port)])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["names"] == local and out["ids"] == [sid] and out["cookie"]
    assert all(x == pytest.approx(X["hmd"], abs=0.01) for x in out["x"])
    assert d.status_now()["udp"]["challenges_sent"] >= 2, "both subscribers proved their address"
