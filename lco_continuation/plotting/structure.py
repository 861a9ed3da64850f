"""Structure figures: mode shapes on the planform, frequencies against hinge stiffness
(the study's Fig. 4)."""
from __future__ import annotations

import numpy as np


def _outline(ax, geometry):
    g = geometry
    ax.plot([0, g.semi_span, g.semi_span, 0, 0],
            [g.x_le(0.0), g.x_le(g.semi_span), g.x_te(g.semi_span), g.x_te(0.0), g.x_le(0.0)],
            "k-", lw=0.8)
    if g.has_control_surface:
        y1, y2 = g.cs_span
        ax.plot([y1, y1, y2, y2], [g.x_te(y1), g.x_hinge(y1), g.x_hinge(y2), g.x_te(y2)],
                "k-", lw=1.2)


def plot_mode_shapes(structure, shapes, frequencies_hz, labels=None, n: int = 6, title: str = ""):
    """Contours of the deflection w (normalized to the largest |w|) of the first ``n``
    columns of ``shapes`` (free DOFs) on the planform: span horizontal, x downstream
    pointing down the page; the control surface outlined (its deflection is drawn on its
    own elements, so the hinge kink shows)."""
    import matplotlib.tri as mtri
    import matplotlib.pyplot as plt
    n = min(n, shapes.shape[1])
    cols = 3 if n > 4 else n
    rows = int(np.ceil(n / cols))
    g = structure.geometry
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.0 * rows), squeeze=False)
    fig.subplots_adjust(hspace=0.45, wspace=0.3, left=0.06, right=0.86, top=0.88, bottom=0.08)
    nodes = structure.mesh.nodes
    tri = mtri.Triangulation(nodes[:, 1], nodes[:, 0], structure.mesh.triangles)
    levels = np.linspace(-1.0, 1.0, 21)
    for i, ax in enumerate(axes.ravel()):
        if i >= n:
            ax.axis("off")
            continue
        w = structure.nodal_displacements(shapes[:, i])[:, 0]
        w = w / np.max(np.abs(w))
        cs = ax.tricontourf(tri, w, levels=levels, cmap="RdBu_r")
        ax.tricontour(tri, w, levels=[0.0], colors="k", linewidths=0.6, linestyles="--")
        _outline(ax, g)
        ax.set_aspect("equal")
        ax.invert_yaxis()
        lab = f"\n{labels[i]}" if labels is not None else ""
        ax.set_title(f"mode {i + 1}: {frequencies_hz[i]:.2f} Hz{lab}", fontsize=9)
        ax.set_xlabel("y, m", fontsize=8)
        ax.set_ylabel("x, m", fontsize=8)
        ax.tick_params(labelsize=7)
    cax = fig.add_axes([0.89, 0.2, 0.015, 0.6])
    fig.colorbar(cs, cax=cax, label="w / max|w| (dashed: nodal line)")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def plot_stiffness_sweep(sweep, ax=None, n_show: int = 6, reference_switches=(20.0, 300.0),
                         case_stiffness=None):
    """Frequencies against K_theta (log axis) from the fictitious-mass basis; the
    flap-dominated mode (of the lowest ``sweep.n_track``) marked, the stiffnesses
    where it changes index (ours: solid, the study's Fig. 4: dotted)."""
    import matplotlib.pyplot as plt
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 5.0))
    else:
        fig = ax.figure
    K, F = sweep.stiffness, sweep.frequencies_hz
    n_show = min(n_show, F.shape[1])
    for j in range(n_show):
        ax.semilogx(K, F[:, j], "-", lw=1.2, label=f"mode {j + 1}")
    ax.semilogx(K, F[np.arange(K.size), sweep.flap_index], "o", mfc="none", mec="k", ms=5,
                label="flap-dominated mode")
    top = F[:, :n_show].max()
    for i, k in enumerate(sweep.switch_stiffness):
        ax.axvline(k, color="k", lw=0.8, label="flap-mode switch (ours)" if i == 0 else None)
        ax.annotate(f"{k:.0f}", (k, top), textcoords="offset points", xytext=(3, -12), fontsize=8)
    for i, k in enumerate(reference_switches or ()):
        ax.axvline(k, color="0.5", lw=1.0, ls=":",
                   label="switch, study's Fig. 4" if i == 0 else None)
    if case_stiffness is not None:
        ax.axvline(case_stiffness, color="tab:red", lw=0.8, ls="--",
                   label=f"case K_theta = {case_stiffness:g}")
    ax.set_xlabel("hinge stiffness K_theta, N m/rad")
    ax.set_ylabel("natural frequency, Hz")
    ax.set_title("Natural frequencies vs hinge stiffness (fictitious-mass basis)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig
