"""The result of a rational function approximation: an immutable :class:`RFAModel`.

Form (Karpel 1982; Roger 1977 as the special case D = [I, I, ...]):

    Q(p) ~ P1 p^2 + P2 p + P3 + D (p I - R)^-1 E p,   p = s b / U (p = ik on the axis)

``P1, P2, P3`` (n, n), ``D`` (n, m), ``E`` (m, n), ``R`` (m,) dimensionless lag roots
(negative). Fit errors are normalized element by element (:func:`error_scale`):
e_rs(k_j) = |Q~_rs(ik_j) - Q_rs(ik_j)| / s_rs(k_j), with s_rs the element's largest
tabulated magnitude over the whole table ("element") or up to k_j ("running").
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


NORMALIZATIONS = ("element", "running")


def error_scale(Q: np.ndarray, normalization: str = "element") -> np.ndarray:
    """s_rs(k_j) (nk, n, n): "element" max_i |Q_rs(ik_i)| over the table at every k_j;
    "running" max_{i <= j} |Q_rs(ik_i)|, the largest magnitude up to k_j, so that a
    table reaching far above the flutter range, where the non-circulatory k^2 term
    makes |Q| large, still measures the error at low k against the low-k values.
    Elements that vanish get 1 (their absolute error)."""
    if normalization not in NORMALIZATIONS:
        raise ValueError(f"normalization: expected one of {NORMALIZATIONS}, got {normalization!r}")
    a = np.abs(np.asarray(Q))
    s = np.maximum.accumulate(a, axis=0) if normalization == "running" else np.broadcast_to(
        a.max(axis=0), a.shape)
    return np.where(s > 0, s, 1.0)


def rational_gaf(p, P1, P2, P3, D, E, R) -> np.ndarray:
    """Q~(p) of the rational form at dimensionless ``p`` (array), (np, n, n)."""
    p = np.atleast_1d(np.asarray(p, complex))[:, None, None]
    lag = (D[None] * (p / (p - R[None, None, :]))) @ E[None]
    return P1[None] * p ** 2 + P2[None] * p + P3[None] + lag


@dataclass(frozen=True, eq=False)
class RFAModel:
    """A fitted rational approximation of tabulated GAFs ``Q`` (nk, n, n) at reduced
    frequencies ``k`` (nk,), with the coefficient matrices, the fit ``weights`` (nk,),
    how it was made (``method``, ``exact_k``, ``lags_optimized``, ``iterations``,
    ``converged``, ``message``; ``optimizer_status`` IPOPT's return status where the lag
    roots were optimized) and the error ``normalization`` (:func:`error_scale`)."""

    method: str
    P1: np.ndarray
    P2: np.ndarray
    P3: np.ndarray
    D: np.ndarray
    E: np.ndarray
    R: np.ndarray
    k: np.ndarray
    Q: np.ndarray
    weights: np.ndarray
    exact_k: float | None = None
    lags_optimized: bool = False
    iterations: int = 0
    converged: bool = True
    message: str = ""
    history: tuple = field(default=())
    normalization: str = "element"
    optimizer_status: str = ""

    def __post_init__(self):
        for nm in ("P1", "P2", "P3", "D", "E", "R", "k", "Q", "weights"):
            a = np.array(getattr(self, nm))
            a.setflags(write=False)
            object.__setattr__(self, nm, a)

    # -- sizes ------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return self.P3.shape[0]

    @property
    def n_lags(self) -> int:
        """Aerodynamic lag states of the state-space model (Roger: n x roots)."""
        return self.R.size

    # -- evaluation -------------------------------------------------------------------
    def __call__(self, p) -> np.ndarray:
        """Q~(p) at dimensionless Laplace variable(s) p = s b / U, (np, n, n)."""
        return rational_gaf(p, self.P1, self.P2, self.P3, self.D, self.E, self.R)

    def at_k(self, k) -> np.ndarray:
        """Q~(ik), (nk, n, n)."""
        return self(1j * np.asarray(k, float))

    # -- errors -----------------------------------------------------------------------
    @cached_property
    def scale(self) -> np.ndarray:
        """s_rs(k_j), (nk, n, n) (:func:`error_scale`)."""
        return error_scale(self.Q, self.normalization)

    @cached_property
    def normalized_errors(self) -> np.ndarray:
        """e_rs(k_j), (nk, n, n) (module docstring)."""
        return np.abs(self.at_k(self.k) - self.Q) / self.scale

    @cached_property
    def element_errors(self) -> np.ndarray:
        """max_j e_rs(k_j) per element, (n, n)."""
        return self.normalized_errors.max(axis=0)

    @property
    def max_error(self) -> float:
        return float(self.element_errors.max())

    @property
    def rms_error(self) -> float:
        return float(np.sqrt(np.mean(self.normalized_errors ** 2)))

    def worst_elements(self, count: int = 4):
        """(r, s) index pairs of the ``count`` elements with the largest error."""
        flat = np.argsort(self.element_errors, axis=None)[::-1][:count]
        return [tuple(int(i) for i in np.unravel_index(f, self.element_errors.shape)) for f in flat]

    def summary(self) -> dict:
        """JSON-ready description (results.json ``rfa`` section)."""
        e = self.element_errors
        worst = self.worst_elements(min(5, e.size))
        return {
            "method": self.method,
            "n_lags": self.n_lags,
            "lag_roots": [float(r) for r in self.R],
            "lags_optimized": self.lags_optimized,
            "exact_k": self.exact_k,
            "normalization": self.normalization,
            "max_normalized_error": float(e.max()),
            "rms_normalized_error": self.rms_error,
            "element_errors": e.tolist(),
            "worst_elements": [{"row": r, "column": s, "error": float(e[r, s])} for r, s in worst],
            "k_range": [float(self.k.min()), float(self.k.max())],
            "P2_symmetric_max_eigenvalue": float(np.linalg.eigvalsh(
                0.5 * (self.P2 + self.P2.T)).max()),
            "iterations": self.iterations,
            "converged": self.converged,
            "message": self.message,
            "lag_optimization_status": self.optimizer_status or None,
        }

    def arrays(self) -> dict:
        """The model.npz entries P1, P2, P3, D, E, R."""
        return {"P1": np.asarray(self.P1), "P2": np.asarray(self.P2), "P3": np.asarray(self.P3),
                "D": np.asarray(self.D), "E": np.asarray(self.E), "R": np.asarray(self.R)}

    def plot(self, elements=None, count: int = 4):
        """Fit against the tabulated values in the complex plane for ``elements`` (list
        of (r, s)) or the ``count`` worst ones; returns the matplotlib Figure."""
        from ..plotting.rfa import plot_rfa_fit
        return plot_rfa_fit(self, elements=elements, count=count)
