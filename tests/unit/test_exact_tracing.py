"""Branches of exact orbits alone (hb/exact_tracing.py, ``branches.method: exact``) on the
Conner et al. (1997) typical section with flap free-play: they reproduce the
harmonic-balance branches within the balance's own stated error (hb_error: its theta_peak
against the exact orbits at its points), every point is an exact orbit with multipliers,
the lowest LCO speed is the exact fold that the balance's fold approximates, and the
stage writes them from a case file."""
import numpy as np
import pytest

from lco_continuation.api import typical_section_model
from lco_continuation.cases import load_case
from lco_continuation.hb.exact_tracing import trace_exact_branches
from lco_continuation.hb.tracing import TraceOptions, hb_error
from lco_continuation.hb.families import trace_branches
from lco_continuation.nonlinear.describing import describing_function_branches
from lco_continuation.periodic.correspondence import orbits_along

SPEEDS = np.arange(2.0, 26.01, 0.25)
CASE = "cases/conner1997_typical_section.yaml"


@pytest.fixture(scope="module")
def both():
    case = load_case(CASE)
    model, hinge = typical_section_model(case), case.hinge_law()
    df = describing_function_branches(model, hinge, SPEEDS)
    exact = trace_exact_branches(model, hinge, SPEEDS, TraceOptions(harmonics=9), df)
    balance, _ = trace_branches(model, hinge, SPEEDS, TraceOptions(harmonics=9), df=df)
    return hinge, exact, balance


def test_every_point_is_an_exact_orbit_with_multipliers(both):
    _, exact, _ = both
    assert len(exact) == 3
    for b in exact:
        assert b.method == "exact" and b.completed, b.reason
        assert np.all(b.has_exact_orbit) and all(s is not None for s in b.stable)
        assert np.all(np.isfinite(b.max_floquet_modulus)) and np.all(b.theta1 > 0)
        assert b.ends                                   # grazing or amplitude, as the case's


def test_exact_branches_reproduce_the_balance_within_its_error(both):
    """At each balance point (H = 9) the exact-only branch's orbit at the point's speed
    differs from the balance's theta_peak by no more than the balance's stated error,
    over the balance's whole speed range."""
    hinge, exact, balance = both
    d = hinge.freeplay
    for hb in balance:
        err = hb_error(hb)
        e = min(exact, key=lambda x: abs(np.median(x.frequency_hz) - np.median(hb.frequency_hz)))
        eb = e.exact.branches[0]
        assert eb.value.min() <= hb.speed.min() * (1 + 1e-3) and eb.value.max() >= hb.speed.max() * (1 - 1e-3)
        ats = orbits_along(eb, hb.speed, hb.hb_theta_peak, hb.period, 2.4, d)
        own = [(at, i) for i, at in enumerate(ats) if at.orbit is not None and not at.projected]
        assert len(own) >= 0.95 * len(hb), (len(own), len(hb))
        for at, i in own:
            pk = max(abs(at.theta_range[0]), abs(at.theta_range[1]))
            assert abs(hb.hb_theta_peak[i] / pk - 1) <= err * (1 + 1e-3) + 1e-9, (hb.speed[i], err)


def test_theta1_is_the_orbits_first_harmonic(both):
    """theta1 of an exact point (closed-form first Fourier coefficient) against the FFT
    of theta sampled along the orbit."""
    from lco_continuation.periodic.switching import state_at
    _, exact, _ = both
    b = exact[0]
    eb = b.exact.branches[0]
    i = len(eb) // 2
    orb = eb.orbits[i]
    n = 4096
    t = np.arange(n) * orb.period / n
    C = orb.regions.flows[0].C
    theta = np.array([C @ state_at(orb, tk) for tk in t])
    c1 = 2 * np.fft.rfft(theta)[1] / n
    assert b.theta1[i] == pytest.approx(abs(c1), rel=1e-5)


def test_lowest_speed_is_the_exact_fold(tmp_path):
    """Through the stage from a case file (``branches.method: exact``, with a seed):
    results.json branches of method "exact", every point with an exact orbit, the lowest
    LCO speed the exact fold near 3.892 m/s (the balance's at H = 9: 3.8919,
    docs/nonlinear.md); the seed (a time response at 15 m/s from 2 delta over 20 s,
    which settles on the section's high-frequency LCO, as the case's own time response
    does) found on one of the branches, as branches_summary.json says."""
    import json
    import yaml
    from pathlib import Path
    from lco_continuation.cases import parse_case
    from lco_continuation.pipeline import run_case
    data = yaml.safe_load(Path(CASE).read_text())
    data.setdefault("branches", {}).update(method="exact", seeds=[{"speed": 15.0, "theta0_over_delta": 2.0,
                                                                   "duration": 20.0}])
    res = run_case(parse_case(data), tmp_path, only=["branches"], quiet=True, log=lambda m: None)
    brs = res["branches"]
    assert brs and all(b["method"] == "exact" for b in brs)
    assert all(b["exact_orbits"]["with_orbit"] == b["exact_orbits"]["points"] == len(b["points"]) for b in brs)
    low = res["lowest_lco_speed"]
    assert low["kind"] == "fold" and low["method"] == "exact" and low["speed"] == pytest.approx(3.8922, abs=2e-4)
    (seed,) = json.loads((tmp_path / "branches_summary.json").read_text())["seeds"]
    assert seed["branch"] in [b["id"] for b in brs] and not seed["traced"], seed
    assert seed["outcome"].startswith(f"lies on branch {seed['branch']}"), seed


