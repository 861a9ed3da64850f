"""Flutter figures: root locus, V-g / V-f diagrams, flutter against hinge stiffness."""
from __future__ import annotations

import numpy as np


def _branches(rl, hide_modes):
    """(column, mode number or None, label) of the structural branches to draw."""
    from .style import mode_number
    out = []
    for j in np.flatnonzero(rl.structural):
        n = mode_number(rl.labels[j])
        if n is not None and n in hide_modes:
            continue
        out.append((j, n, rl.labels[j]))
    return sorted(out, key=lambda e: (e[1] is None, e[1] or 0))


def _style(n, label, mode_names, fallback):
    from .style import mode_color, mode_label
    if n is None:
        return fallback, label
    return mode_color(n), mode_label(n, mode_names) + label[len(f"mode {n}"):]


def _hidden_note(hide_modes) -> str:
    return ("; not shown: " + ", ".join(f"mode {n}" for n in sorted(hide_modes)) +
            " (fictitious-mass, not physical)") if hide_modes else ""


def plot_root_locus(rl, mode_names=(), hide_modes=()):
    """Eigenvalues of the structural branches in the complex plane (frequency in Hz
    against real part in 1/s), one colour per mode (plotting.style), fainter at low
    speed; crossings marked. ``mode_names`` name the modes (1-based order);
    ``hide_modes`` (mode numbers, e.g. the fictitious-mass spoiled one) are left out."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgba
    fig, ax = plt.subplots(figsize=(10.0, 5.6), layout="constrained")
    U = rl.speeds
    shown = _branches(rl, hide_modes)
    fade = np.linspace(0.2, 1.0, U.size)
    for c, (j, n, lab) in enumerate(shown):
        col, text = _style(n, lab, mode_names, f"C{c % 10}")
        lam = rl.eigenvalues[:, j]
        ax.plot(lam.real, lam.imag / (2 * np.pi), "-", color=col, lw=1.2, label=text)
        rgba = np.array([to_rgba(col, a) for a in fade])
        ax.scatter(lam.real, lam.imag / (2 * np.pi), c=rgba, s=8)
    for x in rl.crossings:
        if x.kind == "flutter":
            ax.plot(0.0, x.frequency_hz, "k*" if x.destabilizing else "kx", ms=9)
            ax.annotate(f"{x.speed:.1f} m/s", (0.0, x.frequency_hz), textcoords="offset points",
                        xytext=(6, 4), fontsize=8)
    ax.axvline(0.0, color="k", lw=0.8)
    cols = [j for j, _, _ in shown] or list(np.flatnonzero(rl.structural))
    ev = rl.eigenvalues[:, cols]
    ax.set_xlim(min(-1.0, np.percentile(ev.real, 1) * 1.1), max(1.0, ev.real.max() * 1.1))
    ax.set_ylim(0, np.abs(ev.imag).max() / (2 * np.pi) * 1.08)
    ax.set_xlabel("real part, 1/s")
    ax.set_ylabel("frequency, Hz")
    ax.set_title(f"Root locus, K = {rl.stiffness:g} N m/rad, U = {U[0]:g}..{U[-1]:g} m/s, "
                 f"faint to dark with speed (* flutter, x restabilization)\n"
                 f"{_hidden_note(hide_modes).lstrip('; ')}", fontsize=9)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.grid(alpha=0.3)
    return fig


def plot_vg(rl, pk=None, mode_names=(), hide_modes=()):
    """V-g and V-f diagrams: damping g = 2 Re/Im and frequency of the structural
    branches against speed, root locus (lines) and p-k (markers); colours, names and
    ``hide_modes`` as :func:`plot_root_locus`."""
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10.0, 7.0), sharex=True, layout="constrained")
    shown = _branches(rl, hide_modes)
    for c, (j, n, lab) in enumerate(shown):
        col, text = _style(n, lab, mode_names, f"C{c % 10}")
        a1.plot(rl.speeds, rl.damping[:, j], "-", color=col, label=text)
        a2.plot(rl.speeds, rl.frequency_hz[:, j], "-", color=col)
        if pk is not None and n is not None and n - 1 < pk.s.shape[0]:
            v = pk.valid[n - 1]
            a1.plot(pk.speeds[v], pk.damping[n - 1, v], "o", ms=2.5, mfc="none", color=col)
            a2.plot(pk.speeds[v], pk.frequency_hz[n - 1, v], "o", ms=2.5, mfc="none", color=col)
    a1.axhline(0.0, color="k", lw=0.8)
    cols = [j for j, _, _ in shown] or list(np.flatnonzero(rl.structural))
    g = rl.damping[:, cols]
    a1.set_ylim(max(-1.0, np.nanmin(g) * 1.1), max(0.1, min(1.0, np.nanmax(g) * 1.2)))
    a2.set_ylim(0, np.nanmax(rl.frequency_hz[:, cols]) * 1.08)
    for x in rl.crossings:
        if x.kind == "flutter":
            a1.axvline(x.speed, color="k", lw=0.6, ls=":" if not x.destabilizing else "--")
    a1.set_ylabel("damping g")
    a2.set_ylabel("frequency, Hz")
    a2.set_xlabel("speed, m/s")
    a1.set_title(f"V-g and V-f, K = {rl.stiffness:g} N m/rad (lines: root locus; circles: p-k)\n"
                 f"{_hidden_note(hide_modes).lstrip('; ')}", fontsize=9)
    a1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    return fig


def plot_hinge_sweep(sweep):
    """Lowest flutter speed and its frequency against hinge stiffness (log scale),
    markers by flutter-mode origin; grey bars: unstable speed windows."""
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.0, 7.0), sharex=True)
    K = sweep.stiffness
    for Kk, wins in zip(K, sweep.windows):
        for a, b in wins:
            a1.plot([Kk, Kk], [a, b], "-", color="0.82", lw=3, zorder=0)
    from .style import mode_color, mode_number
    origins = sorted({c.origin for c in sweep.flutter if c is not None})
    for i, o in enumerate(origins):
        sel = np.array([c is not None and c.origin == o for c in sweep.flutter])
        n = mode_number(o)
        col = mode_color(n) if n is not None else f"C{i % 10}"
        a1.semilogx(K[sel], sweep.speed[sel], "o", ms=4, color=col, label=o)
        a2.semilogx(K[sel], sweep.frequency_hz[sel], "o", ms=4, color=col, label=o)
    a1.set_ylim(sweep.speed_range)
    a1.set_xlim(K.min() / 1.1, K.max() * 1.1)
    a1.set_ylabel("flutter speed, m/s")
    a2.set_ylabel("flutter frequency, Hz")
    a2.set_xlabel("hinge stiffness K, N m/rad")
    a1.set_title("Lowest flutter speed against hinge stiffness (grey: unstable speeds)",
                 fontsize=10)
    a1.legend(fontsize=8, title="branch from", title_fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig
