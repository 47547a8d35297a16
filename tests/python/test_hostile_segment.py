"""The pure-Python client against a hostile or dead segment writer (issue 11):
segments and sockets not made by the runtime folder's owner are refused, a
segment truncated under a reader does not kill it (libfovea's SIGBUS guard),
a stopped heartbeat is reported, and the seqlock read takes its fences on
CPUs that reorder loads and never returns a torn record."""

import multiprocessing as mp
import os
import shutil
import tempfile
import socket
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import fovea
import fovea.native as native
import fovea.protocol as P
from fake_segment import FakeSegment

HERE = os.path.dirname(os.path.abspath(__file__))

needs_libfovea = pytest.mark.skipif(not native.available(),
                                    reason="libfovea not found (set FOVEA_BUILD_DIR to a build with it)")


def test_segment_of_another_user_is_refused(seg, runtime_dir):
    if os.geteuid() != 0:
        pytest.skip("needs root to give the segment to another uid")
    s = seg()
    os.chown(s.path, 65534, 65534)
    with pytest.raises(fovea.ProtocolError, match="belongs to uid 65534"):
        fovea.Client(str(runtime_dir))


def test_segment_writable_by_others_is_refused(seg, runtime_dir):
    s = seg()
    os.chmod(s.path, 0o666)
    with pytest.raises(fovea.ProtocolError, match="writable by others"):
        fovea.Client(str(runtime_dir))


def test_runtime_folder_writable_by_others_is_refused(seg, runtime_dir):
    seg()
    os.chmod(runtime_dir, 0o777)
    with pytest.raises(fovea.ProtocolError, match="writable by others"):
        fovea.Client(str(runtime_dir))


