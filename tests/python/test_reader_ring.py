"""Reader and segment validation against a hand-built segment whose every
slot is known: cursor, loss accounting, the seqlock check, waits, restarts."""

import threading
import time

import pytest

import fovea
import fovea.protocol as P
from fake_segment import FakeSegment


def seqs(batch):
    return [int(s) for s in batch["h"]["seq"]]


def test_read_new_delivers_what_was_published_after_the_cursor(seg, runtime_dir):
    s = seg()
    for _ in range(5):
        s.publish()
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    assert r.cursor == 5  # a reader starts at the newest record
    assert seqs(r.read_new()[0]) == []
    for _ in range(3):
        s.publish()
    batch, lost = r.read_new()
    assert seqs(batch) == [5, 6, 7] and lost == 0
    assert batch["eye"][:, 0]["x_norm"].tolist() == pytest.approx([0.05, 0.06, 0.07])
    s.publish()
    s.publish()
    batch, lost = r.read_new(max_records=1)
    assert seqs(batch) == [8] and r.cursor == 9
    assert seqs(r.read_new()[0]) == [9]


def test_falling_more_than_a_ring_behind_counts_the_loss(seg, runtime_dir):
    s = seg(slot_count=8)
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    for _ in range(20):
        s.publish()
    batch, lost = r.read_new()
    assert seqs(batch) == list(range(12, 20)) and lost == 12  # wrapped ring: two copies joined
    assert r.lost == 12


def test_a_slot_overwritten_during_the_read_is_lost_not_returned(seg, runtime_dir):
    s = seg(slot_count=8)
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    for _ in range(8):
        s.publish()
    # The writer has started seq 11 in seq 3's slot: lock 2*11+1, write_seq not yet moved.
    s.u64[s.slot_lock_index(3)] = 2 * 11 + 1
    batch, lost = r.read_new()
    assert seqs(batch) == [0, 1, 2, 4, 5, 6, 7] and lost == 1
    # latest() skips nothing it can read and never returns a torn record.
    assert int(r.latest()["h"]["seq"]) == 7
    # The single-record path checks the lock word the same way.
    s.publish()
    s.u64[s.slot_lock_index(8)] = 2 * 16 + 1
    batch, lost = r.read_new()
    assert seqs(batch) == [] and lost == 1 and r.cursor == 9
    s.publish()
    assert seqs(r.read_new()[0]) == [9]


def test_latest(seg, runtime_dir):
    s = seg()
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    with pytest.raises(fovea.NoDataError, match="no record yet"):
        r.latest()
    for _ in range(3):
        s.publish()
    rec = r.latest()
    assert int(rec["h"]["seq"]) == 2 and r.cursor == 3
    d = r.latest(as_dict=True)
    assert d["h"]["seq"] == 2 and d["eye"][1]["valid"] == P.EYE_GAZE
    assert P.to_dict(rec) == d
    s.publish()
    s.publish()
    batch, _ = r.read_new()
    assert [x["h"]["seq"] for x in P.to_dict(batch)] == [3, 4]


def test_wait_wakes_on_futex_and_polls_in_slices(seg, runtime_dir):
    s = seg()
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    assert r.wait(0.05) is False
    t = threading.Timer(0.1, s.publish)
    t.start()
    t0 = time.monotonic()
    assert r.wait(5.0) is True
    assert time.monotonic() - t0 < 2.0
    t.join()
    r.read_new()
    # A publish without a wake-up (a writer that died mid-way) is still seen
    # at the next 200 ms slice, not at the end of the timeout.
    t = threading.Timer(0.1, lambda: s.publish(wake=False))
    t.start()
    t0 = time.monotonic()
    assert r.wait(10.0) is True
    assert time.monotonic() - t0 < 2.0
    t.join()


def test_restart_resets_the_cursor(seg, runtime_dir):
    s = seg(generation=1)
    c = fovea.Client(str(runtime_dir))
    r = c.reader("gaze")
    for _ in range(4):
        s.publish()
    assert seqs(r.read_new()[0]) == [0, 1, 2, 3]
    s.set_state(P.SHM_STATE_CLOSED)  # old daemon exits ...
    s.close()
    s2 = seg(generation=2)  # ... a new one maps a fresh segment
    s2.publish()
    s2.publish()
    batch, lost = r.read_new()
    assert c.generation == 2 and r.generation == 2
    assert seqs(batch) == [0, 1] and lost == 0


