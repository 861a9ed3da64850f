"""Figures of the aerodynamic model: the panel grid coloured by a quantity (e.g. a mode's
normalwash), and tabulated generalized aerodynamic forces against k."""
from __future__ import annotations

import numpy as np


def plot_panel_grid(grid, values=None, ax=None, label: str = "", cmap: str = "RdBu_r",
                    symmetric_colors: bool = True):
    """Plan view of the boxes (x downstream to the right, y outboard up), coloured by
    ``values`` (n,) when given; the control-surface boxes outlined in black."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
    else:
        fig = ax.figure
    poly = grid.corners[:, :, :2]
    pc = PolyCollection(poly, edgecolors="0.4", linewidths=0.3)
    if values is not None:
        v = np.asarray(values, float)
        pc.set_array(v)
        pc.set_cmap(cmap)
        if symmetric_colors:
            m = float(np.max(np.abs(v))) or 1.0
            pc.set_clim(-m, m)
        cb = fig.colorbar(pc, ax=ax, shrink=0.85)
        if label:
            cb.set_label(label)
    else:
        pc.set_facecolor("0.92")
    ax.add_collection(pc)
    cs = grid.part == 1
    if np.any(cs):
        ax.add_collection(PolyCollection(poly[cs], facecolors="none", edgecolors="k",
                                         linewidths=0.9))
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, downstream)")
    ax.set_ylabel("y (m, outboard)")
    return fig


def plot_grid_normalwash(grid, motion, k: float, b_ref: float, modes, labels=None):
    """The grid with the downwash w/U (real part) of a few modes at reduced frequency k."""
    import matplotlib.pyplot as plt
    modes = list(modes)
    n = len(modes)
    cols = min(n, 2)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 4.2 * rows), squeeze=False)
    w = motion.downwash(k, b_ref)
    for a, j in zip(axes.ravel(), modes):
        name = labels[j] if labels is not None else f"mode {j + 1}"
        plot_panel_grid(grid, w[:, j].real, ax=a, label="Re w/U")
        a.set_title(f"{name}: downwash Re(w/U) at k = {k:g}", fontsize=9)
    for a in axes.ravel()[n:]:
        a.axis("off")
    fig.suptitle(f"aerodynamic boxes ({grid.n}; control surface outlined)", fontsize=10)
    fig.tight_layout()
    return fig


def plot_gaf(result, elements=None):
    """|Q_ij| and phase against k for a few elements of a GAF result (aero.gaf.GAF)."""
    import matplotlib.pyplot as plt
    m = result.n_modes
    if elements is None:
        idx = list(range(min(m, 3)))
        elements = [(i, i) for i in idx] + [(i, j) for i in idx for j in idx if i < j][:3]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.4, 7.6), sharex=True)
    lab = result.labels
    for i, j in elements:
        q = result.Q[:, i, j]
        name = f"Q[{i + 1},{j + 1}]" + ("" if lab is None else f": {lab[i]} / {lab[j]}")
        a1.semilogy(result.k, np.abs(q), "o-", ms=3, label=name)
        a2.plot(result.k, np.degrees(np.unwrap(np.angle(q))), "o-", ms=3, label=name)
    a1.set_ylabel("|Q_ij| (m^2 per unit coordinate)")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("reduced frequency k = omega b_ref / U")
    a2.legend(fontsize=7, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.16),
              frameon=False)
    a1.set_title(f"generalized aerodynamic forces ({result.method}, M = {result.mach:g}, "
                 f"b_ref = {result.b_ref:.4g} m)", fontsize=10)
    a1.grid(True, which="both", alpha=0.3)
    a2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.subplots_adjust(bottom=0.22)
    return fig
