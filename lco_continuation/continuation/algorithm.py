"""Pseudo-arclength continuation (Keller 1977; Allgower & Georg, Introduction to
Numerical Continuation Methods, 2003, ch. 2-6): tangent predictor, Newton corrector on
the arclength hyperplane, adaptive step, special points on test functions located by
Brent's method along the step, and a recorded reason wherever a branch ends."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Callable, Iterable, Optional, Tuple

import numpy as np

from .branch import Branch, End, SpecialPoint, join
from .events import BRANCH_POINT, FOLD, Event, PointView
from .options import ContinuationOptions
from .problem import ContinuationProblem


@dataclass(frozen=True)
class Stop:
    """A stop rule's verdict: the branch ends at the point it was given, with
    ``reason``; ``completed`` (the branch reached an end of its own rather than
    trouble); ``kind``, any value the caller uses to tell its ends apart (kept on the
    branch as ``stop_kinds``); ``locate``: the names of the events located in the last
    step (None: all; a point beyond the problem's domain, e.g., makes only the event
    that marks the domain's edge meaningful there)."""

    reason: str
    completed: bool = False
    kind: object = None
    locate: Optional[Tuple[str, ...]] = None


#: a stop rule: ``stop(point) -> None`` to go on, else a :class:`Stop`, or the tuple
#: ``(reason, completed)`` or ``(reason, completed, kind)``
StopRule = Callable[[PointView], Optional[object]]


def _verdict(v) -> Optional[Stop]:
    if v is None or isinstance(v, Stop):
        return v
    return Stop(str(v[0]), bool(v[1]), v[2] if len(v) > 2 else None)


class _Corrected:
    __slots__ = ("z", "F", "J", "iterations", "ok", "resnorm", "tangent", "monitor", "why")

    def __init__(self, z, F, J, iterations, ok, resnorm, why=""):
        self.z, self.F, self.J = z, F, J
        self.iterations, self.ok, self.resnorm = iterations, ok, resnorm
        self.tangent = None
        self.monitor = {}
        self.why = why

    def view(self, n):
        return PointView(self.z[:n], float(self.z[n]), self.tangent, self.J, self.monitor)


def _newton(problem, z, opts, bordered: Optional[Tuple[np.ndarray, np.ndarray]], predicted: bool = False):
    """Newton on F(z) = 0 with, if ``bordered = (t, z_pred)``, the hyperplane equation
    t . (z - z_pred) = 0 (pseudo-arclength), else with p fixed (``predicted``: z is a
    predictor, accepted as it is where its residual already meets the tolerance); a
    converged point the problem finds inadmissible is a failed correction (its reason
    in ``why``)."""
    c = _newton_iterations(problem, z, opts, bordered, predicted)
    if c.ok and problem.inadmissible is not None:
        n = problem.n_unknowns
        why = problem.inadmissible(c.z[:n], float(c.z[n]))
        if why:
            c.ok, c.why = False, str(why)
    return c


def _newton_iterations(problem, z, opts, bordered, predicted=False):
    n = problem.n_unknowns
    z = np.array(z, float)
    resnorm = np.inf
    stalled = noise = None
    for it in range(1, opts.newton_max_iter + 1):
        try:
            F, J = problem.evaluate(z[:n], z[n])
        except (ArithmeticError, ValueError, np.linalg.LinAlgError):
            return _Corrected(z, np.full(n, np.nan), np.full((n, n + 1), np.nan), it, False, np.inf)
        if not (np.all(np.isfinite(F)) and np.all(np.isfinite(J))):
            return _Corrected(z, F, J, it, False, np.inf)
        resnorm_new = float(np.max(np.abs(F))) if F.size else 0.0
        if it > 3 and resnorm_new > opts.newton_contraction * max(resnorm, opts.newton_tol):
            # not converging (Newton from a good predictor contracts quadratically)
            return _Corrected(z, F, J, it, False, resnorm_new)
        resnorm = resnorm_new
        if resnorm <= opts.newton_tol and (it > 1 or bordered is not None or predicted):
            # converged at this evaluation: F and J belong to z (no step, no re-evaluation;
            # the hyperplane equation holds exactly after any Newton step)
            return _Corrected(z, F, J, it, True, resnorm)
        if opts.noise_floor and it >= 3 and resnorm <= 100.0 * opts.newton_tol and noise is None:
            noise = residual_noise(problem, z, F)
            if resnorm <= 3.0 * noise:
                return _Corrected(z, F, J, it, True, resnorm)
        if stalled is not None:
            ok = bool(np.all(np.isfinite(J))) and resnorm <= min(_stalled_tolerance(J, z, bordered, opts), stalled)
            return _Corrected(z, F, J, it, ok, resnorm)
        try:
            if bordered is None:
                dz = np.zeros(n + 1)
                dz[:n] = np.linalg.solve(J[:, :n], -F)
            else:
                t, zp = bordered
                A = np.vstack([J, t[None, :]])
                dz = np.linalg.solve(A, -np.concatenate([F, [t @ (z - zp)]]))
        except np.linalg.LinAlgError:
            return _Corrected(z, F, J, it, False, resnorm)
        if not np.all(np.isfinite(dz)):          # a singular system solved to inf or NaN
            return _Corrected(z, F, J, it, False, resnorm)
        z = z + dz
        stalled = _stalled(dz, z, J if bordered is None else A, bordered is None, opts)
    try:
        F, J = problem.evaluate(z[:n], z[n])
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        return _Corrected(z, np.full(n, np.nan), np.full((n, n + 1), np.nan), opts.newton_max_iter,
                          False, np.inf)
    resnorm = float(np.max(np.abs(F))) if F.size else 0.0
    ok = bool(np.all(np.isfinite(J))) and resnorm <= opts.newton_tol
    return _Corrected(z, F, J, opts.newton_max_iter, ok, resnorm)


def residual_noise(problem, z, F, samples: int = 3) -> float:
    """The computational noise of the residual at ``z`` (where it is ``F``): the largest
    change of any of its entries over ``samples`` evaluations at ``z`` moved by one to
    three ulps per unknown, with signs at random (fixed seed: reproducible). A
    smooth residual changes by about |J| eps |z| there; one evaluated through an
    ill-conditioned closed form by much more (the difference estimates of Hamming and of
    More & Wild, SIAM J. Sci. Comput. 33, 2011, on the smallest scale)."""
    n = problem.n_unknowns
    rng = np.random.default_rng(0)
    eps = np.finfo(float).eps
    dev = 0.0
    for _ in range(samples):
        dz = z * eps * rng.integers(1, 4, z.size) * rng.choice((-1.0, 1.0), z.size)
        try:
            F1, _ = problem.evaluate((z + dz)[:n], (z + dz)[n])
        except (ArithmeticError, ValueError, np.linalg.LinAlgError):
            continue
        if np.all(np.isfinite(F1)):
            dev = max(dev, float(np.max(np.abs(F1 - F))))
    return dev


def _stalled(dz, z, A, square_part: bool, opts) -> Optional[float]:
    """Whether a Newton step ``dz`` has shrunk to what the arithmetic allows, as the cap
    on the residual then accepted besides the round-off floor: inf below ``step_tol``
    (1 + |z|); with ``opts.solve_round_off``, 100 ``newton_tol`` below the round-off
    uncertainty of the step's linear solve, 10 eps cond(A) (1 + |z|) (max norms; A the
    corrector's matrix, its square part without the parameter column when
    ``square_part``: such steps still move the point by that much); None otherwise.
    Near a residual's round-off floor Newton's steps wander at that size without ever
    reaching a fixed ``step_tol``; cond is computed only for steps within 1e3 step_tol
    of it."""
    step, scale = float(np.max(np.abs(dz))), 1.0 + float(np.max(np.abs(z)))
    if step <= opts.step_tol * scale:
        return np.inf
    if not opts.solve_round_off or step > 1e3 * opts.step_tol * scale:
        return None
    cond = np.linalg.cond(A[:, :A.shape[0]] if square_part else A)
    at_solve = np.isfinite(cond) and cond <= 1e10 and step <= 10.0 * np.finfo(float).eps * cond * scale
    return 100.0 * opts.newton_tol if at_solve else None


def _stalled_tolerance(J, z, bordered, opts) -> float:
    """The residual accepted where the Newton steps have shrunk to ``step_tol``: at least
    max(newton_tol, 1e3 step_tol), and for a numerically solvable system (condition
    number of the corrector's matrix below 1e10) its round-off floor eps cond |J| (1 + |z|)
    (max norms): the residual of a point known to machine precision, which a residual
    that strongly amplifies its unknowns can leave far above an absolute tolerance."""
    base = max(opts.newton_tol, 1e3 * opts.step_tol)
    n = J.shape[0]
    A = J[:, :n] if bordered is None else np.vstack([J, bordered[0][None, :]])
    cond = np.linalg.cond(A)
    if not np.isfinite(cond) or cond > 1e10:
        return base
    return max(base, float(np.finfo(float).eps * cond * np.abs(J).max() * (1.0 + np.abs(z).max())))


def _tangent(J, guess):
    """Unit null vector of J (n, n + 1), oriented along ``guess``."""
    A = np.vstack([J, guess[None, :]])
    rhs = np.zeros(J.shape[0] + 1)
    rhs[-1] = 1.0
    try:
        t = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        t = np.linalg.svd(J)[2][-1]
    t /= np.linalg.norm(t)
    return t if t @ guess >= 0 else -t


def _start(problem, z0, opts, constraint):
    if constraint is None:
        return _newton(problem, z0, opts, None)
    c = np.asarray(constraint, float)
    norm = float(np.linalg.norm(c))
    if not (np.isfinite(norm) and norm > 0):
        raise ValueError("correct: the constraint must be a finite nonzero vector")
    return _newton(problem, z0, opts, (c / norm, z0))


def correct(problem: ContinuationProblem, u0, p0, options: ContinuationOptions = ContinuationOptions(),
            constraint=None):
    """Newton correction of ``(u0, p0)``: at fixed parameter ``p0``, or, with
    ``constraint`` (n + 1), on the hyperplane through (u0, p0) normal to it (e.g. a unit
    vector on one unknown: that unknown held, p free). Returns ``(u, p, ok, residual
    norm, iterations)``."""
    c = _start(problem, np.append(np.asarray(u0, float), p0), options, constraint)
    return c.z[:-1], float(c.z[-1]), c.ok, c.resnorm, c.iterations


def continuation(problem: ContinuationProblem, u0, p0: float,
                 options: ContinuationOptions = ContinuationOptions(), *, direction: int = 1,
                 tangent0=None, monitor: Optional[Callable] = None, events: Iterable[Event] = (),
                 stop: Optional[StopRule] = None, start_constraint=None) -> Branch:
    """Trace the solution curve of ``problem`` through ``(u0, p0)``.

    ``u0`` is first corrected at fixed ``p0`` (or on the hyperplane normal to
    ``start_constraint``, see :func:`correct`). The first step goes along ``tangent0``
    (n + 1) if given, else towards increasing p for ``direction = +1`` (decreasing for
    -1). ``monitor(u, p) -> Mapping`` of numbers/arrays is evaluated at every accepted (and
    every located) point and stored per point (its values may be computed lazily, on
    first access: at the trial points of an event's bisection only what the test
    functions read is used); ``events`` are user test functions (they
    may read the monitor values); ``stop`` ends the branch with a reason. Never raises on
    numerical trouble: the branch ends, with the reason recorded."""
    opts = options
    n = problem.n_unknowns
    with_monitor = _monitored(monitor, n)
    start = _start(problem, np.append(np.asarray(u0, float), float(p0)), opts, start_constraint)
    if not start.ok:
        # still report the (failed) start so the caller sees the residual
        start.tangent = np.zeros(n + 1)
        start.tangent[-1] = 1.0
        return _branch(problem, opts, [start], (), False,
                       f"the starting point did not converge (residual {start.resnorm:.3g} "
                       f"after {start.iterations} Newton iterations)", End.START_FAILED)
    start.tangent = _tangent(start.J, _first_direction(n, direction, tangent0))
    with_monitor(start)
    return _march(problem, opts, start, _all_events(opts, events), stop, with_monitor)


def _monitored(monitor: Optional[Callable], n: int) -> Callable:
    """The function that stores ``monitor``'s values on a point (none without one)."""
    def with_monitor(c):
        if monitor is not None:
            m = monitor(c.z[:n], float(c.z[n]))
            c.monitor = m if isinstance(m, Mapping) else dict(m)
        return c
    return with_monitor


def _march(problem, opts, start, evs, stop, with_monitor) -> Branch:
    """The predictor-corrector steps from the corrected ``start`` until an end: the point
    limit, a step-size collapse, the parameter range, the ``stop`` rule or a closed loop;
    the events ``evs`` tested and located on every accepted step."""
    n = problem.n_unknowns
    points, sps, ds, last_fail = [start], [], opts.ds, None
    tests_prev = [_safe_test(e, start.view(n)) for e in evs]
    located_point, locate = _locators(problem, opts, with_monitor)

    def finish(completed, reason, end, stop_kinds=()):
        return _branch(problem, opts, points, sps, completed, reason, end, stop_kinds)

    while True:
        a = points[-1]
        if len(points) >= opts.max_points:
            return finish(False, f"maximum number of points ({opts.max_points}) reached "
                          f"at {problem.display(a.z[n])}", End.MAX_POINTS)
        b, fail = _step(problem, a, ds, opts)
        if fail:
            last_fail = fail
            ds *= opts.shrink
            if ds < opts.ds_min:
                return finish(False, f"step-size collapse at {problem.display(a.z[n])} "
                              f"(ds < {opts.ds_min:g}; last failure: {last_fail})", End.STEP_COLLAPSE)
            continue
        with_monitor(b)
        bound = _bound_crossed(b.z[n], opts)
        if bound is not None:
            # parameter range: locate the boundary and end there
            end = _on_bound(problem, a, b, bound, opts, with_monitor)
            _events_between(evs, a, end, tests_prev, n, opts, locate, ds_hint=None, sps=sps,
                            idx=len(points) - 1, located_point=located_point)
            points.append(end)
            return finish(True, f"left the parameter range at {problem.display(end.z[n])}", End.PARAMETER_RANGE)
        verdict = _verdict(stop(b.view(n))) if stop is not None else None
        tests_prev = _events_between(evs, a, b, tests_prev, n, opts, locate, ds_hint=ds, sps=sps,
                                     idx=len(points) - 1, located_point=located_point,
                                     only=None if verdict is None else verdict.locate)
        points.append(b)
        if verdict is not None:
            return finish(verdict.completed, verdict.reason, End.STOP_RULE,
                          () if verdict.kind is None else (verdict.kind,))
        if _closes_loop(points, opts):
            return finish(True, "closed loop: returned to the first point", End.CLOSED_LOOP)
        ds = _next_step(ds, b.iterations, opts)


def _closes_loop(points, opts) -> bool:
    """Has the last step (the chord between the last two points) passed within
    ``opts.closed_loop_tol`` of the first point, after ``closed_loop_min_points``? The
    chord, not the last point: a loop traced with steps of length ds passes its start
    between two points, up to ds / 2 from either, while the chord of a step whose
    turning angle is bounded lies within a small fraction of ds of the curve."""
    if opts.closed_loop_tol is None or len(points) <= opts.closed_loop_min_points:
        return False
    a, b, z0 = points[-2].z, points[-1].z, points[0].z
    d = b - a
    t = float(np.clip(np.dot(z0 - a, d) / max(float(np.dot(d, d)), 1e-300), 0.0, 1.0))
    return bool(np.linalg.norm(a + t * d - z0) < opts.closed_loop_tol)


def _bound_crossed(p: float, opts) -> Optional[float]:
    """The end of the parameter range that ``p`` lies beyond, or None."""
    return opts.p_max if p > opts.p_max else (opts.p_min if p < opts.p_min else None)


def _first_direction(n: int, direction: int, tangent0) -> np.ndarray:
    """The guess of the first tangent: ``tangent0`` if given, else along +p or -p."""
    if tangent0 is not None:
        return np.asarray(tangent0, float)
    guess = np.zeros(n + 1)
    guess[-1] = 1.0 if direction >= 0 else -1.0
    return guess


def _next_step(ds: float, iterations: int, opts: ContinuationOptions) -> float:
    """The step after an accepted one that took ``iterations`` Newton iterations: scaled
    by sqrt(newton_target / iterations) within [shrink, grow], within [ds_min, ds_max]."""
    factor = np.clip(np.sqrt(opts.newton_target / max(iterations, 1)), opts.shrink, opts.grow)
    return float(np.clip(ds * factor, opts.ds_min, opts.ds_max))


def _locators(problem, opts, with_monitor):
    """``located_point(a, sigma)``: the corrected point at arclength sigma from point a
    along its tangent; ``locate(a, ds_ab, test_fn, ga, gb, rel_tol, value_tol)``: the
    zero of ``test_fn`` along the step from a (:func:`_root_along`)."""
    n = problem.n_unknowns

    def located_point(a, sigma):
        zp = a.z + sigma * a.tangent
        c = _newton(problem, zp, opts, (a.tangent, zp))
        if c.ok:
            c.tangent = _tangent(c.J, a.tangent)
        return c

    def locate(a, ds_ab, test_fn, ga, gb, rel_tol=None, value_tol=0.0):
        def corrected(sig):
            c = located_point(a, sig)
            if c.ok:
                with_monitor(c)
            return c
        tol = (opts.event_tol if rel_tol is None else rel_tol) * max(ds_ab, 1e-300)
        return _root_along(corrected, lambda c: _safe_test_fn(test_fn, c.view(n)), ds_ab, ga, gb, tol,
                           opts.event_max_iter, value_tol)
    return located_point, locate


def _all_events(opts: ContinuationOptions, events) -> list:
    """The options' fold and branch-point events (with their tolerances), then the
    user's ``events``."""
    evs = []
    if opts.detect_folds:
        evs.append(FOLD if opts.fold_tol is None else replace(FOLD, tol=opts.fold_tol))
    if opts.detect_branch_points:
        evs.append(BRANCH_POINT if opts.branch_point_tol is None
                   else replace(BRANCH_POINT, tol=opts.branch_point_tol))
    return evs + list(events)


def _branch(problem, opts, points, sps, completed, reason, end, stop_kinds=()) -> Branch:
    """The :class:`Branch` of the accepted ``points`` (the monitor keys all of them have)."""
    n = problem.n_unknowns
    Z = np.array([c.z for c in points])
    T = np.array([c.tangent for c in points])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(Z, axis=0), axis=1))])
    keys = set(points[0].monitor) if points else set()
    for c in points:
        keys &= set(c.monitor)
    mon = {k: np.array([c.monitor[k] for c in points]) for k in sorted(keys)}
    return Branch(Z[:, :n], Z[:, n], T, s, np.array([c.iterations for c in points]),
                  np.array([c.resnorm for c in points]), mon, sps, opts, completed,
                  reason, problem.parameter_name, end, stop_kinds)


