"""The cost estimate of a case (cases/cost.py) against its limits: the cases in cases/
pass with room to spare, the estimates bound what the stages build, a limit is raised
by a case key, and a case over a limit is refused before anything is written."""
from pathlib import Path

import pytest
import yaml

from lco_continuation.cases import CaseError, CaseSpec, load_case, parse_case
from lco_continuation.cases.cost import estimate
from lco_continuation.cases.limits import MAX_SAMPLE_RATE_HZ
from lco_continuation.cli import main

ROOT = Path(__file__).resolve().parents[2]
CASES = sorted((ROOT / "cases").glob("*.yaml"))


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_shipped_cases_fit_their_limits_fivefold(path, capsys):
    """Every shipped case runs on the default limits with room to spare: each estimate at
    most a fifth of its limit (the wing cases' aero.richardson grid, 768 boxes and
    7.1e6 AIC entries, is 15 % of the box limit)."""
    assert main(["check", str(path)]) == 0, capsys.readouterr().err
    case = load_case(path)
    for e in estimate(case):
        limit = getattr(case.limits, e.limit)
        if e.limit == "memory_gib":
            assert e.value < limit / 5, e
        else:
            assert e.value <= limit / 5, e


def _wing(mesh, control_surface=None):
    data = yaml.safe_load((ROOT / "cases" / "bae2004_wing_freeplay.yaml").read_text())
    data["structure"]["mesh"] = mesh
    if control_surface is not None:
        data["structure"]["control_surface"].update(control_surface)
    return data


@pytest.mark.parametrize("chordwise, spanwise", [(16, 28), (6, 8), (30, 10), (3, 5), (11, 40)])
@pytest.mark.parametrize("control_surface", [None, {"span_start": 0.0}, {"span_end": 1.0},
                                             {"span_start": 0.0, "span_end": 1.0}],
                         ids=["inboard-outboard", "from-root", "to-tip", "whole-span"])
def test_fe_dofs_estimate_is_the_models_count(chordwise, spanwise, control_surface):
    """The estimate counts the mesh's free DOFs from its stations: the assembled model
    has exactly as many, wherever the control surface starts and ends."""
    from lco_continuation.structure import build_structure
    case = parse_case(_wing({"chordwise": chordwise, "spanwise": spanwise}, control_surface))
    est = {e.limit: e.value for e in estimate(case)}["fe_dofs"]
    assert est == build_structure(case.structure).ndof


@pytest.mark.parametrize("richardson", [None, {"refinement": 2}, {"refinement": 3}])
def test_aero_boxes_estimate_is_the_grid(richardson):
    """The box estimate is the grid the aero stage builds: the case's own, or with
    aero.richardson the nested fine grid (the larger of the two tables)."""
    from lco_continuation.aero import grid_for_case, refined_grid_for_case
    data = _wing({"chordwise": 6, "spanwise": 8})
    data["aero"] = {"richardson": richardson}
    case = parse_case(data)
    grid = grid_for_case(case) if richardson is None else refined_grid_for_case(case, richardson["refinement"])
    est = {e.limit: e.value for e in estimate(case)}
    assert est["aero_boxes"] == grid.n
    assert est["aic_entries"] == grid.n ** 2 * len(case.aero.reduced_frequencies)


def test_sample_rate_bound_is_the_integrators():
    from lco_continuation.simulate.simulation import MAX_SAMPLE_RATE_HZ as integrator_max
    from lco_continuation.simulate.simulation import sample_rate
    import inspect
    assert MAX_SAMPLE_RATE_HZ == integrator_max
    assert inspect.signature(sample_rate).parameters["maximum"].default == MAX_SAMPLE_RATE_HZ


def test_a_limit_is_raised_by_a_case_key():
    data = _wing({"chordwise": 150, "spanwise": 150})
    with pytest.raises(CaseError, match=r"structure.mesh: finite-element degrees of freedom: "
                                        r"about 6\.819e\+04, more than the limit 6e\+04"):
        parse_case(data)
    data["limits"] = {"fe_dofs": 100_000}
    assert parse_case(data).limits.fe_dofs == 100_000


def test_run_case_refuses_a_case_over_its_limits_before_writing(tmp_path):
    """A CaseSpec built without parse_case is checked by run_case too."""
    from lco_continuation.pipeline import run_case
    data = _wing({"chordwise": 16, "spanwise": 28})
    data["limits"] = {"speeds": 5}
    spec = CaseSpec.model_validate(data)
    with pytest.raises(CaseError, match=r"flight.speeds: flight speeds: about 59, more than "
                                        r"the limit 5 \(limits.speeds"):
        run_case(spec, tmp_path / "out", quiet=True, log=lambda m: None)
    assert not (tmp_path / "out").exists()
