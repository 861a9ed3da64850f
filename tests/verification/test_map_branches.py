"""Response map against branches on Conner's typical section (cases/conner1997_typical_section.yaml):
every LCO of the response map (exact time integration, 10 s per response) lies on a
harmonic-balance branch of the branches stage (exact periodic orbits by shooting) within
1 % in theta_peak and in frequency, on a stable part of it; the two come from
independent routes (time integration from an initial condition vs continuation of
periodic solutions)."""
import pytest

from lco_continuation.model import AeroelasticModel
from lco_continuation.simulate.classify import Response, match_branch
from lco_continuation.stages.simulate import branch_curves

#: the slow tier (`-m "not slow"` leaves it out): the reference wing's whole run and the section's map
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def results(section_run):
    case, _, res = section_run                # tests/conftest.py: the whole section run
    return case, res


def _map_lcos_off_branches(case, res, n_min, skip_speed=lambda U: False, stability=True) -> list:
    """The LCO cells of the run's map that lie on no harmonic-balance branch within 1 %
    (plus the branches' balance-vs-exact error where only the balance's theta_peak is
    there), as (speed, theta0/delta, frequency, theta_peak); those on one are checked for
    stability (``stability``) and a family label."""
    hb_json = [b for b in res["branches"] if b["method"] == "harmonic_balance"]
    hb = branch_curves(hb_json)
    m = res["map"]
    n_lco, off = 0, []
    for i, U in enumerate(m["speeds"]):
        for j, r0 in enumerate(m["theta0_over_delta"]):
            if m["response"][i][j] != "lco" or skip_speed(U):
                continue
            n_lco += 1
            f, a = m["frequency_hz"][i][j], m["theta_peak"][i][j]
            r = Response(response="lco", frequency_hz=f, frequencies_hz=(f,), period=1 / f,
                         fundamental_hz=f, period_multiple=1, theta_peak=a, amplitude_trend=0.0,
                         window=(0.0, 1.0), reason="")
            match = match_branch(r, U, hb, tolerance=0.01)
            if match is None:
                # where the branch has no exact orbit near U its theta_peak is the
                # balance's, off the exact one by up to the branch's hb_theta_peak_error
                hb_err = max((b.get("hb_theta_peak_error") or 0.0) for b in hb_json)
                match = match_branch(r, U, hb, tolerance=0.01 + hb_err)
            if match is None:
                off.append((U, r0, f, a))
                continue
            if stability:
                assert match["stable"] is not False
            assert m["family"][i][j] is not None
    assert n_lco >= n_min
    assert {"decay", "lco"} <= {v for row in m["response"] for v in row}
    return off


def _check_map_lcos_on_branches(case, res, n_min, skip_speed=lambda U: False, stability=True):
    off = _map_lcos_off_branches(case, res, n_min, skip_speed, stability)
    assert not off, [f"LCO at {U} m/s from {r0} delta, {f:.4g} Hz, {a / case.freeplay_rad:.4g} delta"
                     for U, r0, f, a in off]


def test_map_lcos_lie_on_hb_branches(results):
    """Map speeds within 1 % of a branch's Neimark-Sacker point are left out: there the
    LCO's largest Floquet modulus is within about 1 % of 1 (0.98-1.03 at 11.6-12.2 m/s
    beside the high-frequency LCO's 11.94 m/s), the approach to it takes longer than
    the 10 s record, and whether the record's end counts as 'lco' (at 12.0 m/s: a
    transient at 1.69 delta, 3 % above the LCO) follows the machine's round-off."""
    _, res = results
    ns = [sp["speed"] for b in res["branches"] if b["method"] == "harmonic_balance"
          for sp in b["special_points"] if sp["type"] == "neimark_sacker"]
    assert ns, "the section's branches have Neimark-Sacker points"
    _check_map_lcos_on_branches(*results, n_min=10, skip_speed=lambda U: any(abs(U - v) <= 0.01 * v for v in ns))


