"""The wing ``aero`` stage (stages/aero_wing.py) through the pipeline, and the
structure -> aerodynamics interpolation it uses.

- the k table chosen from the model (aero.k_table: model) and the grid's boxes per
  wavelength;
- files and keys of the contract (docs/contract.md): aero.npz (mach, b_ref, k,
  panel_corners, aic (nk, n, n) complex, method), model.npz (k, Q, b_ref, density, mach)
  and the plots; the results section;
- the GAF written to model.npz equals gaf() of the written AIC with the FE modes;
- the interpolation keeps the hinge kink: a rigid unit rotation of the control surface
  about the hinge line (StructuralModel.flap_rotation) gives, at the boxes, exactly the
  analytic field h = -d (d the distance behind the hinge line) on control-surface boxes
  and h = 0 with zero slope on every wing box, also those just ahead of the hinge.
"""
import numpy as np

from lco_continuation.aero import BoxGeometry, aic_table, grid_for_case
from lco_continuation.aero.gaf import gaf, motion_from_structure
from lco_continuation.cases import parse_case
from lco_continuation.pipeline import run_case
from lco_continuation.structure import build_structure

PLANFORM = {"root_chord": 0.6, "tip_chord": 0.25, "semi_span": 0.6, "le_sweep_deg": 25.0}


def _case(method="dlm", k_table="given", richardson=None):
    extra = {} if richardson is None else {"richardson": richardson}
    return parse_case({
        "name": "w", "structure": {"planform": PLANFORM, "mesh": {"chordwise": 8, "spanwise": 12},
                                   "n_modes": 5,
                                   "control_surface": {"span_start": 0.2, "span_end": 0.6,
                                                       "chord_fraction": 0.25}},
        "hinge": {"stiffness": 1000.0, "freeplay_deg": 0.125},
        "flight": {"mach": 0.6, "density": 1.1, "speeds": {"start": 10.0, "stop": 50.0, "step": 10.0}},
        "aero": {"method": method, "chordwise_boxes": 4, "control_surface_chordwise_boxes": 2,
                 "spanwise_boxes": 8, "reduced_frequencies": [0.0, 0.1, 0.5, 1.0],
                 "k_table": k_table, **extra}})


def test_model_k_table_reaches_the_highest_mode_at_the_lowest_speed(tmp_path):
    """aero.k_table: model: the given table continued by factors 1.4 until 1.2 x the
    reduced frequency 2 pi f b_ref / U of the highest physical mode (the modes section's
    frequencies without the spoiled fictitious-mass mode) at the lowest speed (10 m/s);
    the resolution entry counts the box grid's longest chord per wavelength."""
    import math
    res = run_case(_case(k_table="model"), tmp_path, only=["aero"], log=lambda m: None)
    modes, aero = res["modes"], res["aero"]
    f = [x for i, x in enumerate(modes["frequencies_hz"], 1) if i != modes["fm_spoiled_mode"]]
    top = 1.2 * 2 * math.pi * max(f) * aero["b_ref"] / 10.0
    k = aero["k"]
    assert k[:4] == [0.0, 0.1, 0.5, 1.0] and k[-2] < top <= k[-1]
    assert np.allclose(np.array(k[4:]) / np.array(k[3:-1]), 1.4, rtol=1e-5)
    with np.load(tmp_path / "model.npz") as z:
        assert z["Q"].shape[0] == len(k)
    r = aero["resolution"]
    dx = BoxGeometry.from_corners(np.load(tmp_path / "aero.npz")["panel_corners"]).chord.max()
    assert r["boxes_per_wavelength"][0] is None
    assert np.allclose(r["boxes_per_wavelength"][1:], 2 * math.pi * aero["b_ref"] / (np.array(k[1:]) * dx))
    assert r["unresolved_k"] == [x for x in k if x * dx > 2 * math.pi * aero["b_ref"] * 0.08]


