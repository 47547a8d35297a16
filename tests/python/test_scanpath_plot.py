"""`fovea plot` (docs/sessions.md "Scanpaths"): figures of synthetic
recordings with known fixations, checked where things must be drawn: the
fixation colour at each fixation, the saccade colour on a saccade, the head
path's colour on it, the stimulus where nothing is drawn; and the errors for
recordings that lack what a figure needs."""

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib")
pytest.importorskip("pyxdf")
import matplotlib.image as mpimg  # noqa: E402

from fovea.scanpath import cli, plot  # noqa: E402
from fovea.scanpath.session import Session  # noqa: E402

from conftest import BUILD  # noqa: E402
from xdf_sessions import fixation_session  # noqa: E402

SCREEN = (640, 480)
# x, y px, duration s, world point (m): three walls of a room seen from its middle.
FIX = [(100, 100, 0.20, -1.5, 1.6, -2.0), (500, 120, 0.60, 1.5, 1.4, -2.0), (520, 400, 0.30, 2.0, 1.0, 0.5),
       (120, 380, 0.45, -2.0, 1.2, 0.8)]
HEAD = [(-0.2 + 0.02 * k, 1.7, 0.3 - 0.01 * k) for k in range(30)]
GREY = (0.5, 0.5, 0.5)


def near(px, rgb, tol=0.12):
    return np.max(np.abs(np.asarray(px[:3], float) - rgb)) <= tol


@pytest.fixture
def session(tmp_path):
    p = tmp_path / "s.xdf"
    fixation_session(p, FIX, SCREEN, head=HEAD)
    return p


@pytest.fixture
def stimulus(tmp_path):
    p = tmp_path / "stim.png"
    mpimg.imsave(p, np.full((SCREEN[1], SCREEN[0], 3), GREY))
    return p


def test_the_recording_reads_back_with_its_fixations(session):
    s = Session(session)
    f = s.world_fixations()
    assert len(f) == 4
    np.testing.assert_allclose(f.duration_s, [r[2] for r in FIX])
    np.testing.assert_allclose(f.world, [r[3:] for r in FIX], atol=1e-9)
    assert s.screen_px() == pytest.approx(SCREEN)
    assert s.head_path().shape == (30, 3)