@pytest.fixture(scope="module")
def wing_run(reference_wing_run):
    """cases/bae2004_wing_freeplay.yaml, every stage (tests/conftest.py, shared)."""
    return reference_wing_run


def _invalid_windows(res):
    """The flutter stage's windows where the model is not valid (flutter.validity)."""
    return [tuple(w) for w in res["flutter"]["validity"]["invalid_speeds"]]


def test_reference_wing_map_lcos_lie_on_hb_branches(wing_run):
    """The same on the reference wing (cases/bae2004_wing_freeplay.yaml, free-play, its
    map: 24 speeds x 5 initial angles, 2 s each): the LCO cells of the map (LCO 1,
    about 15-19 Hz, and LCO 3) lie on harmonic-balance branches within 1 % (plus the
    branch's balance-vs-exact error where only the balance's theta_peak is there), at
    every speed of the map: the model is valid at every speed (no window where it is
    unstable and p-k on the table is not, flutter.validity). Among them LCO 3's isola
    (the map's LCO at 210 m/s from 2 delta, 2.66 delta), which no describing-function
    family reaches: the case seeds it by a time response (``branches.seeds``; the next
    test).

    Stability is not checked here: next to the unstable parts of LCO 1 (its folds,
    Neimark-Sacker and symmetry-breaking points at 73-105 m/s) a 2 s response may not
    have settled, so its label there is not a property of the model (docs/nonlinear.md,
    "Map responses beside unstable parts of LCO 1")."""
    wing, _, res = wing_run
    assert _invalid_windows(res) == []
    _check_map_lcos_on_branches(wing, res, n_min=20, stability=False)


def test_reference_wing_isola_seeded_by_a_time_response(wing_run):
    """The case's ``branches.seeds`` entry (210 m/s, theta0/delta = 2.4, 2 s): the
    response's orbit, solved by shooting, seeds a branch that closes on itself (ends
    ``closed_loop``) between located folds near 189 and 211 m/s. Every point of it has
    an exact orbit (read from the exact branch, itself a closed loop: matched across the
    loop's first point, periodic.correspondence.matches) and the balance lies within 1 %
    of them. Its stable exact orbits hold the orbit the response settles on:
    re-simulated and solved by shooting on the exact flow independently, its theta_peak
    and frequency agree with the branch's stable points interpolated at 210 m/s within
    1e-4 (the interpolation's error)."""
    import json
    import numpy as np
    from lco_continuation.model import piecewise_system
    from lco_continuation.periodic.shooting import shoot
    from lco_continuation.simulate import ExactFlow
    from lco_continuation.simulate.simulation import simulate
    wing, out, res = wing_run
    (record,) = json.loads((out / "branches_summary.json").read_text())["seeds"]
    assert record["traced"] and (record["speed"], record["theta0_over_delta"]) == (210.0, 2.4), record
    b = next(b for b in _hb_branches(res) if b["id"] == record["branch"])
    assert b["family"] == "orbit at 210 m/s from theta0/delta = 2.4" and b["ends"] == ["closed_loop"]
    folds = [sp["speed"] for sp in b["special_points"] if sp["type"] == "fold" and sp["located"]]
    assert min(folds) < 190.0 and 211.0 < max(folds) < 212.0, folds
    speeds = [p["speed"] for p in b["points"]]
    assert min(folds) - 0.1 <= min(speeds) and max(speeds) <= max(folds) + 0.1
    assert all(p["exact_orbit"] for p in b["points"]), b["exact_orbits"]
    assert b["hb_theta_peak_error"] <= 0.01
    model = AeroelasticModel.from_npz(out / "model.npz")
    hinge = wing.hinge_law()
    sim = simulate(model, 210.0, hinge, model.flap_initial_state(2.4 * wing.freeplay_rad), 2.0)
    orbit = shoot(ExactFlow(piecewise_system(model, 210.0, hinge)), sim.x[-1], 1 / 80.9)
    assert orbit.converged and orbit.stable, orbit.reason
    stable = sorted((p for p in b["points"] if p["exact_orbit"] and p["stable"]), key=lambda p: p["speed"])
    U = np.array([p["speed"] for p in stable])
    assert U[0] < 210.0 < U[-1]
    peak = np.interp(210.0, U, [p["theta_peak"] for p in stable])
    freq = np.interp(210.0, U, [p["frequency_hz"] for p in stable])
    assert peak == pytest.approx(orbit.theta_peak, rel=1e-4)
    assert freq == pytest.approx(1.0 / orbit.period, rel=1e-4)


