"""Generic pseudo-arclength continuation on analytic problems whose answer is known."""
import collections
from dataclasses import replace
import numpy as np
import pytest

from lco_continuation.continuation import (ContinuationOptions, ContinuationProblem, Event,
                                           continuation, continuation_both_ways, correct)


def cubic():
    """x^3 - x + p = 0: folds at x = +-1/sqrt(3), p = +-2/(3 sqrt 3)."""
    return ContinuationProblem(lambda u, p: np.array([u[0] ** 3 - u[0] + p]),
                               lambda u, p: np.array([[3 * u[0] ** 2 - 1, 1.0]]), 1, "p")


def circle():
    """u^2 + p^2 = 1: folds at p = +-1, a closed loop."""
    return ContinuationProblem(lambda u, p: np.array([u[0] ** 2 + p ** 2 - 1]),
                               lambda u, p: np.array([[2 * u[0], 2 * p]]), 1, "p")


def test_cubic_passes_both_folds_at_the_analytic_values():
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=-1.0, p_max=1.0)
    br = continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1)
    assert br.completed and "left the parameter range" in br.reason
    folds = br.special("fold")
    assert len(folds) == 2
    pf = 2 / (3 * np.sqrt(3))
    got = sorted((sp.p, sp.u[0]) for sp in folds)
    assert got[0][0] == pytest.approx(-pf, abs=1e-9) and got[0][1] == pytest.approx(-1 / np.sqrt(3), abs=1e-4)
    assert got[1][0] == pytest.approx(pf, abs=1e-9) and got[1][1] == pytest.approx(1 / np.sqrt(3), abs=1e-4)
    assert all(sp.located for sp in folds)
    # every point is on the curve
    assert np.max(np.abs(br.u[:, 0] ** 3 - br.u[:, 0] + br.p)) < 1e-9
    # the branch ends exactly on the range boundary
    assert br.p[-1] == pytest.approx(-1.0, abs=1e-9)
    assert not br.special("branch_point")


def test_circle_is_a_closed_loop_with_two_folds():
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, closed_loop_tol=0.06, max_points=500)
    br = continuation(circle(), [1.0], 0.0, opts)
    assert br.completed and "closed loop" in br.reason
    folds = sorted(sp.p for sp in br.special("fold"))
    assert folds == pytest.approx([-1.0, 1.0], abs=1e-9)
    assert np.allclose(br.u[:, 0] ** 2 + br.p ** 2, 1.0, atol=1e-10)
    # arclength of one loop is 2 pi
    assert br.s[-1] + np.hypot(br.u[-1, 0] - br.u[0, 0], br.p[-1] - br.p[0]) == pytest.approx(2 * np.pi, rel=2e-3)


def test_closed_loop_found_by_the_chord_and_traced_once_both_ways():
    """Steps of 0.3 on the unit circle: the loop passes its start between two points, up
    to 0.15 from either, and the chord within about ds^2 / 8 of it; a tolerance of 0.02
    ends the loop after one turn. Continued both ways, the isola is not traced again
    from its start the other way."""
    opts = ContinuationOptions(ds=0.3, ds_min=0.3, ds_max=0.3, closed_loop_tol=0.02, max_points=200,
                               max_angle=1.0)
    br = continuation_both_ways(circle(), [1.0], 0.0, opts)
    assert br.completed and "closed loop" in br.reason and "other end" not in br.reason
    turn = np.unwrap(np.arctan2(br.u[:, 0], br.p))
    assert abs(turn[-1] - turn[0]) == pytest.approx(2 * np.pi, abs=0.3)
    assert len(br) < 2 * np.pi / 0.3 + 3


def test_pitchfork_branch_point_on_the_trivial_branch():
    """F = p x - x^3: the trivial branch x = 0 has a simple branch point at p = 0."""
    prob = ContinuationProblem(lambda u, p: np.array([p * u[0] - u[0] ** 3]),
                               lambda u, p: np.array([[p - 3 * u[0] ** 2, u[0]]]), 1)
    br = continuation(prob, [0.0], -1.0, ContinuationOptions(ds=0.07, p_max=1.0))
    bps = br.special("branch_point")
    assert len(bps) == 1 and bps[0].p == pytest.approx(0.0, abs=1e-7)
    assert not br.special("fold")


