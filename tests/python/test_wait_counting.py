"""Counted waits (docs/protocol.md section 4.5) from the pure-Python client: a
reader about to sleep announces itself in the daemon's wait file, with an
atomic add it makes through FUTEX_WAKE_OP, and takes the announcement back
when it wakes, so the daemon wakes it (and skips wakes nobody needs)."""

import mmap
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import fovea
import fovea.protocol as P
from conftest import BUILD, die_with_parent

SEGMENT_HOST = BUILD / "bin" / "fovea-test-segment-host"


@pytest.fixture
def host_proc(runtime_dir):
    """The segment host and its process: a line "gaze T" on its stdin publishes a gaze record stamped T."""
    if not SEGMENT_HOST.exists():
        pytest.skip(f"{SEGMENT_HOST} not built (cmake --build build --target {SEGMENT_HOST.name})")
    proc = subprocess.Popen([str(SEGMENT_HOST), str(runtime_dir)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            preexec_fn=die_with_parent)
    assert proc.stdout.readline() == b"ready\n"
    yield runtime_dir, proc
    proc.stdin.close()
    proc.wait(5)


@pytest.fixture
def host(host_proc):
    return host_proc[0]


def publish_gaze(proc, t_ns):
    """Publishes a gaze record stamped t_ns; returns the FUTEX_WAKE calls it made (0 or 1)."""
    proc.stdin.write(f"gaze {t_ns}\n".encode())
    proc.stdin.flush()
    line = proc.stdout.readline()
    assert line.startswith(b"published "), line
    return int(line.split()[1])


def gaze_waiters(runtime_dir):
    with open(runtime_dir / P.WAIT_FILE, "rb") as f:
        mm = mmap.mmap(f.fileno(), P.WAIT_COUNTS.size, prot=mmap.PROT_READ)
    w = np.frombuffer(mm, np.uint32, count=P.WAIT_SLOTS, offset=P.WAIT_COUNTS.offset("waiters"))
    return lambda: int(w[P.STREAM_GAZE])


def test_a_python_reader_announces_its_sleep_and_takes_it_back(host):
    c = fovea.Client(str(host))
    assert c.waits is not None, "the client did not map the daemon's wait file"
    r = c.reader("gaze")
    count = gaze_waiters(host)
    assert count() == 0
    result = []
    # Shorter than the 1 s after which a heartbeat that stands still (this host has none) means stale.
    t = threading.Thread(target=lambda: result.append(r.wait(timeout=0.5)))
    t.start()
    seen = 0
    for _ in range(500):  # the whole sleep, polled every millisecond
        seen = max(seen, count())
        if seen or not t.is_alive():
            break
        threading.Event().wait(0.001)
    t.join()
    assert seen == 1, "the reader slept without announcing it"
    assert result == [False], "nothing was published, the wait must time out"
    assert count() == 0, "the announcement was not taken back"


def until(pred, timeout=10.0):
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            return False
        threading.Event().wait(0.001)
    return True


def test_the_daemon_sees_a_python_readers_announcement(host_proc):
    """The daemon's side of the wait file: a publish into an announced Python
    sleep makes the wake syscall, one nobody announced makes none. A Python
    offset of waiters[] that only agrees with itself fails here."""
    runtime_dir, proc = host_proc
    c = fovea.Client(str(runtime_dir))
    r = c.reader("gaze")
    r.read_new()
    count = gaze_waiters(runtime_dir)
    # Record times 10 ns.. after the host's first wake (t = 0): no unannounced wake is due.
    assert publish_gaze(proc, 10) == 0, "a publish nobody sleeps on made a wake call"
    r.read_new()

    def sleeper(out):
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            try:
                if r.wait(timeout=0.5):
                    out.append(True)
                    return
            except fovea.DaemonStaleError:  # the host has no heartbeat
                pass
        out.append(False)

    woken = []
    for attempt in range(5):  # a sleeper between two 200 ms slices has taken its count back
        got = []
        t = threading.Thread(target=sleeper, args=(got,))
        t.start()
        assert until(lambda: count() == 1), "the reader never announced its sleep"
        woken.append(publish_gaze(proc, 11 + attempt))
        t.join()
        assert got == [True], "the reader did not see the record"
        r.read_new()
        if woken[-1] == 1:
            break
    assert woken[-1] == 1, f"the daemon made no wake call for an announced Python sleep: {woken}"
    assert count() == 0


def test_futex_add_is_an_atomic_add_from_python():
    from fovea.futex import futex_add
    mm = mmap.mmap(-1, 4096)
    addr = np.frombuffer(mm, np.uint8).ctypes.data
    words = np.frombuffer(mm, np.uint32)
    threads = [threading.Thread(target=lambda: [futex_add(addr, 1) for _ in range(2000)]) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert words[0] == 8000
    futex_add(addr, -1)
    assert words[0] == 7999


def test_a_paced_python_reader_sleeps_on_a_timer_unannounced(host_proc):
    """Once the rate is known, Reader.wait_paced sleeps on a timer until just
    before the next record is due, not announced (the daemon owes it no
    wake-up); a record published during that sleep is found when it ends."""
    runtime_dir, proc = host_proc
    c = fovea.Client(str(runtime_dir))
    r = c.reader("gaze")
    r.read_new()
    count = gaze_waiters(runtime_dir)
    base = time.monotonic_ns() + 20_000_000
    publish_gaze(proc, base - 500_000_000)
    publish_gaze(proc, base)  # the next is due at base + 0.5 s
    assert r.wait_paced(timeout=0.9)
    r.read_new()
    done = []
    t = threading.Thread(target=lambda: done.append((r.wait_paced(timeout=0.9), time.monotonic_ns())))
    t.start()
    # Until the reader is inside its ~0.45 s timer sleep (the kernel says
    # where it waits), not for a fixed time that a slow start would outlast.
    wchan = pathlib.Path(f"/proc/self/task/{t.native_id}/wchan")
    assert until(lambda: not t.is_alive() or "nanosleep" in wchan.read_text(), timeout=5), wchan.read_text()
    assert t.is_alive() and count() == 0, "a paced timer sleep is not announced"
    publish_gaze(proc, base + 500_000_000)  # ~0.4 s before it is due
    t.join()
    assert done[0][0], "the record did not end the wait"
    assert done[0][1] >= base + 500_000_000 - 200_000, "the timer sleep ended before its due time less the margin"
    st = r.paced_stats()
    assert st["overslept"] == 1 and st["futex"] == 0, st
