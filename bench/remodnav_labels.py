#!/usr/bin/env python3
"""REMoDNaV baseline for fovea-bench-events: label recordings in the layout of
../shared/data/andersson2017 with REMoDNaV (Dar, Wagner & Hanke 2021), default
parameters, and write one byte per sample (EyeClass codes: 1 fixation,
2 saccade, 3 PSO, 4 pursuit, 0 none; REMoDNaV labels no blinks), files in the
order given on the command line, to OUT.

usage: remodnav_labels.py OUT FILE.tsv...
Exit status 3 when remodnav is not installed (the bench skips the row).
"""
import math
import re
import sys

try:
    import numpy as np
    from remodnav.clf import EyegazeClassifier, deg_per_pixel
    import remodnav
except ImportError as e:  # the bench prints the message and skips the row
    sys.stderr.write(f"remodnav not available ({e}); run scripts/bootstrap.sh\n")
    sys.exit(3)

CODE = {"FIXA": 1, "SACC": 2, "ISAC": 2, "HPSO": 3, "IHPS": 3, "LPSO": 3, "ILPS": 3, "PURS": 4}
GEO = re.compile(r"fs=([\d.]+) Hz; screen (\d+)x(\d+) px, ([\d.]+)x([\d.]+) m, viewing distance ([\d.]+) m")


def labels(path):
    with open(path) as f:
        m = GEO.search(f.readline())
    if not m:
        raise SystemExit(f"{path}: no geometry header")
    fs, wpx, _, wm, _, dist = (float(g) for g in m.groups())
    xy = np.genfromtxt(path, comments="#", skip_header=3, usecols=(1, 2))
    out = np.zeros(len(xy), dtype=np.uint8)
    # SciPy's Savitzky-Golay edge fit (in REMoDNaV's preproc) refuses NaN
    # near the ends of a recording (after REMoDNaV dilates the gaps):
    # classify the span from the first to the last 50 ms of clean signal; the
    # trimmed ends (signal loss in this data) stay unlabelled (0).
    w = int(0.05 * fs)
    fin = np.isfinite(xy).all(axis=1).astype(int)
    clean = np.flatnonzero(np.convolve(fin, np.ones(w, int), "valid") == w)
    if len(clean) == 0:
        return out
    lo, hi = clean[0], clean[-1] + w
    data = np.rec.fromarrays([xy[lo:hi, 0], xy[lo:hi, 1]], names="x,y")
    clf = EyegazeClassifier(px2deg=deg_per_pixel(wm, dist, wpx), sampling_rate=fs)
    events = clf(clf.preproc(data))
    for ev in events:
        a = lo + int(round(ev["start_time"] * fs))
        b = lo + int(round(ev["end_time"] * fs))
        out[max(a, lo):min(b, hi)] = CODE.get(ev["label"], 0)
    return out


def main(argv):
    if len(argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1], "wb") as f:
        for p in argv[2:]:
            f.write(labels(p).tobytes())
    sys.stderr.write(f"remodnav {remodnav.__version__}: {len(argv) - 2} recordings\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
