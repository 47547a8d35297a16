"""`fovea replay`: a recording republished through a replay daemon carries the
recorded raw gaze unchanged (only the host times move, by one constant), the
derived streams are recomputed, and two replays give identical streams.
Damaged or unsuitable files get clear errors."""

import pathlib
import signal
import subprocess
import time

import numpy as np
import pytest

import fovea

from conftest import BUILD, sanitized_build, scripted_config, die_with_parent

pyxdf = pytest.importorskip("pyxdf", reason="pyxdf not installed (scripts/bootstrap.sh installs it)")
FOVEA = BUILD / "bin" / "fovea"
STREAMS = "gaze,gaze.filtered,events"


def load(path):
    streams, _ = pyxdf.load_xdf(str(path), synchronize_clocks=False, dejitter_timestamps=False)
    return {s["info"]["name"][0]: s for s in streams}


def labels(stream):
    return [c["label"][0] for c in stream["info"]["desc"][0]["channels"][0]["channel"]]


def start_recorder(runtime_dir, out, streams=STREAMS, *extra):
    rec = subprocess.Popen([str(FOVEA), "record", str(out), streams, "--runtime-dir", str(runtime_dir), *extra],
                           stderr=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    line = rec.stderr.readline()  # "recording to ..." once every stream is subscribed and open
    assert "recording to" in line, line + rec.stderr.read()
    return rec


def wait_for(cond, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError("timed out")


def replay_and_record(session, tmp_path, tag):
    run = tmp_path / f"run-{tag}"
    run.mkdir()
    rep = subprocess.Popen([str(FOVEA), "replay", str(session), "--speed", "8", "--paused", "--keep",
                            "--runtime-dir", str(run)], stderr=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    c = wait_for(lambda: _client(run))
    out = tmp_path / f"replay-{tag}.xdf"
    rec = start_recorder(run, out)
    assert c.control({"cmd": "device", "name": "replay", "send": "play"})["ok"]
    wait_for(lambda: c.control({"cmd": "devices"})["devices"][0]["message"] == "replay finished")
    time.sleep(0.2)  # the recorder takes the last records (it polls every 10 ms)
    rec.send_signal(signal.SIGINT)
    assert rec.wait(timeout=30) == 0, rec.stderr.read()
    c.close()
    rep.send_signal(signal.SIGINT)
    _, err = rep.communicate(timeout=30)
    assert rep.returncode == 0, err
    assert "100%" in err  # the progress bar reached the end
    return load(out)


@pytest.fixture
def session(fovead, runtime_dir, tmp_path):
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    fovead(scripted_config(rate_hz=500, dwell_ms=200))
    out = tmp_path / "session.xdf"
    rec = start_recorder(runtime_dir, out, STREAMS, "--seconds", "1.2")
    assert rec.wait(timeout=30) == 0, rec.stderr.read()
    return out


def relative(stream):
    """Every channel, with the host times made relative to the stream's first sample."""
    x = stream["time_series"].astype(np.float64).copy()
    t = labels(stream).index("t_host_ns")
    x[:, t] -= x[0, t]
    return x


def test_replayed_twice_identically_and_raw_gaze_unchanged(session, tmp_path):
    orig = load(session)
    a = replay_and_record(session, tmp_path, "a")
    b = replay_and_record(session, tmp_path, "b")
    for name in ("gaze", "gaze.filtered", "events"):
        assert len(a[name]["time_stamps"]) == len(b[name]["time_stamps"]), name
        assert np.array_equal(relative(a[name]), relative(b[name]), equal_nan=True), name
    assert len(a["events"]["time_stamps"]) > 0
    # the raw gaze is the recorded one, sample for sample: only the host time moved (by one constant)
    g0, g1 = orig["gaze"], a["gaze"]
    assert len(g1["time_stamps"]) == len(g0["time_stamps"])
    keep = [i for i, l in enumerate(labels(g0)) if l not in ("t_host_ns", "device_id", "seq")]
    assert np.array_equal(g0["time_series"][:, keep], g1["time_series"][:, keep], equal_nan=True)
    assert np.allclose(np.diff(g0["time_stamps"]), np.diff(g1["time_stamps"]), atol=1e-9, rtol=0)


def test_not_xdf_and_missing_streams_are_clear_errors(session, tmp_path):
    junk = tmp_path / "junk.xdf"
    junk.write_text("hello")
    p = subprocess.run([str(FOVEA), "replay", str(junk), "--runtime-dir", str(tmp_path)], capture_output=True,
                       text=True, timeout=30)
    assert p.returncode == 1 and "not an XDF file" in p.stderr, p.stderr
    # a recording of derived streams only has nothing to replay
    only_events = tmp_path / "events.xdf"
    fovea_run = tmp_path / "run-none"
    rec = subprocess.run([str(FOVEA), "record", str(only_events), "events", "--seconds", "0.3", "--runtime-dir",
                          str(pathlib.Path(session).parent / "run")], capture_output=True, text=True, timeout=30)
    assert rec.returncode == 0, rec.stderr
    p = subprocess.run([str(FOVEA), "replay", str(only_events), "--runtime-dir", str(fovea_run)],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 1 and 'no "gaze" or "head" stream' in p.stderr and "events" in p.stderr, p.stderr


def test_truncated_recording_replays_its_complete_part_with_a_warning(session, tmp_path):
    data = pathlib.Path(session).read_bytes()
    cut = tmp_path / "cut.xdf"
    cut.write_bytes(data[: len(data) * 2 // 3])
    run = tmp_path / "run-cut"
    run.mkdir()
    p = subprocess.run([str(FOVEA), "replay", str(cut), "--fast", "--runtime-dir", str(run)], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "warning" in p.stderr and "beyond end of file" in p.stderr and "100%" in p.stderr, p.stderr


def test_a_long_recording_replays_in_memory_that_does_not_grow_with_it(tmp_path):
    """4 minutes of 2 kHz gaze (480 000 samples, 122 MB of file): the whole-file reader peaked at 306 MB
    on it (docs/benchmarks.md "Replay memory"); the streaming one reads a chunk at a time, so the peak
    stays far below."""
    fixture = BUILD / "bin" / "xdf_fixture"
    if not FOVEA.exists() or not fixture.exists():
        pytest.skip(f"{FOVEA} or {fixture} not built")
    if sanitized_build():  # ASan's shadow memory and quarantine (up to 256 MB of freed blocks) are in the RSS
        pytest.skip("a sanitized build's peak RSS is the sanitizer's, not the reader's (make test checks it)")
    session = tmp_path / "long.xdf"
    subprocess.run([str(fixture), "session", str(session), "240", "2000"], check=True, timeout=120)
    assert session.stat().st_size > 100e6
    run = tmp_path / "run-long"
    run.mkdir()
    rep = subprocess.Popen([str(FOVEA), "replay", str(session), "--fast", "--keep", "--runtime-dir", str(run)],
                           stderr=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    try:
        c = wait_for(lambda: _client(run))
        wait_for(lambda: c.control({"cmd": "devices"})["devices"][0]["message"] == "replay finished", timeout=120)
        published = wait_for(lambda: (lambda p: p if p["gaze"] >= 480_000 else None)(
            {s["name"]: s["published"] for s in c.streams()}), timeout=10)
        # VmHWM of each process while it lives (not the rusage of the exited child: that also holds the
        # RSS the forking test process had when the child was forked, ~130 MB late in the suite)
        daemon = int((pathlib.Path("/proc") / str(rep.pid) / "task" / str(rep.pid) / "children").read_text().split()[0])
        peaks = {name: _vm_hwm_mb(pid) for name, pid in (("fovea", rep.pid), ("fovead", daemon))}
        c.close()
    finally:
        rep.send_signal(signal.SIGINT)
        _, err = rep.communicate(timeout=30)
        session.unlink()
    assert rep.returncode == 0, err
    assert published["gaze"] == 480_000 and published["head"] == 24_000, published  # every record played
    assert max(peaks.values()) < 64, f"peak RSS (MB) {peaks} replaying a 122 MB recording"


def _vm_hwm_mb(pid):
    for line in (pathlib.Path("/proc") / str(pid) / "status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    raise AssertionError(f"no VmHWM for pid {pid}")


def _client(run):
    try:
        return fovea.Client(str(run))
    except fovea.FoveaError:
        return None