def test_exact_method_refuses_a_hinge_parameter():
    import yaml
    from pathlib import Path
    from lco_continuation.cases import parse_case
    data = yaml.safe_load(Path(CASE).read_text())
    data.setdefault("branches", {}).update(method="exact", parameter="stiffness")
    with pytest.raises(Exception, match="continues in speed only"):
        parse_case(data)


def test_further_seeds_lie_outside_the_covered_speeds_nearest_first():
    """exact_tracing._seed_points: with no branch yet the family's points from the middle
    outwards; once branches cover some speeds, only the points outside them, nearest to
    a covered end first, none tried twice."""
    from lco_continuation.hb.exact_tracing import _seed_points

    class Family:                                     # the points' speeds: 100, 110, ..., 200
        speed = np.linspace(100.0, 200.0, 11)

        def __len__(self):
            return 11
    fam = Family()
    first = _seed_points(fam, [], 3, set())
    assert first[0] == 5 and len(first) == 3                         # the middle first
    picks = _seed_points(fam, [(128.0, 161.0)], 8, set())            # 130-160 covered
    assert picks == [2, 7, 1, 8, 0, 9, 10]                           # 120 (8 off), 170 (9), ...
    assert _seed_points(fam, [(128.0, 161.0)], 3, {2, 7}) == [1, 8, 0]
    assert _seed_points(fam, [(100.0, 200.0)], 8, set()) == []


def test_a_branch_over_a_later_one_is_contained():
    """exact_tracing.contained: a curve lying on another within 1e-4 in the point's own
    scaled plane (and 1 % in frequency) is contained; shifted by 1e-3 in theta_peak,
    at another frequency, or reaching beyond the other's end, it is not (the a = 0.2
    wing's flutter-mode family: a further branch retraced the first one's 275.16-276.52
    m/s, which is then left out)."""
    from lco_continuation.hb.exact_tracing import contained
    s = np.linspace(0.0, 1.0, 400)
    later = np.column_stack([275.0 + 4.0 * s, 0.01 * (1.0 + s + 0.3 * np.sin(9 * s)), 30.0 + s])
    part = later[40:120] + np.array([0.0, 0.0, 0.0])
    sub = 0.5 * (part[:-1] + part[1:])            # between the later branch's points
    assert contained(sub, later)
    assert not contained(sub * np.array([1.0, 1.001, 1.0]), later)
    assert not contained(sub + np.array([0.0, 0.0, 3.0]), later)
    beyond = np.vstack([sub, [[280.0, 0.03, 31.0]]])
    assert not contained(beyond, later)
    assert not contained(later, sub)


def test_a_point_past_the_amplitude_limit_need_not_lie_on_the_later_branch():
    from lco_continuation.hb.exact_tracing import contained
    s = np.linspace(0.0, 1.0, 400)
    later = np.column_stack([275.0 + 4.0 * s, 0.01 * (1.0 + s), 30.0 + s])
    sub = 0.5 * (later[40:120][:-1] + later[40:120][1:])
    past = np.vstack([[[275.1, 0.0305, 30.02]], sub])      # one step beyond 0.03 rad
    assert not contained(past, later)
    assert contained(past, later, theta_max=0.03)


def test_branches_renumbered_with_the_change_logged():
    """Branches left out (lying on a later one of their family) leave gaps in the
    numbers the trace logged; the results number 1, 2, ... and the log says which
    logged branch became which."""
    from dataclasses import dataclass
    from lco_continuation.hb.exact_tracing import _renumbered

    @dataclass(frozen=True)
    class Branch:
        id: int
        family: str

    lines = []
    out = _renumbered([Branch(1, "DF 1"), Branch(3, "DF 2"), Branch(4, "DF 2")], lines.append)
    assert [b.id for b in out] == [1, 2, 3]
    assert [b.family for b in out] == ["DF 1", "DF 2", "DF 2"]
    assert lines == ["branch 3 (DF 2) is branch 2 of the results", "branch 4 (DF 2) is branch 3 of the results"]
    lines.clear()
    assert _renumbered(out, lines.append) == out and lines == []
