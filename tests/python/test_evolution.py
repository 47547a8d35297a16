"""The evolution rules of docs/protocol.md section 8, for the Python client:

- the segment and datagrams of protocol "1.7", written by the C producer the C
  and C++ tests read too (tests/protocol/future_producer.h: longer header,
  longer descriptors, longer records, a stream of an unknown type, a datagram
  kind this client does not know), are read by what 1.1 knows;
- protocol 1.0's own Python client, taken from this clone's git history, reads
  a 1.1 segment laid out by the daemon's Segment (with streams beyond the
  classic seven) and a live 1.1 fovead over shared memory, the control socket
  and UDP.
"""

import os
import pathlib
import shutil
import socket
import struct
import subprocess
import sys
import tarfile
import io
import threading

import numpy as np
import pytest

import fovea
import fovea.protocol as P
from conftest import BUILD, ROOT, scripted_config, die_with_parent

PRODUCER = BUILD / "bin" / "fovea-test-future-producer"
SEGMENT_HOST = BUILD / "bin" / "fovea-test-segment-host"

# The values future_producer.h puts in its records.
NAMES = ["gaze", "gaze.filtered", "gaze.3d", "head", "events", "metrics", "status", "gaze@hmd", "seat.state"]
HMD, SEAT, PUBLISHED, LONG_GAZE, UNKNOWN_TYPE, UNKNOWN_SIZE = 7, 8, 5, 160, 200, 96


def gaze_x(stream, seq):
    return np.float32(stream * 0.0625 + seq * 0.125)


def need(path):
    if not path.exists():
        pytest.skip(f"{path} not built (cmake --build build --target {path.name})")


class Held:
    """A program that holds a segment until its stdin closes."""

    def __init__(self, *argv):
        self.proc = subprocess.Popen([str(a) for a in argv], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     preexec_fn=die_with_parent)
        line = self.proc.stdout.readline()
        assert line == b"ready\n", f"{argv[0]} did not get ready: {line!r}"

    def close(self):
        self.proc.stdin.close()
        self.proc.wait(5)


@pytest.fixture
def future(runtime_dir):
    need(PRODUCER)
    h = Held(PRODUCER, "segment", runtime_dir)
    yield runtime_dir
    h.close()


def test_a_17_segment_lists_every_stream(future):
    c = fovea.Client(str(future))
    streams = c.streams()
    assert [s["name"] for s in streams] == NAMES
    assert [s["id"] for s in streams] == list(range(9))
    assert streams[0]["record_size"] == LONG_GAZE and streams[0]["known_size"] == P.GAZE_SAMPLE.size
    assert streams[SEAT]["record_type"] == UNKNOWN_TYPE and not streams[SEAT]["known"]
    assert streams[SEAT]["known_size"] == UNKNOWN_SIZE
    assert all(s["published"] == PUBLISHED and s["active"] for s in streams)
    assert c.stream("gaze@hmd") == HMD and c.stream("seat.state") == SEAT
    with pytest.raises(fovea.ArgumentError, match="gaze@hmd"):
        c.stream("gaze@nowhere")


@pytest.mark.parametrize("name,stream", [("gaze", 0), ("gaze@hmd", HMD)])
def test_longer_records_arrive_as_their_known_prefix(future, name, stream):
    c = fovea.Client(str(future))
    r = c.reader(name)
    assert r.record_size == P.GAZE_SAMPLE.size and r.stream_record_size == LONG_GAZE
    rec = r.latest()
    assert rec.dtype == P.gaze_sample_dtype
    assert rec["h"]["seq"] == PUBLISHED - 1 and rec["h"]["size"] == LONG_GAZE
    assert rec["eye"][0]["x_norm"] == gaze_x(stream, PUBLISHED - 1)
    assert rec["source_seq"] == PUBLISHED - 1 + 100
    assert r.latest(as_dict=True)["eye"][0]["x_norm"] == gaze_x(stream, PUBLISHED - 1)
    for seq in (PUBLISHED, PUBLISHED + 1):
        subprocess.run([str(PRODUCER), "publish", str(future), str(stream), str(seq)], check=True)
    batch, lost = r.read_new()
    assert batch.dtype == P.gaze_sample_dtype and lost == 0
    assert batch["h"]["seq"].tolist() == [PUBLISHED, PUBLISHED + 1]
    assert batch["eye"][:, 0]["x_norm"].tolist() == [gaze_x(stream, PUBLISHED), gaze_x(stream, PUBLISHED + 1)]


def test_a_stream_of_an_unknown_type_is_read_as_header_and_bytes(future):
    r = fovea.Client(str(future)).reader("seat.state")
    rec = r.latest()
    assert rec.dtype.itemsize == UNKNOWN_SIZE
    assert rec["h"]["type"] == UNKNOWN_TYPE and rec["h"]["seq"] == PUBLISHED - 1 and rec["h"]["device_id"] == SEAT + 1
    assert rec["data"].tobytes() == b"\xab" * (UNKNOWN_SIZE - P.RECORD_HEADER.size)
    with pytest.raises(fovea.ProtocolError, match="no dict form"):
        r.latest(as_dict=True)


@pytest.fixture(scope="module")
def dgrams(tmp_path_factory):
    need(PRODUCER)
    d = tmp_path_factory.mktemp("dgrams")
    subprocess.run([str(PRODUCER), "datagrams", str(d)], check=True)
    return {p.stem: p.read_bytes() for p in d.glob("*.bin")}


def test_17_datagrams_decode_at_their_own_header_size(dgrams):
    d = P.decode_datagram(dgrams["data_hmd"])
    assert d["header"]["minor"] == 7 and P.dgram_header_size(d["header"]) == 64
    assert d["ext"]["record_type"] == P.REC_GAZE
    assert [r["h"]["seq"] for r in d["records"]] == [10, 11, 12]
    assert [r["eye"][0]["x_norm"] for r in d["records"]] == [gaze_x(HMD, s) for s in (10, 11, 12)]
    assert P.decode_datagram(dgrams["data_unknown"])["records"] is None  # unknown type: skipped
    assert P.decode_datagram(dgrams["ack"])["ack"]["client_nonce"] == 42  # 8 body bytes more than 1.1's
    with pytest.raises(fovea.ProtocolError, match="unknown datagram kind 64"):
        P.decode_datagram(dgrams["unknown_kind"])


def test_udp_subscriber_skips_what_it_does_not_know(dgrams):
    """A 1.7 daemon on a real socket: ACK, a kind 1.1 lacks, data of an unknown
    type, then gaze@hmd records of 160 bytes. Only the last arrives."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(5)
    got = {}

    def daemon():
        data, addr = sock.recvfrom(2048)
        got["subscribe"] = P.decode_datagram(data)
        nonce = got["subscribe"]["subscribe"]["client_nonce"]
        ack = bytearray(dgrams["ack"])
        struct.pack_into("<Q", ack, 48, nonce)  # the ACK body starts after its 48-byte header
        for d in (bytes(ack), dgrams["unknown_kind"], dgrams["data_unknown"], dgrams["data_hmd"]):
            sock.sendto(d, addr)

    t = threading.Thread(target=daemon)
    t.start()
    with fovea.UdpSubscriber("127.0.0.1", sock.getsockname()[1], [HMD, SEAT]) as u:
        sid, batch = u.recv(5)
    t.join()
    sock.close()
    assert got["subscribe"]["header"]["minor"] == 1 and got["subscribe"]["stream_ids"] == [HMD, SEAT]
    assert sid == HMD and batch.dtype == P.gaze_sample_dtype
    assert batch["h"]["seq"].tolist() == [10, 11, 12]
    assert batch["eye"][:, 0]["x_norm"].tolist() == [gaze_x(HMD, s) for s in (10, 11, 12)]


# ------------------------------------------------------ protocol 1.0's client

def _git(*args):
    return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def client_1_0(tmp_path_factory):
    """clients/python/fovea as of the last commit before protocol 1.1 (the
    parent of the commit that introduced FOVEA_PROTOCOL_MINOR; HEAD itself
    while 1.1 is still uncommitted), exported from this clone's history."""
    if not shutil.which("git") or _git("rev-parse", "--git-dir").returncode != 0:
        pytest.skip("not a git checkout: protocol 1.0's client cannot be taken from history")
    intro = _git("log", "-1", "--format=%H", "-S", "FOVEA_PROTOCOL_MINOR", "--", "protocol/fovea_protocol.h").stdout.strip()
    base = intro + "^" if intro else "HEAD"
    header = _git("show", f"{base}:protocol/fovea_protocol.h")
    if header.returncode != 0:
        pytest.skip(f"this clone lacks {base} (shallow?): {header.stderr.strip()}")
    if "FOVEA_PROTOCOL_MINOR" in header.stdout or "#define FOVEA_PROTOCOL_VERSION 1u" not in header.stdout:
        pytest.skip(f"{base} is not a protocol 1.0 tree")
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", base, "clients/python/fovea"], capture_output=True)
    assert tar.returncode == 0, tar.stderr
    d = tmp_path_factory.mktemp("fovea-1.0")
    tarfile.open(fileobj=io.BytesIO(tar.stdout)).extractall(d)
    return d / "clients" / "python"


def run_1_0(client_dir, code, timeout=30):
    """Runs code under protocol 1.0's fovea package (not this tree's)."""
    env = dict(os.environ, PYTHONPATH=str(client_dir))
    prelude = ("import fovea, sys\n"
               f"assert fovea.__file__.startswith({str(client_dir)!r}), fovea.__file__\n"
               "assert fovea.protocol.PROTOCOL_VERSION == 1 and not hasattr(fovea.protocol, 'PROTOCOL_MINOR')\n")
    p = subprocess.run([sys.executable, "-c", prelude + code], env=env, capture_output=True, text=True,
                       timeout=timeout)
    assert p.returncode == 0, f"1.0 client failed:\n{p.stdout}\n{p.stderr}"
    return p.stdout


def test_the_10_client_reads_a_11_segment_with_streams_it_does_not_know(client_1_0, runtime_dir):
    need(SEGMENT_HOST)
    h = Held(SEGMENT_HOST, runtime_dir)
    try:
        out = run_1_0(client_1_0, f"""
c = fovea.Client({str(runtime_dir)!r})
print(c.segment.stream_count, [c.segment.desc(i)["name"] for i in range(c.segment.stream_count)])
r = c.reader("gaze")
rec = r.latest()
print(int(rec["h"]["seq"]), float(rec["eye"][0]["x_norm"]))
try:
    c.stream("gaze@hmd")
except fovea.ArgumentError:
    print("gaze@hmd unknown")
""")
    finally:
        h.close()
    lines = out.splitlines()
    assert lines[0] == "7 ['gaze', 'gaze.filtered', 'gaze.3d', 'head', 'events', 'metrics', 'status']"
    assert lines[1] == "9 0.5625"  # seq 9, x = 9 / 16
    assert lines[2] == "gaze@hmd unknown"  # beyond what 1.0 validates and sees
    # ... while this tree's client sees the same segment whole (restarted host: a fresh one).
    h = Held(SEGMENT_HOST, runtime_dir)
    try:
        c = fovea.Client(str(runtime_dir))
        assert [s["name"] for s in c.streams()][7:] == ["gaze@hmd", "seat.state"]
        assert c.reader("gaze@hmd").latest()["eye"][0]["x_norm"] == np.float32(0.5 + 9 / 16)
    finally:
        h.close()