def _step(problem, a, ds: float, opts):
    """The predictor-corrector step of length ``ds`` from point ``a``: ``(point, "")``,
    or ``(point, why it is rejected)`` (Newton failed, the tangent turned by more than
    ``max_angle``, the corrector moved farther than ``max_correction`` steps). Corrected
    at the predicted p where ``hold_parameter`` says so, and on the arclength
    hyperplane where that is not so or the held step is rejected (where the curve turns
    within the step, p = const can cut it far from the predictor)."""
    zp = a.z + ds * a.tangent
    if opts.hold_parameter is not None and abs(a.tangent[-1]) >= opts.hold_parameter:
        b, fail = _checked_step(a, _newton(problem, zp, opts, None, predicted=True), zp, ds, opts)
        if not fail:
            return b, fail
    return _checked_step(a, _newton(problem, zp, opts, (a.tangent, zp)), zp, ds, opts)


def _checked_step(a, b, zp, ds: float, opts):
    """The corrected point ``b`` of the step from ``a`` (predictor ``zp``) with why it
    is rejected ("" if it is not)."""
    if not b.ok:
        return b, (f"inadmissible point ({b.why})" if b.why else
                   f"Newton residual {b.resnorm:.3g} after {b.iterations} iterations")
    b.tangent = _tangent(b.J, a.tangent)
    if np.arccos(np.clip(b.tangent @ a.tangent, -1, 1)) > opts.max_angle:
        b.ok = False
        return b, "tangent turned by more than max_angle"
    if np.linalg.norm(b.z - zp) > opts.max_correction * ds:
        b.ok = False
        return b, "the corrector moved farther than max_correction steps (another branch)"
    return b, ""


