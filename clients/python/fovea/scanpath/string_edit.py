"""String-edit scanpath similarity (Privitera & Stark 2000): each fixation
becomes the letter of the cell of a grid over the screen it falls in
(row-major A, B, ...; repeats of one cell in a row collapse to one letter),
and two scanpaths compare by the Levenshtein distance of their strings,
normalised: similarity = 1 - distance / length of the longer string."""

from __future__ import annotations

import string
from typing import Dict

import numpy as np

LETTERS = string.ascii_uppercase + string.ascii_lowercase


def aoi_string(x, y, screen_px, grid=(5, 5), collapse: bool = True) -> str:
    cols, rows = grid
    if not (1 <= cols * rows <= len(LETTERS)):
        raise ValueError(f"grid {cols}x{rows} needs {cols * rows} letters; at most {len(LETTERS)}")
    w, h = screen_px
    cx = np.clip((np.asarray(x, float) / w * cols).astype(int), 0, cols - 1)
    cy = np.clip((np.asarray(y, float) / h * rows).astype(int), 0, rows - 1)
    s = [LETTERS[r * cols + c] for c, r in zip(cx, cy)]
    if collapse:
        s = [ch for k, ch in enumerate(s) if k == 0 or ch != s[k - 1]]
    return "".join(s)


def levenshtein(a: str, b: str) -> int:
    """Insertions, deletions and substitutions, each costing 1 (two-row dynamic program)."""
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


def string_edit(a_xy, b_xy, screen_px, grid=(5, 5)) -> Dict[str, object]:
    sa = aoi_string(a_xy[0], a_xy[1], screen_px, grid)
    sb = aoi_string(b_xy[0], b_xy[1], screen_px, grid)
    d = levenshtein(sa, sb)
    longest = max(len(sa), len(sb))
    return {"a": sa, "b": sb, "distance": d, "similarity": 1.0 - d / longest if longest else 1.0,
            "grid": list(grid)}
