"""A seat session recorded raw replays to what the driver published: for
Modbus RTU and TCP (through fovea-sim's logging tee) and CANopen (the
driver's candump log), fovea-sim records the driver against the emulator
while it moves the seat, then `fovea-sim regress LOG` replays the log
through the same driver and fovead's device loop. The replay publishes as
many seat.state records as the recording did, and every measured attitude
in it is one the emulator's model had (its ground truth), to the register
resolution, in the model's order (CANopen: per axis, each drive's TPDO is
sampled on its own). For Modbus each record also equals, in order, the
actual-attitude registers of the log's read replies decoded here on their
own (input 0 and 1, int16, 0.01 deg): a reply matched to the wrong request
or a one-poll lag fails."""

import json
import os
import pathlib
import re
import struct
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


def modbus_read_replies(log, tcp):
    """(pitch, roll) of each read-input-registers reply in a device log, in
    order: the bytes received after each request, taken as one reply."""
    replies, cur = [], None
    for line in log.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        _, way, *hexes = line.split()
        if way == ">":
            if cur:
                replies.append(cur)
            cur = bytearray()
        elif cur is not None:
            cur += bytes(int(h, 16) for h in hexes)
    if cur:
        replies.append(cur)
    out = []
    for b in replies:
        fn_at = 7 if tcp else 1  # after the MBAP header, or the unit id
        if len(b) > fn_at + 5 and b[fn_at] == 0x04:
            pitch, roll = struct.unpack_from(">hh", b, fn_at + 2)
            out.append((pitch / 100, roll / 100))
    return out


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
    at = [0, 0]  # per axis (CANopen) or both (Modbus): the model never goes back in time
    for k, (p, r) in enumerate(measured):
        if transport == "canopen":  # two drives, each TPDO sampled on its own: each axis is one the model had
            for axis, (name, v) in enumerate((("pitch_deg", p), ("roll_deg", r))):
                while at[axis] < len(model) and not near(model[at[axis]][name], v):
                    at[axis] += 1
                assert at[axis] < len(model), f"record {k}: {name} {v} is no later value of the model's"
        else:  # one register block: the pair is one the model had
            while at[0] < len(model) and not (near(model[at[0]]["pitch_deg"], p) and near(model[at[0]]["roll_deg"], r)):
                at[0] += 1
            assert at[0] < len(model), f"record {k}: ({p}, {r}) is no attitude the model had at or after the last one"
    if transport != "canopen":
        wire = modbus_read_replies(log, tcp=transport == "modbus-tcp")
        assert len(wire) == len(measured), f"{len(wire)} read replies in the log, {len(measured)} measured records"
        for k, ((p, r), (wp, wr)) in enumerate(zip(measured, wire)):
            assert near(p, wp) and near(r, wr), f"record {k} is ({p}, {r}), its read reply says ({wp}, {wr})"
