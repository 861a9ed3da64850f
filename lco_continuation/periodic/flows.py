"""Closed-form flows of the regions of a continuous piecewise-affine system
(model/piecewise.py), ``x' = A x + c`` on each region, and their derivatives in the
switching time and in a parameter of the system.

On a region with ``A = V diag(lam) V^-1`` (balanced eigendecomposition, model/modal.py)
the flow is ``x(t) = x_eq + V (e^{lam t} * V^-1 (x - x_eq))`` with the equilibrium
``x_eq = -A^-1 c``, so that ``theta(t) = C x_eq + Re(sum_j w_j e^{lam_j t})``. Its
derivative in the duration is the vector field at the end, ``A x(t) + c``; in a
parameter p of A and c it follows from the Frechet derivative of the exponential,

    d/dp e^{A t} = V (Gamma(t) o (V^-1 A' V)) V^-1,
    Gamma_ij(t) = (e^{lam_i t} - e^{lam_j t}) / (lam_i - lam_j)   (t e^{lam_i t} if equal)

(the Daleckii-Krein formula; Higham, Functions of Matrices, 2008, Thm. 3.11), and
``x_eq' = -A^-1 (A' x_eq + c')``.
"""
from __future__ import annotations

import numpy as np

from ..model import modal


class RegionFlow:
    """Closed-form flow of ``x' = A x + c`` on one region (module docstring), with
    theta = C x. ``ok`` is False where the closed form is unreliable (eigenvector matrix
    condition above ``max_condition``, or A singular with c along its null space).
    ``modes`` (:class:`~lco_continuation.model.modal.Modes`) may be shared by regions with
    the same A."""

    def __init__(self, A, c, C, modes=None, max_condition: float = 1e8):
        self.A, self.c, self.C = np.asarray(A, float), np.asarray(c, float), np.asarray(C, float)
        md = modes if modes is not None else modal.modes(self.A)
        self.lam, self.V, self.Vinv = md.lam, md.V, md.Vinv
        self.ok = md.usable(max_condition)
        lam = self.lam
        self._small = np.abs(lam) <= 1e-10 * max(float(np.abs(lam).max()), 1.0)
        self.x_eq = np.zeros(self.A.shape[0])
        if np.any(self.c):
            cm = self.Vinv @ self.c
            if np.any(self._small & (np.abs(cm) > 1e-12 * np.abs(cm).max())):
                self.ok = False          # a zero eigenvalue forced along it: no equilibrium
            else:
                self.x_eq = self._solve(-self.c)
        self.g = self.C @ self.V
        self.theta_eq = float(self.C @ self.x_eq)

    def _solve(self, b) -> np.ndarray:
        """A^-1 b through the modes (the components along zero eigenvalues left out)."""
        bm = self.Vinv @ b
        um = bm / np.where(self._small, 1.0, self.lam)
        um[self._small] = 0.0
        return (self.V @ um).real

    def transition(self, tau: float) -> np.ndarray:
        """expm(A tau), real (N, N)."""
        return ((self.V * np.exp(self.lam * tau)) @ self.Vinv).real

    def advance(self, x, tau: float) -> np.ndarray:
        """The state ``tau`` seconds after ``x``."""
        return self.x_eq + (self.V @ (np.exp(self.lam * tau) * (self.Vinv @ (x - self.x_eq)))).real

    def field(self, x) -> np.ndarray:
        """The vector field A x + c."""
        return self.A @ x + self.c

    def weights(self, x) -> np.ndarray:
        """w (N,) with theta(t) = theta_eq + Re(sum w e^{lam t}) from the state x at t = 0."""
        return self.g * (self.Vinv @ (x - self.x_eq))

    def theta(self, w, t, order: int = 2):
        """theta and its derivatives up to ``order`` at the times t (array)."""
        E = np.exp(np.asarray(t, float).reshape(-1, 1) * self.lam)
        if order == 0:
            return [self.theta_eq + (E @ w).real]
        Wk = w[:, None] * self.lam[:, None] ** np.arange(order + 1)
        V = (E @ Wk).real
        V[:, 0] += self.theta_eq
        return [V[:, k] for k in range(order + 1)]

    # -- derivatives in a parameter of A and c ---------------------------------------------
    def modal_perturbation(self, dA) -> np.ndarray:
        """V^-1 A' V for a derivative ``dA`` of A (the Frechet derivative's kernel)."""
        return self.Vinv @ (np.asarray(dA, float) @ self.V)

    def equilibrium_derivative(self, dA, dc) -> np.ndarray:
        """d x_eq / dp = -A^-1 (A' x_eq + c')."""
        return self._solve(-(np.asarray(dA, float) @ self.x_eq + np.asarray(dc, float)))

    def transition_derivative_times(self, tau: float, dA_modal, y) -> np.ndarray:
        """(d expm(A tau) / dp) y from ``dA_modal`` = :meth:`modal_perturbation` (module
        docstring)."""
        lam = self.lam
        e = np.exp(lam * tau)
        dl = lam[:, None] - lam[None, :]
        close = np.abs(dl) <= 1e-9 * np.maximum(np.abs(lam[:, None]), 1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            G = np.where(close, tau * e[:, None], (e[:, None] - e[None, :]) / np.where(close, 1.0, dl))
        return (self.V @ ((G * dA_modal) @ (self.Vinv @ y))).real


def region_flows(system, max_condition: float = 1e8, known=None, scale=None):
    """One :class:`RegionFlow` per region of ``system``; regions with the same matrix
    share its eigendecomposition, ``known`` (A.tobytes() -> modal.Modes) supplies
    decompositions already computed, ``scale`` a balancing scale (modal.modes)."""
    out, cache = [], dict(known or {})
    C = np.asarray(system.C, float)
    for A, c in zip(system.A, system.c):
        A = np.asarray(A, float)
        key = A.tobytes()
        if key not in cache:
            cache[key] = modal.modes(A, scale)
        out.append(RegionFlow(A, np.asarray(c, float), C, cache[key], max_condition))
    return out


def mirror_symmetric(system, rtol: float = 1e-12) -> bool:
    """Is the piecewise-affine ``system`` symmetric under x -> -x (region r mapped on
    region R-1-r: breakpoints b_i = -b_{R-2-i}, A_r = A_{R-1-r}, c_r = -c_{R-1-r}), as
    with a symmetric free-play or bilinear hinge?"""
    bp = np.asarray(system.breakpoints, float)
    scale = float(np.abs(bp).max()) if bp.size else 1.0
    if bp.size == 0 or np.max(np.abs(bp + bp[::-1])) > rtol * scale:
        return False
    R = len(system.A)
    for r in range(R):
        A, Am = np.asarray(system.A[r]), np.asarray(system.A[R - 1 - r])
        c, cm = np.asarray(system.c[r]), np.asarray(system.c[R - 1 - r])
        if np.max(np.abs(A - Am)) > rtol * np.abs(A).max() or \
                np.max(np.abs(c + cm)) > rtol * max(float(np.abs(c).max()), 1e-300):
            return False
    return True
