"""The nonlinear model as a continuous piecewise-affine system.

For a hinge law that is linear on each region (``f = s_i theta + o_i``), the model
``x' = A0 x + B f(C x)`` is, on region i, the linear system
``x' = (A0 + s_i B C) x + o_i B``. Between the switching times where theta = C x crosses
a breakpoint the solution is exact via matrix exponentials; because f is continuous the
saltation matrix at a switch is the identity and the monodromy matrix is a product of
the regions' matrix exponentials.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np


@dataclass(frozen=True, eq=False)
class PiecewiseAffineSystem:
    """``x' = A[i] x + c[i]`` on region i, the region set by theta = C x against the
    ``breakpoints`` (sorted); built by :func:`piecewise_system`."""

    A: Tuple[np.ndarray, ...]
    c: Tuple[np.ndarray, ...]
    C: np.ndarray
    breakpoints: Tuple[float, ...]

    @property
    def n_states(self) -> int:
        return self.C.size

    def region(self, x) -> int:
        return int(np.searchsorted(np.asarray(self.breakpoints), float(self.C @ x), side="left"))

    def rhs(self, x):
        i = self.region(x)
        return self.A[i] @ x + self.c[i]


def piecewise_system(model, speed: float, hinge) -> PiecewiseAffineSystem:
    """The piecewise-affine form of ``model`` at ``speed`` with hinge law ``hinge``
    (a :class:`~lco_continuation.nonlinear.hinge.PiecewiseLinearHinge`)."""
    A0 = model.A0(speed)
    BC = np.outer(model.B, model.C)
    A = tuple(A0 + s * BC for s in hinge.slopes)
    c = tuple(o * model.B for o in hinge.offsets)
    return PiecewiseAffineSystem(A=A, c=c, C=np.asarray(model.C), breakpoints=tuple(hinge.breakpoints))


@dataclass(frozen=True, eq=False)
class PiecewiseFamily:
    """The piecewise-affine systems of ``model`` with ``hinge`` along one scalar
    ``parameter``: the speed (m/s; the hinge fixed) or a parameter of the hinge law
    (``hinge.parameter_names``; the model at the fixed ``speed``). :meth:`at` gives the
    system, :meth:`derivative` the derivatives of its matrices, affine terms and
    breakpoints in the parameter (d A0 / d U from the model's quadratic in U; the law's
    pieces by complex step, exact for their affine dependence on the parameters)."""

    model: object
    hinge: object
    parameter: str = "speed"
    speed: float = float("nan")

    def hinge_at(self, value: float):
        if self.parameter == "speed":
            return self.hinge
        return self.hinge.with_parameters(**{self.parameter: float(value)})

    def speed_at(self, value: float) -> float:
        return float(value) if self.parameter == "speed" else float(self.speed)

    def at(self, value: float) -> PiecewiseAffineSystem:
        """The system at the parameter ``value`` (physical units)."""
        return piecewise_system(self.model, self.speed_at(value), self.hinge_at(value))

    def derivative(self, value: float):
        """``(dA, dc, dbreakpoints)``: per region d A_i / dp (N, N) and d c_i / dp (N,),
        and d b_j / dp, at ``value``."""
        N = self.model.n_states
        BC = np.outer(self.model.B, self.model.C)
        if self.parameter == "speed":
            dA0 = self.model.A0_speed_derivative(float(value))
            R = len(self.hinge.slopes)
            return (tuple(dA0 for _ in range(R)), tuple(np.zeros(N) for _ in range(R)),
                    np.zeros(len(self.hinge.breakpoints)))
        h = 1e-20 * max(abs(float(value)), 1.0)
        par = dict(self.hinge.parameters)
        par[self.parameter] = float(value) + 1j * h
        bp, sl, of = self.hinge.symbolic_pieces(**par)
        dbp = np.array([np.imag(b) / h for b in bp], float)
        dA = tuple((np.imag(s) / h) * BC for s in sl)
        dc = tuple((np.imag(o) / h) * np.asarray(self.model.B, float) for o in of)
        return dA, dc, dbp
