"""Scanpath comparison (docs/sessions.md "Comparing scanpaths"): Fovea's own
MultiMatch against the reference implementation multimatch-gaze (PyPI) as the
oracle, on random pairs, on hand-built pairs and on real scanpaths of the
Andersson et al. (2017) recordings in ../shared; and the string-edit measure
against hand-computed distances."""

import pathlib

import numpy as np
import pytest

from fovea.scanpath.multimatch import MEASURES, Scanpath, multimatch
from fovea.scanpath.string_edit import aoi_string, levenshtein, string_edit


ANDERSSON = pathlib.Path(__file__).resolve().parents[3] / "shared" / "data" / "andersson2017" / "img"
TOL = 1e-9  # the same method in floating point: they agree to rounding


def oracle(a, b, screen, **grouping):
    """multimatch-gaze's answer; skips only the test that needs it when it is
    not installed (the oracle-free tests below still run)."""
    mmg = pytest.importorskip("multimatch_gaze.multimatch_gaze", reason="multimatch-gaze (the oracle) not installed")
    rec = lambda f: np.rec.fromarrays([f[:, 0], f[:, 1], f[:, 2]], names="start_x,start_y,duration")
    if grouping:
        r = mmg.docomparison(rec(a), rec(b), screensize=list(screen), grouping=True, TDir=grouping["t_dir_deg"],
                             TDur=grouping["t_dur"], TAmp=grouping["t_amp"])
    else:
        r = mmg.docomparison(rec(a), rec(b), screensize=list(screen))
    return dict(zip(MEASURES, map(float, r)))


def agree(a, b, screen, **grouping):
    mine = multimatch(Scanpath.of(a), Scanpath.of(b), screen, **grouping)
    ref = oracle(a, b, screen, **grouping)
    for k in MEASURES:
        assert abs(mine[k] - ref[k]) <= TOL, f"{k}: fovea {mine[k]!r} multimatch-gaze {ref[k]!r}"
    return mine


def random_path(rng, n, screen=(1280, 720)):
    return np.column_stack([rng.uniform(0, screen[0], n), rng.uniform(0, screen[1], n), rng.uniform(0.05, 0.6, n)])


def test_random_pairs_agree_with_multimatch_gaze():
    rng = np.random.default_rng(12)
    for _ in range(25):
        n1, n2 = rng.integers(3, 30, 2)
        agree(random_path(rng, n1), random_path(rng, n2), (1280, 720))


def test_hand_built_pairs_agree_and_mean_what_they_say():
    a = np.array([[100, 100, 0.2], [500, 100, 0.3], [500, 400, 0.25], [100, 400, 0.4]], float)
    same = agree(a, a, (1024, 768))
    assert all(v == 1.0 for v in same.values())
    shifted = a + [50, 30, 0]  # same shape, moved: only position suffers
    r = agree(a, shifted, (1024, 768))
    assert r["vector"] == r["direction"] == r["length"] == r["duration"] == 1.0
    assert r["position"] == pytest.approx(1 - np.hypot(50, 30) / np.hypot(1024, 768))
    turned = np.column_stack([600 - a[:, 1], a[:, 0], a[:, 2]])  # every saccade turned by 90 degrees
    r = agree(a, turned, (1024, 768))
    assert r["direction"] < 0.9  # (the alignment pairs some saccades of equal direction)
    slow = a * [1, 1, 2]  # twice as long everywhere: duration similarity 1 - 1/2
    assert agree(a, slow, (1024, 768))["duration"] == pytest.approx(0.5)


def test_grouping_agrees_where_the_reference_merges_inside_the_path():
    # Short, collinear saccades between brief fixations, then long turns: merged in the middle
    # of the path (multimatch-gaze's special case for a short *last* saccade differs, see docs).
    a = np.array([[100, 300, 0.3], [160, 300, 0.05], [220, 300, 0.05], [280, 300, 0.3], [280, 700, 0.4],
                  [900, 700, 0.3], [900, 100, 0.3]], float)
    b = np.array([[120, 320, 0.25], [300, 320, 0.3], [300, 650, 0.05], [320, 690, 0.3], [950, 690, 0.3],
                  [950, 150, 0.2]], float)
    g = dict(t_amp=100.0, t_dir_deg=45.0, t_dur=0.1)
    grouped = agree(a, b, (1280, 800), **g)
    assert grouped != multimatch(Scanpath.of(a), Scanpath.of(b), (1280, 800))  # grouping changed something


