"""MultiMatch scanpath similarity (Jarodzka, Holmqvist & Nyström 2010;
Dewhurst et al. 2012), written for Fovea with numpy. The test oracle is the
reference Python port, multimatch-gaze (Wagner et al. 2019): the same five
normalisations, so the numbers agree with it (tests/python/test_compare.py).

A scanpath is its fixations (x, y in px, duration in s). Saccades are the
vectors between consecutive fixations. The two scanpaths' saccades are aligned
by the cheapest monotone path through the matrix of vector differences (each
step right, down or diagonal; here a dynamic program over that grid, which
finds the same optimum as a shortest-path search), and along that alignment:

  vector     median |u - v|                 / (2 * screen diagonal)
  direction  median angle between u and v  / pi
  length     median ||u| - |v||            / screen diagonal
  position   median distance of the saccades' start points / screen diagonal
  duration   median |d1 - d2| / max(d1, d2) of the fixations the saccades start from

each reported as 1 - that (1 = identical). Optional simplification groups
short saccades and saccades in nearly the same direction, as MultiMatch's
amplitude / direction / duration thresholds do.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

import numpy as np

MEASURES = ("vector", "direction", "length", "position", "duration")


@dataclass
class Scanpath:
    """Fixations: x, y (px), duration (s), equally long 1-D arrays."""
    x: np.ndarray
    y: np.ndarray
    duration: np.ndarray

    @classmethod
    def of(cls, fixations) -> "Scanpath":
        """From an (n, 3) array of x, y, duration."""
        f = np.asarray(fixations, dtype=float)
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"fixations must be an (n, 3) array of x, y, duration, not shape {f.shape}")
        return cls(f[:, 0].copy(), f[:, 1].copy(), f[:, 2].copy())

    def __len__(self) -> int:
        return len(self.x)


@dataclass
class _Saccades:
    start: np.ndarray     # (m, 2) start points
    vec: np.ndarray       # (m, 2) vectors
    duration: np.ndarray  # (m + 1,) fixation durations; [i] is the fixation saccade i leaves


def _saccades(sp: Scanpath) -> _Saccades:
    xy = np.column_stack([sp.x, sp.y])
    return _Saccades(xy[:-1].copy(), np.diff(xy, axis=0), np.asarray(sp.duration, float).copy())


def _angle_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    d = np.abs(np.arctan2(u[:, 1], u[:, 0]) - np.arctan2(v[:, 1], v[:, 0])) % (2 * np.pi)
    return np.minimum(d, 2 * np.pi - d)


def _merge(s: _Saccades, i: int) -> _Saccades:
    """Saccades i and i + 1 become one (their vector sum); the fixation between them goes."""
    vec = np.vstack([s.vec[:i], s.vec[i] + s.vec[i + 1], s.vec[i + 2:]])
    start = np.vstack([s.start[:i + 1], s.start[i + 2:]])
    return _Saccades(start, vec, np.delete(s.duration, i + 1))


def _simplify_direction(s: _Saccades, t_dir_deg: float, t_dur: float) -> _Saccades:
    i = 0
    while i < len(s.vec) - 1:
        ang = np.degrees(_angle_between(s.vec[i:i + 1], s.vec[i + 1:i + 2])[0])
        if ang < t_dir_deg and s.duration[i + 1] < t_dur:
            s = _merge(s, i)
        i += 1
    return s


def _simplify_amplitude(s: _Saccades, t_amp: float, t_dur: float) -> _Saccades:
    i = 0
    while i < len(s.vec) - 1:
        if np.hypot(*s.vec[i]) < t_amp and (s.duration[i + 1] < t_dur or s.duration[i] < t_dur):
            s = _merge(s, i)
        i += 1
    # A short last saccade joins the one before it.
    m = len(s.vec)
    if m >= 2 and np.hypot(*s.vec[-1]) < t_amp and (s.duration[-1] < t_dur or s.duration[-2] < t_dur):
        s = _merge(s, m - 2)
    return s


def simplify(s: _Saccades, t_amp: float, t_dir_deg: float, t_dur: float) -> _Saccades:
    """Groups saccades until nothing changes: by direction, then by amplitude, repeated."""
    while True:
        n = len(s.duration)
        s = _simplify_amplitude(_simplify_direction(s, t_dir_deg, t_dur), t_amp, t_dur)
        if len(s.duration) == n:
            return s


def align(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The cheapest monotone alignment of saccade vectors u (m, 2) and v (k, 2)
    from (0, 0) to (m-1, k-1), cost the sum of |u_i - v_j| over the cells
    entered: (p, 2) index pairs along it."""
    cost = np.hypot(u[:, None, 0] - v[None, :, 0], u[:, None, 1] - v[None, :, 1])
    m, k = cost.shape
    acc = np.full((m, k), np.inf)
    acc[0, 0] = 0.0
    for i in range(m):
        for j in range(k):
            if i == 0 and j == 0:
                continue
            best = min(acc[i - 1, j] if i else np.inf, acc[i, j - 1] if j else np.inf,
                       acc[i - 1, j - 1] if i and j else np.inf)
            acc[i, j] = best + cost[i, j]
    path = [(m - 1, k - 1)]
    i, j = m - 1, k - 1
    while (i, j) != (0, 0):
        steps = []
        if i and j:
            steps.append((acc[i - 1, j - 1], i - 1, j - 1))
        if i:
            steps.append((acc[i - 1, j], i - 1, j))
        if j:
            steps.append((acc[i, j - 1], i, j - 1))
        _, i, j = min(steps, key=lambda s: s[0])
        path.append((i, j))
    return np.array(path[::-1])


def multimatch(a: Scanpath, b: Scanpath, screen_px, t_amp: float = 0.0, t_dir_deg: float = 0.0,
               t_dur: float = 0.0) -> Dict[str, float]:
    """The five similarities (0..1, 1 = identical) of scanpaths a and b on a
    screen of screen_px = (width, height). Simplification runs when both
    t_amp (px) and t_dir_deg are non-zero (t_dur in s), as in multimatch-gaze."""
    for name, sp in (("first", a), ("second", b)):
        if len(sp) < 3:
            raise ValueError(f"the {name} scanpath has {len(sp)} fixations; MultiMatch needs at least 3")
    w, h = (float(v) for v in screen_px)
    if not (w > 0 and h > 0):
        raise ValueError(f"screen size {screen_px} must be positive")
    diag = float(np.hypot(w, h))
    sa, sb = _saccades(a), _saccades(b)
    if t_amp and t_dir_deg:
        sa, sb = simplify(sa, t_amp, t_dir_deg, t_dur), simplify(sb, t_amp, t_dir_deg, t_dur)
    path = align(sa.vec, sb.vec)
    i, j = path[:, 0], path[:, 1]
    u, v = sa.vec[i], sb.vec[j]
    d1, d2 = sa.duration[i], sb.duration[j]
    return {
        "vector": 1 - float(np.median(np.hypot(*(u - v).T))) / (2 * diag),
        "direction": 1 - float(np.median(_angle_between(u, v))) / np.pi,
        "length": 1 - float(np.median(np.abs(np.hypot(*u.T) - np.hypot(*v.T)))) / diag,
        "position": 1 - float(np.median(np.hypot(*(sa.start[i] - sb.start[j]).T))) / diag,
        "duration": 1 - float(np.median(np.abs(d1 - d2) / np.maximum(d1, d2))),
    }