def _on_bound(problem, a, b, bound: float, opts, with_monitor):
    """The point on the parameter bound between points a and b: Newton at p fixed from
    the linear interpolant (b itself where that fails)."""
    n = problem.n_unknowns
    w = (bound - a.z[n]) / (b.z[n] - a.z[n])
    end = _newton(problem, (1 - w) * a.z + w * b.z, opts, None)
    if not end.ok:
        return b
    end.tangent = _tangent(end.J, a.tangent)
    return with_monitor(end)


class _LocationEnded(Exception):
    """The location of a zero cannot go on (a corrector failed, a test value is not
    finite, or the test jumps): ``located`` says whether the best point counts."""

    def __init__(self, located: bool):
        super().__init__()
        self.located = located


def _root_along(corrected, test, ds_ab: float, ga: float, gb: float, tol: float, max_iter: int,
                value_tol: float = 0.0):
    """The zero of ``test(corrected(sigma))`` for sigma in (0, ds_ab) (``corrected``: the
    point at arclength sigma along the step, with ``ok``; ``ga``, ``gb`` the test's
    values at the ends) by Brent's method (scipy.optimize.brentq: inverse quadratic
    interpolation safeguarded by bisection; Brent, Algorithms for Minimization without
    Derivatives, 1973, ch. 4), to ``tol`` in sigma or where ``|value| <= value_tol``.
    A value that does not shrink with its bracket is a jump, not a zero: not located.
    Returns ``((point, value) or None, located)``: the corrected point whose value is
    nearest zero."""
    from scipy.optimize import brentq
    g0 = min(abs(ga), abs(gb))
    state = {"best": None, "lo": 0.0, "hi": ds_ab}

    def f(sig):
        if sig <= 0.0:
            return ga
        if sig >= ds_ab:
            return gb
        c = corrected(sig)
        if not c.ok:
            raise _LocationEnded(False)
        g = test(c)
        if not np.isfinite(g):
            raise _LocationEnded(False)
        if state["best"] is None or abs(g) < abs(state["best"][1]):
            state["best"] = (c, g)
        state["lo" if np.sign(g) == np.sign(ga) else "hi"] = sig
        if abs(g) <= value_tol:
            return 0.0
        if state["hi"] - state["lo"] <= 1e-6 * ds_ab and abs(g) > 1e-3 * g0:
            raise _LocationEnded(False)
        return g
    try:
        brentq(f, 0.0, ds_ab, xtol=tol, rtol=4 * np.finfo(float).eps, maxiter=max_iter, disp=False)
    except _LocationEnded as end:
        return state["best"], end.located
    return state["best"], state["best"] is not None