def andersson_fixations(path, coder="label_MN"):
    t, x, y = np.loadtxt(path, comments="#", skiprows=3, usecols=(0, 1, 2), unpack=True)
    col = 3 if coder == "label_MN" else 4
    lab = np.loadtxt(path, comments="#", skiprows=3, usecols=(col,))
    fix = lab == 1
    edges = np.flatnonzero(np.diff(np.r_[0, fix.astype(int), 0]))
    out = []
    for s, e in zip(edges[::2], edges[1::2]):
        if e - s >= 20 and np.isfinite(x[s:e]).all():  # >= 40 ms at 500 Hz
            out.append([np.mean(x[s:e]), np.mean(y[s:e]), t[e - 1] - t[s] + 0.002])
    return np.array(out)


def test_andersson_viewers_of_one_image_and_the_two_coders_agree_with_multimatch_gaze():
    if not ANDERSSON.is_dir():
        pytest.skip(f"{ANDERSSON} absent: the Andersson et al. 2017 recordings live in ../shared/data")
    screen = (1024, 768)
    europe = [andersson_fixations(ANDERSSON / f"{n}_img_Europe.tsv") for n in ("TH34", "UH29", "UL23")]
    rabbits = [andersson_fixations(ANDERSSON / f"{n}_img_konijntjes.tsv") for n in ("TL20", "TL28", "UL31")]
    for f in europe + rabbits:
        assert len(f) >= 3
    pairs = [(europe[0], europe[1]), (europe[1], europe[2]), (rabbits[0], rabbits[1]), (rabbits[1], rabbits[2]),
             (europe[0], rabbits[0])]
    results = [agree(a, b, screen) for a, b in pairs]
    # The two coders of one recording label nearly the same fixations: closer than two viewers.
    mn = andersson_fixations(ANDERSSON / "UH29_img_Europe.tsv", "label_MN")
    ra = andersson_fixations(ANDERSSON / "UH29_img_Europe.tsv", "label_RA")
    coders = agree(mn, ra, screen)
    assert coders["position"] > results[0]["position"]


def test_too_short_scanpaths_are_refused_by_name():
    a = np.array([[0, 0, 0.1], [10, 10, 0.1]], float)
    with pytest.raises(ValueError, match="first scanpath has 2 fixations"):
        multimatch(Scanpath.of(a), Scanpath.of(np.vstack([a, a])), (100, 100))


def test_levenshtein_and_aoi_strings():
    assert levenshtein("kitten", "sitting") == 3
    assert levenshtein("", "abc") == 3 and levenshtein("flaw", "lawn") == 2 and levenshtein("abc", "abc") == 0
    # 5x5 grid on 1000x500: cells of 200x100 px; letters row-major.
    assert aoi_string([10, 990, 10, 500, 510], [10, 10, 490, 250, 260], (1000, 500)) == "AEUM"
    r = string_edit(([10, 990, 500], [10, 10, 250]), ([10, 500, 990], [10, 250, 10]), (1000, 500))
    assert (r["a"], r["b"], r["distance"]) == ("AEM", "AME", 2) and r["similarity"] == pytest.approx(1 / 3)


def test_fovea_compare_of_two_recordings_text_and_json(tmp_path, capsys):
    pytest.importorskip("pyxdf")
    from fovea.scanpath import cli
    from xdf_sessions import fixation_session
    rng = np.random.default_rng(5)
    a, b = random_path(rng, 9, (1280, 720)), random_path(rng, 12, (1280, 720))
    pa, pb = tmp_path / "a.xdf", tmp_path / "b.xdf"
    fixation_session(pa, a, (1280, 720))
    fixation_session(pb, b, (1280, 720))
    assert cli.compare_main([str(pa), str(pb), "--json"]) == 0
    import json
    r = json.loads(capsys.readouterr().out)
    assert r["fixations"] == [9, 12] and r["screen_px"] == pytest.approx([1280, 720])
    ref = oracle(a, b, (1280, 720))
    for k in MEASURES:
        assert abs(r["multimatch"][k] - ref[k]) <= 1e-6, k  # durations pass through ms in the recording
    assert 0 <= r["string_edit"]["similarity"] <= 1 and len(r["string_edit"]["a"]) >= 1
    assert cli.compare_main([str(pa), str(pb), "--grid", "3x3"]) == 0
    text = capsys.readouterr().out
    assert "vector" in text and "string edit (3x3 AOI grid)" in text
    short = tmp_path / "short.xdf"
    fixation_session(short, a[:2], (1280, 720))
    assert cli.compare_main([str(pa), str(short)]) == 2
    assert "short.xdf: 2 fixations" in capsys.readouterr().err
