"""Figures of a model imported from a NASTRAN deck: the planform (structural elements,
grids, aerodynamic boxes, the control surface) and mode shapes as the grids' vertical
deflection."""
from __future__ import annotations

import numpy as np


def plot_imported_model(xyz, edges, panel_corners, panel_part, title: str = ""):
    """Plan view (x downstream to the right, y outboard up) of the structure and the
    aerodynamic boxes side by side: ``xyz`` (ng, 3) grid positions, m; ``edges`` (ne, 2)
    grid indices of the element sides (shells, beams, springs); ``panel_corners``
    (n, 4, 3); ``panel_part`` (n,) 1 on the control surface."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.8), sharex=True, sharey=True)
    xyz = np.asarray(xyz, float)
    ax = axes[0]
    if len(edges):
        seg = xyz[np.asarray(edges, int)][:, :, :2]
        ax.add_collection(LineCollection(seg, colors="0.35", linewidths=0.6))
    ax.plot(xyz[:, 0], xyz[:, 1], ".", ms=2.5, color="C0")
    ax.set_title(f"structure: {xyz.shape[0]} grids")
    ax = axes[1]
    poly = np.asarray(panel_corners, float)[:, :, :2]
    part = np.asarray(panel_part, int)
    face = np.where(part[:, None] == 1, np.array([[1.0, 0.8, 0.55, 1.0]]),
                    np.array([[0.9, 0.93, 1.0, 1.0]]))
    ax.add_collection(PolyCollection(poly, facecolors=face, edgecolors="0.3", linewidths=0.4))
    ax.set_title(f"aerodynamic boxes: {poly.shape[0]} ({int(np.sum(part == 1))} on the "
                 "control surface)")
    for a in axes:
        a.autoscale_view()
        a.set_aspect("equal")
        a.set_xlabel("x (m, downstream)")
    axes[0].set_ylabel("y (m, outboard)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_grid_deflections(xyz, w, frequencies_hz, n: int = 6, title: str = ""):
    """The vertical deflection ``w`` (ng, m) of the grids of the first ``n`` modes, in
    plan view, each normalized to its largest |w|."""
    import matplotlib.pyplot as plt
    xyz = np.asarray(xyz, float)
    w = np.asarray(w, float)
    n = min(n, w.shape[1])
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False,
                             layout="constrained")
    for i in range(rows * cols):
        ax = axes.flat[i]
        if i >= n:
            ax.axis("off")
            continue
        m = float(np.max(np.abs(w[:, i]))) or 1.0
        sc = ax.scatter(xyz[:, 0], xyz[:, 1], c=w[:, i] / m, cmap="RdBu_r", vmin=-1, vmax=1, s=14)
        ax.set_aspect("equal")
        ax.set_title(f"mode {i + 1}: {frequencies_hz[i]:.2f} Hz", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.colorbar(sc, ax=axes, shrink=0.8, label="w / max|w|")
    if title:
        fig.suptitle(title)
    return fig
