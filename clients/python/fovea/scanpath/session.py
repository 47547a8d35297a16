"""A recorded session (XDF, as `fovea record` writes it) read with pyxdf into
what scanpath work needs: fixations (from the `events` stream's final
fixation records), the 3D gaze (`gaze.3d`, world points) and the head path
(`head`). Channels are found by their labels, the record's field names
as `fovea record` labels them (`centroid_x_px`, `world_x`, `t_host_ns`, ...;
the flat names `point_world[0]`, `h.t_host_ns` are accepted too), so the
order of channels does not matter."""

from __future__ import annotations

import logging
import os
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import protocol as P


class SessionError(Exception):
    """A recording that cannot serve the request: the message names the file and what is missing."""


def _key(label: str) -> str:
    """Label as a lookup key: lower case, alphanumerics only, a trailing x/y/z as 0/1/2."""
    k = re.sub(r"[^a-z0-9]", "", label.lower())
    return re.sub(r"(?<=[a-z])([xyz])$", lambda m: "012"["xyz".index(m.group(1))], k)


@dataclass
class Stream:
    name: str
    labels: List[str]
    data: np.ndarray        # (samples, channels)
    stamps_s: np.ndarray    # XDF time stamps
    _index: Dict[str, int] = field(default_factory=dict)

    def __post_init__(self):
        self._index = {_key(l): i for i, l in enumerate(self.labels) if l}

    def has(self, *aliases: str) -> bool:
        """Whether any of the aliases names a channel."""
        return any(_key(l) in self._index for l in aliases)

    def col(self, *aliases: str, path: str = "") -> np.ndarray:
        for a in aliases:
            i = self._index.get(_key(a))
            if i is not None:
                return self.data[:, i].astype(float)
        raise SessionError(f"{path}: stream '{self.name}' has no channel {aliases[0]!r} "
                           f"(channels: {', '.join(self.labels) or 'none labelled'})")

    def t_host_ns(self) -> np.ndarray:
        """Host time of each record: its t_host_ns channel, else the XDF time stamp."""
        if self.has("t_host_ns", "h.t_host_ns"):
            return self.col("t_host_ns", "h.t_host_ns")
        return self.stamps_s * 1e9


@dataclass
class Fixations:
    onset_ns: np.ndarray
    offset_ns: np.ndarray
    duration_s: np.ndarray
    x_px: np.ndarray
    y_px: np.ndarray
    x_norm: np.ndarray
    y_norm: np.ndarray
    world: Optional[np.ndarray] = None  # (n, 3) mean world gaze point over each fixation; NaN rows where none

    def __len__(self) -> int:
        return len(self.onset_ns)


def _load_streams(path: str) -> Dict[str, Stream]:
    try:
        import pyxdf
    except ImportError as e:
        raise SessionError("reading recordings needs pyxdf (pip install pyxdf)") from e
    logging.getLogger("pyxdf").setLevel(logging.ERROR)  # its notes on absent clock offsets are not the user's business
    if not os.path.isfile(path):
        raise SessionError(f"{path}: no such file")
    try:
        streams, _ = pyxdf.load_xdf(str(path), dejitter_timestamps=False)
    except Exception as e:  # pyxdf raises many kinds for damaged files
        raise SessionError(f"{path}: not a readable XDF recording ({type(e).__name__}: {e})") from None
    out: Dict[str, Stream] = {}
    for s in streams:
        info = s["info"]
        name = info["name"][0]
        labels: List[str] = []
        try:
            for ch in info["desc"][0]["channels"][0]["channel"]:
                labels.append(ch["label"][0])
        except (KeyError, IndexError, TypeError):
            pass
        data = np.asarray(s["time_series"], dtype=float) if len(s["time_stamps"]) else np.zeros((0, len(labels)))
        if data.ndim == 1:
            data = data[:, None]
        out[name] = Stream(name, labels, data, np.asarray(s["time_stamps"], float))
    return out


class Session:
    """The streams of one recording, by name."""

    def __init__(self, path: str):
        self.path = str(path)
        self.streams = _load_streams(path)

    def stream(self, name: str, why: str) -> Stream:
        s = self.streams.get(name)
        if s is None:
            have = ", ".join(sorted(self.streams)) or "none"
            raise SessionError(f"{self.path}: no '{name}' stream, which {why} (streams recorded: {have}); "
                               f"record it with `fovea record ... {name}`")
        return s

    def fixations(self) -> Fixations:
        ev = self.stream("events", "holds the fixations")
        c = lambda *a: ev.col(*a, path=self.path)
        etype, phase = c("event_type"), c("phase")
        keep = (etype == P.EVENT_FIXATION) & (phase == P.PHASE_OFFSET)
        dur_ms = c("duration_ms")[keep]
        f = Fixations(onset_ns=c("onset_ns")[keep], offset_ns=c("offset_ns")[keep], duration_s=dur_ms / 1000.0,
                      x_px=c("centroid_x_px")[keep], y_px=c("centroid_y_px")[keep],
                      x_norm=c("centroid_x_norm")[keep], y_norm=c("centroid_y_norm")[keep])
        order = np.argsort(f.onset_ns, kind="stable")
        for k in ("onset_ns", "offset_ns", "duration_s", "x_px", "y_px", "x_norm", "y_norm"):
            setattr(f, k, getattr(f, k)[order])
        return f

    def screen_px(self) -> Tuple[float, float]:
        """Screen size from the fixations' px / normalised centroids."""
        f = self.fixations()
        ok = (np.abs(f.x_norm) > 1e-3) & (np.abs(f.y_norm) > 1e-3) & np.isfinite(f.x_px) & np.isfinite(f.y_px)
        if not ok.any():
            raise SessionError(f"{self.path}: cannot tell the screen size from the events; give --screen WxH")
        return float(np.median(f.x_px[ok] / f.x_norm[ok])), float(np.median(f.y_px[ok] / f.y_norm[ok]))

    def world_fixations(self) -> Fixations:
        """Fixations with the mean world gaze point (gaze.3d, valid world points) of each."""
        f = self.fixations()
        g = self.stream("gaze.3d", "holds the 3D gaze")
        c = lambda *a: g.col(*a, path=self.path)
        t = g.t_host_ns()
        pw = np.column_stack([c(f"world_{a}", f"point_world[{i}]") for i, a in enumerate("xyz")])
        ok = np.isfinite(pw).all(axis=1)
        if g.has("flags", "h.flags"):
            fl = c("flags", "h.flags").astype(np.int64)
            ok &= (fl & P.G3D_VALID).astype(bool) & (fl & P.G3D_WORLD).astype(bool)
        world = np.full((len(f), 3), np.nan)
        for k in range(len(f)):
            sel = ok & (t >= f.onset_ns[k]) & (t <= f.offset_ns[k])
            if sel.any():
                world[k] = pw[sel].mean(axis=0)
        f.world = world
        return f

    def head_path(self) -> Optional[np.ndarray]:
        """(n, 3) head positions, or None when the recording has no head stream."""
        h = self.streams.get("head")
        if h is None or len(h.data) == 0:
            return None
        c = lambda *a: h.col(*a, path=self.path)
        p = np.column_stack([c(f"position_{a}", f"position_m[{i}]") for i, a in enumerate("xyz")])
        return p[np.isfinite(p).all(axis=1)]
