#!/usr/bin/env python3
"""Plots for docs/accuracy.md from the bench JSON files in docs/accuracy/.

Usage: build/venv/bin/python scripts/plot_accuracy.py [--dir docs/accuracy]
Reads filter.json, vergence.json, events.json, predict.json (written by
`build/bin/fovea-bench-NAME --json > docs/accuracy/NAME.json`) and writes
jitter_lag.png, depth_error.png, kappa.png, kappa_moving.png,
predict_horizon.png and predict_landing.png next to them.
"""
import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(d, name):
    p = d / f"{name}.json"
    if not p.exists():
        raise SystemExit(f"{p}: missing; run build/bin/fovea-bench-{name} --json > {p}")
    return json.loads(p.read_text())


def jitter_lag(d):
    j = load(d, "filter")
    fig, ax = plt.subplots(figsize=(7, 5))
    styles = {"one_euro": "o", "moving_average": "s", "kalman": "^", "stampe": "D"}
    for name, pts in j["filters"].items():
        pts = [p for p in pts if p["lag90_ms"] < 150 and p["jitter_deg"] < 0.3]
        ax.scatter([p["lag90_ms"] for p in pts], [p["jitter_deg"] for p in pts], marker=styles.get(name, "x"),
                   label=name.replace("_", " "), alpha=0.7)
    r = j["raw"]
    ax.scatter([r["lag90_ms"]], [r["jitter_deg"]], c="k", marker="*", s=120, label="raw")
    dft = j["default"]["score"]
    ax.scatter([dft["lag90_ms"]], [dft["jitter_deg"]], facecolors="none", edgecolors="r", s=250, linewidths=2,
               label=f"default 1€ (mincutoff {j['default']['mincutoff_hz']} Hz, β {j['default']['beta']})")
    ax.set_xlabel("saccade lag to 90 % of amplitude (ms)")
    ax.set_ylabel("fixation jitter, RMS error (deg)")
    ax.set_title(f"Online filters on the observer model ({j['signal']['noise_deg']}° white noise, "
                 f"{j['signal']['rate_hz']:.0f} Hz)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "jitter_lag.png", dpi=110)


def depth_error(d):
    j = load(d, "vergence")
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5), sharey=True)
    ref = j["reference_midpoint_0.5deg"]
    for ax, noise in zip(axes, [0.25, 0.5, 1.0]):
        for name, rows in j["methods"].items():
            rs = [r for r in rows if r["noise_deg"] == noise]
            ax.plot([r["depth_m"] for r in rs], [100 * r["median_abs_error_m"] for r in rs], "-o", label=f"{name} median")
            ax.plot([r["depth_m"] for r in rs], [100 * r["p90_abs_error_m"] for r in rs], ":", alpha=0.6,
                    label=f"{name} p90")
        if noise == 0.5:
            ax.plot([float(k) for k in ref], [100 * v for v in ref.values()], "k*", ms=12,
                    label="reference midpoint MC (median)")
        ax.set_yscale("log")
        ax.set_xlabel("target depth (m)")
        ax.set_title(f"{noise}° noise per eye")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("depth error (cm)")
    axes[1].legend(fontsize=7)
    fig.suptitle("Vergence depth error vs depth (63 mm IPD, 500 Hz)")
    fig.tight_layout()
    fig.savefig(d / "depth_error.png", dpi=110)


