"""Immutable settings of the pseudo-arclength algorithm."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional


@dataclass(frozen=True)
class ContinuationOptions:
    """Settings of :func:`~lco_continuation.continuation.continuation`.

    Steps ``ds`` are arclengths in the problem's (scaled) unknowns and parameter.

    - ``ds`` initial step, ``ds_min`` / ``ds_max`` its bounds; the step shrinks by
      ``shrink`` after a failed step and is scaled by ``sqrt(newton_target / iterations)``
      (at most ``grow``) after a good one.
    - ``max_points`` points at most (the branch is then *stopped*).
    - ``p_min`` / ``p_max``: the branch is *completed* when p leaves this range.
    - ``newton_tol`` on the residual's infinity norm, ``step_tol`` on the Newton update
      (relative), ``newton_max_iter`` iterations at most per corrector; from the fourth
      iteration on, a residual above ``newton_contraction`` times the previous one ends
      the corrector (the step is then retried shorter). With ``solve_round_off`` a
      step below the round-off uncertainty of its linear solve, 10 eps cond (1 + |z|),
      also counts as stalled, the point then accepted within 100 ``newton_tol`` (for a
      residual whose round-off floor lies above ``newton_tol`` and whose matrix's
      condition number measures the noise of the solve: a well-scaled system). With
      ``noise_floor`` a corrector whose residual, from its third iteration on, lies
      within 100 ``newton_tol`` but not within ``newton_tol`` is accepted where that
      residual is within three times the residual's computational noise at the point
      (:func:`~.algorithm.residual_noise`): a residual evaluated with an error above
      ``newton_tol`` (a closed form through ill-conditioned eigenvectors) wanders at that
      error and never meets the tolerance.
    - ``max_angle`` (rad): a step whose tangent turns by more is rejected and retried
      shorter (keeps the predictor from jumping to another branch); so is a step whose
      corrector moves the point farther than ``max_correction`` times the step from the
      predictor (it has converged to another branch).
    - ``detect_folds`` / ``detect_branch_points``: the built-in test functions (the
      parameter component of the tangent; the sign of det [J; tangent^T]).
    - ``locate_events``: locate the zero of a test function along the arclength
      (``event_tol`` relative to the step, ``event_max_iter`` iterations of Brent's
      method); a test function whose value does not shrink with its bracket (a jump, not
      a zero) is reported not located. ``branch_point_tol`` and ``fold_tol``: the branch
      points' and the folds' own location tolerances (None: ``event_tol``).
    - ``closed_loop_tol``: a branch whose step (the chord between two successive points)
      passes within this distance of its first point, after ``closed_loop_min_points``
      points, is *completed* as a closed loop (an isola); continued both ways, it is not
      continued the other way from its start.
    - ``hold_parameter``: where the tangent's parameter component is at least this in
      magnitude (None: never), the corrector holds p at its predicted value instead of
      correcting on the arclength hyperplane: a local parameterization by p (PITCON
      fixes the tangent's leading component; Rheinboldt & Burkardt, ACM TOMS 9, 1983).
      The curve then crosses p = const at an angle of at least arcsin of the threshold,
      and what the problem computes from p alone (e.g. an eigendecomposition) is
      computed once per step instead of at every iterate.
    """

    ds: float = 0.05
    ds_min: float = 1e-6
    ds_max: float = 0.5
    shrink: float = 0.5
    grow: float = 1.6
    max_points: int = 400
    p_min: float = -float("inf")
    p_max: float = float("inf")
    newton_tol: float = 1e-10
    step_tol: float = 1e-10
    newton_max_iter: int = 12
    newton_contraction: float = 1e3
    solve_round_off: bool = False
    noise_floor: bool = False
    newton_target: int = 3
    max_angle: float = 0.35
    max_correction: float = 1.0
    detect_folds: bool = True
    detect_branch_points: bool = True
    locate_events: bool = True
    event_tol: float = 1e-6
    event_max_iter: int = 40
    branch_point_tol: Optional[float] = None
    fold_tol: Optional[float] = None
    closed_loop_tol: Optional[float] = None
    closed_loop_min_points: int = 10
    hold_parameter: Optional[float] = None

    def __post_init__(self):
        if not 0 < self.ds_min <= self.ds <= self.ds_max:
            raise ValueError("need 0 < ds_min <= ds <= ds_max")
        if not 0 < self.shrink < 1 or self.grow < 1:
            raise ValueError("need 0 < shrink < 1 <= grow")
        if self.max_points < 2:
            raise ValueError("max_points must be at least 2")
        if not self.p_min < self.p_max:
            raise ValueError("need p_min < p_max")
        if self.hold_parameter is not None and not 0 < self.hold_parameter <= 1:
            raise ValueError("need 0 < hold_parameter <= 1")

    def with_(self, **changes) -> "ContinuationOptions":
        """A copy with some settings changed."""
        return replace(self, **changes)
