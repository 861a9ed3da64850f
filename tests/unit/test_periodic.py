"""The periodic-orbit layer (lco_continuation/periodic) on the Conner et al. (1997)
typical section with flap free-play (cases/conner1997_typical_section.yaml):

* the switching-time problem's Jacobian, the parameter column included (Frechet
  derivative of the exponentials), equals central differences of its residual;
* the exact branch of the lowest family, continued through its switching-sequence
  changes: each located grazing point has theta at the gap edge to 1e-9 delta, each
  exact fold lies within the balance's stated error of the balance's fold, and orbits
  read from the branch close under scipy's DOP853 (events at the gap edges).
"""
import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.hb.exact import seed_orbit
from lco_continuation.hb.tracing import TraceOptions, _Tracer, hb_error
from lco_continuation.hb.families import trace_branches
from lco_continuation.nonlinear.describing import describing_function_branches
from lco_continuation.periodic.branch import ExactOptions, trace_orbits
from lco_continuation.periodic.correspondence import orbits_along
from lco_continuation.api import typical_section_model

SPEEDS = np.arange(2.0, 26.01, 0.25)


@pytest.fixture(scope="module")
def section():
    case = load_case("cases/conner1997_typical_section.yaml")
    model, hinge = typical_section_model(case), case.hinge_law()
    df = describing_function_branches(model, hinge, SPEEDS)
    fam = df.families[0]
    j = len(fam) // 2
    tr = _Tracer(model, hinge, TraceOptions(harmonics=9), SPEEDS)
    hb, u, p = tr.seed(fam.amplitude[j], fam.omega[j], fam.speed[j])
    problem, orbit = seed_orbit(hb, u, p)
    return model, hinge, hb, problem, orbit


def test_switching_jacobian_equals_central_differences(section):
    _, _, _, problem, orbit = section
    cp = problem.continuation_problem()
    u, p = problem.pack(orbit.x0, orbit.durations, orbit.value)
    F, J = cp.evaluate(u, p)
    assert np.abs(F).max() < 1e-9
    z = np.append(u, p)
    Jfd = np.empty_like(J)
    for i in range(z.size):
        h = 1e-6 * max(1.0, abs(z[i]))
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        Jfd[:, i] = (cp.evaluate(zp[:-1], zp[-1])[0] - cp.evaluate(zm[:-1], zm[-1])[0]) / (2 * h)
    assert np.abs(J - Jfd).max() <= 1e-7 * np.abs(J).max()
    assert np.abs(J[:, -1] - Jfd[:, -1]).max() <= 1e-6 * np.abs(J[:, -1]).max()


@pytest.fixture(scope="module")
def branch(section):
    _, hinge, _, problem, orbit = section
    return trace_orbits(problem, orbit, ExactOptions(p_min=SPEEDS[0], p_max=SPEEDS[-1],
                                                     theta_max=20 * hinge.freeplay))


@pytest.fixture(scope="module")
def balance(section):
    model, hinge = section[0], section[1]
    return trace_branches(model, hinge, SPEEDS, TraceOptions(harmonics=9))[0]


def test_grazing_points_at_the_gap_edge(section, branch):
    hinge = section[1]
    d = hinge.freeplay
    graze = [sp for sp in branch.special_points if sp.type == "grazing" and sp.located]
    assert graze
    for sp in graze:
        assert abs(abs(sp.theta) - d) <= 1e-9 * d, (sp.value, sp.detail, sp.theta / d)


def test_exact_fold_within_the_balance_error(balance, branch):
    brs = balance
    low = brs[int(np.argmin([b.speed.min() for b in brs]))]
    err = hb_error(low)
    hb_fold = min(sp["speed"] for sp in low.special_points
                  if sp["type"] == "fold" and sp.get("source", "harmonic_balance") == "harmonic_balance")
    folds = [sp.value for sp in branch.special_points if sp.type == "fold"]
    assert folds
    assert min(abs(f - hb_fold) for f in folds) <= max(err, 1e-3) * hb_fold


