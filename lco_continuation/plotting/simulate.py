"""Figures of time responses and response maps (Bae, Inman & Lee 2004: time histories
and phase plots of Figs. 8-13 and 16-19; response maps of Figs. 7 and 15)."""
from __future__ import annotations

import numpy as np

#: colours of the response types on maps and in titles
COLOURS = {"decay": "#4c72b0", "lco": "#55a868", "periodic": "#dd8452",
           "aperiodic": "#8172b3", "divergent": "#c44e52"}


def plot_simulation(sim, response=None, tip_row=None, tip_label="wing-tip deflection",
                    tip_unit="m", window=None, family_label=None):
    """Time history of theta/delta (and of the output ``tip_row . xi``), phase plots
    theta/delta vs theta'/delta (and of the output) over the analysis window, and the
    spectrum of theta there. Returns the Figure."""
    import matplotlib.pyplot as plt
    d = sim.theta_scale
    t = sim.t
    has_tip = tip_row is not None and sim.x is not None
    tip = sim.output(tip_row) if has_tip else None
    # small deflections in mm: plain tick labels, no offset text to collide with labels
    scale = 1e3 if has_tip and tip_unit == "m" and np.nanmax(np.abs(tip)) < 0.1 else 1.0
    if scale != 1.0:
        tip, tip_unit = tip * scale, "mm"
    t0 = (window[0] if window is not None else
          (response.window[0] if response is not None else t[-1] / 2 if t.size else 0.0))
    sel = t >= t0
    nrow = 3 if has_tip else 2
    fig = plt.figure(figsize=(11, 2.9 * nrow))
    gs = fig.add_gridspec(nrow, 3)
    ax = fig.add_subplot(gs[0, :2])
    ax.plot(t, sim.theta / d, lw=0.7, color="k")
    for b in sim.breakpoints:
        ax.axhline(b / d, color="0.6", lw=0.6, ls="--")
    ax.axvspan(t0, t[-1] if t.size else 1.0, color="0.92", zorder=0)
    ax.set_xlabel("t, s")
    ax.set_ylabel("theta / delta")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(gs[0, 2])
    ax.plot(sim.theta[sel] / d, sim.theta_dot[sel] / d, lw=0.6, color="k")
    ax.set_xlabel("theta / delta")
    ax.set_ylabel("theta' / delta, 1/s")
    ax.set_title("phase plane (analysis window)", fontsize=9)
    ax.grid(alpha=0.3)
    row = 1
    if has_tip:
        ax = fig.add_subplot(gs[1, :2])
        ax.plot(t, tip, lw=0.7, color="tab:blue")
        ax.set_xlabel("t, s")
        ax.set_ylabel(f"{tip_label}, {tip_unit}")
        ax.grid(alpha=0.3)
        ax = fig.add_subplot(gs[1, 2])
        n = np.asarray(tip_row).size
        tip_rate = scale * (sim.x[:, :n] @ np.asarray(tip_row, float))
        ax.plot(tip[sel], tip_rate[sel], lw=0.6, color="tab:blue")
        ax.set_xlabel(f"{tip_label}, {tip_unit}")
        ax.set_ylabel(f"rate, {tip_unit}/s")
        ax.grid(alpha=0.3)
        row = 2
    from ..simulate.classify import spectrum
    ax = fig.add_subplot(gs[row, :])
    f, mag = spectrum(t[sel], sim.theta[sel])
    ax.semilogy(f, np.maximum(mag / d, 1e-12), lw=0.8, color="k")
    ax.set_xlim(0, max(f[-1] / 4, 1.0) if f.size > 1 else 1.0)
    if response is not None and response.frequencies_hz:
        ax.set_xlim(0, max(4 * max(response.frequencies_hz), 1.0))
        for fr in response.frequencies_hz:
            ax.axvline(fr, color="tab:red", lw=0.6, ls=":")
    ax.set_xlabel("frequency, Hz")
    ax.set_ylabel("|theta| / delta")
    ax.grid(alpha=0.3, which="both")
    title = f"U = {sim.speed:.4g} m/s, method {sim.method}"
    if response is not None:
        title += f": {response.response}"
        if response.frequency_hz:
            title += f", {response.frequency_hz:.4g} Hz"
        title += f", theta_peak = {response.theta_peak / d:.4g} delta"
        if response.family:
            title += f" (on {family_label or response.family})"
    if sim.status != "completed":
        title += f" [{sim.reason}]"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


#: hatching of LCO cells by family id 1, 2, ... (the family's colour draws it)
HATCHES = ("//", "\\\\", "xx", "..", "++", "oo", "--", "||")


def plot_map(result, families=None):
    """Labelled colour map of the response type over speed (x) and theta0/delta (y).
    ``families`` maps a branch's ``family`` text to ``(id, label)`` (plotting.style:
    "LCO 2 (16.1–17.4 Hz)"): cells whose response lies on a known family are hatched
    in its colour and tagged with its name. theta_peak/delta is printed in each cell where cells are
    large enough to read. Returns the Figure."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch, Rectangle
    from ..simulate.maps import LABELS
    from .style import family_color
    families = families or {}
    sp = np.asarray(result.speeds, float)
    th = np.asarray(result.theta0_over_delta, float)
    code = np.array([[LABELS.index(v) for v in row] for row in result.response], float)
    fig, ax = plt.subplots(figsize=(max(8.0, 0.48 * sp.size + 3.5), max(3.8, 0.65 * th.size + 2.4)),
                           layout="constrained")
    cmap = ListedColormap([COLOURS[k] for k in LABELS])

    def edges(v):
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        m = 0.5 * (v[1:] + v[:-1])
        return np.concatenate(([v[0] - (m[0] - v[0])], m, [v[-1] + (v[-1] - m[-1])]))
    # theta0 values are often uneven: show them as equal rows labelled by value
    yi = np.arange(th.size)
    xe, ye = edges(sp), edges(yi.astype(float))
    ax.pcolormesh(xe, ye, code.T, cmap=cmap, vmin=-0.5, vmax=len(LABELS) - 0.5, shading="flat")
    used = {}
    text_fits = sp.size <= 30 and th.size <= 12
    for i in range(sp.size):
        for j in range(th.size):
            fam = families.get(result.family[i][j]) if result.family[i][j] else None
            txt = f"{result.theta_peak[i, j] / result.delta:.2g}"
            if fam is not None:
                fid, label = fam
                used[fid] = label
                ax.add_patch(Rectangle((xe[i], ye[j]), xe[i + 1] - xe[i], ye[j + 1] - ye[j],
                                       fill=False, hatch=HATCHES[(fid - 1) % len(HATCHES)],
                                       edgecolor=family_color(fid), lw=0))
                txt += f"\nLCO {fid}"
            if text_fits:
                ax.text(sp[i], yi[j], txt, ha="center", va="center", fontsize=8.5, color="w",
                        fontweight="bold")
    ax.set_yticks(yi)
    ax.set_yticklabels([f"{v:g}" for v in th])
    ax.set_xlabel("speed U, m/s")
    ax.set_ylabel("theta0 / delta")
    present = [k for k in LABELS if any(k in row for row in result.response)]
    handles = [Patch(color=COLOURS[k], label=k) for k in present]
    handles += [Patch(facecolor="white", hatch=HATCHES[(f - 1) % len(HATCHES)],
                      edgecolor=family_color(f), label=f"on {used[f]}") for f in sorted(used)]
    ax.legend(handles=handles, fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              frameon=False)
    ax.set_title(f"response map ({result.duration:g} s per response"
                 + ("; cell text: theta_peak / delta)" if text_fits else ")"), fontsize=10)
    return fig