def test_the_10_client_against_a_live_11_daemon(client_1_0, fovead):
    """Shared memory, the control socket (subscribe to a derived stream) and
    UDP, each through protocol 1.0's own client code."""
    d = fovead(scripted_config(rate_hz=500))
    out = run_1_0(client_1_0, f"""
c = fovea.Client({str(d.runtime_dir)!r})
c.subscribe("gaze.filtered")
for name in ("gaze", "gaze.filtered"):
    r = c.reader(name)
    n = 0
    while n < 20:
        assert r.wait(2.0), name + ": nothing within 2 s"
        b, lost = r.read_new()
        n += len(b)
    print(name, "ok", int(b["h"]["type"][-1]))
with fovea.UdpSubscriber("127.0.0.1", {d.udp_port}, ["gaze"]) as u:
    sid, b = u.recv(2.0)
    print("udp", sid, len(b), int(b["h"]["type"][0]))
""")
    assert out.splitlines() == [f"gaze ok {P.REC_GAZE}", f"gaze.filtered ok {P.REC_GAZE_FILTERED}",
                                f"udp 0 1 {P.REC_GAZE}"]


def test_one_daemon_answers_each_subscriber_in_its_own_minor(fovead):
    """A 1.0 SUBSCRIBE gets 1.0 datagrams, byte for byte the 1.0 layout; a 1.1
    one (naming ids in its extension) gets 48-byte headers with the type."""
    d = fovead(scripted_config(rate_hz=500))
    hdr = struct.Struct(P.DGRAM_HEADER.fmt)
    body = struct.Struct(P.SUBSCRIBE_BODY.fmt)
    old, new = (socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2))
    for s in (old, new):
        s.settimeout(2)
        s.connect(("127.0.0.1", d.udp_port))
    old.send(hdr.pack(P.DGRAM_MAGIC, 1, 0, P.DGRAM_SUBSCRIBE, 0, 0, 0, 0, 0, 0, 0) + body.pack(1, 0, 1, 5000, 1))
    new.send(hdr.pack(P.DGRAM_MAGIC, 1, 1, P.DGRAM_SUBSCRIBE, 5, 0, 0, 0, 0, 0, 0) + body.pack(0, 0, 1, 5000, 2)
             + struct.pack("<III", 1, 0, P.STREAM_GAZE))
    for s, minor, size in ((old, 0, P.DGRAM_HEADER.size), (new, 1, P.DGRAM_HEADER_1_1)):
        ack = P.decode_datagram(s.recv(2048))
        assert ack["header"]["kind"] == P.DGRAM_ACK and ack["header"]["minor"] == minor
        data = P.decode_datagram(s.recv(2048))
        h = data["header"]
        assert h["kind"] == P.DGRAM_DATA and h["minor"] == minor and P.dgram_header_size(h) == size
        assert h["stream_id"] == P.STREAM_GAZE and data["records"][0]["h"]["type"] == P.REC_GAZE
        if minor == 0:
            assert h["header_words"] == 0 and "ext" not in data  # what a 1.0 client demands
        else:
            assert data["ext"]["record_type"] == P.REC_GAZE
        s.close()


def test_fovea_streams_lists_a_17_segment(future):
    cli = BUILD / "bin" / "fovea"
    need(cli)
    p = subprocess.run([str(cli), "streams", "--json", "--runtime-dir", str(future)], capture_output=True, text=True,
                       timeout=30)
    assert p.returncode == 0, p.stderr
    import json
    streams = json.loads(p.stdout)["streams"]
    assert [s["name"] for s in streams] == NAMES
    seat = streams[SEAT]
    assert seat["record_type"] == UNKNOWN_TYPE and seat["record_type_name"] is None
    assert seat["record_size"] == UNKNOWN_SIZE and seat["published"] == PUBLISHED
    assert streams[0]["record_type_name"] == "gaze" and streams[0]["known_size"] == P.GAZE_SAMPLE.size
    assert all(s["demand"] is None for s in streams)  # no control socket: demand unknown, not invented
    text = subprocess.run([str(cli), "streams", "--runtime-dir", str(future)], capture_output=True, text=True,
                          timeout=30).stdout
    assert "seat.state" in text and "type 200 (?)" in text and "gaze@hmd" in text