def test_user_event_stop_rule_and_monitor():
    """A user test function (u = 0.5 on the cubic, i.e. p = 0.375) and a stop rule."""
    ev = Event("half", lambda v: v.u[0] - 0.5)
    stop = lambda v: ("amplitude limit", True) if v.u[0] > 1.2 else None
    br = continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, ContinuationOptions(ds=0.05, ds_max=0.1),
                      direction=-1,
                      monitor=lambda u, p: {"u2": u[0] ** 2}, events=[ev], stop=stop)
    assert br.completed and br.reason == "amplitude limit" and br.u[-1, 0] > 1.2
    half = br.special("half")
    assert len(half) == 1 and half[0].p == pytest.approx(0.5 - 0.125, abs=1e-8)
    assert half[0].monitor["u2"] == pytest.approx(0.25, abs=1e-7)
    assert np.allclose(br.monitor["u2"], br.u[:, 0] ** 2)


def test_event_location_converges_superlinearly_to_its_own_tolerance():
    """An event whose test function is smooth along the arclength (u = 0.5 on the
    cubic) is located by Brent's method in a handful of corrections (bisection
    would need about 30 for 1e-9 of the step), and an event's own ``tol`` overrides
    the options' event_tol."""
    calls = {"n": 0}

    def test(v):
        calls["n"] += 1
        return v.u[0] - 0.5
    opts = ContinuationOptions(ds=0.2, ds_max=0.2, event_tol=1e-12, detect_folds=False,
                               detect_branch_points=False)
    stop = lambda v: ("past", True) if v.u[0] > 0.9 else None
    br = continuation(cubic(), [0.0], 0.0, opts, direction=1, events=[Event("half", test)], stop=stop)
    half = br.special("half")
    assert len(half) == 1 and half[0].p == pytest.approx(0.375, abs=1e-9)
    tight = calls["n"] - len(br)                  # evaluations beyond one per branch point
    assert tight <= 8, tight
    calls["n"] = 0
    br = continuation(cubic(), [0.0], 0.0, opts, direction=1, events=[Event("half", test, tol=1e-3)], stop=stop)
    loose = calls["n"] - len(br)
    assert loose < tight and abs(br.special("half")[0].p - 0.375) <= 1e-3 * 0.2


def test_a_jump_of_a_test_function_is_not_located_as_a_zero():
    """A test function that jumps from -1 to +1 (at u = 0.5 on the cubic) changes sign
    without a zero: the location stops once its bracket has shrunk a millionfold while
    the value has not, and the special point is reported not located."""
    calls = {"n": 0}

    def test(v):
        calls["n"] += 1
        return float(np.sign(v.u[0] - 0.5)) * (1.0 + abs(v.u[0] - 0.5))
    opts = ContinuationOptions(ds=0.2, ds_max=0.2, event_tol=1e-14, event_max_iter=60,
                               detect_folds=False, detect_branch_points=False)
    stop = lambda v: ("past", True) if v.u[0] > 0.9 else None
    br = continuation(cubic(), [0.0], 0.0, opts, direction=1, events=[Event("jump", test)], stop=stop)
    sp = br.special("jump")
    assert len(sp) == 1 and not sp[0].located
    assert abs(sp[0].u[0] - 0.5) <= 1e-6 * 0.2
    assert calls["n"] - len(br) <= 25            # 2^-20 of the step, not event_max_iter


def test_branch_point_test_is_a_smooth_function_through_the_branch_point():
    """branch_point_test on the trivial branch of p x - x^3 (J = [p, 0], tangent along
    p): det [J; t] / ||[J; t]||_F^2 = p / (1 + p^2), through zero linearly at p = 0."""
    from lco_continuation.continuation.events import PointView, branch_point_test
    t = np.array([0.0, 1.0])
    ps = np.array([-0.2, -1e-3, 1e-3, 0.2])
    vals = [branch_point_test(PointView(np.zeros(1), p, t, np.array([[p, 0.0]]), {})) for p in ps]
    assert vals == pytest.approx(ps / (1 + ps ** 2), rel=1e-12)


