"""The seat driver's raw CAN log against python-can, an independent reader
and writer of candump's log format: a session recorded by seat_canopen's
`log` key (against the CiA 402 emulator) parses with can.CanutilsLogReader
into the frames the CANopen set-up must contain, with our directions and
wall-clock stamps; and python-can's CanutilsLogWriter, given what its reader
parsed from our logs (the recording and the committed regression cases),
writes our frame lines back byte for byte."""

import io
import os
import pathlib
import subprocess
import time

import pytest

can = pytest.importorskip("can", reason="python-can not installed (scripts/bootstrap.sh)")

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
SIM = BUILD / "bin" / "fovea-sim"
CASES = sorted((ROOT / "tests" / "data" / "devices").glob("seat-canopen-*.log"))


def frame_lines(path):
    """Our log minus its header and event comments: what python-can reads
    (canplayer skips the comments itself; python-can's reader does not)."""
    return [l for l in pathlib.Path(path).read_text().splitlines() if l and not l.startswith("#")]


def parse(lines):
    return list(can.CanutilsLogReader(io.StringIO("\n".join(lines) + "\n")))


def rewrite(msgs):
    out = io.StringIO()
    w = can.CanutilsLogWriter(out)
    for m in msgs:
        w.on_message_received(m)
    return out.getvalue().splitlines()


@pytest.fixture
def recording(tmp_path):
    if not SIM.exists():
        pytest.skip(f"{SIM} not built")
    log = tmp_path / "seat.can.log"
    t0 = time.time()
    p = subprocess.run([str(SIM), "seat", "--transport", "canopen", "--bus", f"unix:{tmp_path}/bus.sock", "--seconds",
                        "1", "--adaptor", '{driver = "seat_canopen", bus = "unix:/none", rate_hz = 20}',
                        "--adaptor-log", str(log)], capture_output=True, text=True, timeout=30)
    assert p.returncode == 0, p.stderr
    return log, t0, time.time(), p.stderr


def test_python_can_reads_the_drivers_log_as_the_canopen_session_it_was(recording):
    log, t0, t1, err = recording
    text = log.read_text()
    assert text.startswith("# Fovea-Device-Log: 1\n") and "# Transport: can\n" in text and "# Fovea-Config: {" in text
    msgs = parse(frame_lines(log))
    assert len(msgs) > 50
    assert all(not m.is_extended_id and not m.is_fd and not m.is_remote_frame for m in msgs)
    assert all(t0 - 0.01 <= m.timestamp <= t1 + 0.01 for m in msgs), "CLOCK_REALTIME stamps, as candump writes"
    assert all(a.timestamp <= b.timestamp for a, b in zip(msgs, msgs[1:]))
    tx = [m for m in msgs if not m.is_rx]
    rx = [m for m in msgs if m.is_rx]
    # The set-up begins with NMT pre-operational to both drives, sent by the host.
    assert [(m.arbitration_id, bytes(m.data)) for m in tx[:2]] == [(0x000, b"\x80\x01"), (0x000, b"\x80\x02")]
    # The heartbeat consumer (0x1016:01 = host 127 << 16 | 300 ms), an expedited 4-byte SDO download per drive.
    for node in (1, 2):
        assert any(m.arbitration_id == 0x600 + node and bytes(m.data) == bytes.fromhex("231610012c017f00") for m in tx), \
            f"consumer heartbeat SDO to node {node}"
        # ... answered by the drive: an SDO download response for the same object.
        assert any(m.arbitration_id == 0x580 + node and bytes(m.data[:4]) == bytes.fromhex("60161001") for m in rx)
        # Streaming: the drive's TPDO1 (statusword + position, 6 bytes), received.
        assert sum(m.arbitration_id == 0x180 + node and m.dlc == 6 for m in rx) >= 10
        # Our RPDO1 (controlword + target), sent.
        assert sum(m.arbitration_id == 0x200 + node and m.dlc == 6 for m in tx) >= 10
    assert any(m.arbitration_id == 0x080 and m.dlc == 0 for m in tx), "CSP: SYNC frames"
    assert any(m.arbitration_id == 0x77F for m in tx), "the host's heartbeat (node 127)"
    assert "# ! close\n" in text, "the close sequence is marked"


@pytest.mark.parametrize("path", [pytest.param(None, id="recording")] + [pytest.param(p, id=p.stem) for p in CASES])
def test_python_cans_writer_gives_back_our_frame_lines(path, request):
    if path is None:
        path = request.getfixturevalue("recording")[0]
    ours = frame_lines(path)
    assert ours, f"{path}: no frames"
    assert rewrite(parse(ours)) == ours
