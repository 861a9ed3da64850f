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
from lco_continuation.hb.tracing import TraceOptions, _Tracer, hb_error, trace_branches
from lco_continuation.nonlinear.describing import describing_function_branches
from lco_continuation.periodic.branch import ExactOptions, orbit_at, trace_orbits
from lco_continuation.section.model import typical_section_model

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


def test_grazing_points_at_the_gap_edge(section, branch):
    hinge = section[1]
    d = hinge.freeplay
    graze = [sp for sp in branch.special_points if sp.type == "grazing" and sp.located]
    assert graze
    for sp in graze:
        assert abs(abs(sp.theta) - d) <= 1e-9 * d, (sp.value, sp.detail, sp.theta / d)


def test_exact_fold_within_the_balance_error(section, branch):
    model, hinge = section[0], section[1]
    brs, _ = trace_branches(model, hinge, SPEEDS, TraceOptions(harmonics=9))
    low = brs[int(np.argmin([b.speed.min() for b in brs]))]
    err = hb_error(low)
    hb_fold = min(sp["speed"] for sp in low.special_points
                  if sp["type"] == "fold" and sp["source"] == "harmonic_balance")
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
        at = orbit_at(branch, value, float(branch.theta_peak[i]), branch.orbits[i].period, 2.4, hinge.freeplay)
        assert at.orbit is not None, at.reason
        x0 = at.orbit.x0
        xT = _integrate(model, hinge, value, x0, at.orbit.period)
        assert np.linalg.norm(xT - x0) <= 1e-8 * np.linalg.norm(x0)
