"""An exact branch through a grazing-induced fold: where an interior extremum reaches a
gap edge and the switching sequence with the new excursion has no orbit beyond that
grazing point, the branch turns back there and goes on with the new sequence on the near
side (periodic/branch._split_start).

The model: the reference wing (cases/bae2004_wing_freeplay.yaml: its planform refitted to
every linear target on `aero.richardson`, docs/structure.md), K_theta = 3000 N m/rad,
free-play 0.125 deg; model.npz from the modes, aero and rfa stages, built here (not the
fixture shared by the other reference-wing tests, so that this test runs beside them on
pytest-xdist). Its flutter-mode family (about 30 Hz) meets such a grazing
point near 275.95 m/s. Checked: the family's exact branch, traced alone from its
describing-function seeds (`branches.method: exact`), is one branch over 275.3-293 m/s, every point a
certified orbit, with the grazing point located on it; so it is from the case's own
seeds (H = 9). Also traced alone: LCO 1 (about
15 Hz), one branch through a tangle of grazing points at 33-40 m/s and another at 88-105
m/s, from the grazing end near 77 m/s round its fold near 32.8 m/s and along its upper
sheet to the grazing end near 178 m/s (each new excursion entered in the direction in
which it lengthens), and LCO 3
(about 81 Hz), through a grazing point where an in-gap segment between two excursions
vanishes and its neighbours' end crossings turn tangential."""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.hb.exact_tracing import trace_exact_branches
from lco_continuation.hb.tracing import TraceOptions
from lco_continuation.model import AeroelasticModel
from lco_continuation.nonlinear.describing import describing_function_branches
from lco_continuation.pipeline import run_case

#: the slow tier: the wing's modes, aero (two grids), rfa and the exact branches (about
#: 2 min); the module's tests share one model, in one pytest-xdist worker
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("exact_wing")]

CASE = Path(__file__).resolve().parents[2] / "cases" / "bae2004_wing_freeplay.yaml"


@pytest.fixture(scope="module")
def wing(tmp_path_factory):
    """(model, hinge law, speeds, describing-function families) of the case."""
    case = load_case(CASE)
    out = tmp_path_factory.mktemp("exact_wing")
    run_case(case, out, only=["rfa"], quiet=True, log=lambda m: None)
    model = AeroelasticModel.from_npz(out / "model.npz")
    hinge = case.hinge_law()
    speeds = np.arange(10.0, 300.01, 5.0)
    return model, hinge, speeds, describing_function_branches(model, hinge, speeds, amplitude_max=20.0)


def _family(df, hz):
    return min(df.families, key=lambda f: abs(np.median(f.frequency_hz) - hz))


def test_exact_branch_turns_back_at_a_grazing_point(wing):
    model, hinge, speeds, df = wing
    fam = _family(df, 30.2)
    assert 29.0 < np.median(fam.frequency_hz) < 31.5
    from dataclasses import replace
    lines = []
    out = trace_exact_branches(model, hinge, speeds, TraceOptions(harmonics=51), replace(df, families=(fam,)),
                               log=lines.append)
    assert len(out) == 1, lines
    b = out[0]
    assert np.min(b.speed) < 275.5 and np.max(b.speed) > 292.0, (np.min(b.speed), np.max(b.speed), b.status)
    assert np.all(b.has_exact_orbit)
    grazing = [sp["speed"] for sp in b.special_points if sp["type"] == "grazing"]
    assert any(275.5 < u < 276.5 for u in grazing), grazing


def _alone(wing, hz):
    """The exact branches of the family nearest ``hz`` traced alone (the case's seeds:
    H = 9), with the log."""
    from dataclasses import replace
    model, hinge, speeds, df = wing
    lines = []
    out = trace_exact_branches(model, hinge, speeds, TraceOptions(harmonics=9),
                               replace(df, families=(_family(df, hz),)), log=lines.append)
    return out, lines


def test_flutter_mode_family_alone_from_the_case_seeds_runs_whole(wing):
    """The flutter-mode family (about 30 Hz) from the case's seeds (H = 9): one branch,
    every point a certified orbit, from the amplitude limit next to the linear flutter
    speed (275.26 m/s) to the grazing point near 293.1 m/s where no excursion is left,
    through the tangle of sequence changes at 275.9-276.2 m/s, where its orbits have
    five excursions per half period and the switching problem's residual is evaluated
    with a noise of 3-4e-9 (the continuation's noise_floor accepts its points there),
    and through the rise to 20 delta, where the orbits outgrow the seed's states'
    scales by far (the piece goes on rescaled)."""
    out, lines = _alone(wing, 30.2)
    assert len(out) == 1, lines
    b = out[0]
    assert b.completed and np.all(b.has_exact_orbit), b.status
    assert np.min(b.speed) < 275.3 and 293.0 < np.max(b.speed) < 293.2, (np.min(b.speed), np.max(b.speed))
    assert sorted(e.name for e, _ in b.exact.branches[0].ends) == ["AMPLITUDE_LIMIT", "GRAZING"]


