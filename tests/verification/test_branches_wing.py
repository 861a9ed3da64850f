"""LCO branches of the reference wing (cases/bae2004_wing_freeplay.yaml: the study's plate
wing with free-play, Bae, Inman & Lee 2004; model.npz from the modes, aero and rfa stages,
built once per pytest session by tests/conftest.py).

Periodicity on the wing: sampled points of every traced branch are periodic
orbits of the exported model (model.npz arrays; scipy DOP853, rtol 1e-10, events at the
switches, the step bounded so that no excursion beyond the gap is stepped over): the
state returns to state0 after one period within 1e-6 relative. The comparison with the
study's narrative is in docs/nonlinear.md (no test is tuned to it)."""
import numpy as np
import pytest

from lco_continuation.model import piecewise_system
from lco_continuation.simulate import integrate_events
from lco_continuation.hb.tracing import TraceOptions
from lco_continuation.hb.families import trace_branches
from lco_continuation.model import AeroelasticModel

#: the slow tier (`-m "not slow"` leaves it out): traces the reference wing's branches (about 35 s) and their harmonic convergence
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def wing(reference_wing_rfa):
    case, out, _ = reference_wing_rfa          # tests/conftest.py: built once per pytest session
    model = AeroelasticModel.from_npz(out / "model.npz")
    hinge = case.hinge_law()
    brs, df = trace_branches(model, hinge, case.flight.speeds.values(),
                             TraceOptions(harmonics=9, max_points=80))
    return model, hinge, brs, df


def _integrate(model, hinge, U, x0, T):
    """DOP853 (rtol 1e-10) region by region with terminal events at the breakpoints,
    restarted at each switch (the scipy reference, simulate.integrate_events);
    max_step T/4000 so that no grazing excursion is stepped over."""
    return integrate_events(piecewise_system(model, U, hinge), x0, T, method="DOP853",
                            rtol=1e-10, max_step=T / 4000).x_end


def test_wing_families_are_traced(wing):
    """Every describing-function family within the tabulated aerodynamics seeds a
    harmonic-balance branch (or lies on one already traced), and most points of each
    branch carry an exact orbit."""
    _, _, brs, df = wing
    assert len(df.families) >= 3
    assert len(brs) >= 3
    for b in brs:
        assert len(b) >= 5
        assert b.has_exact_orbit.mean() >= 0.3, (b.id, b.family)


def test_wing_points_are_periodic_orbits_of_the_exported_model(wing):
    model, hinge, brs, _ = wing
    checked = 0
    for b in brs:
        exact = np.flatnonzero(b.has_exact_orbit)
        for i in exact[np.linspace(0, exact.size - 1, min(3, exact.size)).astype(int)]:
            x0, T = b.state0[i], b.period[i]
            xT = _integrate(model, hinge, b.speed[i], x0, T)
            assert np.linalg.norm(xT - x0) <= 1e-6 * np.linalg.norm(x0), (b.id, i)
            checked += 1
    assert checked >= 6


@pytest.fixture(scope="module")
def lco3(wing, reference_wing_rfa):
    """The study's LCO 3 (the describing-function family nearest 81 Hz), traced finely
    (step bound 0.06: about 200 points over 189-300 m/s, as benchmarks/branches.py) with
    the number of harmonics by convergence (the case's default)."""
    from dataclasses import replace
    case = reference_wing_rfa[0]
    model, hinge, _, df = wing
    fam = min(df.families, key=lambda f: abs(np.median(f.frequency_hz) - 81.0))
    brs, _ = trace_branches(model, hinge, case.flight.speeds.values(),
                            TraceOptions(harmonics=None, ds_max=0.06, max_points=600),
                            df=replace(df, families=(fam,)))
    assert len(brs) == 1
    return brs[0]


def test_lco3_harmonic_convergence(lco3):
    """Harmonic convergence on the wing: with H by convergence the balance's theta_peak is
    within 1 % of the exact orbit's at every point of LCO 3, and the record shows it
    against H: H = 9 (enough for the typical section) is more than 1 % off (the switches
    excite the 1.2 kHz mode of the stiff hinge, about the 15th harmonic of the LCO)."""
    from lco_continuation.hb.tracing import hb_error
    assert lco3.has_exact_orbit.mean() >= 0.97
    assert hb_error(lco3) <= 0.01
    rec = lco3.harmonic_convergence
    assert [r["branch_error"] for r in rec if r["harmonics"] == lco3.harmonics and "branch_error" in r] \
        == [pytest.approx(hb_error(lco3))]
    errs9 = [r.get("seed_error", r.get("branch_error")) for r in rec if r["harmonics"] == 9]
    assert errs9 and errs9[0] > 0.01
    assert lco3.harmonics > 9