def _safe_test(ev: Event, view: PointView) -> float:
    return _safe_test_fn(ev.test, view)


def _safe_test_fn(fn, view) -> float:
    try:
        return float(fn(view))
    except (ValueError, KeyError, np.linalg.LinAlgError, FloatingPointError):
        return float("nan")


def _events_between(evs, a, b, tests_prev, n, opts, locate, ds_hint, sps, idx, located_point,
                    only=None):
    """Test every event (those named in ``only`` if given) between points a and b;
    append located special points."""
    vb = b.view(n)
    va = a.view(n)
    tests_b = [_safe_test(e, vb) for e in evs]
    ds_ab = ds_hint if ds_hint is not None else float(np.linalg.norm(b.z - a.z))
    found = []
    for e, ga, gb in zip(evs, tests_prev, tests_b):
        if not (np.isfinite(ga) and np.isfinite(gb)) or ga == 0 or np.sign(ga) == np.sign(gb):
            continue
        if only is not None and e.name not in only:
            continue
        typ = e.name if e.classify is None else e.classify(va, vb)
        if typ is None:
            continue
        c, ok = (None, False)
        if opts.locate_events:
            best, ok = locate(a, ds_ab, e.test, ga, gb, e.tol, e.value_tol)
            c = best[0] if best is not None else None
        if c is None:
            c, g, ok = b, gb, False
        else:
            g = _safe_test_fn(e.test, c.view(n))
            if ok and e.classify_located is not None:
                typ = e.classify_located(c.view(n)) or typ
        found.append((float(np.linalg.norm(c.z - a.z)), SpecialPoint(
            typ, idx, c.z[:n].copy(), float(c.z[n]), c.tangent.copy(), float(g), bool(ok),
            dict(c.monitor))))
    for _, sp in sorted(found, key=lambda x: x[0]):
        sps.append(sp)
    return tests_b


def continuation_both_ways(problem: ContinuationProblem, u0, p0: float,
                           options: ContinuationOptions = ContinuationOptions(), **kw) -> Branch:
    """Continue from ``(u0, p0)`` in both directions and join the halves into one branch
    (ordered from the decreasing-p end; ``reason`` names both ends). ``tangent0`` in
    ``kw`` orients the second half; the first goes the opposite way."""
    t0 = kw.pop("tangent0", None)
    up = continuation(problem, u0, p0, options, direction=+1, tangent0=t0, **kw)
    if (len(up) == 1 and not up.completed) or up.end is End.CLOSED_LOOP:
        return up                      # no start, or a whole isola already
    kw.pop("start_constraint", None)
    down = continuation(problem, up.u[0], float(up.p[0]), options, direction=-1,
                        tangent0=-up.tangent[0], **kw)
    return join(down, up)