@pytest.mark.parametrize("field,value,message", [
    ("magic", 0, "no Fovea magic"),
    ("version", 2, "protocol 2"),
    ("header_size", 1000, "inconsistent"),
    ("segment_size", 4096, "inconsistent"),
    ("stream_count", 17, "17 streams"),
    ("streams[0].slot_count", 6, "stream 0 descriptor"),
    ("streams[0].record_size", 16, "stream 0 descriptor"),  # not even a record header
    ("streams[0].slot_size", 136, "stream 0 descriptor"),
    ("streams[0].ring_offset", 1 << 40, "stream 0 descriptor"),
    ("streams[0].ring_offset", 1732, "stream 0 descriptor"),
])
def test_inconsistent_segments_are_refused(seg, runtime_dir, field, value, message):
    seg(**{field: value})
    with pytest.raises(fovea.ProtocolError, match=message):
        fovea.Client(str(runtime_dir))


def test_a_stream_of_an_unknown_record_type_is_read_as_header_and_bytes(seg, runtime_dir):
    s = seg(**{"streams[0].record_type": 99})  # a later minor's type, 136-byte records
    c = fovea.Client(str(runtime_dir))  # accepted, like libfovea: unknown types are skipped, not fatal
    assert c.streams()[0]["known"] is False and c.streams()[0]["known_size"] == P.GAZE_SAMPLE.size
    r = c.reader("gaze")
    s.publish()
    batch, lost = r.read_new()
    assert batch.dtype.names == ("h", "data") and batch.dtype.itemsize == P.GAZE_SAMPLE.size
    assert int(batch["h"]["seq"][0]) == 0 and lost == 0
    assert batch["data"][0].tobytes() == FakeSegment.record(0, x=0.0)[P.RECORD_HEADER.size:]


def test_a_known_type_with_records_shorter_than_it_cannot_be_read(seg, runtime_dir):
    seg(**{"streams[0].record_size": 100})
    c = fovea.Client(str(runtime_dir))  # the segment is sound ...
    with pytest.raises(fovea.ProtocolError, match="shorter than protocol"):
        c.reader("gaze")  # ... but a 100-byte "gaze" record lacks fields this client would read


def test_no_daemon(tmp_path):
    with pytest.raises(fovea.NoDaemonError, match="does not exist"):
        fovea.Client(str(tmp_path))


def test_unknown_stream_names_the_known_ones(seg, runtime_dir):
    seg()
    c = fovea.Client(str(runtime_dir))
    with pytest.raises(fovea.ArgumentError, match="known: gaze"):
        c.reader("gaze.filterd")
    with pytest.raises(fovea.ArgumentError):
        c.reader(5)
    with pytest.raises(fovea.NoDaemonError, match="control socket"):
        c.control({"cmd": "ping"})  # a segment but no daemon behind it


def test_runtime_dir_resolution(monkeypatch, seg, runtime_dir):
    seg()
    monkeypatch.setenv("FOVEA_RUNTIME_DIR", str(runtime_dir) + "//")
    assert fovea.Client().runtime_dir == str(runtime_dir)
    monkeypatch.delenv("FOVEA_RUNTIME_DIR")
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(runtime_dir.parent))
    assert fovea.default_runtime_dir() == str(runtime_dir.parent) + "/fovea"
    monkeypatch.delenv("XDG_RUNTIME_DIR")
    assert fovea.default_runtime_dir() == "/run/fovea"


class ControlPeer:
    """A scripted control socket: answers every line with ok and records it."""

    def __init__(self, path):
        import socket
        self.path, self.lines = str(path), []
        self.srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.srv.bind(self.path)
        self.srv.listen(4)
        self.srv.settimeout(0.05)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        import socket
        conns = []
        while not self.stop.is_set():
            try:
                conns.append(self.srv.accept()[0])
                conns[-1].settimeout(0.01)
            except socket.timeout:
                pass
            for c in conns:
                try:
                    data = c.recv(4096)
                except socket.timeout:
                    continue
                for line in data.decode().splitlines():
                    self.lines.append(line)
                    c.sendall(b'{"ok":true}\n')
        for c in conns:
            c.close()

    def close(self):
        import os
        self.stop.set()
        self.thread.join()
        self.srv.close()
        os.unlink(self.path)


def test_subscriptions_are_redeclared_once_the_new_control_socket_listens(seg, runtime_dir):
    """A new daemon maps its segment before its control socket listens: the
    client must keep trying to redeclare, not give up after the first try."""
    s = seg(generation=1)
    peer = ControlPeer(runtime_dir / "control")
    c = fovea.Client(str(runtime_dir))
    c.subscribe(0)
    r = c.reader("gaze")
    assert peer.lines == ['{"cmd":"subscribe","streams":["gaze"]}']  # by name: ids may change
    s.set_state(P.SHM_STATE_CLOSED)
    peer.close()
    s.close()
    seg(generation=2)  # the new segment, no control socket yet
    r.wait(0.05)
    assert c.generation == 2
    peer2 = ControlPeer(runtime_dir / "control")
    deadline = time.monotonic() + 2
    while not peer2.lines and time.monotonic() < deadline:
        r.wait(0.05)  # reader activity drives the retries
    peer2.close()
    assert peer2.lines == ['{"cmd":"subscribe","streams":["gaze"]}']
