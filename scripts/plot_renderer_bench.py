#!/usr/bin/env python3
"""Plots for docs/renderer.md from the JSON of `fovea-view --bench dof|lod --json`.

usage: plot_renderer_bench.py DOF.json LOD.json OUTDIR [IMAGES_DIR]
Writes OUTDIR/dof_error_vs_time.png (FLIP against the accumulation reference
versus median ms, whole frame and foveal disk, one panel per frame) and
OUTDIR/lod_triangles_error.png (triangles and max screen-space error). With
IMAGES_DIR (the bench's --bench-images folder) also OUTDIR/dof_<frame>_methods.png:
each method beside the reference, full frame and a 3x crop.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = {"pinhole": "x", "seed": "o", "gather": "s"}


def family(name):
    return next((k for k in MARKERS if name.startswith(k)), "gather")


def plot_dof(dof, path):
    frames = dof["frames"]
    cols = 4
    rows = (len(frames) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    for ax, f in zip(axes.flat, frames):
        for m in f["methods"]:
            fam = family(m["name"])
            ax.scatter(m["ms_median"], m["flip"], marker=MARKERS[fam], color="C0")
            ax.scatter(m["ms_median"], m["fovea_flip"], marker=MARKERS[fam], color="C3")
            ax.annotate(m["name"].replace("_16tap", "").replace("tap", ""), (m["ms_median"], m["flip"]),
                        fontsize=6, xytext=(3, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_title(f["name"], fontsize=9)
        ax.set_xlabel("median ms (DoF passes)", fontsize=8)
        ax.set_ylabel("mean FLIP vs reference", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(frames):]:
        ax.axis("off")
    fig.legend(handles=[plt.Line2D([], [], color="C0", marker="o", ls="", label="whole frame"),
                        plt.Line2D([], [], color="C3", marker="o", ls="", label="foveal disk (5 deg)")],
               loc="lower right", fontsize=8)
    fig.suptitle("Depth of field: error against the accumulation reference vs. time (%s, %dx%d)"
                 % (dof["gl"], dof["size"][0], dof["size"][1]), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_lod(lod, path):
    modes = lod["modes"]
    names = [m["name"] for m in modes]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.4))
    a.bar(names, [m["triangles_mean"] for m in modes], color=["C7", "C0", "C2"])
    a.set_ylabel("triangles drawn (mean over flight)")
    ax2 = a.twinx()
    ax2.plot(names, [m["ms_median"] for m in modes], "ko-")
    ax2.set_ylabel("median ms (terrain draw)")
    x = range(len(modes))
    b.bar([i - 0.2 for i in x], [m["max_error_fovea_px"] for m in modes], 0.4, label="fovea")
    b.bar([i + 0.2 for i in x], [m["max_error_periphery_px"] for m in modes], 0.4, label="periphery")
    b.axhline(lod["tolerance_px"], color="k", ls="--", lw=0.8)
    b.set_xticks(list(x), names)
    b.set_ylabel("max screen-space error, px")
    b.legend(fontsize=8)
    fig.suptitle("Terrain LOD over the scripted flight (%dx%d)" % (lod["size"][0], lod["size"][1]), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


MONTAGE = ["reference", "pinhole", "seed_k8_16tap", "seed_k4_16tap", "seed_k4_adaptive",
           "seed_k4_adaptive_skip_packed", "gather_16tap", "gather_49tap", "gather_71tap"]


def montage(images, frame, crop, path):
    """crop = (x0, y0, w, h) in pixels of the 640x360 bench image."""
    n = len(MONTAGE)
    fig, axes = plt.subplots(2, n, figsize=(2.3 * n, 3.1))
    x0, y0, w, h = crop
    for i, name in enumerate(MONTAGE):
        img = plt.imread("%s/%s_%s.png" % (images, frame, name))
        axes[0, i].imshow(img)
        axes[0, i].add_patch(plt.Rectangle((x0, y0), w, h, fill=False, color="w", lw=0.6))
        axes[1, i].imshow(img[y0:y0 + h, x0:x0 + w], interpolation="nearest")
        axes[0, i].set_title(name.replace("_16tap", " 16").replace("tap", ""), fontsize=7)
        for a in axes[:, i]:
            a.set_xticks([])
            a.set_yticks([])
    fig.tight_layout(pad=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        dof = json.load(f)
    with open(sys.argv[2]) as f:
        lod = json.load(f)
    plot_dof(dof, sys.argv[3] + "/dof_error_vs_time.png")
    plot_lod(lod, sys.argv[3] + "/lod_triangles_error.png")
    if len(sys.argv) == 5:
        crops = {"room_edge": (90, 120, 120, 100), "room_far": (90, 120, 120, 100),
                 "room_near": (150, 60, 160, 120), "terrain_near": (240, 20, 160, 100)}
        for frame, crop in crops.items():
            montage(sys.argv[4], frame, crop, "%s/dof_%s_methods.png" % (sys.argv[3], frame))


if __name__ == "__main__":
    main()