def _hb_branches(res) -> list:
    return [b for b in res["branches"] if b["method"] == "harmonic_balance"]


def _lowest_speed(out) -> dict:
    import json
    return json.loads((out / "branches_summary.json").read_text())["lowest_lco_speed"]


def test_reference_wing_branches_stage(wing_run):
    """Harmonic convergence as the branches stage runs it (H by convergence, the case's
    default): each harmonic-balance branch of the reference wing has its balance's
    theta_peak within 1 % of the exact orbits' (hb_theta_peak_error), or its ladder
    ended above 1 % (stalled: a larger H no closer, or at its end) and the branch kept is
    the closest of those traced to their ends (of all, where none was); the H tried are
    recorded. LCO 1 (near grazing over much of its length) stays at 1.28 % at H = 63,
    the end of its ladder (docs/nonlinear.md); the others converge. The model is valid
    at every speed (flutter.validity), so no branch ends at a window where it is not and
    the lowest-speed summary has no such warning."""
    _, out, res = wing_run
    hb = _hb_branches(res)
    assert len(hb) >= 4
    above = []
    for b in hb:
        err = b["hb_theta_peak_error"]
        rec = [r for r in b["harmonic_convergence"] if "branch_error" in r]
        assert err is not None
        assert [r["branch_error"] for r in rec if r["harmonics"] == b["harmonics"]] == [err]
        if err > 0.01:
            above.append(b["family"])
            errs = [r["branch_error"] for r in rec if r["branch_error"] is not None]
            done = [r["branch_error"] for r in rec if r["completed"] and r["branch_error"] is not None]
            assert len(rec) >= 2 and err == min(done or errs), (b["family"], rec)
    assert len(above) <= 1, above
    low = _lowest_speed(out)
    assert _invalid_windows(res) == []
    assert not [b for b in hb if "invalid_speed_window" in b["ends"]]
    assert "artefact_warning" not in low


