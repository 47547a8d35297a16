#!/usr/bin/env python3
"""The washout filter's response to the reference manoeuvre, for docs/seat.md.

Usage: build/venv/bin/python scripts/plot_washout.py [--build build] [--out docs/seat/washout.png]
Runs `fovea-bench-seat --washout-csv` (the daemon's own WashoutFilter and SeatShaper, offline) and plots
the inputs (specific force, roll rate) and the outputs (washout attitude, its tilt-coordination share,
the envelope-shaped setpoint and its rate against the 3 deg/s tilt-rate limit).
"""
import argparse
import csv
import pathlib
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "seat" / "washout.png"))
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "washout.csv"
        subprocess.run([str(pathlib.Path(a.build) / "bin" / "fovea-bench-seat"), "--washout-csv", str(path)],
                       check=True)
        rows = list(csv.DictReader(path.open()))
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    t = col["t_s"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(t, col["fx"], label="specific force x (fwd), m/s²")
    ax[0].plot(t, col["fy"], label="specific force y (left), m/s²")
    ax[0].plot(t, [w / 10 for w in col["wx_dps"]], label="roll rate / 10, °/s")
    ax[0].set_title("reference manoeuvre: pull away, brake, left bend, kerb")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, col["wo_pitch_deg"], label="washout pitch (nose up)")
    ax[1].plot(t, col["tilt_pitch_deg"], "--", label="  of which tilt coordination")
    ax[1].plot(t, col["seat_pitch_deg"], ":", label="seat setpoint pitch (envelope-shaped)")
    ax[1].plot(t, col["wo_roll_deg"], label="washout roll (right side down)")
    ax[1].plot(t, col["tilt_roll_deg"], "--", label="  of which tilt coordination")
    ax[1].plot(t, col["seat_roll_deg"], ":", label="seat setpoint roll")
    ax[1].set_ylabel("deg")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, col["seat_pitch_rate_dps"], label="setpoint pitch rate")
    ax[2].plot(t, col["seat_roll_rate_dps"], label="setpoint roll rate")
    for y in (3, -3):
        ax[2].axhline(y, color="grey", lw=0.8, ls="--")
    ax[2].text(0.2, 3.3, "tilt-rate limit ±3 °/s", fontsize=8, color="grey")
    ax[2].set_ylabel("deg/s")
    ax[2].set_xlabel("time, s")
    ax[2].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    out = pathlib.Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    main()
