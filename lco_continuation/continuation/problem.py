"""The continuation problem: a residual and its Jacobian in the unknowns and the
parameter, nothing else (the algorithm never knows what they mean)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np


@dataclass(frozen=True)
class ContinuationProblem:
    """``residual(u, p) -> (n,)`` and ``jacobian(u, p) -> (n, n + 1)`` (the last column
    is dF/dp) of ``F(u, p) = 0``, ``u`` in R^n, ``p`` a scalar. Arclength is measured in
    the Euclidean norm of ``(u, p)``: scale the unknowns so that unit changes are
    comparable (the harmonic-balance problem does). ``name`` labels the parameter.

    ``residual_and_jacobian(u, p) -> (F, J)``, if given, is used where both are needed
    (one call instead of two). ``parameter_scale`` converts p to the
    physical parameter in the branch's end reasons. ``inadmissible(u, p) -> str``, if
    given, is asked at every converged correction: a non-empty answer (why the point
    is not a solution of the problem meant, though F vanishes there) makes the
    correction fail, as if Newton had not converged (a step is then retried shorter)."""

    residual: Callable[[np.ndarray, float], np.ndarray]
    jacobian: Callable[[np.ndarray, float], np.ndarray]
    n_unknowns: int
    parameter_name: str = "p"
    residual_and_jacobian: Optional[Callable] = None
    parameter_scale: float = 1.0
    inadmissible: Optional[Callable[[np.ndarray, float], str]] = None

    def display(self, p) -> str:
        """The parameter in its physical units for messages (``p * parameter_scale``)."""
        return f"{self.parameter_name} = {float(p) * self.parameter_scale:.6g}"

    def evaluate(self, u, p):
        """(F, J) at (u, p)."""
        if self.residual_and_jacobian is not None:
            F, J = self.residual_and_jacobian(u, p)
        else:
            F, J = self.residual(u, p), self.jacobian(u, p)
        return np.asarray(F, float).reshape(-1), np.asarray(J, float)