def test_stage_writes_contract_files(tmp_path):
    case = _case()
    lines = []
    res = run_case(case, tmp_path, only=["aero"], log=lines.append)["aero"]
    # longest box: the root strip's, ahead of the hinge (about 0.6 * 0.75 / 4 m); b_ref
    # 0.2125 m, k_max 1: 12.2 boxes per wavelength, under the 12.5 of aero.resolution,
    # so the stage warns
    dx = np.max(grid_for_case(case).boxes.chord)
    assert abs(res["boxes_per_wavelength"] - 2 * np.pi * 0.2125 / dx) < 1e-9
    assert res["boxes_per_wavelength"] < 12.5
    assert res["resolution_warning"].startswith("the box grid is too coarse for k = 1")
    assert any("[aero] warning: the box grid is too coarse for k = 1" in ln for ln in lines)
    assert res["method"] == "dlm" and res["n_panels"] == 6 * 8 and res["n_modes"] == 5
    assert res["symmetry"] == "symmetric" and res["kernel_evaluations"] > 0
    b_ref = 0.5 * 0.5 * (0.6 + 0.25)
    assert abs(res["b_ref"] - b_ref) < 1e-15
    with np.load(tmp_path / "aero.npz") as z:
        assert float(z["mach"]) == 0.6 and float(z["b_ref"]) == b_ref
        np.testing.assert_array_equal(z["k"], [0.0, 0.1, 0.5, 1.0])
        assert z["panel_corners"].shape == (48, 4, 3)
        assert z["aic"].shape == (4, 48, 48) and np.iscomplexobj(z["aic"])
        assert str(z["method"]) == "dlm"
        aic = z["aic"]
    with np.load(tmp_path / "model.npz") as z:
        Q = z["Q"]
        assert Q.shape == (4, 5, 5) and np.iscomplexobj(Q)
        np.testing.assert_array_equal(z["k"], [0.0, 0.1, 0.5, 1.0])
        assert float(z["density"]) == 1.1 and float(z["mach"]) == 0.6
        assert float(z["b_ref"]) == b_ref
        assert "GM" in z.files          # the modes stage's arrays are kept
    assert (tmp_path / "aero_grid.png").stat().st_size > 0
    assert (tmp_path / "aero_gaf.png").stat().st_size > 0
    # Q is the GAF of the written AIC with the FE modes
    st = build_structure(case.structure)
    Phi = np.load(tmp_path / "structure.npz")["modes"]
    grid = grid_for_case(case)
    table = aic_table(grid.corners, 0.6, [0.0, 0.1, 0.5, 1.0], b_ref, symmetry="symmetric")
    np.testing.assert_allclose(table.aic, aic, rtol=0, atol=1e-12 * np.abs(aic).max())
    ref = gaf(table, motion_from_structure(st, grid, Phi), grid.areas).Q
    np.testing.assert_allclose(Q, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    assert np.all(np.abs(Q[0].imag) < 1e-12 * np.abs(Q[0]).max())     # steady: real


def test_dhm_stage(tmp_path):
    res = run_case(_case("dhm"), tmp_path, only=["aero"], log=lambda m: None)["aero"]
    assert res["method"] == "dhm" and res["near_field_strips"] == 4
    assert 0 <= res["kernel_evaluations_saved"] < res["line_integration_evaluations"]


def test_flap_rotation_keeps_the_hinge_kink():
    case = _case()
    st = build_structure(case.structure)
    grid = grid_for_case(case)
    m = motion_from_structure(st, grid, st.flap_rotation[:, None])
    e = st.hinge_axis
    x0 = st.geometry.x_hinge(0.0)
    aft = np.array([e[1], -e[0]])                 # in-plane normal of the hinge, aft

    def dist(p):
        return (p[:, 0] - x0) * aft[0] + p[:, 1] * aft[1]
    cs = grid.part == 1
    np.testing.assert_allclose(m.h_collocation[cs, 0], -dist(grid.collocation_points[cs]), atol=1e-12)
    np.testing.assert_allclose(m.h_force[cs, 0], -dist(grid.doublet_points[cs]), atol=1e-12)
    np.testing.assert_allclose(m.slope_collocation[cs, 0], -aft[0], atol=1e-10)
    assert np.max(np.abs(m.h_collocation[~cs])) < 1e-12
    assert np.max(np.abs(m.slope_collocation[~cs])) < 1e-12
    assert np.max(np.abs(m.h_force[~cs])) < 1e-12


def test_richardson_stage(tmp_path):
    """aero.richardson: model.npz's Q is the extrapolation (p = 1, r = 2) of the GAF on
    the case's grid and on its nested refinement, each computed here from aic_table at
    the k the case's grid resolves (the fine grid's Q above); aero.npz holds the fine
    grid; the results name both grids."""
    from lco_continuation.aero import refined_grid_for_case
    from lco_continuation.aero.resolution import resolved_k
    case = _case(richardson={"refinement": 2, "order": 1.0})
    res = run_case(case, tmp_path, only=["aero"], log=lambda m: None)["aero"]
    rich = res["richardson"]
    assert rich["case_grid_boxes"] == 48 and rich["fine_grid_boxes"] == 192 == res["n_panels"]
    k = [0.0, 0.1, 0.5, 1.0]
    b_ref = res["b_ref"]
    st = build_structure(case.structure)
    Phi = np.load(tmp_path / "structure.npz")["modes"]
    Qs = []
    for grid in (grid_for_case(case), refined_grid_for_case(case, 2)):
        table = aic_table(grid.corners, 0.6, k, b_ref, symmetry="symmetric")
        Qs.append(gaf(table, motion_from_structure(st, grid, Phi), grid.areas).Q)
    k_res = resolved_k(grid_for_case(case).boxes.chord, b_ref)
    assert 0.5 < k_res < 1.0                          # the case's grid does not resolve k = 1
    ref = Qs[1] + (Qs[1] - Qs[0])
    ref[3] = Qs[1][3]
    assert rich["extrapolated_up_to_k"] == 0.5
    with np.load(tmp_path / "model.npz") as z:
        np.testing.assert_allclose(z["Q"], ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    with np.load(tmp_path / "aero.npz") as z:
        assert z["panel_corners"].shape == (192, 4, 3) and z["aic"].shape == (4, 192, 192)