def test_max_points_and_step_collapse_are_stopped_with_reasons():
    br = continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, ContinuationOptions(ds=0.01, max_points=5))
    assert not br.completed and "maximum number of points (5)" in br.status and len(br) == 5
    # a residual that has no solution beyond p = 0 (x^2 + p = 0 with x >= 0 enforced by a
    # kink): the corrector fails and the step collapses
    prob = ContinuationProblem(lambda u, p: np.array([u[0] ** 2 - p if p > 0 else np.nan]),
                               lambda u, p: np.array([[2 * u[0], -1.0]]), 1)
    br = continuation(prob, [1.0], 1.0, ContinuationOptions(ds=0.1, ds_min=1e-4, detect_folds=False),
                      direction=-1)
    assert not br.completed and br.status.startswith("stopped: step-size collapse")


def test_both_ways_joins_the_halves():
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=-1.0, p_max=1.0)
    br = continuation_both_ways(cubic(), [0.0], 0.0, opts)
    assert br.completed and br.reason.count("left the parameter range") == 2
    assert np.all(np.diff(br.s) > 0) and len(br.special("fold")) == 2
    assert np.max(np.abs(br.u[:, 0] ** 3 - br.u[:, 0] + br.p)) < 1e-9


def test_correct_at_fixed_parameter():
    u, p, ok, res, _ = correct(cubic(), [1.2], 0.0)
    assert ok and u[0] == pytest.approx(1.0, abs=1e-12) and p == 0.0
    # with u held instead: p = u - u^3
    u, p, ok, res, _ = correct(cubic(), [1.2], 0.0, constraint=[1.0, 0.0])
    assert ok and u[0] == 1.2 and p == pytest.approx(1.2 - 1.2 ** 3, abs=1e-12)


def test_end_is_recorded_as_an_enum():
    """How a branch ended, for callers that branch on it: parameter range, maximum
    number of points, the stop rule, a start that does not converge, a joined branch."""
    from lco_continuation.continuation import End
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=-1.0, p_max=1.0)
    assert continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1).end is End.PARAMETER_RANGE
    assert continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts.with_(max_points=5)).end is End.MAX_POINTS
    stop = continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, stop=lambda v: ("enough", True))
    assert stop.end is End.STOP_RULE and stop.reason == "enough"
    bad = ContinuationProblem(lambda u, p: np.array([u[0] ** 2 + 1.0]), lambda u, p: np.array([[2 * u[0], 0.0]]), 1)
    assert continuation(bad, [0.3], 0.0, opts).end is End.START_FAILED
    assert continuation_both_ways(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts).end is End.JOINED


def test_stop_kinds_name_the_ends_the_stop_rule_ended():
    """A stop rule's third item is kept per end, through the join of a two-way branch,
    in the order of the joined branch (decreasing-p end first); an end the parameter
    range ended has none."""
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=-1.0, p_max=1.0)
    stop = lambda v: ("high", True, "HIGH") if v.u[0] > 1.1 else (("low", True, "LOW") if v.u[0] < -1.1 else None)
    one = continuation(cubic(), [0.0], 0.0, opts, stop=stop)
    assert one.stop_kinds in (("HIGH",), ("LOW",))
    both = continuation_both_ways(cubic(), [0.0], 0.0, opts, stop=stop)
    # p decreases from 0 towards u < 0, past the fold at u = -1/sqrt(3), to u < -1.1
    assert both.u[0, 0] < -1.1 < 1.1 < both.u[-1, 0]
    assert both.stop_kinds == ("LOW", "HIGH")
    assert continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1).stop_kinds == ()
    assert continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, stop=lambda v: ("enough", True)).stop_kinds == ()


