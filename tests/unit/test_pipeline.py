"""Pipeline mechanics: --only resolution, reuse of stages whose inputs are unchanged,
rerun of what depends on a changed input, atomic files."""
import json

import numpy as np
import pytest

from lco_continuation import pipeline
from lco_continuation.cases import parse_case
from lco_continuation.store import RunDirectory

CASE = {"name": "pipe", "model": "typical_section",
        "hinge": {"stiffness": 2.0, "freeplay_deg": 1.15},
        "flight": {"mach": 0.0, "density": 1.225, "speeds": {"start": 2.0, "stop": 26.0, "step": 1.0}}}


def test_resolve_adds_what_is_needed_in_order():
    assert pipeline.resolve(["flutter"]) == ("modes", "aero", "rfa", "flutter")
    assert pipeline.resolve(["map", "modes"]) == ("modes", "aero", "rfa", "flutter", "branches", "map")
    assert pipeline.resolve(None) == pipeline.STAGES
    with pytest.raises(ValueError, match="unknown stage"):
        pipeline.resolve(["nope"])


@pytest.fixture
def counting_stages(monkeypatch):
    calls = []

    def make(stage):
        def run(ctx):
            calls.append(stage)
            return {"stage": stage, "stiffness": ctx.case.hinge.stiffness}
        return run
    monkeypatch.setattr(pipeline, "_implementation", lambda case, stage: make(stage))
    return calls


def test_reuse_and_invalidation(tmp_path, counting_stages):
    case = parse_case(CASE)
    r1 = pipeline.run_case(case, tmp_path, only=["flutter"], log=lambda m: None)
    assert counting_stages == ["modes", "aero", "rfa", "flutter"]
    counting_stages.clear()
    r2 = pipeline.run_case(case, tmp_path, only=["flutter"], log=lambda m: None)
    assert counting_stages == [] and r1 == r2
    # a flutter-only key: only flutter reruns
    case2 = parse_case({**CASE, "flutter": {"speed_tolerance": 0.01}})
    pipeline.run_case(case2, tmp_path, only=["flutter"], log=lambda m: None)
    assert counting_stages == ["flutter"]
    counting_stages.clear()
    # the hinge stiffness is read by modes: everything downstream reruns
    case3 = parse_case({**CASE, "hinge": {"stiffness": 3.0, "freeplay_deg": 1.15}})
    pipeline.run_case(case3, tmp_path, only=["flutter"], log=lambda m: None)
    assert counting_stages == ["modes", "aero", "rfa", "flutter"]
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["schema_version"] == 1 and res["case"] == "pipe"
    assert res["flutter"]["stiffness"] == 3.0


def test_atomic_write_keeps_old_file_on_failure(tmp_path):
    out = RunDirectory(tmp_path)
    out.save_npz("a.npz", x=np.arange(3))

    class Boom:
        def __array__(self, *a, **k):
            raise RuntimeError("interrupted")
    with pytest.raises(RuntimeError):
        out.save_npz("a.npz", x=Boom())
    assert np.array_equal(out.load_npz("a.npz")["x"], np.arange(3))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz"]


def test_results_refuse_nan(tmp_path):
    with pytest.raises(ValueError, match="non-finite"):
        RunDirectory(tmp_path).write_json("results.json", {"x": float("nan")})
    assert not (tmp_path / "results.json").exists()
