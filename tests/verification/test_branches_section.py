"""The LCO branches on the Conner et al. (1997) typical section
with flap free-play (cases/conner1997_typical_section.yaml; published figures restated
in docs/references.md).

1. every sampled point of every branch is a periodic orbit of the exported model
   (model.npz arrays, scipy DOP853 rtol 1e-10 with events at the switches): return to
   state0 within 1e-6 relative;
2. stability agrees with a finite-difference monodromy (DOP853) and with the growth or
   decay of a perturbed orbit;
3. harmonic convergence: HB theta_peak within 1 % of the exact orbit's at the default H;
4. invariance: pure free-play, delta -> 2 delta leaves theta/delta and omega unchanged
   (0.1 %) -- continuation in the free-play at fixed speed;
5. grazing: branches are born at theta_peak = delta at the flutter speeds of the in-gap
   stiffness (root locus) and grow without bound towards the flutter speed of the full
   stiffness.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lco_continuation.cases import load_case
from lco_continuation.flutter import flutter_crossings
from lco_continuation.hb.tracing import TraceOptions, trace_in_parameter
from lco_continuation.hb.families import trace_branches
from lco_continuation.model import AeroelasticModel
from lco_continuation.hb import DEFAULT_HARMONICS

SPEEDS = np.arange(2.0, 26.01, 0.25)


@pytest.fixture(scope="module")
def traced():
    from lco_continuation.api import typical_section_model
    case = load_case("cases/conner1997_typical_section.yaml")
    model = typical_section_model(case)
    exported = AeroelasticModel.from_arrays(model.to_arrays())      # what model.npz holds
    hinge = case.hinge_law()
    brs, df = trace_branches(model, hinge, SPEEDS, TraceOptions(harmonics=DEFAULT_HARMONICS))
    return model, exported, hinge, brs, df


def _integrate(model, hinge, U, x0, T, rtol=1e-10, max_step=np.inf):
    """DOP853 across the switches: each region integrated with terminal events at the
    breakpoints it can reach, restarted from the event state. Events are found from
    sign changes between steps, so near grazing the step must be bounded (``max_step``):
    an orbit that barely reaches beyond the gap (theta_peak = delta (1 + 3e-4) spends
    0.5 % of its period outside) would otherwise be stepped over."""
    A0 = model.A0(U)
    Bv, Cv = np.asarray(model.B), np.asarray(model.C)
    bp = np.asarray(hinge.breakpoints)
    t, x = 0.0, np.asarray(x0, float)
    while t < T:
        r = int(np.searchsorted(bp, Cv @ x))
        s, o = hinge.slopes[r], hinge.offsets[r]
        A = A0 + s * np.outer(Bv, Cv)
        c = o * Bv
        evs = []
        for b in bp:
            ev = lambda tt, xx, b=b: Cv @ xx - b
            ev.terminal = True
            evs.append(ev)
        sol = solve_ivp(lambda tt, xx: A @ xx + c, (t, T), x, method="DOP853", rtol=rtol,
                        atol=1e-14 * max(np.abs(x).max(), 1e-12), events=evs, max_step=max_step)
        x = sol.y[:, -1]
        if sol.status == 1:
            # step just past the switching surface into the next region
            te = sol.t[-1]
            dx = (A @ x + c) * 1e-12 * T
            x = x + dx
            t = te + 1e-12 * T
        else:
            t = T
    return x


def _to_section(model, hinge, U, y, x0, f, T):
    """Integrate y (DOP853 with events at the switches, :func:`_integrate`) to its next
    crossing of the hyperplane (x - x0) . f = 0 in the direction of f, after at least
    0.8 of a period (the Poincare return; the orbit may cross the hyperplane in the
    direction of f elsewhere too, e.g. near the half period of a symmetric orbit): the
    crossing bracketed by steps of T/100 and located by Brent's method."""
    from scipy.optimize import brentq
    y = _integrate(model, hinge, U, y, 0.8 * T)
    g_prev = (y - x0) @ f
    h = T / 100
    for _ in range(60):
        y_next = _integrate(model, hinge, U, y, h)
        g_next = (y_next - x0) @ f
        if g_prev < 0 <= g_next:
            ya = y
            tc = brentq(lambda t: (_integrate(model, hinge, U, ya, t) - x0) @ f if t > 0 else g_prev,
                        0.0, h, xtol=1e-14 * T)
            return _integrate(model, hinge, U, ya, tc)
        y, g_prev = y_next, g_next
    raise AssertionError("no return to the Poincare section within 1.4 periods")