def test_a_stop_verdict_names_the_events_located_in_the_last_step():
    """Stop(locate=...): in the step to the point the stop rule ends on, only the events
    it names are located (a point beyond the problem's domain makes the others
    meaningless there). On the cubic from x = -1.2 the last step (x = -0.98 to -0.81)
    crosses user events at x = -0.95 and x = -0.9; the stop rule ends beyond -0.95."""
    from lco_continuation.continuation import Stop
    opts = ContinuationOptions(ds=0.3, ds_max=0.3, ds_min=0.3)
    events = [Event("a", lambda v: v.u[0] + 0.95), Event("b", lambda v: v.u[0] + 0.9)]

    def run(verdict):
        return continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1, events=events,
                            stop=lambda v: verdict if v.u[0] > -0.95 else None)
    every = run(Stop("beyond"))
    assert every.reason == "beyond" and not every.completed and every.u[-2, 0] < -0.95 < -0.9 < every.u[-1, 0]
    assert [(sp.type, round(float(sp.u[0]), 9)) for sp in every.special_points] == [("a", -0.95), ("b", -0.9)]
    assert [sp.type for sp in run(Stop("beyond", locate=("b",))).special_points] == ["b"]
    assert run(Stop("beyond", locate=())).special_points == ()
    kind = run(Stop("beyond", True, "KIND"))
    assert kind.completed and kind.stop_kinds == ("KIND",)


def test_newton_stops_on_a_singular_step():
    """A Jacobian so nearly singular that the Newton step overflows: Newton fails without
    evaluating the residual at inf or NaN."""
    seen = []

    def residual(u, p):
        seen.append(float(u[0]))
        return np.array([u[0] ** 2 + 1.0])
    prob = ContinuationProblem(residual, lambda u, p: np.array([[1e-320, 0.0]]), 1)
    u, p, ok, _, _ = correct(prob, [0.0], 0.0)
    assert not ok and all(np.isfinite(seen))


def test_correct_refuses_a_zero_constraint():
    """A hyperplane needs a normal: a zero constraint vector is refused, not turned into
    NaN iterates."""
    with pytest.raises(ValueError, match="nonzero"):
        correct(cubic(), [0.5], 0.0, constraint=[0.0, 0.0])


def test_an_inadmissible_solution_fails_the_correction_and_the_step_shrinks():
    """``ContinuationProblem.inadmissible``: the cubic's lower sheet with x > -0.7 declared
    inadmissible: no point of the branch lies there, the branch ends before the fold on
    a step-size collapse whose last failure names the reason, and a correction that
    converges onto an inadmissible point fails."""
    def why(u, p):
        return "x above -0.7" if u[0] > -0.7 else ""
    base = cubic()
    prob = ContinuationProblem(base.residual, base.jacobian, 1, "p", inadmissible=why)
    br = continuation(prob, [-1.2], -1.2 + 1.2 ** 3, ContinuationOptions(ds=0.05, ds_max=0.1, ds_min=1e-6),
                      direction=-1)
    assert np.all(br.u[:, 0] <= -0.7) and br.u[-1, 0] > -0.71
    assert br.status.startswith("stopped: step-size collapse") and "x above -0.7" in br.status
    assert not correct(prob, [-0.5], 0.3)[2] and correct(base, [-0.5], 0.3)[2]


def test_a_residual_that_amplifies_round_off_is_accepted_at_its_floor():
    """S (u - p^3) = 0 with S = 1e9: a point exact to machine precision has a residual of
    about eps S |u| (1e-7), far above newton_tol; where the Newton steps have stalled, the
    corrector accepts the round-off floor of its system (eps cond |J| (1 + |z|)) and the
    branch is traced whole (with the absolute acceptance alone every corrector fails and
    the step collapses). The points lie on the curve to machine precision."""
    S = 1e9
    prob = ContinuationProblem(lambda u, p: np.array([S * (u[0] - p ** 3)]),
                               lambda u, p: np.array([[S, -3 * S * p ** 2]]), 1, "p")
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=0.5, p_max=1.5, newton_tol=1e-9, step_tol=1e-11,
                               max_points=2000)
    br = continuation(prob, [0.7 ** 3], 0.7, opts)
    assert br.completed and "left the parameter range" in br.reason, br.reason
    assert br.p[-1] == pytest.approx(1.5, abs=1e-9)
    assert np.max(np.abs(br.u[:, 0] - br.p ** 3)) < 1e-14


