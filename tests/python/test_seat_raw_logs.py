"""A seat session recorded raw replays to what the driver published: for
Modbus RTU and TCP (through fovea-sim's logging tee) and CANopen (the
driver's candump log), fovea-sim records the driver against the emulator
while it moves the seat, then `fovea-sim regress LOG` replays the log
through the same driver and fovead's device loop. The replay publishes as
many seat.state records as the recording did, and every measured attitude
in it is one the emulator's model had (its ground truth), to the register
resolution (CANopen: per axis, each drive's TPDO is sampled on its own)."""

import json
import os
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
SIM = BUILD / "bin" / "fovea-sim"

CASES = {
    # transport: (driver table, resolution of the measured attitude in degrees)
    "modbus-rtu": ('{driver = "seat_modbus", transport = "rtu", path = "/dev/null", rate_hz = 10, timeout_ms = 100}', 0.01),
    "modbus-tcp": ('{driver = "seat_modbus", transport = "tcp", port = 1, rate_hz = 10, timeout_ms = 100}', 0.01),
    "canopen": ('{driver = "seat_canopen", bus = "unix:/none", rate_hz = 20}', 0.001),
}


@pytest.mark.parametrize("transport", sorted(CASES))
def test_a_recorded_seat_session_replays_to_what_was_published(transport, tmp_path):
    if not SIM.exists():
        pytest.skip(f"{SIM} not built")
    table, res = CASES[transport]
    log, truth = tmp_path / "seat.log", tmp_path / "truth.jsonl"
    extra = ["--bus", f"unix:{tmp_path}/bus.sock"] if transport == "canopen" else []
    rec = subprocess.run([str(SIM), "seat", "--transport", transport, "--seconds", "1.6", "--truth", str(truth), *extra,
                          "--adaptor", table, "--adaptor-log", str(log), "--at", "0.3:move 8 -4"],
                         capture_output=True, text=True, timeout=30)
    assert rec.returncode == 0, rec.stderr
    published = int(re.search(r"adaptor published (\d+)", rec.stderr).group(1))
    rep = subprocess.run([str(SIM), "regress", str(log)], capture_output=True, text=True, timeout=30)
    assert rep.returncode == 0, rep.stderr
    seats = [json.loads(l) for l in rep.stdout.splitlines() if '"type":"seat"' in l]
    assert len(seats) == published, f"replayed {len(seats)} seat.state records, the recording published {published}"
    model = [json.loads(l) for l in truth.read_text().splitlines()]
    measured = [(s["pitch_deg"], s["roll_deg"]) for s in seats if s["pitch_deg"] is not None]
    assert len(measured) >= published - 2
    assert any(p > 4 for p, _ in measured), "the seat moved toward the commanded 8 deg in the recording"
    near = lambda a, b: abs(a - b) <= res / 2 + 1e-6
    for p, r in measured:
        if transport == "canopen":  # two drives, each TPDO sampled on its own: each axis is one the model had
            assert any(near(m["pitch_deg"], p) for m in model) and any(near(m["roll_deg"], r) for m in model), (p, r)
        else:  # one register block: the pair is one the model had
            assert any(near(m["pitch_deg"], p) and near(m["roll_deg"], r) for m in model), f"({p}, {r}) is no attitude the model had"