def test_lco1_alone_runs_from_grazing_to_grazing_over_both_sheets(wing):
    """LCO 1 (about 15 Hz at its seed): one branch, every point a certified orbit, over
    the low speeds where the study's LCO 1 lives (35-58 m/s included): from the grazing
    point near 77 m/s where no excursion is left (14.5 Hz), round the fold near 32.8 m/s
    and through the tangles of grazing points at 33-40 and 88-105 m/s, along the upper
    sheet (16.0-16.7 Hz at 50-100 m/s, theta_peak 1.03-1.06 delta: the harmonic
    balance's sheet) to the grazing point near 178.4 m/s (19.0 Hz). Both ends grazing:
    where the sheet passes its own orbits in a tangle the branch does not take them for
    a closed loop."""
    from lco_continuation.periodic.branch import BranchEnd
    _, hinge, _, _ = wing
    out, lines = _alone(wing, 15.3)
    assert len(out) == 1, lines
    b = out[0]
    assert b.completed and np.all(b.has_exact_orbit), b.status
    assert 32.7 < np.min(b.speed) < 32.9 and 178.3 < np.max(b.speed) < 178.4, (np.min(b.speed), np.max(b.speed))
    assert [e for e, _ in b.exact.branches[0].ends] == [BranchEnd.GRAZING] * 2, b.exact.branches[0].ends
    upper = (b.speed > 50.0) & (b.speed < 100.0) & (b.frequency_hz > 15.9)
    delta = hinge.breakpoints[-1]
    assert np.ptp(b.speed[upper]) > 45.0, b.speed[upper]
    assert np.all((b.theta_peak[upper] > 1.02 * delta) & (b.theta_peak[upper] < 1.06 * delta))
    assert np.all(b.frequency_hz[upper] < 16.8)


def test_lco3_alone_goes_through_a_vanishing_in_gap_segment(wing):
    """LCO 3 (about 81 Hz): one branch from its fold near 189.5 m/s to the end of the
    speed range both ways, every point certified, through the grazing point near
    201.44 m/s where an in-gap segment vanishes (located, and the branch goes on with
    the merged sequence)."""
    from lco_continuation.periodic.branch import BranchEnd
    out, lines = _alone(wing, 81.0)
    assert len(out) == 1, lines
    b = out[0]
    assert b.completed and np.all(b.has_exact_orbit), b.status
    assert [e for e, _ in b.exact.branches[0].ends] == [BranchEnd.PARAMETER_RANGE] * 2
    assert 189.0 < np.min(b.speed) < 190.0 and np.max(b.speed) == pytest.approx(300.0)
    grazing = [sp["speed"] for sp in b.special_points if sp["type"] == "grazing"]
    assert any(abs(u - 201.44) < 0.01 for u in grazing), grazing


def test_lco3_isola_from_a_time_response_as_exact_orbits_alone(wing):
    """The case's seed (210 m/s, theta0 = 2.4 delta) traced as exact orbits alone
    (``branches.method: exact``: the shooting orbit's own switching sequence seeds the
    switching-time problem, no balance): LCO 3's isola, a closed loop between the exact
    folds near 188.96 and 211.19 m/s (those the balance-seeded run locates on the same
    isola; the balance's own folds 188.95 and 211.22, within its error), every point
    certified. Independent check: the loop's stable orbits at 210 m/s, interpolated,
    are the seeding orbit found by single shooting on the exact flow (theta_peak and
    frequency to 1e-5)."""
    from lco_continuation.cases.analysis import BranchSeed
    from lco_continuation.hb.orbit_seeds import trace_exact_from_orbit
    from lco_continuation.periodic.branch import BranchEnd
    from lco_continuation.stages.branches import _orbit_seed
    model, hinge, speeds, _ = wing
    seed, text, flow = _orbit_seed(model, hinge, BranchSeed(speed=210.0, theta0_over_delta=2.4), hinge.breakpoints[-1])
    assert seed is not None, text
    lco, outcome = trace_exact_from_orbit(model, hinge, speeds, seed, TraceOptions(), [], 1, flow)
    assert outcome.traced, outcome.text
    assert all(e is BranchEnd.CLOSED_LOOP for e, _ in lco.exact.branches[0].ends), lco.exact.branches[0].ends
    assert np.all(lco.has_exact_orbit)
    folds = sorted(sp["speed"] for sp in lco.special_points if sp["type"] == "fold")
    assert folds[0] == pytest.approx(188.96, abs=0.02) and folds[-1] == pytest.approx(211.19, abs=0.02), folds
    stable = np.array([bool(s) for s in lco.stable])
    U, th, f = lco.speed, lco.theta_peak, lco.frequency_hz
    at = [j for j in range(len(U) - 1) if stable[j] and stable[j + 1] and (U[j] - 210.0) * (U[j + 1] - 210.0) <= 0]
    assert at, "no stable step across 210 m/s"
    for i in at:
        w = (210.0 - U[i]) / (U[i + 1] - U[i])
        assert th[i] + w * (th[i + 1] - th[i]) == pytest.approx(seed.theta_peak, rel=1e-5)
        assert f[i] + w * (f[i + 1] - f[i]) == pytest.approx(1.0 / seed.period, rel=1e-5)
    # the grazing points' theta_peak is refined as at every other point (the
    # certificate cannot prove a grazing orbit's tangential crossing): against the
    # orbit sampled densely on the exact flow (simulate.exact), 1e-6
    from lco_continuation.model.piecewise import piecewise_system
    from lco_continuation.simulate.exact import ExactFlow
    grazing = [sp for sp in lco.exact.branches[0].special_points if sp.type == "grazing"]
    assert grazing
    for sp in grazing:
        o = sp.orbit
        r = ExactFlow(piecewise_system(model, sp.value, hinge)).propagate(
            o.x0, o.period, t_eval=np.linspace(0.0, o.period, 200001), states=False)
        assert max(abs(v) for v in sp.theta_range) == pytest.approx(np.abs(r.theta).max(), rel=1e-6), sp.value