def test_2d_scanpath_over_the_stimulus(session, stimulus, tmp_path):
    out = tmp_path / "scan2d.png"
    assert cli.plot_main(["scanpath2d", str(session), "-o", str(out), "--image", str(stimulus)]) == 0
    img = mpimg.imread(out)
    assert img.shape[:2] == (SCREEN[1], SCREEN[0])
    for x, y, *_ in FIX:  # left of the centre, clear of the number
        assert near(img[y, x - 5], plot.FIXATION_RGB), (x, y, img[y, x - 5])
    mid = ((FIX[0][0] + FIX[1][0]) // 2, (FIX[0][1] + FIX[1][1]) // 2)
    assert near(img[mid[1], mid[0]], plot.SACCADE_RGB, 0.25), img[mid[1], mid[0]]
    assert near(img[240, 320], GREY, 0.02)  # nothing drawn in the middle


def test_heat_map_peaks_on_the_longest_fixation(session, stimulus, tmp_path):
    out = tmp_path / "heat.png"
    assert cli.plot_main(["heatmap", str(session), "-o", str(out), "--image", str(stimulus), "--sigma-px", "30"]) == 0
    img = mpimg.imread(out)[..., :3]
    change = np.abs(img - GREY).sum(axis=2)
    y, x = np.unravel_index(np.argmax(change), change.shape)
    assert np.hypot(x - FIX[1][0], y - FIX[1][1]) < 15, (x, y)
    assert change[240, 320] < 0.02  # far from every fixation: the stimulus shows through


def test_3d_scanpath_spheres_segments_and_head_path(session, tmp_path):
    out = tmp_path / "scan3d.png"
    assert cli.plot_main(["scanpath", str(session), "-o", str(out)]) == 0
    s = Session(session)
    f = s.world_fixations()
    fig, ax = plot.scanpath_3d(f.world, f.duration_s, s.head_path())
    fig.canvas.draw()
    centres = plot.project_3d(fig, ax, f.world)
    head = plot.project_3d(fig, ax, s.head_path())
    plot.save(fig, str(tmp_path / "again.png"))
    img = mpimg.imread(out)
    assert img.shape[:2] == (800, 1000)
    for (x, y) in centres:
        assert near(img[int(round(y)), int(round(x))], plot.FIXATION_RGB), (x, y)
    # Larger spheres for longer fixations: count fixation-coloured pixels around each centre.
    area = [np.sum([near(img[int(y) + dy, int(x) + dx], plot.FIXATION_RGB)
                    for dy in range(-14, 15) for dx in range(-14, 15)]) for x, y in centres]
    assert area[1] > area[0]  # 0.6 s vs 0.2 s
    hx, hy = head[15]
    assert near(img[int(round(hy)), int(round(hx))], plot.HEAD_RGB, 0.2)


def test_missing_streams_are_named(tmp_path, capsys):
    p = tmp_path / "noevents.xdf"
    fixation_session(p, FIX, SCREEN, with_events=False)
    assert cli.plot_main(["scanpath2d", str(p), "-o", str(tmp_path / "x.png")]) == 2
    assert "no 'events' stream" in capsys.readouterr().err
    q = tmp_path / "no3d.xdf"
    fixation_session(q, FIX, SCREEN, with_gaze3d=False)
    assert cli.plot_main(["scanpath", str(q), "-o", str(tmp_path / "x.png")]) == 2
    assert "no 'gaze.3d' stream" in capsys.readouterr().err
    assert cli.plot_main(["scanpath", str(tmp_path / "absent.xdf"), "-o", str(tmp_path / "x.png")]) == 2
    assert "no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.xdf"
    bad.write_bytes(b"not an xdf file at all")
    assert cli.plot_main(["scanpath2d", str(bad), "-o", str(tmp_path / "x.png")]) == 2
    assert "bad.xdf" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


FOVEA = BUILD / "bin" / "fovea"


def test_fovea_plot_runs_fovea_plot_and_says_when_it_is_missing(session, tmp_path):
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    venv_bin = os.path.dirname(sys.executable)
    env = dict(os.environ, PATH=venv_bin + os.pathsep + os.environ.get("PATH", ""))
    out = tmp_path / "via-cli.png"
    r = subprocess.run([str(FOVEA), "plot", "scanpath", str(session), "-o", str(out)], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10_000
    env["PATH"] = "/nonexistent"
    r = subprocess.run([str(FOVEA), "plot", "scanpath", str(session), "-o", str(out)], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "fovea-plot" in r.stderr and "pip install" in r.stderr, r.stderr


def test_a_recording_made_by_fovea_record_plots_and_compares(fovead, runtime_dir, tmp_path, capsys):
    """The real recorder's format: scripted gaze between two targets, recorded
    with `fovea record`; its fixations sit on the targets. No head tracker, so
    the 3D scanpath refuses with a reason."""
    if not FOVEA.exists():
        pytest.skip(f"{FOVEA} not built")
    from conftest import TARGETS, scripted_config
    fovead(scripted_config(rate_hz=250, dwell_ms=400))
    out = tmp_path / "rec.xdf"
    r = subprocess.run([str(FOVEA), "record", str(out), "events,gaze.3d", "--seconds", "2.5", "--runtime-dir",
                        str(runtime_dir)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    f = Session(out).fixations()
    assert len(f) >= 3, f"{len(f)} fixations recorded"
    for xn, yn in zip(f.x_norm, f.y_norm):
        assert min(np.hypot(xn - tx, yn - ty) for tx, ty in TARGETS) < 0.02, (xn, yn)
    assert cli.plot_main(["scanpath2d", str(out), "-o", str(tmp_path / "2d.png")]) == 0
    assert "scanpath2d" in capsys.readouterr().out
    assert cli.compare_main([str(out), str(out), "--json"]) == 0
    import json
    same = json.loads(capsys.readouterr().out)["multimatch"]
    assert all(v == pytest.approx(1.0) for v in same.values()), same
    assert cli.plot_main(["scanpath", str(out), "-o", str(tmp_path / "3d.png")]) == 2
    assert "no fixation has a valid world point" in capsys.readouterr().err
