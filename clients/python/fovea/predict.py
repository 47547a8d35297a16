"""Gaze at display time: evaluate a ``gaze.predicted`` record at time t.

The Python twin of libfovea's ``fovea_predict_gaze`` (same model, same
rules; see protocol/fovea_protocol.h)::

    r = c.reader("gaze.predicted")
    rec = r.latest()                           # or one row of read_new()'s batch
    est = fovea.predict_gaze(rec, scanout_ns)  # CLOCK_MONOTONIC ns
    if est.valid:
        draw_focus(est.x_px, est.y_px)

With an invalid record, t before t0 or beyond t0 + max_horizon_ms the
estimate has ``valid = False`` and NaN positions: nothing is invented.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from .protocol import constants as C


class GazeEstimate(NamedTuple):
    x_px: float
    y_px: float
    x_norm: float
    y_norm: float
    horizon_ms: float
    confidence: float
    error_deg: float
    phase: int
    valid: bool


def _minjerk(tau: float) -> float:
    if tau <= 0:
        return 0.0
    if tau >= 1:
        return 1.0
    return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau)


def _get(rec: Any, name: str) -> Any:
    return rec[name]


def predict_gaze(rec: Any, t_ns: int) -> GazeEstimate:
    """Evaluates prediction record ``rec`` (numpy record or dict) at ``t_ns``."""
    nan = float("nan")
    h = _get(rec, "h")
    if int(_get(h, "type")) != C.REC_GAZE_PREDICTION:
        raise ValueError(f"not a gaze prediction record (type {int(_get(h, 'type'))})")
    t0 = int(_get(rec, "t0_ns"))
    phase = int(_get(rec, "phase"))
    horizon = (int(t_ns) - t0) * 1e-6
    bad = GazeEstimate(nan, nan, nan, nan, horizon, 0.0, nan, phase, False)
    x, y = float(_get(rec, "x_px")), float(_get(rec, "y_px"))
    vx, vy = float(_get(rec, "vx_px_s")), float(_get(rec, "vy_px_s"))
    max_h = float(_get(rec, "max_horizon_ms"))
    valid = int(_get(rec, "valid"))
    if not (valid & C.PRED_VALID) or t0 == C.TIME_NONE or not all(map(math.isfinite, (x, y, vx, vy))):
        return bad
    if not (0 <= horizon <= max_h):
        return bad
    on, land = int(_get(rec, "saccade_onset_ns")), int(_get(rec, "landing_ns"))
    lx, ly = float(_get(rec, "landing_x_px")), float(_get(rec, "landing_y_px"))
    if ((valid & C.PRED_LANDING) and phase == C.PRED_SACCADE and math.isfinite(lx) and math.isfinite(ly)
            and on != C.TIME_NONE and land > on):
        g = float(_get(rec, "profile_exp"))
        if not (math.isfinite(g) and 0.05 < g < 20):
            g = 1.0
        dur = float(land - on)
        s0 = _minjerk(max(0.0, (t0 - on) / dur) ** g)
        s1 = _minjerk(max(0.0, (int(t_ns) - on) / dur) ** g)
        f = (s1 - s0) / (1 - s0) if s0 < 1 else 1.0
        px, py = x + f * (lx - x), y + f * (ly - y)
    elif phase == C.PRED_PURSUIT:
        px, py = x + vx * horizon * 1e-3, y + vy * horizon * 1e-3
    else:
        px, py = x, y
    w, hh = float(_get(rec, "screen_w_px")), float(_get(rec, "screen_h_px"))
    xn, yn = (px / w, py / hh) if w > 0 and hh > 0 else (nan, nan)
    fall = 1 - horizon / max_h if max_h > 0 else 0.0
    conf = max(0.0, min(1.0, float(_get(rec, "confidence")) * fall))
    err = float(_get(rec, "error0_deg")) + float(_get(rec, "error_rate_deg_s")) * horizon * 1e-3
    return GazeEstimate(px, py, xn, yn, horizon, conf, err, phase, True)