def test_lco3_has_an_exact_orbit_at_every_point(wing, lco3):
    """The benchmark's branch (benchmarks/branches.py, LCO 3): an exact orbit with Floquet multipliers at every
    point, the lower (unstable) part too (excursions across the gap edges appear and
    vanish along it), except next to a fold of the balance (where the exact fold lies a
    little away, so that the exact orbit at the balance's speed may not exist: at most
    3 % of the points, each within 1 % of a reported fold's speed; observed: 0.3 %);
    sampled points of both
    parts are periodic orbits of the exported model (DOP853, 1e-6)."""
    model, hinge, _, _ = wing
    b = lco3
    assert len(b) >= 150
    folds = np.array([sp["speed"] for sp in b.special_points if sp["type"] == "fold"])
    miss = np.flatnonzero(~b.has_exact_orbit)
    assert miss.size <= 0.03 * len(b)
    for i in miss:
        assert folds.size and np.min(np.abs(folds - b.speed[i])) <= 0.01 * b.speed[i], b.speed[i]
    assert all((s is not None) == ok for s, ok in zip(b.stable, b.has_exact_orbit))
    d = hinge.freeplay
    lower = np.flatnonzero(b.theta_peak < 1.45 * d)
    upper = np.flatnonzero(b.theta_peak > 2.0 * d)
    assert lower.size >= 10 and upper.size >= 10
    for idx in (lower, upper):
        for i in idx[np.linspace(0, idx.size - 1, 3).astype(int)]:
            xT = _integrate(model, hinge, b.speed[i], b.state0[i], b.period[i])
            assert np.linalg.norm(xT - b.state0[i]) <= 1e-6 * np.linalg.norm(b.state0[i]), i


def test_lco1_symmetry_breaking_pitchfork(wing, reference_wing_rfa):
    """Between two symmetry-breaking points of LCO 1 (reported where the half-period
    map's multiplier passes +1, located on its exact branch, so at a fixed H = 21: the
    first two near 100.4 and 101.5 m/s, between 95 and 110 m/s), the symmetric orbit
    (theta(t + T/2) = -theta(t)) is unstable through a real multiplier above 1, and a
    stable asymmetric LCO exists: time integration (exact flow) from the perturbed
    symmetric orbit settles on it; it is a periodic orbit of the exported model (DOP853,
    1e-6) with |theta_max + theta_min| above 1e-3 delta (about 4e-3 delta at 100.8 m/s,
    growing from zero at the pitchfork; the symmetric orbit's half-period symmetry holds
    to 1e-7), and its multipliers are inside the unit circle."""
    from dataclasses import replace
    from lco_continuation.model import piecewise_system
    from lco_continuation.periodic.shooting import shoot
    from lco_continuation.simulate.exact import ExactFlow
    model, hinge, _, df = wing
    fam = min(df.families, key=lambda f: abs(np.median(f.frequency_hz) - 15.0))
    brs, _ = trace_branches(model, hinge, reference_wing_rfa[0].flight.speeds.values(), TraceOptions(harmonics=21),
                            df=replace(df, families=(fam,)))
    b = brs[0]
    bps = sorted(sp["speed"] for sp in b.special_points if sp["type"] == "symmetry_breaking")
    pair = [(u1, u2) for u1, u2 in zip(bps[:-1], bps[1:]) if 95 < u1 < u2 < 110]
    assert pair, bps
    # the branch's point between the pair nearest its middle, at that point's own speed
    # (the branch may have few points there: shooting starts from its orbit)
    u1, u2 = pair[0]
    inside = np.flatnonzero((b.speed > u1) & (b.speed < u2))
    assert inside.size, (u1, u2)
    i = int(inside[np.argmin(np.abs(b.speed[inside] - 0.5 * (u1 + u2)))])
    U = float(b.speed[i])
    flow = ExactFlow(piecewise_system(model, U, hinge))
    sym = shoot(flow, b.state0[i], b.period[i])
    assert sym.converged and not sym.stable
    half = flow.propagate(sym.state0, 0.5 * sym.period).x_end
    assert np.linalg.norm(half + sym.state0) <= 1e-7 * np.linalg.norm(sym.state0)
    mu = sym.multipliers[1:]
    crit = mu[np.argmax(np.abs(mu))]
    assert abs(crit.imag) < 1e-9 and crit.real > 1.0
    w, V = np.linalg.eig(sym.monodromy)
    v = np.real(V[:, int(np.argmin(np.abs(w - crit)))])
    x = sym.state0 + 1e-3 * np.linalg.norm(sym.state0) * v / np.linalg.norm(v)
    x = flow.propagate(x, 400 * sym.period, states=False).x_end
    asym = shoot(flow, x, sym.period)
    assert asym.converged and asym.stable
    lo, hi = asym.theta_range
    assert abs(hi + lo) > 1e-3 * hinge.freeplay
    xT = _integrate(model, hinge, U, asym.state0, asym.period)
    assert np.linalg.norm(xT - asym.state0) <= 1e-6 * np.linalg.norm(asym.state0)


