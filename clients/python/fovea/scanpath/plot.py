"""Scanpath figures (matplotlib, Agg): the 3D scanpath in world space
(fixations as spheres sized by duration, saccades as segments, the head
path), the 2D scanpath over a stimulus image and a duration-weighted fixation
heat map. Each function takes arrays, draws one figure and returns it, so
tests can find where things were drawn."""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

FIXATION_RGB = (0.85, 0.20, 0.15)  # the spheres / circles
SACCADE_RGB = (0.15, 0.35, 0.85)
HEAD_RGB = (0.10, 0.60, 0.25)


def _pyplot():
    try:
        import matplotlib
    except ImportError as e:  # the CLI turns this into an install hint
        raise ImportError("fovea plot needs matplotlib (pip install matplotlib, or apt install python3-matplotlib)") from e
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def sphere_sizes(duration_s: np.ndarray, smallest: float = 30.0, largest: float = 600.0) -> np.ndarray:
    """Marker areas (pt²) proportional to fixation duration, from smallest to largest."""
    d = np.asarray(duration_s, float)
    if len(d) == 0:
        return d
    top = float(np.max(d))
    return smallest + (largest - smallest) * (d / top if top > 0 else np.ones_like(d))


def scanpath_3d(world: np.ndarray, duration_s: np.ndarray, head: Optional[np.ndarray] = None,
                size_px: Tuple[int, int] = (1000, 800), dpi: int = 100, title: str = ""):
    """world: (n, 3) fixation points (metres, x right, y up, z towards the
    viewer: OpenGL's world frame), drawn with y as the vertical axis;
    head: (k, 3) head positions. Returns (figure, axes)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    ax.computed_zorder = False  # spheres over segments, in the order drawn
    w = np.asarray(world, float)
    # matplotlib's z is up: plot (x, -z, y) so the floor is the xy plane and depth goes away.
    P = lambda a: (a[:, 0], -a[:, 2], a[:, 1])
    pts = [w]
    if len(w) > 1:
        ax.plot(*P(w), color=SACCADE_RGB, linewidth=1.5, label="saccades", zorder=1)
    ax.scatter(*P(w), s=sphere_sizes(duration_s), color=FIXATION_RGB, alpha=1.0, depthshade=False,
               edgecolors="none", label="fixations (area ~ duration)", zorder=3)
    if head is not None and len(head):
        h = np.asarray(head, float)
        pts.append(h)
        ax.plot(*P(h), color=HEAD_RGB, linewidth=2.0, label="head path", zorder=2)
    allp = np.vstack(pts)
    lo, hi = np.nanmin(allp, axis=0), np.nanmax(allp, axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 0.1) * 1.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(-centre[2] - half, -centre[2] + half)
    ax.set_zlim(centre[1] - half, centre[1] + half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("-z (m)")
    ax.set_zlabel("y (m, up)")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    return fig, ax


def project_3d(fig, ax, world: np.ndarray) -> np.ndarray:
    """Pixel positions (x right, y down from the top of the saved PNG) of world
    points in a figure from scanpath_3d (after fig.canvas.draw())."""
    from mpl_toolkits.mplot3d import proj3d
    w = np.asarray(world, float)
    x, y, _ = proj3d.proj_transform(w[:, 0], -w[:, 2], w[:, 1], ax.get_proj())
    disp = ax.transData.transform(np.column_stack([x, y]))
    return np.column_stack([disp[:, 0], fig.bbox.height - disp[:, 1]])


def _screen_figure(screen_px, image, dpi):
    """A figure whose axes fill it exactly: data (x, y) px land on PNG pixel (x, y)."""
    plt = _pyplot()
    w, h = screen_px
    fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.axis("off")
    if image is not None:
        ax.imshow(image, extent=(0, w, h, 0), interpolation="bilinear", zorder=0)
    return fig, ax


def scanpath_2d(x_px, y_px, duration_s, screen_px, image=None, dpi: int = 100):
    """Fixations as numbered circles (area ~ duration) joined by saccades, on the stimulus image."""
    fig, ax = _screen_figure(screen_px, image, dpi)
    x, y = np.asarray(x_px, float), np.asarray(y_px, float)
    ax.plot(x, y, color=SACCADE_RGB, linewidth=1.5, zorder=1)
    ax.scatter(x, y, s=sphere_sizes(duration_s, 80, 900), color=FIXATION_RGB, alpha=1.0, edgecolors="white",
               linewidths=0.8, zorder=2)
    for k, (a, b) in enumerate(zip(x, y), 1):
        ax.annotate(str(k), (a, b), color="white", fontsize=7, ha="center", va="center", zorder=3)
    return fig, ax


def heat_density(x_px, y_px, duration_s, screen_px, sigma_px: float = 40.0, cell_px: int = 4) -> np.ndarray:
    """Duration-weighted sum of Gaussians (sigma_px) at the fixations, on a grid
    of cell_px cells over the screen: (rows, cols), peak 1."""
    w, h = screen_px
    cols, rows = int(np.ceil(w / cell_px)), int(np.ceil(h / cell_px))
    gx = (np.arange(cols) + 0.5) * cell_px
    gy = (np.arange(rows) + 0.5) * cell_px
    d = np.zeros((rows, cols))
    for x, y, t in zip(np.asarray(x_px, float), np.asarray(y_px, float), np.asarray(duration_s, float)):
        if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(t)):
            continue
        d += t * np.outer(np.exp(-0.5 * ((gy - y) / sigma_px) ** 2), np.exp(-0.5 * ((gx - x) / sigma_px) ** 2))
    top = d.max()
    return d / top if top > 0 else d


def heatmap(x_px, y_px, duration_s, screen_px, image=None, sigma_px: float = 40.0, dpi: int = 100):
    """The heat map over the image: transparent where nobody looked."""
    plt = _pyplot()
    fig, ax = _screen_figure(screen_px, image, dpi)
    d = heat_density(x_px, y_px, duration_s, screen_px, sigma_px)
    cmap = plt.get_cmap("inferno").copy()
    rgba = cmap(d)
    rgba[..., 3] = np.clip(d * 1.5, 0, 0.85)  # opacity follows density
    w, h = screen_px
    ax.imshow(rgba, extent=(0, w, h, 0), interpolation="bilinear", zorder=1)
    return fig, ax


def save(fig, path: str) -> None:
    fig.savefig(path, dpi=fig.dpi)
    _pyplot().close(fig)