def _sample(br, k=4):
    exact = np.nonzero(br.has_exact_orbit)[0]
    return exact[np.linspace(0, exact.size - 1, min(k, exact.size)).astype(int)]


def test_every_family_traced(traced):
    model, _, hinge, brs, df = traced
    assert len(brs) >= 2
    for b in brs:
        assert b.completed, b.reason
        assert np.mean(b.has_exact_orbit) > 0.9


def test_points_are_periodic_orbits_of_the_exported_model(traced):
    model, exported, hinge, brs, _ = traced
    for b in brs:
        for i in _sample(b):
            x0, T = b.state0[i], b.period[i]
            xT = _integrate(exported, hinge, b.speed[i], x0, T, max_step=T / 2000)
            assert np.linalg.norm(xT - x0) <= 1e-6 * np.linalg.norm(x0), (b.id, i)


def test_stability_against_fd_monodromy_and_perturbed_orbits(traced):
    model, exported, hinge, brs, _ = traced
    checked = {True: 0, False: 0}
    for b in brs:
        picks = []
        for want in (True, False):
            idx = [i for i in range(len(b)) if b.stable[i] is want and abs(b.max_floquet_modulus[i] - 1) > 0.02]
            if idx:
                picks.append(idx[len(idx) // 2])
        for i in picks:
            x0, T, U = b.state0[i], b.period[i], b.speed[i]
            N = x0.size
            h = 1e-6 * np.linalg.norm(x0)
            M = np.empty((N, N))
            for j in range(N):
                e = np.zeros(N)
                e[j] = h
                M[:, j] = (_integrate(exported, hinge, U, x0 + e, T) - _integrate(exported, hinge, U, x0 - e, T)) / (2 * h)
            mu = np.linalg.eigvals(M)
            mu = np.delete(mu, np.argmin(np.abs(mu - 1)))
            # central differences of DOP853 (rtol 1e-10) with h = 1e-6 |x0|: ~1e-4 relative
            assert np.max(np.abs(mu)) == pytest.approx(b.max_floquet_modulus[i], rel=2e-4)
            m = b.max_floquet_modulus[i]
            if abs(m - 1) < 0.02:
                continue
            # perturbed orbit: distance to x0 after k periods ~ m^k, measured across the
            # orbit (the component along the vector field, a phase shift, is neutral)
            k = min(60, int(np.ceil(np.log(8.0) / abs(np.log(m)))))
            f = exported.A0(U) @ x0 + np.asarray(exported.B) * hinge(exported.C @ x0)
            P = np.eye(N) - np.outer(f, f) / (f @ f)
            rng = np.random.default_rng(i)
            y = x0 + 1e-5 * np.linalg.norm(x0) * (P @ rng.standard_normal(N)) / np.sqrt(N)
            # the monodromy is far from normal (transient growth over the first returns):
            # compare with the distance after two returns
            for _ in range(2):
                y = _to_section(exported, hinge, U, y, x0, f, T)
            d0 = np.linalg.norm(y - x0)
            for _ in range(k):
                y = _to_section(exported, hinge, U, y, x0, f, T)
            grew = np.linalg.norm(y - x0) > d0
            assert grew == (not b.stable[i]), (b.id, i, m)
            checked[bool(b.stable[i])] += 1
    assert checked[True] >= 1 and checked[False] >= 1


def test_harmonic_convergence_at_the_default_h(traced):
    _, _, hinge, brs, _ = traced
    for b in brs:
        ok = b.has_exact_orbit
        rel = np.abs(b.hb_theta_peak[ok] - b.theta_peak[ok]) / b.theta_peak[ok]
        assert np.max(rel) < 0.01, (b.id, np.max(rel))


def test_freeplay_invariance_by_continuation_in_delta(traced):
    model, _, hinge, brs, _ = traced
    d = hinge.freeplay
    opts = TraceOptions(harmonics=DEFAULT_HARMONICS, floquet=False, max_points=60)
    pb = trace_in_parameter(model, hinge, brs[:1], "freeplay", 6.0, (d, 2 * d), opts)
    assert pb
    for b in pb:
        mon = b.continuation.monitor
        ratio = b.hb_theta_peak / b.parameter_value
        assert b.parameter_value.max() == pytest.approx(2 * d, rel=1e-9)
        assert np.ptp(ratio) <= 1e-3 * ratio.mean()
        assert np.ptp(mon["omega"]) <= 1e-3 * mon["omega"].mean()


def test_grazing_births_and_unbounded_growth(traced):
    model, _, hinge, brs, _ = traced
    born = [c.speed for c in flutter_crossings(model, 0.0, SPEEDS, tol=1e-6) if c.kind == "flutter"]
    # the balance's grazing points: where a branch is born from the neutral orbit of the
    # in-gap linear system (the exact branches' grazing points, where an excursion
    # beyond a gap edge appears or vanishes along a branch, are sequence changes)
    graze = [sp["speed"] for b in brs for sp in b.special_points
             if sp["type"] == "grazing" and sp.get("source", "harmonic_balance") == "harmonic_balance"]
    for U in graze:
        assert min(abs(U - x) for x in born) <= 2e-4 * U
        assert np.isclose(min(abs(U - x) for x in born), 0.0, atol=2e-4 * U)
    full = min(c.speed for c in flutter_crossings(model, hinge.stiffness, SPEEDS, tol=1e-6)
               if c.destabilizing and c.kind == "flutter")
    big = [b for b in brs if "amplitude limit" in b.reason]
    assert big
    b = big[0]
    assert b.hb_theta_peak.max() >= 20 * hinge.freeplay
    assert b.speed[np.argmax(b.hb_theta_peak)] == pytest.approx(full, rel=5e-3)


def _monotone_pieces(x, y):
    """Split a curve at the turning points of x: [(x, y)] with x increasing in each."""
    d = np.sign(np.diff(x))
    cuts = [0] + [i + 1 for i in range(1, d.size) if d[i] != d[i - 1] and d[i] != 0] + [x.size]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        xs, ys = x[a:b + 1], y[a:b + 1]
        if xs.size >= 2:
            o = np.argsort(xs)
            out.append((xs[o], ys[o]))
    return out


@pytest.mark.slow
def test_freeplay_invariance_of_whole_branches(traced):
    """Pure free-play is homogeneous in delta (docs/nonlinear.md, free-play
    modelling facts): branches traced for delta and 2 delta give the same exact-orbit
    theta_peak / delta against speed within 0.1 % (each monotone-in-speed piece of one
    interpolated at the other's speeds), the same frequencies and special points. Scaling
    by 2 is exact in binary floating point (the traces then agree to the last bit unless
    some step of the chain is not homogeneous, e.g. an absolute tolerance); 1.37 delta is
    checked too, where rounding differs."""
    model, _, hinge, brs, df = traced
    for factor in (2.0, 1.37):
        h2 = hinge.with_parameters(freeplay=factor * hinge.freeplay)
        brs2, _ = trace_branches(model, h2, SPEEDS, TraceOptions(harmonics=DEFAULT_HARMONICS))
        _same_curves(brs, brs2, factor)


def _same_curves(brs, brs2, factor):
    assert len(brs2) == len(brs)
    for b1, b2 in zip(brs, brs2):
        assert b2.freeplay == pytest.approx(factor * b1.freeplay, rel=1e-15)
        p1 = _monotone_pieces(b1.speed, b1.theta_peak / b1.freeplay)
        p2 = _monotone_pieces(b2.speed, b2.theta_peak / b2.freeplay)
        f1 = _monotone_pieces(b1.speed, b1.frequency_hz)
        f2 = _monotone_pieces(b2.speed, b2.frequency_hz)
        assert len(p1) == len(p2)
        checked = 0
        for (x1, y1), (x2, y2), (_, g1), (_, g2) in zip(p1, p2, f1, f2):
            # a piece between two close folds may have no point of the other inside it
            inside = (x2 >= x1[0]) & (x2 <= x1[-1])
            if not inside.any():
                continue
            rel = np.abs(np.interp(x2[inside], x1, y1) - y2[inside]) / y2[inside]
            assert rel.max() < 1e-3, (b1.id, rel.max())
            relf = np.abs(np.interp(x2[inside], x1, g1) - g2[inside]) / g2[inside]
            assert relf.max() < 1e-3
            checked += int(inside.sum())
        # every point compared but, at most, one end point per monotone piece (its
        # neighbour's piece may end a rounding error short of it)
        assert checked >= min(0.9 * len(b2), len(b2) - len(p2)), (b2.id, checked, len(b2))
        for kind in ("fold", "grazing", "neimark_sacker"):
            s1 = sorted(sp["speed"] for sp in b1.special_points if sp["type"] == kind)
            s2 = sorted(sp["speed"] for sp in b2.special_points if sp["type"] == kind)
            assert s1 == pytest.approx(s2, rel=1e-4)


def test_lowest_lco_speed_by_optimisation(traced):
    """The lowest LCO speed as an optimisation (min U subject to the HB equations, IPOPT)
    equals the fold located by continuation (to 1e-8: two algorithms on the same
    equations); with one harmonic (the describing-function equations) it equals Tang,
    Dowell & Virgin's (1998) rule, the lowest linear flutter speed over hinge stiffnesses
    in [0, K] (minimum over K located by Brent, crossings to 1e-9 m/s): 1e-7. The H = 9
    onset lies within 3 % above Tang's rule (docs/nonlinear.md reports the numbers)."""
    from lco_continuation.hb.optimize import lowest_lco_speed_on_branch
    from lco_continuation.nonlinear.describing import tang_rule
    model, _, hinge, brs, df = traced
    low = brs[int(np.argmin([b.speed.min() for b in brs]))]
    fold = min(sp["speed"] for sp in low.special_points if sp["type"] == "fold")
    r = lowest_lco_speed_on_branch(model, hinge, low, (SPEEDS[0], SPEEDS[-1]))
    assert r.success and r.active is None
    assert r.speed == pytest.approx(fold, rel=1e-8)
    brs1, _ = trace_branches(model, hinge, SPEEDS, TraceOptions(harmonics=1, floquet=False), df=df)
    low1 = brs1[int(np.argmin([b.speed.min() for b in brs1]))]
    r1 = lowest_lco_speed_on_branch(model, hinge, low1, (SPEEDS[0], SPEEDS[-1]))
    assert r1.success and r1.active is None
    tang = tang_rule(model, hinge, SPEEDS, tol=1e-9)
    assert r1.speed == pytest.approx(tang[0], rel=1e-7)
    assert r1.frequency_hz == pytest.approx(tang[2], rel=1e-6)
    assert 0 < (r.speed - tang[0]) / r.speed < 0.03


def _at(x, y, x0):
    """y at x0 on every monotone piece of the curve (x, y) that spans x0."""
    return [float(np.interp(x0, xs, ys)) for xs, ys in _monotone_pieces(x, y) if xs[0] <= x0 <= xs[-1]]


@pytest.mark.slow
def test_continuation_in_hinge_stiffness_and_ratio(traced):
    """Branches in K_theta and in the stiffness ratio a at a fixed speed U, seeded from
    the speed branches at U: at another value of the parameter (K = 1.5 K_case; a =
    0.25) they meet the speed branches traced with that hinge at U (theta_peak and
    frequency, 0.5 %: linear interpolation between points on both), and their points
    away from the case's value are periodic orbits of the exported model with that
    hinge (DOP853, 1e-6)."""
    model, exported, hinge, brs, df = traced
    U = 15.0
    sb = [b for b in brs if b.speed.min() < U < b.speed.max()]
    assert sb
    opts = TraceOptions(harmonics=DEFAULT_HARMONICS, max_points=120)
    for par, rng, other in (("stiffness", (0.5 * hinge.stiffness, 2.0 * hinge.stiffness), 1.5 * hinge.stiffness),
                            ("stiffness_ratio", (0.0, 0.5), 0.25)):
        pb = trace_in_parameter(model, hinge, sb, par, U, rng, opts)
        assert pb
        h2 = hinge.with_parameters(**{par: other})
        ref, _ = trace_branches(model, h2, SPEEDS, TraceOptions(harmonics=DEFAULT_HARMONICS, floquet=False))
        peaks = [p for r in ref for p in _at(r.speed, r.hb_theta_peak, U)]
        freqs = [f for r in ref for f in _at(r.speed, r.frequency_hz, U)]
        met = 0
        for b in pb:
            x = b.parameter_value
            for pk, fk in zip(_at(x, b.hb_theta_peak, other), _at(x, b.frequency_hz, other)):
                assert min(abs(pk - p) / p for p in peaks) < 5e-3, (par, pk, peaks)
                assert min(abs(fk - f) / f for f in freqs) < 5e-3, (par, fk, freqs)
                met += 1
            val0 = hinge.parameters[par]
            far = np.flatnonzero(b.has_exact_orbit & (np.abs(x - val0) > 0.2 * max(abs(val0), 0.1)))
            assert far.size
            i = far[far.size // 2]
            h = hinge.with_parameters(**{par: float(x[i])})
            xT = _integrate(exported, h, b.speed[i], b.state0[i], b.period[i], max_step=b.period[i] / 2000)
            assert np.linalg.norm(xT - b.state0[i]) <= 1e-6 * np.linalg.norm(b.state0[i]), (par, i)
        assert met >= 1, par


def _balance_speeds(lco):
    """The balance's own speeds at the branch's points."""
    return np.asarray(lco.continuation.monitor["speed"], float)[lco.continuation_index]


def test_a_branch_ends_at_a_speed_window_where_the_model_is_not_valid(traced):
    """TraceOptions.invalid_speeds (the branches stage passes the speed windows where the
    linear model is unstable where the tabulated aerodynamics is not): a branch that
    reaches such a window ends there with that reason, no point lies inside it, and
    outside it the branch is the one traced without the window (same theta_peak at the
    same speeds)."""
    model, _, hinge, brs, df = traced
    b = max(brs, key=len)
    lo, hi = np.percentile(b.speed, [40, 60])
    brw, _ = trace_branches(model, hinge, SPEEDS,
                            TraceOptions(harmonics=DEFAULT_HARMONICS, invalid_speeds=((lo, hi),)), df=df)
    assert all(not np.any((x.speed >= lo) & (x.speed <= hi)) for x in brw)
    ended = [x for x in brw if x.entered_invalid_window]
    assert all("entered the speed window" in x.status for x in ended)
    assert ended
    # outside the window the same balance: its theta_peak at the piece's speeds on some
    # monotone piece of the same family's branch traced without the window (linear
    # interpolation between its points: 0.5 %)
    # (the balance's own speeds: a point's reported speed is its exact orbit's, which
    # beyond an exact fold is not the balance point's)
    checked = 0
    for x in ended:
        (b0,) = [y for y in brs if y.family == x.family]
        for U, pk in zip(_balance_speeds(x)[1:-1:5], x.hb_theta_peak[1:-1:5]):
            vals = _at(_balance_speeds(b0), b0.hb_theta_peak, U)
            if vals:
                assert min(abs(pk - v) / pk for v in vals) < 5e-3, U
                checked += 1
    assert checked >= 3


def test_lowest_speed_combines_the_three_estimates(traced):
    """hb.lowest_speed on the section's branches (the same with the branches' IPOPT
    problems on a pool of processes): the best IPOPT result is the lowest
    located fold (two algorithms on the same equations, 1e-8), Tang's rule lies below it
    within 3 % (as above), no window warning without invalid speeds, and one in
    ``section()`` and the branches' ``ends`` when a branch ends at such a window."""
    from concurrent.futures import ProcessPoolExecutor
    from lco_continuation.hb.lowest_speed import lowest_lco_speed
    model, _, hinge, brs, df = traced
    found = lowest_lco_speed(model, hinge, brs, df, SPEEDS)
    # the branches' IPOPT problems on an executor's processes (as the branches stage runs
    # them on the reference wing): the same results
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = lowest_lco_speed(model, hinge, brs, df, SPEEDS, executor=pool)
    assert pooled.section() == found.section()
    assert found.optimisation["success"] and found.continuation_fold is not None
    assert found.optimisation["speed"] == pytest.approx(found.continuation_fold[0], rel=1e-8)
    assert 0 < (found.optimisation["speed"] - found.tang_rule[0]) / found.optimisation["speed"] < 0.03
    assert found.invalid_window_warning is None and "artefact_warning" not in found.section()
    assert found.message().startswith("lowest LCO speed: IPOPT")
    assert found.section()["continuation_fold"] == {"speed": found.continuation_fold[0],
                                                     "branch": found.continuation_fold[1]}
    b = max(brs, key=len)
    lo, hi = np.percentile(b.speed, [40, 60])
    brw, _ = trace_branches(model, hinge, SPEEDS, TraceOptions(harmonics=DEFAULT_HARMONICS, floquet=False,
                                                               invalid_speeds=((lo, hi),)), df=df)
    assert any("invalid_speed_window" in x.section()["ends"] for x in brw)
    warned = lowest_lco_speed(model, hinge, brw, df, SPEEDS, invalid_speeds=((lo, hi),))
    assert warned.invalid_window_warning and "artefact_warning" in warned.section()


def test_lowest_speed_seed_at_the_fold_gives_the_slowest_points_minimum(traced):
    """IPOPT seeded at a branch's lowest located fold (hb.optimize._branch_seed) ends where
    it ends seeded at the branch's slowest point, which it has to find the fold from by
    itself (the section's branches, H as traced: 1e-8)."""
    from lco_continuation.hb.optimize import _branch_seed, _theta_coefficients, lowest_lco_speed
    model, _, hinge, brs, _ = traced
    compared = 0
    for b in brs:
        theta1, w, U, q = _branch_seed(b)
        j = int(np.argmin(b.speed))
        if U >= b.speed[j]:
            continue                       # no fold below the slowest point: that point is the seed
        k = int(b.continuation_index[j])
        qs = _theta_coefficients(b, b.continuation.u[k])
        slowest = (b.theta1[j], float(b.continuation.monitor["omega"][k]), float(b.speed[j]))
        at_fold = lowest_lco_speed(model, hinge, (theta1, w, U), b.harmonics, coefficients=q)
        at_slowest = lowest_lco_speed(model, hinge, slowest, b.harmonics, coefficients=qs)
        assert at_fold.success and at_slowest.success
        assert at_fold.speed == pytest.approx(at_slowest.speed, rel=1e-8)
        compared += 1
    assert compared >= 1


def _orbit_seed_of(model, hinge, b, i, label="seed"):
    """An OrbitSeed from point i of branch b: its exact orbit sampled on the exact flow."""
    from lco_continuation.hb.orbit_seeds import OrbitSeed
    from lco_continuation.model import piecewise_system
    from lco_continuation.simulate import ExactFlow
    flow = ExactFlow(piecewise_system(model, float(b.speed[i]), hinge))
    T, n = float(b.period[i]), 1024
    theta = flow.propagate(b.state0[i], T, t_eval=np.linspace(0.0, T, n + 1), states=False).theta[:n]
    return OrbitSeed(float(b.speed[i]), T, np.asarray(theta), float(b.theta_peak[i]), label, b.state0[i])


def test_a_branch_seeded_by_one_of_its_orbits_is_the_same_branch(traced):
    """A branch seeded by an exact orbit of a traced branch (hb.orbit_seeds, the route of
    the case key ``branches.seeds``) is reported as lying on it; seeded with no branch
    traced before, it is that branch again: the same curve from an independent seed
    (the same span of speeds and the same located folds) and completed."""
    from lco_continuation.hb.orbit_seeds import trace_from_orbit
    model, _, hinge, brs, _ = traced
    b = max(brs, key=len)
    stable = [i for i in range(len(b)) if b.stable[i]]
    i = stable[len(stable) // 2]
    seed = _orbit_seed_of(model, hinge, b, i)
    opts = TraceOptions(harmonics=b.harmonics)
    lco, outcome = trace_from_orbit(model, hinge, SPEEDS, seed, opts, brs, len(brs) + 1)
    assert lco is None and not outcome.traced and outcome.branch == b.id, outcome
    assert outcome.text.startswith(f"lies on branch {b.id}")
    again, outcome = trace_from_orbit(model, hinge, SPEEDS, seed, opts, [], 1)
    assert again is not None and outcome.traced and again.completed, outcome
    # the same curve: the same span of speeds and the same located folds, to the
    # events' location tolerance (event_tol of the largest step; the speed's scale is a
    # tenth of the range)
    tol = opts.event_tol * opts.ds_max * (SPEEDS[-1] - SPEEDS[0]) / 10
    assert again.speed.min() == pytest.approx(b.speed.min(), abs=tol)
    assert again.speed.max() == pytest.approx(b.speed.max(), abs=tol)

    def folds(lco):
        return sorted(sp["speed"] for sp in lco.special_points
                      if sp["type"] == "fold" and sp["source"] == "harmonic_balance" and sp["located"])
    assert folds(again) == pytest.approx(folds(b), abs=tol)


def test_an_exact_branch_seeded_by_one_of_its_orbits_is_the_same_exact_branch(traced):
    """``branches.seeds`` with ``branches.method: exact`` (hb.orbit_seeds.
    trace_exact_from_orbit: the orbit's own switching sequence, read from the exact flow,
    seeds the switching-time problem): an orbit of a traced exact branch is reported as
    lying on it; seeded with no branch traced before, it is that branch again, from an
    independent seed (the switches of a time-integrated orbit instead of a balance point):
    the same span of speeds and the same located exact folds, completed."""
    from lco_continuation.hb.exact_tracing import trace_exact_branches
    from lco_continuation.hb.orbit_seeds import trace_exact_from_orbit
    from lco_continuation.model import piecewise_system
    from lco_continuation.periodic.branch import BranchEnd
    from lco_continuation.simulate import ExactFlow
    model, _, hinge, _, df = traced
    opts = TraceOptions(harmonics=9)
    ex = trace_exact_branches(model, hinge, SPEEDS, opts, df)
    b = max(ex, key=len)
    stable = [i for i in range(len(b)) if b.stable[i]]
    i = stable[len(stable) // 2]
    seed = _orbit_seed_of(model, hinge, b, i)
    flow = ExactFlow(piecewise_system(model, seed.speed, hinge))
    lco, outcome = trace_exact_from_orbit(model, hinge, SPEEDS, seed, opts, ex, len(ex) + 1, flow)
    assert lco is None and not outcome.traced and outcome.branch == b.id, outcome
    again, outcome = trace_exact_from_orbit(model, hinge, SPEEDS, seed, opts, [], 1, flow)
    assert again is not None and outcome.traced and again.completed, outcome
    assert again.method == "exact" and np.all(again.has_exact_orbit)
    # the same ends (grazing where no excursion is left, at the speed whose
    # located grazing extremum is within 1e-11 of the gap: 1e-4 relative, and the
    # amplitude limit, a step beyond it) and the same located folds (1e-6 of the range)
    ends = [[e for e, _ in x.exact.branches[0].ends] for x in (b, again)]
    assert ends[0] == ends[1] and BranchEnd.GRAZING in ends[0], ends
    graze = [[sp["speed"] for sp in x.special_points if sp["type"] == "grazing"] for x in (b, again)]
    assert graze[0] and len(graze[1]) == len(graze[0])
    for u in graze[0]:
        assert min(graze[1], key=lambda v: abs(v - u)) == pytest.approx(u, rel=1e-4)

    def folds(lco):
        return sorted(sp["speed"] for sp in lco.special_points if sp["type"] == "fold" and sp["located"])
    tol = 1e-6 * (SPEEDS[-1] - SPEEDS[0])
    assert len(folds(b)) >= 1 and folds(again) == pytest.approx(folds(b), abs=tol)
