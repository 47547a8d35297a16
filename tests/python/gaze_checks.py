"""Checks of gaze batches against the scripted path (conftest.TARGETS)."""

import numpy as np

import fovea.protocol as P
from conftest import TARGETS

DWELL_TOL = 0.005  # normalized units: noise 0, only drift and tremor remain during a dwell
PATH_TOL = 0.03    # saccades and PSO stay near the segment between the targets


def left(batch):
    eye = batch["eye"][:, P.EYE_LEFT]
    return eye["x_norm"].astype(float), eye["y_norm"].astype(float)


def target_distance(x, y):
    return np.min([np.hypot(x - tx, y - ty) for tx, ty in TARGETS], axis=0)


def nearest_target(x, y):
    return np.argmin([np.hypot(x - tx, y - ty) for tx, ty in TARGETS], axis=0)


def on_path(x, y, tol=PATH_TOL):
    (ax, ay), (bx, by) = TARGETS
    dx, dy = bx - ax, by - ay
    t = np.clip(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), -0.15, 1.15)
    return np.hypot(x - (ax + t * dx), y - (ay + t * dy)) < tol


def assert_contiguous(batch, what):
    seq = batch["h"]["seq"].astype(np.int64)
    assert len(seq) > 0, f"{what}: no records"
    gaps = np.nonzero(np.diff(seq) != 1)[0]
    assert len(gaps) == 0, f"{what}: seq jumps at {[(int(seq[i]), int(seq[i + 1])) for i in gaps[:5]]}"


def assert_follows_script(batch, what, min_at_target=0.6):
    """Every sample on the path, most of them at a target, both targets visited,
    both eyes on one screen point (targets at screen depth)."""
    assert np.all(batch["eye"]["valid"] & P.EYE_GAZE), f"{what}: samples without valid gaze"
    x, y = left(batch)
    off = ~on_path(x, y)
    assert not off.any(), f"{what}: {off.sum()} samples off the scripted path, e.g. {x[off][:3]}, {y[off][:3]}"
    rx = batch["eye"][:, P.EYE_RIGHT]["x_norm"].astype(float)
    assert np.allclose(x, rx, atol=1e-6), f"{what}: left and right eyes disagree at screen depth"
    at = target_distance(x, y) < DWELL_TOL
    assert at.mean() > min_at_target, f"{what}: only {at.mean():.0%} of samples at a target"
    assert set(nearest_target(x[at], y[at])) == {0, 1}, f"{what}: not both targets visited"
