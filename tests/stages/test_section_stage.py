"""The staged run of the typical section (modes, aero, rfa, flutter) writes what
docs/contract.md promises, and the staged model equals the in-memory chain."""
import json
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.model import MODEL_KEYS, AeroelasticModel
from lco_continuation.pipeline import run_case
from lco_continuation.api import typical_section_model

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("section")
    case = load_case(CASE)
    run_case(case, out, only=["flutter"], quiet=True, log=lambda m: None)
    return case, out


def test_files_and_sections(run):
    case, out = run
    res = json.loads((out / "results.json").read_text())
    m = res["modes"]
    assert m["n_modes"] == 3 and len(m["frequencies_hz"]) == 3
    assert m["direct_frequencies_hz"] == m["frequencies_hz"]
    r = res["rfa"]
    assert r["method"] == "minimum_state" and r["n_lags"] == 4
    assert 0 < r["max_normalized_error"] < 0.01
    f = res["flutter"]
    for key in ("speed", "frequency_hz", "method", "crosscheck", "hinge_sweep", "crossings"):
        assert key in f
    assert f["crosscheck"]["method"] == "p-k"
    assert len(f["hinge_sweep"]) == case.flutter.hinge_sweep.count
    assert all({"stiffness", "speed", "frequency_hz", "mode"} <= set(e) for e in f["hinge_sweep"])
    for name in ("rfa_fit.png", "flutter_root_locus.png", "flutter_vg.png",
                 "flutter_hinge_sweep.png", "aero.npz", "model.npz"):
        assert (out / name).is_file()
    with np.load(out / "aero.npz") as z:
        assert str(z["method"]) == "theodorsen"
        assert z["panel_corners"].shape == (0, 4, 3)


def test_staged_model_equals_in_memory_chain(run):
    case, out = run
    with np.load(out / "model.npz") as z:
        assert set(MODEL_KEYS) | {"k", "Q"} <= set(z.files)
    staged = AeroelasticModel.from_npz(out / "model.npz")
    direct = typical_section_model(case)
    assert np.allclose(staged.state_matrix(20.0, 2.0), direct.state_matrix(20.0, 2.0),
                       rtol=1e-10, atol=1e-10)


@pytest.mark.slow
def test_branches_stage_in_hinge_stiffness(tmp_path):
    """`branches.parameter: stiffness` with H left to convergence: the stage traces the
    speed branches (each with its H), then branches in K_theta at `branches.speed`, and
    writes them with the parameter's values (each point carries `stiffness`)."""
    import yaml
    from lco_continuation.cases import parse_case
    data = yaml.safe_load(CASE.read_text())
    data.setdefault("branches", {}).update(parameter="stiffness", speed=15.0)
    case = parse_case(data)
    res = run_case(case, tmp_path, only=["branches"], quiet=True, log=lambda m: None)
    brs = [b for b in res["branches"] if b["method"] == "harmonic_balance"]
    assert brs and all(b["parameter"] == "stiffness" and b["harmonics"] for b in brs)
    ks = [p["stiffness"] for b in brs for p in b["points"]]
    assert min(ks) < case.hinge.stiffness < max(ks)
