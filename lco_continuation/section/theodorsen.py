"""Theodorsen's thin-airfoil theory with a trailing-edge flap (Theodorsen 1935, NACA
Report 496), tabulated as generalized aerodynamic forces Q(ik) of the 3-DOF section.

Conventions (the project's, docs/contract.md, and Theodorsen's own):

- time dependence e^{i omega t}, reduced frequency k = omega b / U, p = s b / U (= ik);
- plunge h positive DOWN (m), pitch alpha positive nose UP about the elastic axis x = a b
  from mid-chord, flap angle beta positive trailing edge DOWN about the hinge x = c b
  (both rad); the generalized forces conjugate to (h, alpha, beta) are Theodorsen's
  P (force, positive down), M_alpha (nose up) and M_beta (trailing edge down);
- F = q Q(ik) xi with q = rho U^2 / 2 and xi = (h, alpha, beta); the hinge angle is
  theta = beta, i.e. ``hinge_row = [0, 0, 1]``.

In the dimensionless coordinates z = (h/b, alpha, beta) and forces
(P b, M_alpha, M_beta) / (rho U^2 b^2), Theodorsen's equations read

    Qt(p) = -(M_nc p^2 + B_nc p + K_nc) + C(k) l_c (w_0 + w_1 p)^T

(non-circulatory apparent mass, damping and stiffness; circulatory part through the
downwash at the three-quarter chord w = (w_0 + w_1 p) . z, distributed to the three
generalized forces by l_c). The physical Q per span is 2 b^2 T Qt T, T = diag(1/b, 1, 1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import hankel2


def theodorsen_function(k):
    """Theodorsen's function C(k) = H1(k) / (H1(k) + i H0(k)), H = Hankel functions of
    the second kind (e^{i omega t}); C(0) = 1. Vectorized over k >= 0."""
    k = np.asarray(k, float)
    out = np.ones(k.shape, complex)
    pos = k > 0
    if np.any(pos):
        h1 = hankel2(1, k[pos])
        h0 = hankel2(0, k[pos])
        out[pos] = h1 / (h1 + 1j * h0)
    return out if out.ndim else complex(out)


@dataclass(frozen=True)
class TFunctions:
    """Theodorsen's geometric flap functions T1..T14 of the elastic axis ``a`` and hinge
    ``c`` (semichords from mid-chord), NACA Report 496."""

    a: float
    c: float

    @property
    def _s(self):
        return np.sqrt(1.0 - self.c ** 2)

    @property
    def _f(self):
        return np.arccos(self.c)

    @property
    def T1(self):
        c, s, f = self.c, self._s, self._f
        return -s * (2 + c ** 2) / 3 + c * f

    @property
    def T3(self):
        c, s, f = self.c, self._s, self._f
        return -(1 / 8 + c ** 2) * f ** 2 + c * s * f * (7 + 2 * c ** 2) / 4 - (1 - c ** 2) * (5 * c ** 2 + 4) / 8

    @property
    def T4(self):
        c, s, f = self.c, self._s, self._f
        return -f + c * s

    @property
    def T5(self):
        c, s, f = self.c, self._s, self._f
        return -(1 - c ** 2) - f ** 2 + 2 * c * s * f

    @property
    def T7(self):
        c, s, f = self.c, self._s, self._f
        return -(1 / 8 + c ** 2) * f + c * s * (7 + 2 * c ** 2) / 8

    @property
    def T8(self):
        c, s, f = self.c, self._s, self._f
        return -s * (2 * c ** 2 + 1) / 3 + c * f

    @property
    def T9(self):
        return 0.5 * (self._s ** 3 / 3 + self.a * self.T4)

    @property
    def T10(self):
        return self._s + self._f

    @property
    def T11(self):
        c, s, f = self.c, self._s, self._f
        return f * (1 - 2 * c) + s * (2 - c)

    @property
    def T12(self):
        c, s, f = self.c, self._s, self._f
        return s * (2 + c) - f * (2 * c + 1)

    @property
    def T13(self):
        return 0.5 * (-self.T7 - (self.c - self.a) * self.T1)


@dataclass(frozen=True)
class SectionAerodynamics:
    """Dimensionless Theodorsen operators of a flapped section (module docstring):
    ``M_nc, B_nc, K_nc`` (3, 3), ``l_c, w_0, w_1`` (3,)."""

    M_nc: np.ndarray
    B_nc: np.ndarray
    K_nc: np.ndarray
    l_c: np.ndarray
    w_0: np.ndarray
    w_1: np.ndarray

    @classmethod
    def from_geometry(cls, a: float, c: float) -> "SectionAerodynamics":
        """Theodorsen (1935) Eqs. for P, M_alpha, M_beta with elastic axis ``a`` and
        hinge ``c`` (semichords from mid-chord, -1 <= a <= 1, -1 <= c < 1)."""
        T = TFunctions(float(a), float(c))
        pi = np.pi
        M_nc = np.array([
            [pi, -pi * a, -T.T1],
            [-pi * a, pi * (1 / 8 + a ** 2), -(T.T7 + (c - a) * T.T1)],
            [-T.T1, 2 * T.T13, -T.T3 / pi]])
        B_nc = np.array([
            [0.0, pi, -T.T4],
            [0.0, pi * (0.5 - a), T.T1 - T.T8 - (c - a) * T.T4 + 0.5 * T.T11],
            [0.0, -2 * T.T9 - T.T1 + T.T4 * (a - 0.5), -T.T4 * T.T11 / (2 * pi)]])
        K_nc = np.array([
            [0.0, 0.0, 0.0],
            [0.0, 0.0, T.T4 + T.T10],
            [0.0, 0.0, (T.T5 - T.T4 * T.T10) / pi]])
        l_c = np.array([-2 * pi, 2 * pi * (a + 0.5), -T.T12])
        w_0 = np.array([0.0, 1.0, T.T10 / pi])
        w_1 = np.array([1.0, 0.5 - a, T.T11 / (2 * pi)])
        return cls(M_nc, B_nc, K_nc, l_c, w_0, w_1)

    def dimensionless_gaf(self, k) -> np.ndarray:
        """Qt(ik), (nk, 3, 3), dimensionless (module docstring)."""
        k = np.atleast_1d(np.asarray(k, float))
        p = 1j * k[:, None, None]
        C = theodorsen_function(k)[:, None, None]
        circ = np.einsum("i,j->ij", self.l_c, self.w_0)[None] + \
            p * np.einsum("i,j->ij", self.l_c, self.w_1)[None]
        return -(self.M_nc * p ** 2 + self.B_nc * p + self.K_nc) + C * circ


def section_gaf(k, semichord: float, elastic_axis: float, hinge_position: float,
                span: float = 1.0) -> np.ndarray:
    """Generalized aerodynamic forces Q(ik) (nk, 3, 3) of ``span`` metres of the flapped
    section, SI units, such that F = q Q xi with q = rho U^2/2, xi = (h [m], alpha,
    beta [rad]), F = (force [N], pitch moment, hinge moment [N m]); ``semichord`` b in m,
    ``elastic_axis`` a and ``hinge_position`` c in semichords from mid-chord."""
    b = float(semichord)
    Qt = SectionAerodynamics.from_geometry(elastic_axis, hinge_position).dimensionless_gaf(k)
    T = np.array([1.0 / b, 1.0, 1.0])
    return 2.0 * b ** 2 * span * Qt * T[None, :, None] * T[None, None, :]
