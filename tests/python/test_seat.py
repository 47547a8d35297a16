"""The motion seat from Python, the CLI and the C API (ctypes on libfovea),
against a real fovead and its synthetic seat: seat.state found by name and
decoded, the lease and its keepalive, clamped and refused answers, and an
unauthorized peer (a second uid) refused while the seat stays put."""
import ctypes
import json
import os
import pathlib
import pwd
import grp
import shutil
import subprocess
import sys
import tempfile
import time

import pytest

import fovea
from fovea import protocol as P
from fovea.command import ACCEPTED, CLAMPED, REFUSED, CommandChannel

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
CLI = BUILD / "bin" / "fovea"
LIB = BUILD / "lib" / "libfovea.so"

CONFIG = """[udp]
enabled = false
{access}
[[device]]
name = "seat"
driver = "synthetic_actuator"
kind = "seat"
rate_hz = 250

[device.seat]
pitch_max_deg = 25
roll_max_deg = 25
pitch_rate_dps = 60
roll_rate_dps = 60
pitch_accel_dps2 = 300
roll_accel_dps2 = 300
"""


def wait_until(pred, timeout=4.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.01)
    return pred()


def has_record(c):
    try:
        return c.reader("seat.state").latest() is not None
    except fovea.NoDataError:
        return False


def seat_up(c):
    # Streaming, publishing, and past the shaper's start (it begins from the first measured attitude).
    def ready():
        dev = c.control({"cmd": "devices"})["devices"][0]
        return dev["state"] == "streaming" and dev["seat"]["shaping"] and has_record(c)
    return wait_until(ready)


