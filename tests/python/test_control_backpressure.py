"""The control socket against clients that send requests and do not read the
answers (docs/reliability.md): the daemon stops reading such a connection
once its unsent answers back up (256 KiB), so its memory stays bounded
whatever is pipelined; every request it took is answered, in order, once the
client reads; other clients are served meanwhile. Real fovead, real Unix
sockets."""

import json
import select
import socket
import time

import fovea
from fovea.names import control_path

FLOODERS = 4
LINE = b'{"cmd":"status"}\n'  # ~4 KB answer for 17 bytes: the most a reader can ask for per byte


def rss_kib(pid: int) -> int:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS")


def flood(socks, limit: int):
    """Sends up to `limit` status lines on each socket without reading,
    round robin, until none stays writable for 1 s (the daemon stopped
    reading them). Returns, per socket, (requests begun, the bytes that
    finish the last one if it was cut)."""
    data = LINE * limit
    sent = [0] * len(socks)
    for s in socks:
        s.setblocking(False)
    while True:
        open_ = [s for s, n in zip(socks, sent) if n < len(data)]
        if not open_ or not select.select([], open_, [], 1.0)[1]:
            break
        for k, s in enumerate(socks):
            try:
                sent[k] += s.send(data[sent[k]:sent[k] + 4096])
            except BlockingIOError:
                pass
    out = []
    for n in sent:
        whole, cut = divmod(n, len(LINE))
        out.append((whole + (1 if cut else 0), LINE[cut:] if cut else b""))
    return out


def read_answers(socks, counts, tails):
    """Reads every socket's answers at once (each must be read within the
    daemon's 10 s stall rule), sending the rest of a cut last request once
    the daemon reads again; returns how many answers each gave, all checked."""
    got = [0] * len(socks)
    bufs = [b""] * len(socks)
    tails = list(tails)
    deadline = time.monotonic() + 60
    while any(g < n for g, n in zip(got, counts)) and time.monotonic() < deadline:
        readable, writable, _ = select.select([s for s, g, n in zip(socks, got, counts) if g < n],
                                              [s for s, t in zip(socks, tails) if t], [], 1.0)
        for s in writable:
            k = socks.index(s)
            try:
                tails[k] = tails[k][s.send(tails[k]):]
            except BlockingIOError:
                pass
        for s in readable:
            k = socks.index(s)
            chunk = s.recv(1 << 20)
            assert chunk, f"connection {k} closed after {got[k]} of {counts[k]} answers"
            lines = (bufs[k] + chunk).split(b"\n")
            bufs[k] = lines.pop()
            for line in lines:
                assert line.startswith(b'{"ok":true'), line[:200]
            got[k] += len(lines)
    return got


def test_a_client_that_never_reads_cannot_make_the_daemon_hold_its_answers(fovead, runtime_dir):
    d = fovead()
    path = control_path(str(runtime_dir))
    size = len(json.dumps(d.status_now()))
    assert size > 1000, "status answers are what makes this flood expensive"
    before = rss_kib(d.proc.pid)
    socks = []
    for _ in range(FLOODERS):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 16384)  # few requests wait in the kernel
        s.connect(path)
        socks.append(s)
    begun = flood(socks, 40000)  # 680 KB of requests each: ~160 MB of answers if all were read
    counts = [n for n, _ in begun]
    grown = rss_kib(d.proc.pid) - before
    # Without the pause each connection held up to 16 MiB of answers (64 MiB here), then was dropped.
    assert grown < 16 * 1024, f"fovead grew by {grown} KiB for {FLOODERS} connections that do not read"
    assert all(n < 40000 for n in counts), f"the daemon read every request without its answers being taken: {counts}"

    with fovea.Client(str(runtime_dir)) as c:  # another client is served meanwhile
        assert c.control({"cmd": "ping"})["ok"]

    got = read_answers(socks, counts, [t for _, t in begun])
    assert got == counts, f"answers {got} to requests {counts}: every request taken is answered"
    for s in socks:
        s.close()
    assert d.proc.poll() is None
    with fovea.Client(str(runtime_dir)) as c:
        assert c.control({"cmd": "ping"})["ok"]


def test_a_client_that_shuts_its_side_after_pipelining_gets_every_answer(fovead, runtime_dir):
    """As `printf 'req\\n…' | nc -U` does: write every request, shut the
    writing side, then read. The answers owed when the daemon sees the end of
    the requests go out before it closes."""
    fovead()
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.connect(control_path(str(runtime_dir)))
        n = 300  # ~1.2 MB of answers: more than the socket buffers hold
        s.sendall(LINE * n)
        s.shutdown(socket.SHUT_WR)
        s.settimeout(30)
        data = b""
        while chunk := s.recv(1 << 20):
            data += chunk
    lines = data.split(b"\n")
    assert lines.pop() == b"", "the last answer is whole"
    assert len(lines) == n and all(line.startswith(b'{"ok":true') for line in lines), len(lines)
