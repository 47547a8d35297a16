"""`fovea-plot` and `fovea-compare`: the Python halves of `fovea plot ...` and
`fovea compare ...` (the C++ `fovea` CLI runs them, git-style). Exit status
0 on success, 2 for bad arguments or a recording that lacks what is asked."""

from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional, Tuple

import numpy as np

from .session import Session, SessionError


def _screen(text: Optional[str], session: Session) -> Tuple[float, float]:
    if not text:
        return session.screen_px()
    try:
        w, h = (float(v) for v in text.lower().split("x"))
    except ValueError:
        raise SessionError(f"--screen {text!r}: expected WIDTHxHEIGHT in px, e.g. 1920x1080") from None
    if w <= 0 or h <= 0:
        raise SessionError(f"--screen {text!r}: width and height must be positive")
    return w, h


def _image(path: Optional[str]):
    if not path:
        return None
    import matplotlib.image as mpimg
    try:
        return mpimg.imread(path)
    except (OSError, ValueError, SyntaxError) as e:
        raise SessionError(f"--image {path}: cannot read the image ({e})") from None


def _need(fix, what: str, path: str, least: int = 1):
    if len(fix) < least:
        raise SessionError(f"{path}: {len(fix)} fixations in the events stream; {what} needs at least {least}")


def _plot(args) -> str:
    from . import plot
    s = Session(args.session)
    if args.kind == "scanpath":
        f = s.world_fixations()
        _need(f, "a 3D scanpath", s.path)
        ok = np.isfinite(f.world).all(axis=1)
        if not ok.any():
            raise SessionError(f"{s.path}: no fixation has a valid world point in 'gaze.3d' "
                               f"(was the head pose recorded and the vergence valid?)")
        fig, _ = plot.scanpath_3d(f.world[ok], f.duration_s[ok], s.head_path(), title=args.title or s.path)
        note = f"{int(ok.sum())} fixations in world space"
    else:
        f = s.fixations()
        _need(f, f"a {args.kind}", s.path)
        screen = _screen(args.screen, s)
        img = _image(args.image)
        if args.kind == "scanpath2d":
            fig, _ = plot.scanpath_2d(f.x_px, f.y_px, f.duration_s, screen, img)
        else:
            fig, _ = plot.heatmap(f.x_px, f.y_px, f.duration_s, screen, img, sigma_px=args.sigma_px)
        note = f"{len(f)} fixations on {screen[0]:g}x{screen[1]:g} px"
    plot.save(fig, args.output)
    return f"{args.output}: {args.kind}, {note}"


def plot_main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="fovea plot", description="Figures of a recorded session (docs/sessions.md).")
    sub = p.add_subparsers(dest="kind", required=True)
    for kind, helptext in (("scanpath", "3D scanpath: world-space fixations (spheres ~ duration), saccades, head path"),
                           ("scanpath2d", "2D scanpath over the stimulus image"),
                           ("heatmap", "duration-weighted fixation heat map over the stimulus image")):
        q = sub.add_parser(kind, help=helptext)
        q.add_argument("session", help="recording (XDF) with an events stream (and gaze.3d for the 3D scanpath)")
        q.add_argument("-o", "--output", required=True, help="PNG to write")
        if kind == "scanpath":
            q.add_argument("--title", default="")
        else:
            q.add_argument("--image", help="stimulus image, stretched over the screen")
            q.add_argument("--screen", help="screen WIDTHxHEIGHT in px (default: from the events)")
        if kind == "heatmap":
            q.add_argument("--sigma-px", type=float, default=40.0, help="Gaussian radius per fixation (px)")
    args = p.parse_args(argv)
    try:
        print(_plot(args))
        return 0
    except SessionError as e:
        print(f"fovea plot: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"fovea plot: {e}", file=sys.stderr)
        return 2


def _grid(text: str) -> Tuple[int, int]:
    try:
        c, r = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise SessionError(f"--grid {text!r}: expected COLSxROWS, e.g. 5x5") from None
    return c, r


def compare(a_path: str, b_path: str, screen: Optional[str] = None, grid: str = "5x5", t_amp: float = 0.0,
            t_dir: float = 0.0, t_dur: float = 0.0) -> dict:
    from .multimatch import Scanpath, multimatch
    from .string_edit import string_edit
    sa, sb = Session(a_path), Session(b_path)
    fa, fb = sa.fixations(), sb.fixations()
    for f, s in ((fa, sa), (fb, sb)):
        _need(f, "MultiMatch", s.path, 3)
    scr = _screen(screen, sa)
    path = lambda f: Scanpath(f.x_px, f.y_px, f.duration_s)
    try:
        mm = multimatch(path(fa), path(fb), scr, t_amp=t_amp, t_dir_deg=t_dir, t_dur=t_dur)
    except ValueError as e:
        raise SessionError(str(e)) from None
    se = string_edit((fa.x_px, fa.y_px), (fb.x_px, fb.y_px), scr, _grid(grid))
    return {"a": sa.path, "b": sb.path, "fixations": [len(fa), len(fb)], "screen_px": list(scr),
            "multimatch": mm, "grouping": {"amplitude_px": t_amp, "direction_deg": t_dir, "duration_s": t_dur},
            "string_edit": se}


def compare_main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="fovea compare",
                                description="MultiMatch's five similarities and a string-edit measure of two recordings.")
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--screen", help="screen WIDTHxHEIGHT in px (default: from A's events)")
    p.add_argument("--grid", default="5x5", help="AOI grid of the string-edit measure, COLSxROWS (default 5x5)")
    p.add_argument("--amplitude-threshold", type=float, default=0.0, metavar="PX",
                   help="group saccades shorter than this (with --direction-threshold; MultiMatch's TAmp)")
    p.add_argument("--direction-threshold", type=float, default=0.0, metavar="DEG", help="MultiMatch's TDir")
    p.add_argument("--duration-threshold", type=float, default=0.0, metavar="S", help="MultiMatch's TDur")
    args = p.parse_args(argv)
    try:
        r = compare(args.a, args.b, args.screen, args.grid, args.amplitude_threshold, args.direction_threshold,
                    args.duration_threshold)
    except SessionError as e:
        print(f"fovea compare: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(r))
        return 0
    print(f"A {r['a']}: {r['fixations'][0]} fixations\nB {r['b']}: {r['fixations'][1]} fixations")
    print(f"screen {r['screen_px'][0]:g}x{r['screen_px'][1]:g} px")
    print("MultiMatch (1 = identical):")
    for k, v in r["multimatch"].items():
        print(f"  {k:<10} {v:.4f}")
    se = r["string_edit"]
    print(f"string edit ({se['grid'][0]}x{se['grid'][1]} AOI grid): distance {se['distance']}, "
          f"similarity {se['similarity']:.4f}\n  A {se['a']}\n  B {se['b']}")
    return 0
