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
certified orbit, with the grazing point located on it."""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.hb.exact_tracing import trace_exact_branches
from lco_continuation.hb.tracing import TraceOptions
from lco_continuation.model import AeroelasticModel
from lco_continuation.nonlinear.describing import describing_function_branches
from lco_continuation.pipeline import run_case

#: the slow tier: the wing's modes, aero (two grids), rfa and the exact branch (about 90 s)
pytestmark = pytest.mark.slow

CASE = Path(__file__).resolve().parents[2] / "cases" / "bae2004_wing_freeplay.yaml"


def test_exact_branch_turns_back_at_a_grazing_point(tmp_path):
    case = load_case(CASE)
    run_case(case, tmp_path, only=["rfa"], quiet=True, log=lambda m: None)
    model = AeroelasticModel.from_npz(tmp_path / "model.npz")
    hinge = case.hinge_law()
    speeds = np.arange(10.0, 300.01, 5.0)
    df = describing_function_branches(model, hinge, speeds, amplitude_max=20.0)
    fam = min(df.families, key=lambda f: abs(np.median(f.frequency_hz) - 30.2))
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
