"""fovea.predict_gaze: closed forms, the invalid cases, and agreement with
libfovea's fovea_predict_gaze (loaded with ctypes from the build) on random
records - two independent implementations of one contract."""

import ctypes
import math
import os
import pathlib
import random

import numpy as np
import pytest

import fovea
from fovea.protocol import constants as C
from fovea.protocol import layout as L

ROOT = pathlib.Path(__file__).resolve().parents[2]
LIB = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build")) / "lib" / "libfovea.so"


def record(phase, **kw):
    r = np.zeros((), dtype=L.gaze_prediction_dtype)
    r["h"]["type"] = C.REC_GAZE_PREDICTION
    r["h"]["size"] = L.GAZE_PREDICTION.size
    r["t0_ns"] = 1_000_000_000
    r["saccade_onset_ns"] = r["landing_ns"] = C.TIME_NONE
    r["x_px"], r["y_px"] = 100, 200
    r["phase"] = phase
    r["valid"] = C.PRED_VALID
    r["max_horizon_ms"] = 100
    r["confidence"] = 0.8
    r["error0_deg"], r["error_rate_deg_s"] = 0.1, 2
    r["screen_w_px"], r["screen_h_px"] = 1000, 500
    r["profile_exp"] = 1
    for k, v in kw.items():
        r[k] = v
    return r


def test_closed_forms():
    e = fovea.predict_gaze(record(C.PRED_FIXATION), 1_020_000_000)
    assert e.valid and e.x_px == 100 and math.isclose(e.y_norm, 0.4)
    assert math.isclose(e.confidence, 0.8 * 0.8, rel_tol=1e-6)
    e = fovea.predict_gaze(record(C.PRED_PURSUIT, vx_px_s=500, vy_px_s=-250), 1_010_000_000)
    assert math.isclose(e.x_px, 105) and math.isclose(e.y_px, 197.5)
    sac = record(C.PRED_SACCADE, valid=C.PRED_VALID | C.PRED_LANDING, saccade_onset_ns=1_000_000_000,
                 landing_ns=1_040_000_000, landing_x_px=300, landing_y_px=200)
    assert math.isclose(fovea.predict_gaze(sac, 1_020_000_000).x_px, 200, abs_tol=1e-6)
    assert math.isclose(fovea.predict_gaze(sac, 1_060_000_000).x_px, 300, abs_tol=1e-6)


def test_nothing_is_invented():
    for rec, t in ((record(C.PRED_FIXATION, valid=0), 1_010_000_000),
                   (record(C.PRED_FIXATION), 1_101_000_000),      # beyond max horizon
                   (record(C.PRED_FIXATION), 999_000_000),        # before t0
                   (record(C.PRED_PURSUIT, x_px=float("nan")), 1_010_000_000)):
        e = fovea.predict_gaze(rec, t)
        assert not e.valid and math.isnan(e.x_px) and e.confidence == 0
    bad = record(C.PRED_FIXATION)
    bad["h"]["type"] = C.REC_EVENT
    with pytest.raises(ValueError):
        fovea.predict_gaze(bad, 0)


class Estimate(ctypes.Structure):
    _fields_ = [("x_px", ctypes.c_float), ("y_px", ctypes.c_float), ("x_norm", ctypes.c_float),
                ("y_norm", ctypes.c_float), ("horizon_ms", ctypes.c_float), ("confidence", ctypes.c_float),
                ("error_deg", ctypes.c_float), ("phase", ctypes.c_uint32), ("valid", ctypes.c_uint32)]


def test_matches_libfovea_on_random_records():
    if not LIB.exists():
        pytest.skip(f"{LIB} not built (cmake --build build --target fovea_client)")
    lib = ctypes.CDLL(str(LIB))
    lib.fovea_predict_gaze.argtypes = [ctypes.c_void_p, ctypes.c_int64, ctypes.POINTER(Estimate)]
    rng = random.Random(5)
    checked = 0
    for _ in range(2000):
        phase = rng.choice([C.PRED_FIXATION, C.PRED_PURSUIT, C.PRED_SACCADE])
        on = 1_000_000_000 - rng.randint(0, 30_000_000)
        rec = record(phase, x_px=rng.uniform(0, 1000), y_px=rng.uniform(0, 500), vx_px_s=rng.uniform(-900, 900),
                     vy_px_s=rng.uniform(-900, 900), valid=rng.choice([0, 1, 3, 3, 3]), saccade_onset_ns=on,
                     landing_ns=on + rng.randint(20_000_000, 80_000_000), landing_x_px=rng.uniform(0, 1000),
                     landing_y_px=rng.uniform(0, 500), profile_exp=rng.choice([1.0, 0.65, 0.0]))
        t = 1_000_000_000 + rng.randint(-5_000_000, 110_000_000)
        buf = rec.tobytes()
        out = Estimate()
        rc = lib.fovea_predict_gaze(ctypes.c_char_p(buf), t, ctypes.byref(out))
        e = fovea.predict_gaze(rec, t)
        assert (rc == 0) == e.valid == bool(out.valid)
        if e.valid:
            assert math.isclose(out.x_px, e.x_px, abs_tol=1e-3) and math.isclose(out.y_px, e.y_px, abs_tol=1e-3)
            assert math.isclose(out.confidence, e.confidence, abs_tol=1e-6)
            checked += 1
    assert checked > 500