def test_orbits_read_from_the_branch_close_under_dop853(section, branch):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).parents[1] / "verification" / "test_branches_section.py"
    spec = importlib.util.spec_from_file_location("dop853_across_switches", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    _integrate = mod._integrate                 # DOP853 with events at the gap edges
    model, hinge = section[0], section[1]
    for value in (8.0, 14.0, 20.0):
        i = int(np.argmin(np.abs(branch.value - value)))
        at = orbits_along(branch, value, branch.theta_peak[i], branch.orbits[i].period, 2.4, hinge.freeplay)[0]
        assert at.orbit is not None, at.reason
        x0 = at.orbit.x0
        xT = _integrate(model, hinge, value, x0, at.orbit.period)
        assert np.linalg.norm(xT - x0) <= 1e-8 * np.linalg.norm(x0)


@pytest.mark.slow
def test_every_balance_point_is_certified_or_names_the_bound(balance):
    """Every balance point has an exact orbit with multipliers, or its reason names the
    fold or the end of the exact branch that bounds it."""
    brs = balance
    total = found = 0
    for b in brs:
        total += len(b)
        found += int(b.has_exact_orbit.sum())
        for ok, why in zip(b.has_exact_orbit, b.exact_reason):
            assert ok or ("fold" in why or "end of the exact branch" in why or "off the balance" in why), why
        assert all((s is not None) == ok for s, ok in zip(b.stable, b.has_exact_orbit))
    assert found > 0


def test_multipliers_equal_a_finite_difference_monodromy(section, branch):
    """The exact multipliers (product of the segments' exponentials) against central
    differences of the exact flow over one period (simulate.exact.ExactFlow), at orbits
    away from grazing."""
    from lco_continuation.model.piecewise import piecewise_system
    from lco_continuation.simulate.exact import ExactFlow
    model, hinge = section[0], section[1]
    for value in (8.0, 14.0, 20.0):               # away from grazing (the flow map is not smooth there)
        i = int(np.argmin(np.abs(branch.value - value)))
        at = orbits_along(branch, value, branch.theta_peak[i], branch.orbits[i].period, 2.4, hinge.freeplay)[0]
        orb, fq = at.orbit, at.floquet
        flow = ExactFlow(piecewise_system(model, orb.value, hinge))
        x0, T = orb.x0, orb.period
        # each state perturbed in proportion to its own size (the states' scales differ
        # by orders of magnitude)
        hs = 1e-6 * np.maximum(np.abs(x0), 1e-3 * np.abs(x0).max())
        M = np.column_stack([(flow.propagate(x0 + h * e, T).x_end - flow.propagate(x0 - h * e, T).x_end) / (2 * h)
                             for h, e in zip(hs, np.eye(x0.size))])
        fd = np.sort(np.abs(np.linalg.eigvals(M)))
        assert np.allclose(np.sort(np.abs(fq.multipliers)), fd, rtol=1e-5, atol=1e-5)


def test_a_point_beyond_the_exact_fold_reads_the_orbit_nearest_along_the_branch(section, branch):
    """periodic.correspondence: a point 1e-3 m/s beyond the exact fold (where the
    balance's own fold lies, 3.8919 m/s at H = 9) has no orbit at its speed; it reads the
    exact orbit nearest to it along the branch, on the normal hyperplane, at that
    orbit's own speed (on the branch's side of the fold), and says which fold."""
    hinge = section[1]
    d = hinge.freeplay
    fold = min((sp for sp in branch.special_points if sp.type == "fold"), key=lambda sp: sp.value)
    pk = max(abs(fold.theta_range[0]), abs(fold.theta_range[1]))
    at = orbits_along(branch, fold.value - 1e-3, pk, fold.orbit.period, 2.4, d)[0]
    assert at.orbit is not None and at.projected
    assert at.orbit.value >= fold.value * (1 - 1e-9) and at.orbit.value - fold.value < 1e-3
    assert f"{fold.value:.6g}" in at.reason
    # the orbit is a solution of its switching problem at its own speed
    assert at.orbit.residual <= 1e-8


def test_orbits_beside_a_grazing_point_grow_their_excursion_as_the_square_root(section, branch):
    """periodic.correspondence next to a grazing point where an excursion appears (the
    first orbit of a piece, with a zero-length segment): the orbits read at 1 % and 4 %
    of the next interval are certified solutions at those speeds, and the new
    excursion's duration doubles between them, as the square root of the distance from
    grazing (di Bernardo et al. 2008, sec. 7.4: for a linear field beside a grazing
    tangency the penetration time scales as sqrt(U - U_g)), to 5 %."""
    d = section[1].freeplay
    starts = [i for i in range(1, len(branch) - 1)
              if branch.piece[i] != branch.piece[i - 1] and branch.piece[i + 1] == branch.piece[i]
              and np.any(branch.orbits[i].durations <= 1e-12 * branch.orbits[i].period)]
    assert starts, "the section's branch has a grazing point where an excursion appears"
    i = starts[0]
    k = int(np.argmin(branch.orbits[i].durations))
    taus = []
    for w in (0.01, 0.04):
        v = branch.value[i] + w * (branch.value[i + 1] - branch.value[i])
        pk = (1 - w) * branch.theta_peak[i] + w * branch.theta_peak[i + 1]
        per = (1 - w) * branch.orbits[i].period + w * branch.orbits[i + 1].period
        at = orbits_along(branch, v, pk, per, 2.4, d)[0]
        assert at.orbit is not None and not at.projected and at.orbit.value == pytest.approx(v, abs=1e-12)
        assert at.orbit.residual <= 1e-8
        taus.append(at.orbit.durations[k])
    assert taus[1] / taus[0] == pytest.approx(2.0, rel=0.05)