def kappa(d):
    j = load(d, "events")
    classes = ["fixation", "saccade", "pso"]
    published = {  # images, from reference/algorithms.md (Andersson et al. 2017; REMoDNaV paper)
        "REMoDNaV (pub., vs RA)": [0.55, 0.78, 0.59],
        "best of Andersson's 10": [0.67, 0.81, 0.64],
        "human MN vs RA": [0.84, 0.91, 0.76],
    }
    rows = {"Fovea (this subset)": [j["img"][c] for c in classes],
            "I-VT 45°/s (this subset)": [j["baselines"]["ivt"]["img"][c] for c in classes],
            "I-DT 2.7° (this subset)": [j["baselines"]["idt"]["img"][c] for c in classes]}
    rows.update(published)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [3, 2]})
    ax = axes[0]
    w = 0.8 / len(rows)
    for i, (name, vals) in enumerate(rows.items()):
        ax.bar([k + i * w for k in range(len(classes))], vals, w, label=name)
    ax.set_xticks([k + 0.4 - w / 2 for k in range(len(classes))], classes)
    ax.set_ylabel("Cohen's κ (one class vs rest)")
    ax.set_title("Images: κ per class (published values: all 34 recordings)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    ax = axes[1]
    allc = ["fixation", "saccade", "pso", "pursuit", "blink"]
    for i, stim in enumerate(["img", "dots", "video"]):
        ax.bar([k + i * 0.27 for k in range(len(allc))], [j[stim][c] for c in allc], 0.27, label=stim)
    ax.set_xticks([k + 0.27 for k in range(len(allc))], allc, rotation=20)
    ax.set_title("Fovea κ by stimulus type")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(d / "kappa.png", dpi=110)


def kappa_moving(d):
    """Cross-validated kappa per stimulus and class against REMoDNaV and the coders."""
    j = load(d, "events")
    classes = ["fixation", "saccade", "pso", "pursuit"]
    before = d / "events_before.json"  # the previous detector, same run (docs/accuracy.md §4)
    rows = {"Fovea, CV, one setting": j["cv"]["kappa"],
            "Fovea before, CV, stimulus-aware": load(d, "events_before")["cv"]["stimulus_aware"]["kappa"]
            if before.exists() else None,
            "Fovea, CV, stimulus-aware": j["cv"]["stimulus_aware"]["kappa"],
            "REMoDNaV 1.1.1": j["baselines"].get("remodnav"),
            "human MN vs RA": j["baselines"]["human_mn_vs_ra"]}
    rows = {k: v for k, v in rows.items() if v}
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    w = 0.8 / len(rows)
    for ax, stim in zip(axes, ["img", "dots", "video"]):
        for i, (name, v) in enumerate(rows.items()):
            ax.bar([k + i * w for k in range(len(classes))], [v[stim][c] for c in classes], w, label=name)
        ax.set_xticks([k + 0.4 - w / 2 for k in range(len(classes))], classes)
        ax.set_title(stim)
        ax.set_ylim(0, 1)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("Cohen's κ (one class vs rest)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(d / "kappa_moving.png", dpi=110)


def predict_plots(d):
    j = load(d, "predict")
    srcs = [s for s in ("observer", "andersson_cv") if s in j]
    fig, axes = plt.subplots(1, len(srcs), figsize=(6 * len(srcs), 4.2))
    axes = axes if len(srcs) > 1 else [axes]
    for ax, src in zip(axes, srcs):
        hs = sorted(j[src]["horizon"], key=lambda k: int(k[:-2]))
        x = [int(h[:-2]) for h in hs]
        for ph, style in (("all", "-"), ("saccade", "--"), ("pursuit", ":")):
            if all(ph in j[src]["horizon"][h] for h in hs):
                ax.plot(x, [j[src]["horizon"][h][ph]["pred_mean"] for h in hs], "o" + style, color="C0", label=f"predicted, {ph}")
                ax.plot(x, [j[src]["horizon"][h][ph]["none_mean"] for h in hs], "s" + style, color="C3", label=f"no prediction, {ph}")
        ax.axhline(0.9, color="gray", lw=0.8)
        ax.set_xlabel("horizon (ms)")
        ax.set_ylabel("mean error (°)")
        ax.set_title({"observer": "synthetic observer (truth: noise-free eye)",
                      "andersson_cv": "Andersson recordings, CV (truth: recorded sample)"}[src])
        ax.set_yscale("log")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(d / "predict_horizon.png", dpi=110)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for src, c in (("observer", "C0"), ("andersson_cv", "C2")):
        if src not in j:
            continue
        fr = sorted(j[src]["landing"], key=float)
        ax.plot([float(f) for f in fr], [j[src]["landing"][f]["pred_mean"] for f in fr], "o-", color=c, label=f"{src}: predicted landing")
        ax.plot([float(f) for f in fr], [j[src]["landing"][f]["none_mean"] for f in fr], "s--", color=c, label=f"{src}: current position")
    ax.set_xlabel("fraction of the saccade elapsed")
    ax.set_ylabel("mean landing error (°)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(d / "predict_landing.png", dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dir", default=str(pathlib.Path(__file__).resolve().parent.parent / "docs" / "accuracy"))
    d = pathlib.Path(ap.parse_args().dir)
    jitter_lag(d)
    depth_error(d)
    kappa(d)
    kappa_moving(d)
    predict_plots(d)
    print(f"wrote {d}/jitter_lag.png, depth_error.png, kappa.png, kappa_moving.png, predict_horizon.png, predict_landing.png")


if __name__ == "__main__":
    main()
