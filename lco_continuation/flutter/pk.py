"""The p-k method on the tabulated generalized aerodynamic forces (Hassig 1971,
J. Aircraft 8; the NASTRAN PK method): an independent cross-check of the state-space
root locus, using Q(ik) itself (cubic spline in k per element) instead of its rational
approximation.

At speed U, for each structural mode, iterate on the reduced frequency k:

    [GM s^2 + GC s + GK - q Q(ik)] z = 0,  q = rho U^2 / 2,

solved as a 2n companion eigenproblem in s; the root continuing the mode (eigenvalue
and eigenvector closest to the previous ones) gives k <- Im(s) b / U, until k changes by
less than ``tol``. Damping g = 2 Re(s) / Im(s), frequency Im(s) / 2 pi. Each mode is
followed from the lowest speed at which its reduced frequency lies inside the table
(no extrapolation of Q); a branch whose k leaves the table is ended there and the
truncation is recorded.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from .rootlocus import FlutterCrossing, in_vacuo_modes, mode_label


class TabulatedGAF:
    """Q(ik) by cubic splines in k (real and imaginary parts, per element)."""

    def __init__(self, k, Q):
        self.k = np.asarray(k, float)
        Q = np.asarray(Q, complex)
        self._re = CubicSpline(self.k, Q.real, axis=0)
        self._im = CubicSpline(self.k, Q.imag, axis=0)
        self.k_max = float(self.k.max())

    def __call__(self, k) -> np.ndarray:
        return self._re(k) + 1j * self._im(k)


@dataclass(frozen=True, eq=False)
class PKResult:
    """p-k solution: ``speeds`` (nU,), ``s`` (n, nU) complex roots (1/s) of each mode
    branch, ``valid`` (n, nU) where computed, ``crossings``, ``notes``."""

    speeds: np.ndarray
    s: np.ndarray
    valid: np.ndarray
    stiffness: float
    crossings: Tuple[FlutterCrossing, ...]
    notes: Tuple[str, ...] = ()

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.where(self.valid, np.abs(self.s.imag) / (2 * np.pi), np.nan)

    @property
    def damping(self) -> np.ndarray:
        im = np.where(self.valid, self.s.imag, 1.0)
        return np.where(self.valid, 2 * self.s.real / im, np.nan)

    @property
    def flutter(self) -> Optional[FlutterCrossing]:
        d = [c for c in self.crossings if c.destabilizing and not c.outside_table]
        return d[0] if d else None


class _PK:
    def __init__(self, model, stiffness, gaf: TabulatedGAF, tol, max_iter):
        self.GM, self.GC = model.GM, model.GC
        self.GK = model.generalized_stiffness(stiffness)
        self.Minv = np.linalg.inv(self.GM)
        self.n = model.n_modes
        self.b, self.rho = model.b_ref, model.density
        self.gaf, self.tol, self.max_iter = gaf, tol, max_iter

    def roots(self, U, k):
        n = self.n
        q = 0.5 * self.rho * U ** 2
        Kq = self.GK - q * self.gaf(k)
        A = np.zeros((2 * n, 2 * n), complex)
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -self.Minv @ Kq
        A[n:, n:] = -self.Minv @ self.GC
        lam, V = np.linalg.eig(A)
        return lam, V[:n]

    def solve(self, U, s_guess, z_guess):
        """Converged (s, z, ok) of the branch near (s_guess, z_guess) at speed U."""
        k = abs(s_guess.imag) * self.b / U
        s, z = s_guess, z_guess
        for _ in range(self.max_iter):
            if k > self.gaf.k_max * (1 + 1e-12):
                return s, z, False
            lam, Z = self.roots(U, k)
            up = lam.imag > 0
            if not np.any(up):
                return s, z, False
            lam, Z = lam[up], Z[:, up]
            mac = np.abs(z.conj() @ Z) ** 2 / (np.sum(np.abs(z) ** 2) * np.sum(np.abs(Z) ** 2, 0))
            dist = np.abs(lam - s) / (np.abs(lam) + abs(s))
            j = int(np.argmin((1 - mac) + dist))
            s, z = lam[j], Z[:, j]
            k_new = s.imag * self.b / U
            if abs(k_new - k) <= self.tol * max(k_new, 1e-3):
                return s, z, k_new <= self.gaf.k_max * (1 + 1e-12)
            k = k_new
        return s, z, False


def pk_flutter(model, stiffness: float, speeds: Sequence[float], tol: float = 1e-3,
               k_tol: float = 1e-9, max_iter: int = 200) -> PKResult:
    """p-k analysis of ``model``'s tabulated ``k, Q`` at hinge ``stiffness`` (N m/rad)
    over ``speeds`` (m/s) with every crossing of zero damping located to ``tol`` m/s by
    Brent's method (module docstring)."""
    if model.k is None or model.Q is None:
        raise ValueError("the p-k method needs the tabulated k and Q in the model")
    gaf = TabulatedGAF(model.k, model.Q)
    pk = _PK(model, stiffness, gaf, k_tol, max_iter)
    U = np.asarray(speeds, float)
    n = model.n_modes
    w, phi = in_vacuo_modes(model, stiffness)
    s = np.zeros((n, U.size), complex)
    Z = np.zeros((n, U.size, n), complex)
    valid = np.zeros((n, U.size), bool)
    notes = []
    for i in range(n):
        # first speed at which the in-vacuo reduced frequency lies in the table
        ok_start = np.flatnonzero(w[i] * model.b_ref / U <= 0.95 * gaf.k_max)
        if ok_start.size == 0:
            notes.append(f"mode {i + 1}: reduced frequency above the table at every speed")
            continue
        i0 = ok_start[0]
        if i0 > 0:
            notes.append(f"mode {i + 1}: from {U[i0]:g} m/s (below, k > k_max = {gaf.k_max:g})")
        sg, zg = 1j * w[i], phi[:, i].astype(complex)
        for j in range(i0, U.size):
            sj, zj, ok = pk.solve(U[j], sg, zg)
            if not ok:
                notes.append(f"mode {i + 1}: ended at {U[j]:g} m/s (no converged root "
                             f"inside the table)")
                break
            s[i, j], Z[i, j], valid[i, j] = sj, zj, True
            sg, zg = sj, zj
    crossings = []
    for i in range(n):
        re = np.where(valid[i], s[i].real, np.nan)
        for j in np.flatnonzero(valid[i, :-1] & valid[i, 1:] & (np.sign(re[:-1]) * np.sign(re[1:]) < 0)):
            U0, U1 = U[j], U[j + 1]

            def f(u, _j=j, _i=i, _U0=U0, _U1=U1):
                ref = _j if u - _U0 < _U1 - u else _j + 1
                return pk.solve(u, s[_i, ref], Z[_i, ref])[0].real
            try:
                Uc = brentq(f, U0, U1, xtol=tol, rtol=1e-12)
            except ValueError:
                # the iteration restarted at an end of the interval converged to another
                # root there: the crossing of the tracked roots, by linear interpolation
                Uc = float(U0 + (U1 - U0) * re[j] / (re[j] - re[j + 1]))
                notes.append(f"mode {i + 1}: zero damping between {U0:g} and {U1:g} m/s "
                             "located by linear interpolation (a p-k restart found another "
                             "root at an end)")
            ref = j if Uc - U0 < U1 - Uc else j + 1
            sc, zc, _ = pk.solve(Uc, s[i, ref], Z[i, ref])
            eta = np.abs(phi.T @ model.GM @ zc)
            share = eta / eta.max()
            origin = f"mode {i + 1}"
            crossings.append(FlutterCrossing(
                speed=float(Uc), frequency_hz=float(sc.imag / (2 * np.pi)), eigenvalue=complex(sc),
                branch=i, origin=origin, mode=mode_label(origin, share),
                participation=tuple(float(x) for x in share),
                direction="destabilizing" if re[j + 1] > re[j] else "restabilizing",
                kind="flutter", stiffness=float(stiffness), method="p-k",
                reduced_frequency=float(sc.imag * model.b_ref / Uc)))
    crossings.sort(key=lambda c: c.speed)
    return PKResult(speeds=U, s=s, valid=valid, stiffness=float(stiffness),
                    crossings=tuple(crossings), notes=tuple(notes))
