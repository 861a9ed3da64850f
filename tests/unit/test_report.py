"""The report's pieces on small hand-made results (lco_continuation.reporting and
stages/report.py): the lowest LCO speed as one figure and why, the family table's
stability ranges, repeated special points counted once, numbers with units."""
import json

from lco_continuation.reporting import answers, units
from lco_continuation.reporting.detail import _special_points
from lco_continuation.stages.report import render

WINDOWS = [[10.0, 56.72]]


def _per_branch(branch, speed, bound, fold=None, success=True):
    return {"branch": branch, "speed": speed, "success": success, "status": "Solve_Succeeded",
            "active_bound": bound, "continuation_fold": fold, "continuation_lowest_point": speed + 1}


def test_lowest_speed_is_a_fold_where_ipopt_ends_on_one():
    low = {"per_branch": [_per_branch(1, 141.37, None, 141.37), _per_branch(2, 198.7, None, 198.7)],
           "tang_rule": {"speed": 33.9, "stiffness": 20.0}}
    a = answers.lowest_lco_speed(low, WINDOWS, 10.0)
    assert (a["speed"], a["branch"], a["kind"], a["determined"]) == (141.37, 1, "fold", True)
    assert "fold" in a["reason"] and a["others"]["tang_rule"]["speed"] == 33.9


def test_an_ipopt_fold_names_the_exact_orbits_fold_beside_it():
    d = dict(_per_branch(1, 35.25, None, 35.25), exact_fold=35.29)
    a = answers.lowest_lco_speed({"per_branch": [d]}, (), 10.0)
    assert (a["speed"], a["method"], a["kind"]) == (35.25, "optimisation", "fold")
    assert "the fold of its exact periodic orbits 35.29 m/s" in a["reason"]


def test_lowest_speed_at_the_valid_edge_is_a_bound():
    low = {"per_branch": [_per_branch(1, 56.72, "speed_range"), _per_branch(3, 141.37, None, 141.37)]}
    a = answers.lowest_lco_speed(low, WINDOWS, 10.0)
    assert (a["speed"], a["kind"], a["determined"]) == (56.72, "valid_speed_edge", False)
    assert "at most" in a["reason"] and "10.00–56.72 m/s" in a["reason"]
    b = answers.lowest_lco_speed({"per_branch": [_per_branch(1, 10.0, "speed_range")]}, (), 10.0)
    assert b["kind"] == "speed_range_start" and "flight.speeds" in b["reason"]


def test_lowest_speed_falls_back_to_the_continuation_and_says_none():
    a = answers.lowest_lco_speed({"per_branch": [_per_branch(2, 80.0, None, success=False)]})
    assert (a["speed"], a["method"], a["kind"]) == (81.0, "continuation", "lowest_point")
    n = answers.lowest_lco_speed(None, reason="free-play 0: the hinge is linear")
    assert n["speed"] is None and n["reason"] == "free-play 0: the hinge is linear"


def test_where_ipopt_fails_an_exact_fold_at_the_branch_s_low_end_is_the_lowest_speed():
    """IPOPT on the balance did not converge, but the branch's exact orbits turn at a
    located fold at its lowest point: the lowest LCO speed is determined, that fold."""
    d = dict(_per_branch(1, 141.67, None, success=False), exact_fold=35.30, continuation_fold=35.25)
    d["continuation_lowest_point"] = 35.44
    a = answers.lowest_lco_speed({"per_branch": [d, _per_branch(2, 141.66, None, 141.66)]}, (), 10.0)
    assert (a["speed"], a["method"], a["kind"], a["determined"]) == (35.30, "exact", "fold", True)
    assert "located on the exact orbits" in a["reason"]
    far = dict(d, exact_fold=60.0)                 # a fold elsewhere on the branch: not its low end
    b = answers.lowest_lco_speed({"per_branch": [far]}, (), 10.0)
    assert (b["speed"], b["kind"]) == (35.44, "lowest_point")


def _branch(stable):
    pts = [{"speed": 100.0 + i, "frequency_hz": 15.0 + 0.1 * i, "theta_peak": 0.002 * (1 + 0.1 * i),
            "stable": s, "exact_orbit": i != 2} for i, s in enumerate(stable)]
    return {"id": 1, "method": "harmonic_balance", "harmonics": 15, "points": pts,
            "status": "completed", "special_points": []}


def test_family_stability_ranges_are_merged():
    res = {"branches": [_branch([True, True, False, True, True, None])]}
    f = answers.families(res, 0.002)[0]
    assert f["stable"] == [[100.0, 101.0], [103.0, 104.0]]
    assert f["unstable"] == [[102.0, 102.0]] and f["undetermined"] == [[105.0, 105.0]]
    assert f["exact_orbits"] == 5 and f["theta_peak_over_delta"][0] == 1.0
    res = {"branches": [_branch([True] * 3 + [False] + [True] * 3)]}
    # a gap of one point below 1 % of the span would merge; here it is 1/6 of the span
    assert answers.families(res, 0.002)[0]["stable"] == [[100.0, 102.0], [104.0, 106.0]]


