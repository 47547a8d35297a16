"""`fovea lsl`: a pylsl inlet in another process (this one) receives every
record of a Fovea stream in order, with the stream's metadata (type, channel
labels and units, nominal rate), time stamps on LSL's clock (the records'
CLOCK_MONOTONIC host times) and a sane time correction; the source_id is the
same after a restart. LSL stays on loopback (bench/lsl_latency.py's config)."""

import importlib.util
import os
import pathlib
import subprocess
import time

import numpy as np
import pytest

from conftest import BUILD, scripted_config, die_with_parent

ROOT = pathlib.Path(__file__).resolve().parents[2]
FOVEA = BUILD / "bin" / "fovea"


def bench_module():
    spec = importlib.util.spec_from_file_location("lsl_latency", ROOT / "bench" / "lsl_latency.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def pylsl(tmp_path_factory):
    """pylsl with a loopback-only, private-session configuration (set before liblsl loads)."""
    cfg = bench_module().write_loopback_config(str(tmp_path_factory.mktemp("lsl")), f"fovea-test-{os.getpid()}")
    os.environ["LSLAPICFG"] = cfg  # inherited by the fovea lsl processes too
    return pytest.importorskip("pylsl", reason="pylsl not installed (scripts/bootstrap.sh installs it)")


def start_outlets(runtime_dir, streams):
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    p = subprocess.Popen([str(FOVEA), "lsl", streams, "--runtime-dir", str(runtime_dir)], stderr=subprocess.PIPE,
                         text=True, env=dict(os.environ), preexec_fn=die_with_parent)
    lines = []
    for _ in streams.split(","):
        lines.append(p.stderr.readline())
    lines.append(p.stderr.readline())
    assert all("fovea lsl:" in l for l in lines), "".join(lines) + p.stderr.read()
    return p


def resolve(pylsl, name):
    found = pylsl.resolve_byprop("name", name, 1, 10.0)
    assert found, f"LSL stream {name} not found"
    return found[0]


def channels(info):
    ch = info.desc().child("channels").child("channel")
    out = []
    while not ch.empty():
        out.append((ch.child_value("label"), ch.child_value("unit"), ch.child_value("type")))
        ch = ch.next_sibling()
    return out


def test_inlet_receives_every_sample_in_order_with_metadata(pylsl, fovead, runtime_dir):
    fovead(scripted_config(rate_hz=500))
    p = start_outlets(runtime_dir, "gaze,events")
    try:
        inlet = pylsl.StreamInlet(resolve(pylsl, "fovea.gaze"), max_buflen=30, recover=False)
        info = inlet.info(10.0)
        assert info.type() == "Gaze" and info.nominal_srate() == 500 and info.channel_format() == pylsl.cf_double64
        assert info.source_id().endswith(f"{runtime_dir}/gaze")
        ch = channels(info)
        labels = [c[0] for c in ch]
        assert ch[labels.index("left_x_norm")] == ("left_x_norm", "normalized", "ScreenX")
        assert ch[labels.index("right_pupil_mm")][1] == "mm"
        assert 'name = "scripted"' in info.desc().child("fovea").child_value("config")
        inlet.open_stream(10.0)
        data, stamps = [], []
        deadline = time.monotonic() + 1.5
        while time.monotonic() < deadline:
            chunk, ts = inlet.pull_chunk(timeout=0.2)
            data.extend(chunk)
            stamps.extend(ts)
        x = np.array(data)
        assert len(x) > 300
        seq = x[:, labels.index("seq")]
        assert np.all(np.diff(seq) == 1), "an LSL sample was lost or reordered"
        # time stamps are the records' host times, on LSL's clock
        assert np.array_equal(np.array(stamps), x[:, labels.index("t_host_ns")] * 1e-9)
        t_now = pylsl.local_clock()
        assert 0 <= t_now - stamps[-1] < 5.0
        corr = inlet.time_correction(5.0)
        assert abs(corr) < 0.005, corr  # same host, same clock
        source_id = info.source_id()
        inlet.close_stream()
    finally:
        p.terminate()
        p.wait(10)
    # a restarted bridge keeps the source_id (LabRecorder reconnects by it)
    p = start_outlets(runtime_dir, "gaze")
    try:
        again = resolve(pylsl, "fovea.gaze")
        assert again.source_id() == source_id
    finally:
        p.terminate()
        p.wait(10)


def test_unknown_stream_is_a_clear_error(fovead, runtime_dir):
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    fovead()
    p = subprocess.run([str(FOVEA), "lsl", "gaze,nope", "--runtime-dir", str(runtime_dir)], capture_output=True,
                       text=True, timeout=30)
    assert p.returncode == 1 and 'unknown stream "nope"' in p.stderr, p.stderr


def test_missing_liblsl_is_a_clear_error(fovead, runtime_dir, tmp_path):
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    fovead()
    env = dict(os.environ, FOVEA_LIBLSL=str(tmp_path / "nowhere.so"))
    # a copy of the CLI outside the build tree, so the venv's wheel is not found next to it either
    cli = tmp_path / "bin" / "fovea"
    cli.parent.mkdir()
    cli.write_bytes(FOVEA.read_bytes())
    cli.chmod(0o755)
    p = subprocess.run([str(cli), "lsl", "gaze", "--runtime-dir", str(runtime_dir)], capture_output=True, text=True,
                       timeout=30, env=env)
    if p.returncode == 0:
        pytest.skip("a system liblsl is installed (found by the loader)")
    assert p.returncode == 1 and "liblsl not found" in p.stderr and "FOVEA_LIBLSL" in p.stderr, p.stderr
