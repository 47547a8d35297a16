"""`fovea record` against a real fovead, checked with pyxdf (the independent
XDF reader) and with the Python client (an independent reader of the same
shared-memory streams): every record the client saw is in the file, with the
same values; the stream headers carry channel metadata, the configuration and
the calibration; a recorder killed with SIGKILL leaves a file pyxdf loads;
bad input gets a clear error."""

import json
import os
import pathlib
import signal
import subprocess
import time

import numpy as np
import pytest

import fovea

from conftest import BUILD, scripted_config, die_with_parent

pyxdf = pytest.importorskip("pyxdf", reason="pyxdf not installed (scripts/bootstrap.sh installs it)")
FOVEA = BUILD / "bin" / "fovea"


def record_cmd(runtime_dir, out, streams, *extra):
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    return [str(FOVEA), "record", str(out), streams, "--runtime-dir", str(runtime_dir), *extra]


def load(path):
    streams, _ = pyxdf.load_xdf(str(path), synchronize_clocks=False, dejitter_timestamps=False)
    return {s["info"]["name"][0]: s for s in streams}


def column(stream, label):
    labels = [c["label"][0] for c in stream["info"]["desc"][0]["channels"][0]["channel"]]
    return stream["time_series"][:, labels.index(label)]


def test_recording_holds_every_record_a_live_reader_saw(fovead, runtime_dir, tmp_path):
    fovead(scripted_config(rate_hz=500))
    out = tmp_path / "s.xdf"
    rec = subprocess.Popen(record_cmd(runtime_dir, out, "gaze,gaze.filtered,events,status"),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    first = rec.stderr.readline()  # printed once every stream is subscribed and its reader open
    assert "recording to" in first, first + rec.stderr.read()
    seen = []
    with fovea.Client(str(runtime_dir)) as c:
        c.subscribe("gaze.filtered")
        r = c.reader("gaze.filtered")  # opened after the recorder's: everything it sees is recorded
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            batch, _ = r.read_new()
            seen.append(batch)
            time.sleep(0.01)
        seen.append(r.read_new()[0])
    rec.send_signal(signal.SIGINT)
    _, err = rec.communicate(timeout=30)
    assert rec.returncode == 0, err
    assert "on disk" in err  # progress and size on the terminal
    seen = np.concatenate(seen)
    assert len(seen) > 100

    s = load(out)
    assert set(s) == {"gaze", "gaze.filtered", "events", "status"}
    g = s["gaze.filtered"]
    assert g["info"]["type"] == ["Gaze"] and g["info"]["nominal_srate"] == ["500"]
    assert g["info"]["source_id"][0].endswith(f"{runtime_dir}/gaze.filtered")
    seq = column(g, "seq").astype(np.uint64)
    assert np.all(np.diff(seq) == 1), "the recording lost records"
    assert g["footer"]["info"]["sample_count"] == [str(len(seq))]
    # pyxdf's time stamps are the records' CLOCK_MONOTONIC host times
    assert np.array_equal(g["time_stamps"], column(g, "t_host_ns") * 1e-9)
    # every record the live reader saw while the recorder ran, field by field
    idx = {int(q): i for i, q in enumerate(seq)}
    common = [k for k, q in enumerate(seen["h"]["seq"]) if int(q) in idx]
    assert len(common) == len(seen), "records the live reader saw are missing from the file"
    for k in common[:: max(1, len(common) // 50)]:
        i = idx[int(seen["h"]["seq"][k])]
        assert column(g, "t_host_ns")[i] == seen["h"]["t_host_ns"][k]
        for e, name in enumerate(("left", "right")):
            for f in ("x_norm", "y_norm", "x_px", "pupil_mm"):
                a, b = column(g, f"{name}_{f}")[i], float(seen["eye"][f][k][e])
                assert a == b or (np.isnan(a) and np.isnan(b)), (name, f, a, b)
            assert column(g, f"{name}_valid")[i] == seen["eye"]["valid"][k][e]

    # the status stream starts with the device's state at the start
    st = s["status"]["time_series"]
    assert len(st) >= 1 and st[0][11] == "scripted"
    fv = g["info"]["desc"][0]["fovea"][0]
    assert 'name = "scripted"' in fv["config"][0]
    assert fv["calibration"][0].startswith('{"active":false')
    labels = [c["label"][0] for c in g["info"]["desc"][0]["channels"][0]["channel"]]
    units = [c["unit"][0] for c in g["info"]["desc"][0]["channels"][0]["channel"]]
    assert units[labels.index("left_x_norm")] == "normalized" and units[labels.index("right_pupil_mm")] == "mm"


def test_sigkill_leaves_a_file_pyxdf_loads(fovead, runtime_dir, tmp_path):
    fovead(scripted_config(rate_hz=1000))
    out = tmp_path / "k.xdf"
    rec = subprocess.Popen(record_cmd(runtime_dir, out, "gaze,events"), stderr=subprocess.PIPE, text=True,
                           preexec_fn=die_with_parent)
    first = rec.stderr.readline()
    assert "recording to" in first, first + rec.stderr.read()
    time.sleep(0.6)
    with fovea.Client(str(runtime_dir)) as c:
        latest_before_kill = c.reader("gaze").latest()["h"]["t_host_ns"] * 1e-9
    rec.send_signal(signal.SIGKILL)
    rec.wait(timeout=10)
    s = load(out)  # no footers: the recorder never closed the file
    g = s["gaze"]
    assert len(g["time_stamps"]) > 100
    assert np.all(np.diff(column(g, "seq")) == 1)
    # chunks reach the disk every 50 ms; a loose bound keeps this robust on a loaded host
    assert latest_before_kill - g["time_stamps"][-1] < 2.0
    # our own reader: a whole file, no footer
    dump = subprocess.run([str(BUILD / "bin" / "xdf_fixture"), "dump", str(out)], capture_output=True, text=True)
    assert dump.returncode == 0, dump.stderr
    d = json.loads(dump.stdout)
    assert d["problems"] == [] and not any(x["has_footer"] for x in d["streams"])
    assert {x["name"]: len(x["timestamps"]) for x in d["streams"]}["gaze"] == len(g["time_stamps"])


def test_unknown_stream_is_refused_and_nothing_is_written(fovead, runtime_dir, tmp_path):
    fovead()
    out = tmp_path / "u.xdf"
    p = subprocess.run(record_cmd(runtime_dir, out, "gaze,gaze.nope"), capture_output=True, text=True, timeout=30)
    assert p.returncode == 1
    assert 'unknown stream "gaze.nope"' in p.stderr and "gaze.filtered" in p.stderr, p.stderr
    assert not out.exists()


ARM = """
[[device]]
name = "arm"
driver = "synthetic_actuator"
rate_hz = 100
axes = [{name = "pitch", min = -20, max = 20, max_rate = 80}]
"""


def test_actuator_state_is_not_recorded_and_says_why(fovead, runtime_dir, tmp_path):
    """actuator.state@NAME has no XDF channel layout yet: asked for by name it is refused before anything is
    written, saying why; a recording of every stream leaves it out and says so."""
    fovead(scripted_config(extra=ARM))
    out = tmp_path / "a.xdf"
    p = subprocess.run(record_cmd(runtime_dir, out, "gaze,actuator.state@arm"), capture_output=True, text=True,
                       timeout=30)
    assert p.returncode == 1
    assert 'stream "actuator.state@arm" cannot be recorded: this version has no XDF channel layout' in p.stderr, \
        p.stderr
    assert not out.exists()
    p = subprocess.run([str(FOVEA), "record", str(out), "--seconds", "0.5", "--runtime-dir", str(runtime_dir)],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 0, p.stderr
    assert "not recording actuator.state@arm (record type 16): no XDF channel layout" in p.stderr, p.stderr
    names = set(load(out))
    assert {"gaze", "gaze.filtered", "status"} <= names and "actuator.state@arm" not in names, names


def test_a_full_disk_is_a_clear_error(fovead, runtime_dir):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    fovead()
    p = subprocess.run(record_cmd(runtime_dir, "/dev/full", "gaze", "--seconds", "0.3"), capture_output=True,
                       text=True, timeout=30)
    assert p.returncode == 1 and "/dev/full: write failed: No space left on device" in p.stderr, p.stderr


def test_no_daemon_is_a_clear_error(tmp_path):
    p = subprocess.run(record_cmd(tmp_path, tmp_path / "x.xdf", "gaze"), capture_output=True, text=True, timeout=30)
    assert p.returncode == 1 and "fovea record:" in p.stderr, p.stderr
