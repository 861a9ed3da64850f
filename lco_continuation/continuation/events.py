"""Test functions along a branch. A special point lies where a test function changes
sign between two consecutive points; it is then located by bisection along the
arclength (Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., sec. 10.2)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np


@dataclass(frozen=True)
class PointView:
    """What a test function sees at one point: unknowns ``u``, parameter ``p``, unit
    ``tangent`` (n + 1), ``jacobian`` (n, n + 1) and the ``monitor`` values."""

    u: np.ndarray
    p: float
    tangent: np.ndarray
    jacobian: np.ndarray
    monitor: dict


@dataclass(frozen=True)
class Event:
    """A user test function ``test(point: PointView) -> float``; a sign change between
    consecutive points is a special point of type ``name`` (or of the type that
    ``classify(before, after) -> str | None`` returns from the two bracketing
    :class:`PointView`; None discards the crossing). A test value that is not finite
    (e.g. the monitor failed) never triggers the event. ``tol``: the event's location
    tolerance relative to the step (None: the options' ``event_tol``); ``value_tol``:
    the location also ends at a point where ``|test| <= value_tol`` (a test whose
    values near its zero are at the level of the corrector's tolerance cannot locate
    it closer in the arclength). ``classify_located(point) -> str | None``: the type
    from the located point itself, used instead of ``classify``'s where the location
    converged and it returns one (the step's two ends can disagree with what happens
    at the zero when something else changes within the same step)."""

    name: str
    test: Callable[[PointView], float]
    classify: Optional[Callable[[PointView, PointView], Optional[str]]] = None
    tol: Optional[float] = None
    value_tol: float = 0.0
    classify_located: Optional[Callable[[PointView], Optional[str]]] = None


def fold_test(point: PointView) -> float:
    """Parameter component of the oriented tangent: zero at a fold (limit point)."""
    return float(point.tangent[-1])


def branch_point_test(point: PointView) -> float:
    """det [J; tangent^T] / ||[J; tangent^T]||_F^(n+1) (smooth, and bounded by 1 in
    magnitude by Hadamard's inequality): changes sign at a simple branch point and not
    at a fold (Keller 1977; Kuznetsov sec. 10.2.2)."""
    Jb = np.vstack([point.jacobian, point.tangent[None, :]])
    sign, logdet = np.linalg.slogdet(Jb)
    if sign == 0:
        return 0.0
    return float(sign * np.exp(logdet - Jb.shape[0] * np.log(np.linalg.norm(Jb))))


FOLD = Event("fold", fold_test)
BRANCH_POINT = Event("branch_point", branch_point_test)