def test_repeated_special_points_are_counted():
    sps = [{"type": "neimark_sacker", "speed": 141.6}] * 3 + [{"type": "fold", "speed": 141.37}]
    assert _special_points(sps) == "neimark-sacker at 141.6 m/s (3 points); fold at 141.4 m/s"


def test_numbers_with_units():
    assert units.quantity(275.70915, "m/s") == "275.7\u00a0m/s"
    assert units.quantity(0.0021, "rad", 3) == "0.00210\u00a0rad"
    assert units.quantity(None, "Hz") == "–"
    assert units.percent(0.013819) == "1.38 %"
    assert units.span(14.02, 14.49, "Hz", 3) == "14.0–14.5\u00a0Hz"
    assert units.number(1.2e-7, 3) == "1.20e-07"


def test_report_page_opens_with_the_answers(tmp_path):
    res = {"case": "x", "flutter": {"speed": 275.709, "frequency_hz": 29.71, "method": "root locus",
                                    "stiffness": 3000.0, "crosscheck": {"speed": 274.33, "frequency_hz": 30.1,
                                                                        "method": "p-k"}},
           "branches": [_branch([True, False, True])],
           "lowest_lco_speed": answers.lowest_lco_speed(
               {"per_branch": [_per_branch(1, 100.0, None, 100.0)]}, (), 10.0)}
    (tmp_path / "branches_summary.json").write_text(json.dumps({"lowest_lco_speed": {
        "artefact_warning": "branch(es) [1] end where they enter a speed window"}}))
    t = render(res, {"model": "wing", "hinge": {"stiffness": 3000.0, "freeplay_deg": 0.125}},
               tmp_path, summary=json.loads((tmp_path / "branches_summary.json").read_text()))
    first = t.index('id="flutter-speed"')
    assert first < t.index('id="lowest-lco-speed"') < t.index('id="families"') < t.index('<h2 id="branches"')
    assert "275.7\u00a0m/s" in t and "274.3\u00a0m/s" in t and "100.0\u00a0m/s" in t
    assert "end where they enter a speed window" in t


def test_aero_resolution_warning_is_a_report_warning():
    text = "the box grid is too coarse for k = 2: 9.0 boxes per wavelength"
    assert f"Aerodynamics: {text}" in answers.warnings({"aero": {"resolution_warning": text}})
    assert not any(w.startswith("Aerodynamics") for w in
                   answers.warnings({"aero": {"resolution_warning": None, "boxes_per_wavelength": 15.9}}))


def test_points_without_an_exact_orbit_are_listed_with_their_reason_not_as_solver_failures():
    """A balance point beyond a located grazing end has no exact orbit for a reason that
    names the bifurcation: the report lists it apart from the solvers that did not
    converge, with that reason; IPOPT stopped at its iteration limit on the lag roots is
    such a solver."""
    why = "beyond the end of the exact branch at 155.175 (grazing: no excursion left beyond a breakpoint)"
    pts = [{"speed": 150.0, "exact_orbit": True}, {"speed": 155.18, "exact_orbit": False}]
    res = {"branches": [{"id": 1, "method": "harmonic_balance", "points": pts,
                         "exact_orbits": {"points": 2, "with_orbit": 1, "reasons": {why: 1}}}],
           "rfa": {"converged": True, "lag_optimization_status": "Maximum_Iterations_Exceeded"}}
    lines = answers.without_exact_orbits(res)
    assert lines == [f"LCO 1: 1 of 2 points (the balance's values are shown there); {why} (1 point)"]
    unconv = answers.unconverged(res)
    assert not any("exact" in u for u in unconv)
    assert any("Maximum_Iterations_Exceeded" in u for u in unconv)
    res["rfa"]["lag_optimization_status"] = "Solve_Succeeded"
    assert answers.unconverged(res) == []


def test_branches_of_exact_orbits_are_lco_branches_with_their_lowest_exact_speed(tmp_path):
    """``branches.method: exact``: its branches are named as LCO families (LCO N, the
    ids the headline, the seeds and the plots use, not DF N), with no H, and the lowest
    speed per family is the exact orbits' (no IPOPT run) and says so."""
    from lco_continuation.reporting.detail import branches
    b = dict(_branch([True, True]), method="exact", harmonics=None)
    per = dict(_per_branch(1, 32.81, None, 32.81), method="exact")
    html = branches({"branches": [b]}, tmp_path, {"lowest_lco_speed": {"per_branch": [per]}})
    first = html.index("<tr><td>")
    row = html[first:html.index("</tr>", first)]
    assert "LCO 1" in row and "DF 1" not in row and "None" not in row
    low = html[html.index("Lowest speed per family"):]
    assert "lowest exact orbit or located fold" in low and "IPOPT" not in low and "exact orbits" in low
