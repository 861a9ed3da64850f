"""The aeroelastic state-space model (Bae, Inman & Lee 2004, Eqs. 14-17; seed paper
item 5) with the hinge moment as its own input channel.

State ``x = [xi', xi, x_a]`` (n modal velocities, n modal displacements, m lag states).
With the minimum-state approximation ``Q(p) = P1 p^2 + P2 p + P3 + D (pI - R)^-1 E p``,
``p = s b/U``::

    Mbar = GM - rho b^2 P1 / 2      Cbar = GC - rho U b P2 / 2
    Kbar = GK0 - rho U^2 P3 / 2     Dbar = rho U^2 D / 2
    Mbar xi'' + Cbar xi' + Kbar xi = Dbar x_a - h^T f(theta),   theta = h xi
    x_a' = (U / b) R x_a + E xi'

so ``x' = A0(U) x + B f(C x)`` with ``A0(U) = A_0 + U A_1 + U^2 A_2`` built once,
``B = [-Mbar^-1 h^T; 0; 0]`` and ``C = [0, h, 0]``. ``GK0`` has no hinge spring: a
linear hinge of stiffness K gives ``A(U, K) = A0(U) + K B C``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Optional

import numpy as np

#: arrays of model.npz (docs/contract.md) that define the model
MODEL_KEYS = ("GM", "GC", "GK0", "hinge_row", "b_ref", "density", "mach",
              "P1", "P2", "P3", "D", "E", "R")


@dataclass(frozen=True, eq=False)
class AeroelasticModel:
    """Immutable state-space aeroelastic model in physical units (SI).

    ``GM, GC, GK0`` (n, n) generalized mass, damping and stiffness without the hinge
    spring; ``hinge_row`` (n,) gives theta = hinge_row . xi; ``P1, P2, P3`` (n, n),
    ``D`` (n, m), ``E`` (m, n), ``R`` (m,) dimensionless lag roots (negative);
    ``b_ref`` m, ``density`` kg/m^3, ``mach``; optionally the tabulated GAF ``k`` (nk,)
    and ``Q`` (nk, n, n) for frequency-domain (p-k) cross-checks.
    """

    GM: np.ndarray
    GC: np.ndarray
    GK0: np.ndarray
    hinge_row: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    P3: np.ndarray
    D: np.ndarray
    E: np.ndarray
    R: np.ndarray
    b_ref: float
    density: float
    mach: float = 0.0
    k: Optional[np.ndarray] = None
    Q: Optional[np.ndarray] = None
    name: str = field(default="model")

    def __post_init__(self):
        n = np.asarray(self.GM).shape[0]
        R = np.asarray(self.R, float)
        if R.ndim == 2:
            R = np.diag(R).copy()
        object.__setattr__(self, "R", R)
        m = R.size
        for nm, shape in (("GM", (n, n)), ("GC", (n, n)), ("GK0", (n, n)), ("P1", (n, n)),
                          ("P2", (n, n)), ("P3", (n, n)), ("D", (n, m)), ("E", (m, n)),
                          ("hinge_row", (n,))):
            a = np.array(getattr(self, nm), float)
            if a.shape != shape:
                raise ValueError(f"{nm} has shape {a.shape}, expected {shape}")
            a.setflags(write=False)
            object.__setattr__(self, nm, a)
        object.__setattr__(self, "b_ref", float(self.b_ref))
        object.__setattr__(self, "density", float(self.density))
        object.__setattr__(self, "mach", float(self.mach))

    # -- sizes ---------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return self.GM.shape[0]

    @property
    def n_lags(self) -> int:
        return self.R.size

    @property
    def n_states(self) -> int:
        return 2 * self.n_modes + self.n_lags

    # -- matrices built once ---------------------------------------------------------
    @cached_property
    def Mbar(self) -> np.ndarray:
        return self.GM - 0.5 * self.density * self.b_ref ** 2 * self.P1

    @cached_property
    def _Mbar_inv(self) -> np.ndarray:
        return np.linalg.inv(self.Mbar)

    @cached_property
    def _speed_polynomial(self):
        n = self.n_modes
        N = self.n_states
        Mi, rho, b = self._Mbar_inv, self.density, self.b_ref
        A0 = np.zeros((N, N))
        A1 = np.zeros((N, N))
        A2 = np.zeros((N, N))
        v, u, a = slice(0, n), slice(n, 2 * n), slice(2 * n, N)
        A0[v, v] = -Mi @ self.GC
        A0[v, u] = -Mi @ self.GK0
        A0[u, v] = np.eye(n)
        A0[a, v] = self.E
        A1[v, v] = 0.5 * rho * b * Mi @ self.P2
        A1[a, a] = np.diag(self.R) / b
        A2[v, u] = 0.5 * rho * Mi @ self.P3
        A2[v, a] = 0.5 * rho * Mi @ self.D
        for M in (A0, A1, A2):
            M.setflags(write=False)
        return A0, A1, A2

    @cached_property
    def B(self) -> np.ndarray:
        """Input vector of the hinge moment f (N m): x' = A0 x + B f."""
        b = np.zeros(self.n_states)
        b[: self.n_modes] = -self._Mbar_inv @ self.hinge_row
        b.setflags(write=False)
        return b

    @cached_property
    def C(self) -> np.ndarray:
        """Output row of the hinge angle: theta = C x."""
        c = np.zeros(self.n_states)
        c[self.n_modes: 2 * self.n_modes] = self.hinge_row
        c.setflags(write=False)
        return c

    def A0(self, speed: float) -> np.ndarray:
        """State matrix at ``speed`` (m/s) without hinge spring."""
        P0, P1, P2 = self._speed_polynomial
        return P0 + speed * P1 + speed ** 2 * P2

    def A0_speed_derivative(self, speed: float) -> np.ndarray:
        """d A0 / d U at ``speed`` (m/s), 1/(s m/s): A0 is a quadratic in U."""
        _, P1, P2 = self._speed_polynomial
        return P1 + 2.0 * speed * P2

    def state_matrix(self, speed: float, stiffness: float) -> np.ndarray:
        """State matrix of the linear hinge ``f = stiffness * theta``: A0(U) + K B C."""
        return self.A0(speed) + stiffness * np.outer(self.B, self.C)

    def generalized_stiffness(self, stiffness: float) -> np.ndarray:
        """GK = GK0 + K h^T h (N m/rad hinge spring added)."""
        return self.GK0 + stiffness * np.outer(self.hinge_row, self.hinge_row)

    def rhs(self, x, speed: float, hinge) -> np.ndarray:
        """dx/dt of the nonlinear model for a hinge law ``hinge`` (callable f(theta))."""
        x = np.asarray(x, float)
        return self.A0(speed) @ x + self.B * hinge(self.C @ x)

    # -- CasADi ------------------------------------------------------------------------
    def casadi_rhs(self):
        """CasADi Function ``rhs(x, U, K, delta, a) -> x'`` of the bilinear free-play
        hinge (speed, hinge stiffness, free-play and stiffness ratio are parameters)."""
        import casadi as ca

        from ..nonlinear.hinge import FreeplayBilinear
        N = self.n_states
        x = ca.SX.sym("x", N)
        U, K, d, a = (ca.SX.sym(s) for s in ("U", "K", "delta", "a"))
        P0, P1, P2 = (ca.DM(M) for M in self._speed_polynomial)
        theta = ca.mtimes(ca.DM(self.C).T, x)
        f = FreeplayBilinear.symbolic_moment(theta, K, d, a)
        xdot = ca.mtimes(P0 + U * P1 + U ** 2 * P2, x) + ca.DM(self.B) * f
        return ca.Function("rhs", [x, U, K, d, a], [xdot],
                           ["x", "U", "K", "delta", "a"], ["xdot"])

    # -- initial conditions --------------------------------------------------------------
    def flap_initial_state(self, theta0: float, mode: Optional[int] = None) -> np.ndarray:
        """State with the modal coordinate of the rigid-flap mode (default: the mode with
        the largest |hinge_row| entry) displaced so that theta = theta0 (the study's
        initial condition); all else zero."""
        i = int(np.argmax(np.abs(self.hinge_row))) if mode is None else mode
        x = np.zeros(self.n_states)
        x[self.n_modes + i] = theta0 / self.hinge_row[i]
        return x

    # -- frequency domain ------------------------------------------------------------------
    def rfa_Q(self, p):
        """Q(p) of the rational approximation at dimensionless p = s b / U (array ok)."""
        from ..rfa.model import rational_gaf
        return rational_gaf(p, self.P1, self.P2, self.P3, self.D, self.E, self.R)

    # -- files -------------------------------------------------------------------------------
    def to_arrays(self) -> dict:
        d = {k: np.asarray(getattr(self, k)) for k in MODEL_KEYS}
        if self.k is not None:
            d["k"] = np.asarray(self.k)
            d["Q"] = np.asarray(self.Q)
        return d

    @classmethod
    def from_arrays(cls, arrays, name: str = "model") -> "AeroelasticModel":
        missing = [k for k in MODEL_KEYS if k not in arrays]
        if missing:
            raise KeyError(f"model arrays lack {missing}")
        kw = {k: (float(arrays[k]) if np.ndim(arrays[k]) == 0 else np.asarray(arrays[k]))
              for k in MODEL_KEYS}
        if "k" in arrays and "Q" in arrays:
            kw["k"] = np.asarray(arrays["k"])
            kw["Q"] = np.asarray(arrays["Q"])
        return cls(name=name, **kw)

    @classmethod
    def from_npz(cls, path) -> "AeroelasticModel":
        with np.load(Path(path)) as z:
            return cls.from_arrays({k: z[k] for k in z.files}, name=Path(path).stem)
