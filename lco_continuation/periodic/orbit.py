"""The record of an exact periodic orbit."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(frozen=True, eq=False)
class PeriodicOrbit:
    """``state0`` (N,) at phase zero, ``period`` (s), ``multipliers`` (N,) complex with
    the trivial one first, ``max_modulus`` of the others, ``stable`` (max_modulus < 1),
    ``theta_peak`` (rad, max |theta| over the orbit), ``theta_range`` (min, max),
    ``converged``, the final relative ``residual`` |phi_T(x0) - x0| / |x0|, Newton
    ``iterations`` and, if not converged, the ``reason``; ``method`` "flow"
    (:func:`shoot`) or "switching" (the switching-time problem) and
    the ``monodromy`` matrix at ``state0``; ``parameter_value``: the continuation
    parameter (physical units) where :func:`exact_orbit` had to free it, else None;
    ``sequence`` = (state at the first switch, segment durations, regions, breakpoint
    index of each switch) of a switching-time orbit (a seed for the next point);
    ``half_multipliers``: for a mirror-symmetric orbit solved on its half period, the
    eigenvalues nu of the half-period product P (the multipliers are nu^2; the trivial
    one is nu = -1): a real multiplier through +1 with nu = +1 breaks the symmetry
    (pitchfork to a pair of asymmetric orbits), with nu = -1 it is a fold of symmetric
    orbits."""

    state0: np.ndarray
    period: float
    multipliers: np.ndarray
    max_modulus: float
    stable: bool
    theta_peak: float
    theta_range: tuple
    converged: bool
    residual: float
    iterations: int
    reason: str = ""
    method: str = "flow"
    monodromy: Optional[np.ndarray] = None
    parameter_value: Optional[float] = None
    sequence: Optional[tuple] = None
    half_multipliers: Optional[np.ndarray] = None