def test_control_socket_of_another_uid_is_refused(seg, runtime_dir, tmp_path):
    if os.geteuid() != 0:
        pytest.skip("needs root to act as two other uids")
    seg()
    # uid 1000 serves a fake control socket; root moves it into a folder of
    # ours (SO_PEERCRED stays the listener's uid).
    other = tempfile.mkdtemp(prefix="fovea-fake-")  # reachable by uid 1000 (tmp_path's parents are not)
    os.chmod(other, 0o777)
    sock = os.path.join(other, "fake.sock")
    fake = subprocess.Popen(["setpriv", "--reuid=1000", "--regid=1000", "--clear-groups", sys.executable, "-c",
                             "import socket, time, sys; s = socket.socket(socket.AF_UNIX); "
                             f"s.bind({str(sock)!r}); s.listen(1); print('up', flush=True); time.sleep(30)"],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert fake.stdout.readline().strip() == "up"
        os.rename(sock, runtime_dir / "control")
        c = fovea.Client(str(runtime_dir))
        with pytest.raises(fovea.ProtocolError, match="served by uid 1000"):
            c.control({"cmd": "status"})
    finally:
        fake.kill()
        fake.wait()
        shutil.rmtree(other, ignore_errors=True)


def test_a_stopped_heartbeat_is_reported_stale(seg, runtime_dir):
    seg()  # nobody moves its heartbeat
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    t0 = time.monotonic()
    with pytest.raises(fovea.DaemonStaleError, match="heartbeat has not moved"):
        r.wait(30.0)
    assert time.monotonic() - t0 < 25.0  # told long before the timeout


@needs_libfovea
def test_truncated_under_the_reader_does_not_kill_it(seg, runtime_dir):
    s = seg()
    s.publish()
    # In a child: without the guard the read dies of SIGBUS.
    code = textwrap.dedent(f"""
        import os, sys
        sys.path.insert(0, {HERE!r})
        import fovea
        c = fovea.Client({str(runtime_dir)!r})
        r = c.reader("gaze")
        r.latest()
        os.truncate({s.path!r}, 0)
        batch, lost = r.read_new()
        try:
            r.latest()
            sys.exit(3)
        except fovea.FoveaError:
            pass
        assert c.segment.truncated()
        print("survived")
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=os.environ)
    assert out.returncode == 0, out.stderr
    assert "survived" in out.stdout


def test_weakly_ordered_cpu_reads_take_fences(seg, runtime_dir, monkeypatch):
    s = seg()
    for _ in range(4):
        s.publish()
    calls = []
    monkeypatch.setattr(native, "NEEDS_FENCE", True)
    monkeypatch.setattr(native, "available", lambda: True)
    monkeypatch.setattr(native, "fence", lambda: calls.append(1))
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    r.latest()
    assert len(calls) == 2  # after the first lock load, before the second
    s.publish()
    s.publish()
    calls.clear()
    batch, _ = r.read_new()
    assert len(batch) == 2 and len(calls) == 2
    s.publish()
    calls.clear()
    assert len(r.read_new()[0]) == 1 and len(calls) == 2


def test_weakly_ordered_cpu_without_libfovea_is_refused(seg, runtime_dir, monkeypatch):
    seg()
    monkeypatch.setattr(native, "NEEDS_FENCE", True)
    monkeypatch.setattr(native, "available", lambda: False)
    with pytest.raises(fovea.ProtocolError, match="needs libfovea"):
        fovea.Client(str(runtime_dir)).reader("gaze")


def _hammer(path, slot_count, stop, halves):
    """A writer lapping a small ring as fast as it can; record seq is filled
    with bytes derived from seq, written in two halves (a wide tear window)."""
    import mmap as _mmap
    from fake_segment import RING_OFFSET, SLOT
    fd = os.open(path, os.O_RDWR)
    mm = _mmap.mmap(fd, 0)
    os.close(fd)
    u64 = memoryview(mm).cast("Q")
    ws = (P.SHM_HEADER.offset("streams") + P.STREAM_DESC.offset("write_seq")) // 8
    size = P.GAZE_SAMPLE.size
    seq = u64[ws]
    while not stop.is_set():
        off = RING_OFFSET + (seq % slot_count) * SLOT
        u64[off // 8] = 2 * seq + 1
        fill = bytes([seq % 251]) * size
        mm[off + 8: off + 8 + halves] = fill[:halves]
        mm[off + 8 + halves: off + 8 + size] = fill[halves:]
        u64[off // 8] = 2 * seq + 2
        u64[ws] = seq + 1
        seq += 1
    u64.release()
    mm.close()


def test_seqlock_never_returns_a_torn_record(seg, runtime_dir):
    s = seg(slot_count=2)  # a reader is lapped all the time; every record is the writer's
    stop = mp.Event()
    w = mp.Process(target=_hammer, args=(s.path, 2, stop, P.GAZE_SAMPLE.size // 2))
    w.start()
    try:
        r = fovea.Client(str(runtime_dir)).reader("gaze")
        good = 0
        t_end = time.monotonic() + 1.5
        while time.monotonic() < t_end:
            batch, _ = r.read_new()
            for rec in batch:
                raw = np.frombuffer(rec.tobytes(), np.uint8)
                assert (raw == raw[0]).all(), "torn record: two writes mixed"
                good += 1
            try:
                raw = np.frombuffer(r.latest().tobytes(), np.uint8)
                assert (raw == raw[0]).all(), "torn record from latest()"
                good += 1
            except fovea.NoDataError:
                pass
    finally:
        stop.set()
        w.join(10)
    assert good > 50  # the race was exercised, not skipped


def test_a_write_between_the_lock_loads_is_caught(seg, runtime_dir, monkeypatch):
    """Deterministic torn read: the writer rewrites the slot while the reader
    copies it (at the reader's first fence); the second lock load must reject
    the copy, in latest() and in both read_new() paths."""
    s = seg(slot_count=2)
    monkeypatch.setattr(native, "NEEDS_FENCE", True)
    monkeypatch.setattr(native, "available", lambda: True)
    state = {"armed": False, "calls": 0}

    def writer_strikes():
        state["calls"] += 1
        if state["armed"] and state["calls"] % 2 == 1:  # between the first lock load and the copy
            seq = s.u64[s.ws]
            # Rewrite the slot of the record being read with a record two ahead
            # (same slot in a ring of 2), as a writer lapping the reader would.
            for target in range(seq - 2, seq):
                if target >= 0:
                    lock = s.slot_lock_index(target)
                    s.u64[lock] = 2 * (target + 2) + 1  # mid-write: odd
                    off = lock * 8 + 8
                    s.mm[off: off + 8] = b"\xee" * 8
    monkeypatch.setattr(native, "fence", writer_strikes)
    r = fovea.Client(str(runtime_dir)).reader("gaze")
    for _ in range(2):
        s.publish()
    state["armed"] = True
    with pytest.raises(fovea.NoDataError):  # every try torn: it gives up, never returns the mix
        r.latest()
    state["armed"] = False
    for _ in range(2):
        s.publish()
    state["armed"] = True
    batch, lost = r.read_new()  # seq 0..3: two lapped, two torn
    assert len(batch) == 0 and lost == 4
    state["armed"] = False
    s.publish()
    state["armed"] = True
    batch, lost = r.read_new()
    assert len(batch) == 0 and lost == 1


def test_a_segment_still_starting_is_not_attached(seg, runtime_dir):
    """As libfovea: a daemon whose segment says STARTING may not listen on
    its control socket yet, so a client refuses it and is told why; once
    RUNNING it attaches."""
    s = seg()
    s.set_state(P.SHM_STATE_STARTING)
    with pytest.raises(fovea.NoDaemonError, match="still starting"):
        fovea.Client(str(runtime_dir))
    s.set_state(P.SHM_STATE_RUNNING)
    fovea.Client(str(runtime_dir)).close()