def test_newton_steps_wandering_at_the_round_off_of_the_solve_are_accepted():
    """A residual with a noise floor above newton_tol whose Newton steps wander at the
    round-off uncertainty of the linear solve (eps cond (1 + |z|)), never reaching a fixed
    step_tol, as the wing's harmonic balance at H = 63 does next to a grazing point
    (cond 2e5, residual 2-9e-9 against 1e-9, steps 1e-10 to 9e-10): the corrector
    accepts the point with ``solve_round_off`` (the balance's setting) and the branch is
    traced whole; without it the steps shrink and the branch stops short (below p = 1, at
    its point limit). The model: S (u1 - p^3) = 0,
    1e-5 S (u2 - p) + a sin(1e13 u2) = 0 (S = 1e6, a = 2e-9: the sine is the noise, left
    out of the Jacobian as round-off is); the points lie on the curve to the noise's
    size."""
    S, a = 1e6, 2e-9

    def residual(u, p):
        return np.array([S * (u[0] - p ** 3), 1e-5 * S * (u[1] - p) + a * np.sin(1e13 * u[1])])

    def jacobian(u, p):
        return np.array([[S, 0.0, -3 * S * p ** 2], [0.0, 1e-5 * S, -1e-5 * S]])
    prob = ContinuationProblem(residual, jacobian, 2, "p")
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=0.5, p_max=1.5, newton_tol=1e-9, step_tol=1e-11,
                               newton_max_iter=10, max_points=2000, solve_round_off=True)
    plain = continuation(prob, [0.7 ** 3, 0.7], 0.7, replace(opts, solve_round_off=False))
    assert not plain.completed and plain.p.max() < 1.0, plain.status
    br = continuation(prob, [0.7 ** 3, 0.7], 0.7, opts)
    assert br.completed and "left the parameter range" in br.reason, br.reason
    assert br.p[-1] == pytest.approx(1.5, abs=1e-9)
    assert np.max(np.abs(br.u[:, 0] - br.p ** 3)) < 1e-12
    assert np.max(np.abs(br.u[:, 1] - br.p)) < 1e-9


def test_a_residual_evaluated_with_noise_above_the_tolerance_is_accepted_at_its_noise():
    """u - p^3 + a sin(3e16 u) = 0 with a = 5e-9 against newton_tol 1e-9: the sine
    changes at the scale of u's last bits (the computational noise of a residual
    evaluated through an ill-conditioned closed form, as the exact switching problem on
    the wing's flutter-mode family is near 276 m/s: 3-4e-9 against 1e-9), its condition
    number is 1, so neither step_tol nor the solve's round-off allowance ever accepts a
    point. Without ``noise_floor`` the correctors fail and the branch stops short; with
    it each point is accepted once its residual lies within three times the noise
    residual_noise measures there, the branch is traced whole and its points lie on the
    curve to the noise's size."""
    from lco_continuation.continuation.algorithm import residual_noise
    a = 5e-9

    def residual(u, p):
        return np.array([u[0] - p ** 3 + a * np.sin(3e16 * u[0])])

    prob = ContinuationProblem(residual, lambda u, p: np.array([[1.0, -3 * p ** 2]]), 1, "p")
    z = np.array([0.7 ** 3, 0.7])
    noise = residual_noise(prob, z, residual(z[:1], z[1]))
    assert a <= noise <= 2 * a
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=0.5, p_max=1.5, newton_tol=1e-9, step_tol=1e-14,
                               max_points=200)
    plain = continuation(prob, [0.7 ** 3], 0.7, opts)
    assert not plain.completed, plain.reason
    br = continuation(prob, [0.7 ** 3], 0.7, replace(opts, noise_floor=True))
    assert br.completed and "left the parameter range" in br.reason, br.reason
    assert np.max(np.abs(br.u[:, 0] - br.p ** 3)) < 3 * a


