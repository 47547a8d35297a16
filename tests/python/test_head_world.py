"""head.world from the clients, against a real fovead owning an emulated
Flock (fovea-sim fob on a pty) with its transmitter in the room: the pure
Python reader, `fovea tail` and a UDP subscription all find head.world by
name (UDP by the id the name gives) and decode it as a head pose of record type 18, equal to the measured
pose of the same instant (the room transmitter passes it through)."""
import json
import os
import pathlib
import subprocess
import time

import numpy as np
import pytest

import fovea
from fovea import protocol as P
from conftest import die_with_parent

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
SIM = BUILD / "bin" / "fovea-sim"
CLI = BUILD / "bin" / "fovea"


@pytest.fixture
def flock(tmp_path):
    if not SIM.exists():
        pytest.skip(f"{SIM} not built")
    link = tmp_path / "fob.tty"
    p = subprocess.Popen([str(SIM), "fob", "--link", str(link), "--baud", "115200", "--rate", "100"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    p.stdout.readline()  # the pty is there
    yield link
    p.terminate()
    p.wait(5)


def config(link):
    return f"""[udp]
port = 0

[[device]]
name = "head"
driver = "fob"
path = "{link}"
baud = 115200
boot_ms = 0
rts_ms = 0
timeout_ms = 300
"""


def poses_by_time(recs):
    """Head poses by read time: records decoded from one read share it."""
    out = {}
    for r in recs:
        out.setdefault(int(r["h"]["t_host_ns"]), []).append(r)
    return out


def same_pose(a, b):
    return (np.array_equal(a["position_m"], b["position_m"]) and np.array_equal(a["orientation"], b["orientation"])
            and int(a["sensor"]) == int(b["sensor"]))


def test_head_world_reads_like_any_stream(fovead, flock, runtime_dir):
    d = fovead(config(flock))
    with fovea.Client(runtime_dir) as c:
        names = [s["name"] for s in c.streams()]
        assert "head.world" in names
        c.subscribe(c.stream("head.world"))
        world, head = c.reader("head.world"), c.reader("head")
        got_w, got_h = [], []
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and len(got_w) < 30:
            w, _ = world.read_new()
            h, _ = head.read_new()
            got_w += list(w)
            got_h += list(h)
            time.sleep(0.02)
        assert len(got_w) >= 30, "head.world records through shared memory"
        heads = poses_by_time(got_h + list(head.read_new()[0]))
        matched = [(w, heads[int(w["h"]["t_host_ns"])]) for w in got_w if int(w["h"]["t_host_ns"]) in heads]
        assert len(matched) >= 20
        for w, hs in matched:
            assert int(w["h"]["type"]) == P.REC_HEAD_WORLD and int(w["h"]["flags"]) & P.POSE_SEAT == 0
            assert any(same_pose(w, h) for h in hs), "transmitter in the room: the world pose is the measured one"

        # fovea tail decodes it (the CLI's own reader, libfovea).
        t = subprocess.run([str(CLI), "tail", "head.world", "--json", "--count", "3"], capture_output=True, text=True,
                           timeout=10, env=dict(os.environ, FOVEA_RUNTIME_DIR=str(runtime_dir)))
        assert t.returncode == 0, t.stderr
        lines = [json.loads(l) for l in t.stdout.splitlines()]
        assert len(lines) == 3 and all(l["stream"] == "head.world" and len(l["orientation_wxyz"]) == 4 for l in lines)

        # A UDP subscription (1.1 streams by id, found by name).
        with fovea.UdpSubscriber("127.0.0.1", d.udp_port, [c.stream("head.world")]) as u:
            recs = []
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline and len(recs) < 10:
                sid, r = u.recv(1.0)
                recs += list(r)
            assert len(recs) >= 10
            assert all(int(r["h"]["type"]) == P.REC_HEAD_WORLD for r in recs)
            heads = poses_by_time(list(head.read_new()[0]) + got_h)
            # Every record whose instant the head reader saw is that instant's measured pose.
            timed = [r for r in recs if int(r["h"]["t_host_ns"]) in heads]
            assert len(timed) >= len(recs) // 2, f"only {len(timed)} of {len(recs)} UDP records have a head pose"
            for r in timed:
                assert any(same_pose(r, h) for h in heads[int(r["h"]["t_host_ns"])]), \
                    f"UDP head.world record seq {int(r['h']['seq'])} is not the measured pose"