def test_reference_wing_stage_exact_orbits(wing_run):
    """The branches stage's own output (the case's run): the points flagged exact_orbit
    are periodic orbits of the exported model.npz, stability is reported exactly where
    they are, the others say why, and each branch's counts are its points'."""
    _, out, res = wing_run
    hb = _hb_branches(res)
    # periodic orbits: DOP853 rtol 1e-10, events at the switches, back to state0 within
    # 1e-6 after one period; nearly every point has one
    import numpy as np
    from lco_continuation.model import AeroelasticModel, piecewise_system
    from lco_continuation.simulate import integrate_events
    wing = wing_run[0]
    model = AeroelasticModel.from_npz(out / "model.npz")
    hinge = wing.hinge_law()
    pts = [p for b in hb for p in b["points"]]
    assert all((p["stable"] is not None) == p["exact_orbit"] for p in pts)
    # and where there is none, the results say why
    assert all(p.get("exact_orbit_reason") for p in pts if not p["exact_orbit"])
    assert not any("exact_orbit_reason" in p for p in pts if p["exact_orbit"])
    assert sum(p["exact_orbit"] for p in pts) >= 0.98 * len(pts)
    # each branch's count of them in results.json is its points'
    for b in hb:
        c = b["exact_orbits"]
        assert c["points"] == len(b["points"]) and c["with_orbit"] == sum(p["exact_orbit"] for p in b["points"])
        assert c["without_orbit"] == sum(c["reasons"].values()) == c["points"] - c["with_orbit"]
    for b in hb:
        ex = [p for p in b["points"] if p["exact_orbit"]]
        for p in (ex[len(ex) // 3], ex[(2 * len(ex)) // 3]):
            x0, T = np.array(p["state0"]), p["period"]
            xT = integrate_events(piecewise_system(model, p["speed"], hinge), x0, T, method="DOP853",
                                  rtol=1e-10, max_step=T / 4000).x_end
            assert np.linalg.norm(xT - x0) <= 1e-6 * np.linalg.norm(x0), (b["family"], p["speed"])


def test_reference_wing_stage_lowest_speed(wing_run):
    """The branches stage's lowest LCO speed per branch: IPOPT on the balance against the
    continuation's located fold or the bound that holds."""
    wing, out, res = wing_run
    low = _lowest_speed(out)
    # IPOPT (min U subject to the balance) and the continuation agree on each branch's
    # lowest speed: a located fold (two algorithms on the same equations: 1e-7; 1e-4 where
    # IPOPT stops at its acceptable level, not its tolerance), or the amplitude bound on
    # the flutter-mode branch (the continuation's last point there: 1e-3)
    # (IPOPT may fail on LCO 1 at its H, 21 with the default fit: its exact fold at the
    # branch's low end is then the figure, results.json lowest_lco_speed)
    ok = [d for d in low["per_branch"] if d["success"]]
    failed = [d for d in low["per_branch"] if not d["success"]]
    assert len(low["per_branch"]) >= 4 and len(ok) >= 3
    for d in failed:
        assert d["exact_fold"] is not None and d["exact_fold"] <= d["continuation_lowest_point"] * (1 + 1e-3), d
        if d["exact_fold"] < min(o["speed"] for o in ok):
            assert res["lowest_lco_speed"]["method"] == "exact"
            assert res["lowest_lco_speed"]["speed"] == pytest.approx(d["exact_fold"], rel=1e-12)
    for d in ok:
        if d["active_bound"] == "speed_range":
            # bounded by the case's speed range: at its start
            assert d["speed"] == pytest.approx(wing.flight.speeds.start, rel=1e-9), d
            continue
        tol = 1e-3 if d["active_bound"] is not None else 1e-4 if d["status"] == "Solved_To_Acceptable_Level" \
            else 1e-7
        assert abs(d["relative_difference"]) <= tol, d


def test_reference_wing_low_end_folds_located_on_the_exact_orbits(wing_run):
    """Where a balance branch of the case begins at a fold (its lowest point), the exact
    orbits place that fold too, within the balance's stated error (its hb_theta_peak_error
    as a relative speed, at least 1e-3: the section's check in tests/unit/test_periodic.py),
    and the branch's lowest_lco_speed entry names it as the exact fold."""
    _, out, res = wing_run
    per_branch = {d["branch"]: d for d in _lowest_speed(out)["per_branch"]}
    checked = 0
    for b in _hb_branches(res):
        low = min(p["speed"] for p in b["points"])
        folds = {src: [sp["speed"] for sp in b["special_points"] if sp["type"] == "fold" and sp["source"] == src]
                 for src in ("harmonic_balance", "exact")}
        hb_folds, exact = folds["harmonic_balance"], folds["exact"]
        if not hb_folds or min(hb_folds) > low * (1 + 1e-6):
            continue                 # the branch does not begin at a balance fold
        tol = max(b["hb_theta_peak_error"], 1e-3) * min(hb_folds)
        assert exact and min(abs(f - min(hb_folds)) for f in exact) <= tol, (b["id"], min(hb_folds), exact[:3])
        assert per_branch[b["id"]]["exact_fold"] == pytest.approx(min(exact), rel=1e-12)
        checked += 1
    assert checked >= 3             # LCO 1, LCO 2 and LCO 3 begin at folds
