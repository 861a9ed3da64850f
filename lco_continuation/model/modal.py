"""Modal (eigen) form of a real state matrix, shared by the harmonic-balance resolvent
and the closed-form region flows of the exact orbits (periodic/flows.py).

``A = V diag(lam) V^-1`` after diagonal balancing (Parlett & Reinsch 1969; LAPACK
``gebal`` through scipy.linalg.matrix_balance): ``V = D W``, ``V^-1 = W^-1 D^-1`` with the
eigenvectors W of the balanced matrix normalized to unit columns. ``cond`` is the
Frobenius-norm condition number of W (an upper bound of its 2-norm condition): the
modal form is used only where it is small (distinct, well separated eigenvectors).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla


@dataclass(frozen=True, eq=False)
class Modes:
    """``lam`` (N,) eigenvalues, ``V`` (N, N) right eigenvectors, ``Vinv`` its inverse,
    ``cond`` the condition estimate (inf if W is singular)."""

    lam: np.ndarray
    V: np.ndarray
    Vinv: np.ndarray
    cond: float

    def usable(self, max_condition: float = 1e8) -> bool:
        return bool(np.isfinite(self.cond) and self.cond <= max_condition)


def balancing(A) -> np.ndarray:
    """The diagonal balancing scale d of ``A`` (LAPACK gebal without permutation):
    ``D^-1 A D`` with ``D = diag(d)`` has rows and columns of comparable norms."""
    # scipy casts LAPACK's permutation output to int even with permute=False; for badly
    # scaled matrices that cast warns ("invalid value") though the permutation is unused
    with np.errstate(invalid="ignore"):
        _, (sc, _) = sla.matrix_balance(np.asarray(A, float), permute=False, separate=True)
    return sc


def modes(A, scale=None) -> Modes:
    """The balanced eigendecomposition of the real matrix ``A``; ``scale``: a balancing
    scale computed before (:func:`balancing`, e.g. of the same model at another speed:
    the states' scales do not change with it), else A's own."""
    A = np.asarray(A, float)
    if not np.all(np.isfinite(A)):
        n = A.shape[0]
        nan = np.full((n, n), np.nan + 0j)
        return Modes(np.full(n, np.nan + 0j), nan, nan, np.inf)
    sc = balancing(A) if scale is None else np.asarray(scale, float)
    B = A * sc[None, :] / sc[:, None]
    lam, W = np.linalg.eig(B)
    W = W / np.linalg.norm(W, axis=0)
    try:
        Winv = np.linalg.inv(W)
    except np.linalg.LinAlgError:
        return Modes(lam, W, W, np.inf)
    cond = float(np.linalg.norm(W) * np.linalg.norm(Winv))
    return Modes(lam, W * sc[:, None], Winv / sc[None, :], cond)
