"""The wing ``modes`` stage (stages/modes_wing.py) through the pipeline: the contract's
results and files (docs/contract.md), CSR parts that rebuild K and M, the FM basis
consistent with model.npz, a clean wing with a zero hinge_row, and modal damping that
gives every mode the requested damping ratio at the case's stiffness."""
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from lco_continuation.cases import parse_case
from lco_continuation.pipeline import run_case

PLANFORM = {"root_chord": 0.6, "tip_chord": 0.25, "semi_span": 0.6, "le_sweep_deg": 25.0}


def _case(**structure):
    d = {"name": "w", "structure": {"planform": PLANFORM, "mesh": {"chordwise": 8, "spanwise": 12},
                                    "n_modes": 6, **structure},
         "flight": {"mach": 0.7, "density": 1.23, "speeds": {"start": 10.0, "stop": 50.0, "step": 10.0}}}
    if "control_surface" in structure:
        d["hinge"] = {"stiffness": 1000.0, "freeplay_deg": 0.125}
    return parse_case(d)


def _csr(z, p):
    return sp.csr_matrix((z[f"{p}_data"], z[f"{p}_indices"], z[f"{p}_indptr"]), shape=tuple(z[f"{p}_shape"]))


def test_wing_with_control_surface(tmp_path):
    case = _case(control_surface={"span_start": 0.2, "span_end": 0.6, "chord_fraction": 0.25},
                 damping_ratio=0.02)
    res = run_case(case, tmp_path, only=["modes"], log=lambda m: None)["modes"]
    assert res["n_modes"] == 6 and len(res["frequencies_hz"]) == 6
    assert np.allclose(res["frequencies_hz"][:5], res["direct_frequencies_hz"][:5], rtol=2e-3)
    with np.load(tmp_path / "structure.npz") as z:
        K, M = _csr(z, "K"), _csr(z, "M")
        Phi, h = z["modes"], z["hinge_vector"]
        T = _csr(z, "T")
        assert T.shape == (3 * z["nodes"].shape[0], K.shape[0])
        assert float(z["hinge_stiffness"]) == 1000.0
    with np.load(tmp_path / "model.npz") as m:
        GM, GK0, GC, hr = m["GM"], m["GK0"], m["GC"], m["hinge_row"]
    assert GM == pytest.approx(Phi.T @ (M @ Phi), abs=1e-12)
    assert GK0 == pytest.approx(Phi.T @ (K @ Phi), rel=1e-9, abs=1e-6)
    assert hr == pytest.approx(h @ Phi)
    GK = GK0 + 1000.0 * np.outer(hr, hr)
    lam, V = sla.eigh(GK, GM)
    assert np.sqrt(lam) / (2 * np.pi) == pytest.approx(res["frequencies_hz"], rel=1e-9)
    # modal damping: V^T GC V = diag(2 zeta omega)
    assert V.T @ GC @ V == pytest.approx(np.diag(2 * 0.02 * np.sqrt(lam)), abs=1e-8 * np.sqrt(lam).max())
    assert res["flap_mode_switches"] and res["mode_characters"][0]["label"] == "first bending"
    assert sum(c["flap_dominated"] for c in res["mode_characters"]) == 1
    for png in ("modes_shapes.png", "modes_vs_stiffness.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_clean_wing(tmp_path):
    res = run_case(_case(), tmp_path, only=["modes"], log=lambda m: None)["modes"]
    with np.load(tmp_path / "model.npz") as m:
        assert not m["hinge_row"].any() and not m["GC"].any()
    with np.load(tmp_path / "structure.npz") as z:
        assert not z["hinge_vector"].any()
    assert res["frequencies_hz"] == pytest.approx(res["direct_frequencies_hz"], rel=1e-9)
    assert "no hinge" in res["note"]
    assert (tmp_path / "modes_shapes.png").exists()
    assert not (tmp_path / "modes_vs_stiffness.png").exists()
