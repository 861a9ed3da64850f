"""report.html (stages/report.py): the branches section lists each branch with its H, its
exact-orbit count and the balance's error, and the lowest LCO speed from
branches_summary.json with its warning."""
import json

from lco_continuation.stages.report import render


def test_branches_section_of_the_report(tmp_path):
    pts = [{"speed": 100.0 + i, "frequency_hz": 15.0, "period": 1 / 15, "theta_peak": 0.0022,
            "theta1": 0.0022, "stable": None if i == 2 else True,
            "max_floquet_modulus": 0.9, "exact_orbit": i != 2} for i in range(4)]
    results = {"case": "x", "branches": [
        {"id": 1, "family": "DF 1", "method": "harmonic_balance", "harmonics": 27,
         "status": "stopped: one end: entered the speed window 10-57.5 m/s ...", "points": pts,
         "special_points": [{"type": "fold", "speed": 100.5}], "hb_theta_peak_error": 0.0099}]}
    (tmp_path / "branches_summary.json").write_text(json.dumps({"lowest_lco_speed": {
        "per_branch": [{"branch": 1, "speed": 100.5, "status": "Solve_Succeeded", "active_bound": None,
                        "continuation_fold": 100.5, "relative_difference": 1e-10}],
        "tang_rule": {"speed": 98.0, "stiffness": 20.0, "frequency_hz": 15.0},
        "artefact_warning": "branch(es) [1] end where they enter a speed window"}}))
    t = render(results, {}, tmp_path)
    assert "exact orbits" in t and "<td>3</td>" in t          # 3 of 4 points exact
    assert "0.99 %" in t
    assert "Lowest LCO speed" in t and "Tang's rule 98 m/s" in t
    assert "artefact warning" in t and "end where they enter a speed window" in t