def keep(ch, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        assert ch.acquire("seat").accepted
        time.sleep(0.02)


def keep_until(ch, pred, timeout=5.0):
    """Holds the lease (keepalive every 20 ms) until pred() or timeout: a loaded machine may run late."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        assert ch.acquire("seat").accepted
        if pred():
            return True
        time.sleep(0.02)
    return pred()


def test_python_reads_seat_state_by_name_and_holds_the_lease(fovead, runtime_dir):
    fovead(CONFIG.format(access=""))
    with fovea.Client(str(runtime_dir)) as c:
        assert seat_up(c)
        r = c.reader("seat.state")
        rec = r.latest(as_dict=True)
        assert rec["h"]["type"] == P.REC_SEAT_STATE
        assert rec["flags"] & P.SEAT_ENABLED and not rec["flags"] & P.SEAT_CONTROLLED
        with CommandChannel(runtime_dir) as ch:
            m = ch.move("seat", 10.0, -5.0)
            assert m.status == ACCEPTED and m.applied == (10.0, -5.0), m
            at = lambda: (abs(r.latest(as_dict=True)["pitch_deg"] - 10) < 0.05
                          and abs(r.latest(as_dict=True)["roll_deg"] + 5) < 0.05)
            assert keep_until(ch, at), r.latest(as_dict=True)
            s = r.latest(as_dict=True)
            assert s["flags"] & P.SEAT_CONTROLLED and s["command_seq"] >= m.command_seq
            cl = ch.burst("seat", 40.0, 0.0, 0.0, 0.5)
            assert cl.status == CLAMPED and "pitch 40 -> 25" in cl.reason, cl
            cue = ch.cue("seat", (1.0, 0.0, 9.8), (0.0, 0.0, 0.0))
            assert cue.accepted and cue.applied[:3] == (1.0, 0.0, 9.8)
            assert ch.release("seat").accepted
        # Released: the seat goes home, nobody controls it.
        assert wait_until(lambda: abs(r.latest(as_dict=True)["pitch_deg"]) < 1e-3
                          and not r.latest(as_dict=True)["flags"] & P.SEAT_CONTROLLED)


def test_seat_state_over_udp(fovead, runtime_dir):
    d = fovead(CONFIG.format(access="").replace("enabled = false", "port = 0"))
    with fovea.Client(str(runtime_dir)) as c:
        assert seat_up(c)
        sid = c.stream("seat.state")
        port = c.control({"cmd": "status"})["udp"]["port"]
    from fovea.udp import UdpSubscriber
    with UdpSubscriber(port=port, streams=[sid]) as u, CommandChannel(runtime_dir) as ch:
        assert ch.move("seat", -7.0, 4.0).accepted
        end = time.monotonic() + 3
        last = None
        while time.monotonic() < end:
            ch.acquire("seat")
            got, recs = u.recv(timeout=1.0)
            assert got == sid and recs.dtype == P.seat_state_dtype
            last = recs[-1]
            if abs(last["pitch_deg"] + 7) < 0.05 and abs(last["roll_deg"] - 4) < 0.05:
                break
        assert last is not None and abs(last["pitch_deg"] + 7) < 0.05, last
        assert last["flags"] & P.SEAT_CONTROLLED and last["h"]["type"] == P.REC_SEAT_STATE


def test_cli_streams_tail_status_and_move(fovead, runtime_dir):
    if not CLI.exists():
        pytest.skip(f"{CLI} not built")
    fovead(CONFIG.format(access=""))
    env = dict(os.environ, FOVEA_RUNTIME_DIR=str(runtime_dir))
    with fovea.Client(str(runtime_dir)) as c:
        assert seat_up(c)
    run = lambda *a, **k: subprocess.run([str(CLI), *a], env=env, capture_output=True, text=True, timeout=20, **k)
    streams = run("streams")
    assert streams.returncode == 0 and "seat.state" in streams.stdout, streams.stdout
    tail = run("tail", "seat.state", "--json", "--count", "3")
    rows = [json.loads(l) for l in tail.stdout.splitlines()]
    assert len(rows) == 3 and rows[0]["type"] == 17 and "pitch_deg" in rows[0] and "enabled" in rows[0]["flag_names"]
    st = run("seat", "status", "--json")
    assert st.returncode == 0, st.stderr
    j = json.loads(st.stdout)
    assert j["name"] == "seat" and j["envelope"]["pitch"]["max_deg"] == 25 and j["controlled"] is False
    # move holds the lease for 1 s; meanwhile the state says so and the seat gets there.
    p = subprocess.Popen([str(CLI), "seat", "move", "8", "3", "--hold", "1.2"], env=env, stdout=subprocess.PIPE,
                         text=True)
    with fovea.Client(str(runtime_dir)) as c:
        r = c.reader("seat.state")
        assert wait_until(lambda: abs(r.latest(as_dict=True)["pitch_deg"] - 8) < 0.05
                          and r.latest(as_dict=True)["flags"] & P.SEAT_CONTROLLED, 3)
        busy = run("seat", "move", "1", "1")
        assert busy.returncode == 1 and "controlled by another connection" in busy.stderr, busy.stderr
        out, _ = p.communicate(timeout=10)
        assert p.returncode == 0 and out.startswith("move: accepted [8 3]"), out
        assert wait_until(lambda: abs(r.latest(as_dict=True)["pitch_deg"]) < 1e-3)
    clamped = run("seat", "move", "90", "0", "--hold", "0.1")
    assert clamped.returncode == 0 and "clamped" in clamped.stdout and "pitch 90 -> 25" in clamped.stdout
    bad = run("seat", "move", "x", "0")
    assert bad.returncode == 2 and "PITCH and ROLL must be numbers" in bad.stderr or "stod" in bad.stderr


class Reply(ctypes.Structure):
    _fields_ = [("magic", ctypes.c_uint32), ("version", ctypes.c_uint16), ("status", ctypes.c_uint16),
                ("size", ctypes.c_uint32), ("error", ctypes.c_uint32), ("client_seq", ctypes.c_uint64),
                ("command_seq", ctypes.c_uint64), ("axis_count", ctypes.c_uint32), ("reserved", ctypes.c_uint32),
                ("applied", ctypes.c_double * 8), ("reason", ctypes.c_char * 96)]


def test_c_api_seat_calls(fovead, runtime_dir):
    if not LIB.exists():
        pytest.skip(f"{LIB} not built")
    assert ctypes.sizeof(Reply) == 200
    lib = ctypes.CDLL(str(LIB))
    fovead(CONFIG.format(access=""))
    with fovea.Client(str(runtime_dir)) as c:
        assert seat_up(c)
        r = c.reader("seat.state")
        cmd = ctypes.c_void_p()
        assert lib.fovea_command_open(ctypes.byref(cmd), str(runtime_dir).encode()) == 0
        rep = Reply()
        lib.fovea_seat_move.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double, ctypes.c_double,
                                        ctypes.POINTER(Reply)]
        lib.fovea_seat_burst.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double, ctypes.c_double,
                                         ctypes.c_double, ctypes.c_double, ctypes.POINTER(Reply)]
        assert lib.fovea_seat_acquire(cmd, b"seat", ctypes.byref(rep)) == 0 and rep.status == ACCEPTED
        # 12 deg in 0.6 s: peak 37.5 deg/s and 192 deg/s^2, inside the envelope.
        assert lib.fovea_seat_burst(cmd, b"seat", -12.0, 6.0, 0.0, 0.6, ctypes.byref(rep)) == 0
        assert rep.status == ACCEPTED and abs(rep.applied[2] - 0.6) < 1e-9, rep.reason
        end = time.monotonic() + 5.0
        while time.monotonic() < end:
            lib.fovea_seat_acquire(cmd, b"seat", ctypes.byref(rep))
            s = r.latest(as_dict=True)
            if abs(s["pitch_deg"] + 12) < 0.05 and abs(s["roll_deg"] - 6) < 0.05:
                break
            time.sleep(0.02)
        assert abs(s["pitch_deg"] + 12) < 0.05 and abs(s["roll_deg"] - 6) < 0.05, s
        assert lib.fovea_seat_move(cmd, b"seat", float("nan"), 0.0, ctypes.byref(rep)) != 0
        assert rep.status == REFUSED and b"not a finite" in rep.reason
        assert lib.fovea_seat_stop(cmd, b"seat", ctypes.byref(rep)) == 0
        lib.fovea_command_close(cmd)
        # The commander closed: the lease ends and the seat returns to neutral.
        assert wait_until(lambda: abs(r.latest(as_dict=True)["pitch_deg"]) < 1e-3
                          and r.latest(as_dict=True)["flags"] & P.SEAT_WATCHDOG)


NOBODY_CLIENT = r"""
import sys
sys.path.insert(0, sys.argv[2])
from fovea.command import CommandChannel
with CommandChannel(sys.argv[1]) as ch:
    for r in (ch.acquire("seat"), ch.move("seat", 10, 0), ch.burst("seat", 5, 5), ch.stop("seat")):
        print(r.status, r.error, r.reason)
"""


def test_an_unauthorized_peer_is_refused(fovead, runtime_dir, tmp_path):
    if os.geteuid() != 0 or not shutil.which("setpriv"):
        pytest.skip("needs root and setpriv to run a client as a second uid (nobody)")
    try:
        pwd.getpwnam("nobody")
        gid = grp.getgrnam("nogroup").gr_gid
    except KeyError:
        pytest.skip("needs the nobody user and the nogroup group")
    fovead(CONFIG.format(access='[access]\nreader_groups = ["nogroup"]\noperator_groups = ["fovea-operator"]\n'))
    with fovea.Client(str(runtime_dir)) as c:
        assert seat_up(c)
        r = c.reader("seat.state")
        before = r.latest(as_dict=True)
    tmp_root = pathlib.Path(tempfile.gettempdir())
    p = runtime_dir
    while p.is_relative_to(tmp_root) and p != tmp_root:  # up to pytest's own folders, never the system's
        os.chmod(p, 0o755)
        p = p.parent
    for s in ("control", "command"):
        os.chown(runtime_dir / s, 0, gid)
    script = tmp_path / "nobody.py"
    script.write_text(NOBODY_CLIENT)
    os.chmod(script, 0o644)
    pkg = tmp_path / "pkg"
    shutil.copytree(ROOT / "clients" / "python" / "fovea", pkg / "fovea")
    subprocess.run(["chmod", "-R", "a+rX", str(tmp_path)], check=True)
    out = subprocess.run(["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups", sys.executable,
                          str(script), str(runtime_dir), str(pkg)], capture_output=True, text=True, timeout=20)
    lines = out.stdout.splitlines()
    assert len(lines) == 4, out.stdout + out.stderr
    for line, op in zip(lines, ("acquire", "set_target", "burst", "stop")):
        assert line.startswith(f"{REFUSED} permission {op} needs the operator role; uid 65534 (nobody)"), line
    time.sleep(0.1)
    with fovea.Client(str(runtime_dir)) as c:
        after = c.reader("seat.state").latest(as_dict=True)
    assert after["command_seq"] == before["command_seq"] and after["pitch_deg"] == before["pitch_deg"]
    assert not after["flags"] & P.SEAT_CONTROLLED