def test_held_parameter_steps_evaluate_the_problem_at_one_parameter_value_each():
    """``hold_parameter``: where the tangent's p component is at least the threshold the
    corrector holds p at its predicted value, so a step evaluates the problem at one p
    (what depends on p alone, e.g. an eigendecomposition, is built once per step); where
    it is smaller (near the folds) it corrects on the arclength hyperplane. On the cubic
    x^3 - x + p = 0 traced over both folds the branch, its points and its folds are the
    same curve and values as the plain corrector's, and p is evaluated at fewer values."""
    for_p = []

    def residual(u, p):
        for_p.append(float(p))
        return np.array([u[0] ** 3 - u[0] + p])

    prob = ContinuationProblem(residual, lambda u, p: np.array([[3 * u[0] ** 2 - 1, 1.0]]), 1, "p")
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=-1.0, p_max=1.0)
    plain = continuation(prob, [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1)
    repeats_plain = len(for_p) - len(set(for_p))
    for_p.clear()
    held = continuation(prob, [-1.2], -1.2 + 1.2 ** 3, replace(opts, hold_parameter=0.5), direction=-1)
    assert held.completed and "left the parameter range" in held.reason
    assert np.max(np.abs(held.u[:, 0] ** 3 - held.u[:, 0] + held.p)) < 1e-9
    pf = 2 / (3 * np.sqrt(3))
    assert sorted(sp.p for sp in held.special("fold")) == pytest.approx([-pf, pf], abs=1e-9)
    assert sorted(sp.p for sp in plain.special("fold")) == pytest.approx([-pf, pf], abs=1e-9)
    # a step from a point with |t_p| >= 0.5 evaluates at its predicted p only: the
    # accepted point's p was evaluated at every iteration of its corrector (at least
    # twice: the predictor and the converged iterate), where the arclength corrector
    # moves p at every iteration
    steep = np.abs(held.tangent[:-1, -1]) >= 0.5
    assert steep.sum() > 10 and (~steep).sum() > 4
    counts = collections.Counter(for_p)
    assert all(counts[p] >= 2 for p, it in zip(held.p[1:][steep], held.newton_iterations[1:][steep]) if it >= 2)
    # the plain corrector moves p at every iteration (it repeats a value only in the
    # start's correction at fixed p); the held one repeats it at least once per held step
    assert len(for_p) - len(counts) >= repeats_plain + steep.sum()


def test_a_located_event_takes_the_type_its_located_point_gives():
    """``Event.classify_located``: where the location converges, the located point's
    own type replaces the one ``classify`` gave from the step's two ends; where the
    located point gives none, the ends' type stays."""
    def test(v):
        return v.p - 0.3

    def ends(a, b):
        return "from_the_ends"
    opts = ContinuationOptions(ds=0.05, ds_max=0.1, p_min=-1.0, p_max=1.0)
    for located, want in ((lambda v: "at_the_zero" if abs(v.p - 0.3) < 1e-5 else "elsewhere", "at_the_zero"),
                          (lambda v: None, "from_the_ends")):
        ev = Event("crossing", test, ends, classify_located=located)
        br = continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1, events=[ev])
        sps = [sp for sp in br.special_points if sp.type in ("at_the_zero", "from_the_ends", "elsewhere")]
        # the S-shaped curve crosses p = 0.3 on each of its three sheets
        assert len(sps) == 3 and all(sp.located and sp.type == want for sp in sps)
        assert [sp.p for sp in sps] == pytest.approx([0.3] * 3, abs=1e-6)


def test_a_held_step_that_fails_is_corrected_on_the_arclength_hyperplane():
    """Held down to |t_p| = 0.01, steps of up to 0.3 towards a fold of the cubic predict
    a p beyond the fold, where p = const does not cut the curve: the held Newton fails
    and the same step is corrected on the arclength hyperplane, so the branch passes
    both folds and ends at the range's end (without that fallback it shrinks its steps
    at the folds until the point limit)."""
    opts = ContinuationOptions(ds=0.05, ds_max=0.3, p_min=-1.0, p_max=1.0, max_points=400, hold_parameter=0.01)
    br = continuation(cubic(), [-1.2], -1.2 + 1.2 ** 3, opts, direction=-1)
    assert br.completed and "left the parameter range" in br.reason, br.reason
    pf = 2 / (3 * np.sqrt(3))
    assert sorted(sp.p for sp in br.special("fold")) == pytest.approx([-pf, pf], abs=1e-9)
    assert np.max(np.abs(br.u[:, 0] ** 3 - br.u[:, 0] + br.p)) < 1e-9
