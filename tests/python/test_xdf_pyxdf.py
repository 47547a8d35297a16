"""The XDF codec (sessions/xdf) against pyxdf, the LSL project's own reader:
a file written by fovea::xdf::Writer loads in pyxdf with every stream's
metadata, counts, time stamps and values, and a truncated file loads in both
readers up to the same last complete chunk. The expected values are the
formulas tests/sessions/xdf_fixture.cpp writes."""

import json
import math
import os
import pathlib
import subprocess

import pytest

pyxdf = pytest.importorskip("pyxdf", reason="pyxdf not installed (scripts/bootstrap.sh installs it)")

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
FIXTURE = BUILD / "bin" / "xdf_fixture"


def fixture(*args):
    if not FIXTURE.exists():
        pytest.skip(f"{FIXTURE} not built (cmake --build build --target xdf_fixture)")
    p = subprocess.run([str(FIXTURE), *map(str, args)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    return p.stdout


def load(path):
    streams, header = pyxdf.load_xdf(str(path), synchronize_clocks=False, dejitter_timestamps=False)
    return {s["info"]["name"][0]: s for s in streams}, header


@pytest.fixture
def written(tmp_path):
    path = tmp_path / "fixture.xdf"
    fixture("write", path)
    return path


def test_pyxdf_loads_every_stream(written):
    streams, header = load(written)
    assert header["info"]["version"] == ["1.0"]
    assert sorted(streams) == ["big", "f32", "gaze", "ints", "markers"]

    g = streams["gaze"]
    assert g["info"]["channel_format"] == ["double64"] and g["info"]["nominal_srate"] == ["1000"]
    assert g["info"]["source_id"] == ["fixture-gaze"]
    chans = g["info"]["desc"][0]["channels"][0]["channel"]
    assert [c["label"][0] for c in chans] == ["c0", "c1", "c2"]
    assert [c["unit"][0] for c in chans] == ["unit0", "unit1", "unit2"]
    assert g["time_series"].shape == (2500, 3)
    for i in (0, 1, 1234, 2499):
        assert g["time_stamps"][i] == pytest.approx(100 + i / 1000.0, abs=1e-12)
        assert list(g["time_series"][i]) == [float(i), math.sin(i), -0.5 * i]
    assert g["clock_times"] == [100.0, 105.0] and g["clock_values"] == [0.25, 0.125]
    assert g["footer"]["info"]["sample_count"] == ["2500"]

    ints = streams["ints"]
    assert ints["time_series"].dtype.name == "int16"
    assert [list(r) for r in ints["time_series"]] == [[i * 1000, -i] for i in range(10)]
    assert list(ints["time_stamps"]) == pytest.approx([200.0 + i * 0.37 for i in range(10)], abs=1e-12)

    marks = streams["markers"]["time_series"]
    assert marks[:5] == [[f"m{i}"] for i in range(5)]
    assert marks[5] == ["x" * 300 + "<&>"]  # a 4-byte string length

    assert [int(r[0]) for r in streams["big"]["time_series"]] == [(1 << 40) + i for i in range(3)]
    f32 = streams["f32"]["time_series"]
    assert f32.dtype.name == "float32" and f32.shape == (50, 4)
    assert list(f32[7]) == [7.0, 7.25, 7.5, 7.75]


def test_our_reader_agrees_with_pyxdf(written):
    ours = {s["name"]: s for s in json.loads(fixture("dump", written))["streams"]}
    theirs, _ = load(written)
    for name, s in theirs.items():
        assert len(ours[name]["timestamps"]) == len(s["time_stamps"])
        assert ours[name]["timestamps"] == list(s["time_stamps"])
        if name != "markers":
            assert ours[name]["values"] == [float(v) for row in s["time_series"] for v in row]


@pytest.mark.parametrize("fraction", [0.1, 0.45, 0.8, 0.999])
def test_truncated_file_loads_up_to_the_last_complete_chunk(written, tmp_path, fraction):
    data = written.read_bytes()
    cut = tmp_path / "cut.xdf"
    cut.write_bytes(data[: int(len(data) * fraction)])
    dump = json.loads(fixture("dump", cut))
    assert len(dump["problems"]) == 1 and "beyond end of file" in dump["problems"][0], dump["problems"]
    ours = {s["name"]: len(s["timestamps"]) for s in dump["streams"]}
    theirs, _ = load(cut)
    assert {n: len(s["time_stamps"]) for n, s in theirs.items()} == ours
    assert ours["gaze"] % 100 == 0  # whole chunks of 100 samples only
    assert ours["gaze"] >= 100


def test_garbage_is_refused_with_a_clear_error(tmp_path):
    junk = tmp_path / "junk.xdf"
    junk.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    p = subprocess.run([str(FIXTURE), "dump", str(junk)], capture_output=True, text=True, timeout=30)
    assert p.returncode == 1 and "not an XDF file" in p.stderr, p.stderr