@pytest.fixture(scope="module")
def flutter_mode_bilinear(wing):
    """(case, hinge law, branch): the flutter-mode family of cases/bae2004_wing_bilinear.yaml
    (the reference wing's model.npz, its hinge law) traced with H by convergence (the
    case's default)."""
    from dataclasses import replace
    from pathlib import Path
    from lco_continuation.cases import load_case
    from lco_continuation.nonlinear.describing import describing_function_branches
    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "bae2004_wing_bilinear.yaml")
    model = wing[0]
    hinge = case.hinge_law()
    df = describing_function_branches(model, hinge, case.flight.speeds.values(), amplitude_max=20.0)
    fam = min(df.families, key=lambda f: abs(np.median(f.frequency_hz) - 30.0))
    brs, _ = trace_branches(model, hinge, case.flight.speeds.values(),
                            TraceOptions(harmonics=None), df=replace(df, families=(fam,)))
    assert len(brs) == 1
    return case, hinge, brs[0]


def _flutter_mode_of_run(res) -> dict:
    """The flutter-mode branch (about 30 Hz) of a run's results.json."""
    hb = [b for b in res["branches"] if b["method"] == "harmonic_balance"]
    return min(hb, key=lambda b: abs(np.median([p["frequency_hz"] for p in b["points"]]) - 30.0))


def _check_flutter_mode_ladder(harmonics, exact_fraction, record, error):
    """The flutter-mode branch's harmonic ladder (see the two tests below)."""
    assert exact_fraction >= 0.97
    tried = {r["harmonics"]: r.get("branch_error", r.get("seed_error")) for r in record}
    assert harmonics > 27
    assert 27 in tried and tried[27] > 0.01
    traced = [r["branch_error"] for r in record if r.get("branch_error") is not None]
    assert error <= 0.01 or error == min(traced)


def test_flutter_mode_branch_harmonic_convergence(flutter_mode_bilinear):
    """Harmonic convergence on the wing's bending-torsion flutter-mode family (about 30 Hz,
    born at the linear flutter speed with the full hinge stiffness), bilinear a = 0.1:
    the 1.2 kHz hinge mode is about the 40th harmonic of this LCO, so H = 27 leaves the
    balance more than 1 % off the exact orbits and the convergence ladder goes on past it
    (docs/nonlinear.md: the case's run keeps H = 63, 3.2 % off over a branch to the
    amplitude limit, where the seeds at H = 27 are 1.8 % off: large orbits excite the
    hinge mode more): the branch kept is within 1 % or the closest of those traced, and
    its reported values are the exact orbits' (at 97 % of its points or more)."""
    from lco_continuation.hb.tracing import hb_error
    _, _, b = flutter_mode_bilinear
    _check_flutter_mode_ladder(b.harmonics, float(b.has_exact_orbit.mean()), b.harmonic_convergence, hb_error(b))


def test_flutter_mode_branch_harmonic_convergence_free_play(reference_wing_run):
    """The same on the free-play case, read from its whole run (tests/conftest.py; the
    branches stage traces the family as the test above does): the case keeps H = 51,
    0.87 % off."""
    _, _, res = reference_wing_run
    b = _flutter_mode_of_run(res)
    c = b["exact_orbits"]
    _check_flutter_mode_ladder(b["harmonics"], c["with_orbit"] / c["points"], b["harmonic_convergence"],
                               b["hb_theta_peak_error"])


def _check_flutter_limit(speed, theta_peak, freeplay):
    top = int(np.argmax(theta_peak))
    assert theta_peak[top] >= 15 * freeplay
    assert speed[top] == pytest.approx(275.26, rel=0.002)


def test_flutter_mode_branch_reaches_the_flutter_limit(flutter_mode_bilinear):
    """The flutter limit on the flutter-mode family (bilinear a = 0.1): theta_peak grows
    towards the amplitude bound (20 delta) as the speed approaches the linear flutter
    speed with the full stiffness (root locus 275.26 m/s, the flutter stage of the
    case)."""
    _, hinge, b = flutter_mode_bilinear
    _check_flutter_limit(b.speed, b.theta_peak, hinge.freeplay)


def test_flutter_mode_branch_reaches_the_flutter_limit_free_play(reference_wing_run):
    """The same on the free-play case's run."""
    case, _, res = reference_wing_run
    b = _flutter_mode_of_run(res)
    _check_flutter_limit(np.array([p["speed"] for p in b["points"]]),
                         np.array([p["theta_peak"] for p in b["points"]]), case.freeplay_rad)
