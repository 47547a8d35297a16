"""Flat field names, as protocol/vectors/*.json and docs use them.

A nested decoded dict becomes {"h.seq": 42, "eye[0].x_norm": 0.25, ...}:
sub-structs join with ".", arrays index in row-major order with one flat index
("origin[0]".."origin[5]" for float origin[2][3]), NaN floats are the string
"nan". from_flat() is the inverse and fills fields not named with zero.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List

from .layout import Layout


def _leaves(v: Any) -> List[Any]:
    if isinstance(v, list):
        return [x for e in v for x in _leaves(e)]
    return [v]


def to_flat(lay: Layout, d: Dict[str, Any], prefix: str = "") -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for f in lay.fields:
        vals = _leaves(d[f.name])
        for i, v in enumerate(vals):
            name = prefix + f.name + (f"[{i}]" if f.shape else "")
            if isinstance(f.kind, Layout):
                out.update(to_flat(f.kind, v, name + "."))
            elif isinstance(v, float) and math.isnan(v):
                out[name] = "nan"
            else:
                out[name] = v
    return out


def _zero(kind) -> Any:
    if isinstance(kind, Layout):
        return None
    if kind.startswith("S"):
        return ""
    return 0.0 if kind == "f4" else 0


def _reshape(flat: List[Any], shape: tuple) -> Any:
    if len(shape) <= 1:
        return flat
    step = len(flat) // shape[0]
    return [_reshape(flat[i * step:(i + 1) * step], shape[1:]) for i in range(shape[0])]


def from_flat(lay: Layout, flat: Dict[str, Any], prefix: str = "") -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for f in lay.fields:
        vals = []
        for i in range(f.count):
            name = prefix + f.name + (f"[{i}]" if f.shape else "")
            if isinstance(f.kind, Layout):
                vals.append(from_flat(f.kind, flat, name + "."))
            else:
                v = flat.get(name, _zero(f.kind))
                vals.append(float("nan") if v == "nan" else (float(v) if f.kind == "f4" else v))
        out[f.name] = _reshape(vals, f.shape) if f.shape else vals[0]
    return out


def known_names(lay: Layout) -> List[str]:
    """Every flat field name of lay, in layout order."""
    from .codec import decode
    return list(to_flat(lay, decode(lay, bytes(lay.size))).keys())
