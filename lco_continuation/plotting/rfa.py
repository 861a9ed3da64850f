"""Figures of a rational function approximation (:class:`lco_continuation.rfa.RFAModel`)."""
from __future__ import annotations

import numpy as np


def plot_rfa_fit(rfa, elements=None, count: int = 4):
    """Tabulated Q_rs(ik) (markers) against the fit (line, dense in k) in the complex
    plane, and the normalized error against k, for ``elements`` or the ``count`` worst
    ones. Returns the Figure."""
    import matplotlib.pyplot as plt

    els = list(elements) if elements is not None else rfa.worst_elements(count)
    ncol = len(els)
    fig, axes = plt.subplots(2, ncol, figsize=(3.4 * ncol, 6.2), squeeze=False)
    kd = np.linspace(0.0, float(rfa.k.max()), 400)
    Qd = rfa.at_k(kd)
    for j, (r, s) in enumerate(els):
        ax = axes[0, j]
        ax.plot(rfa.Q[:, r, s].real, rfa.Q[:, r, s].imag, "o", ms=4, label="tabulated")
        ax.plot(Qd[:, r, s].real, Qd[:, r, s].imag, "-", lw=1.2, label=f"{rfa.method}")
        ax.set_title(f"Q[{r + 1},{s + 1}]  max err {rfa.element_errors[r, s]:.2%}", fontsize=9)
        ax.set_xlabel("Re Q")
        ax.set_ylabel("Im Q")
        ax.grid(alpha=0.3)
        ax = axes[1, j]
        ax.plot(rfa.k, 100 * rfa.normalized_errors[:, r, s], "o-", ms=3)
        ax.set_xlabel("k = omega b / U")
        ax.set_ylabel("normalized error, %")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"RFA ({rfa.method}, {rfa.n_lags} lag states): max normalized error "
                 f"{rfa.max_error:.2%}", fontsize=10)
    fig.tight_layout()
    return fig
