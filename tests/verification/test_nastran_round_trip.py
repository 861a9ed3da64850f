"""Round trip (an invariance, not published data): the reference wing written as a SOL
145 deck by ``lco export --nastran`` and read back as a ``model: nastran`` case is the
same model by another route, to round-off.

- Structure: the deck's CTRIA3 are assembled by the same DKT and cubic-mass functions,
  the hinge joint becomes RBE2s and the actuator an MPC on a SPOINT with a CELAS2, in
  another DOF numbering; so the invariants agree to the large-field cards' 11 digits:
  direct frequencies at K_theta, fictitious-mass frequencies, the hinge inertia, and
  the fictitious-mass basis's GM, GK0 and hinge_row (modes unique up to sign).
- Boxes: the CAERO1 with its AEFACT divisions gives the aero stage's boxes and control
  surface to round-off.
- Modes: the export's OP2 (pyNastran's writer), read back by pyNastran, holds on the
  deck's grids the normal modes at K_theta (mass-normalized) and the fictitious-mass
  basis of the deck read back, to the OP2's single precision (1e-6 of the largest
  component), with their eigenvalues.
- Box motion, GAF and flutter: the deck's SPLINE3 cards carry the plate elements' own
  interpolation at each box as its k-set (T3, R5), so the modes' motion at the boxes,
  the GAF and the flutter speeds agree to 1e-8 of their size (measured: 5e-12). The
  flutter comparison fits both routes' GAF with fixed lag roots (``rfa.optimize_lags:
  false``, a linear least-squares fit): the lag-root optimization moves the lag roots
  by 5e-3 for a 5e-12 change of Q (docs/nastran.md), which is the optimizer's, not the
  round trip's.
"""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from lco_continuation.aero import aic_table, grid_for_case
from lco_continuation.aero.gaf import gaf, motion_from_structure
from lco_continuation.api import changed
from lco_continuation.cases import load_case
from lco_continuation.nastran import HingeSpec, build_structure, panel_grid, read_deck, spline_motion
from lco_continuation.pipeline import run_case
from lco_continuation.structure import build_structure as plate_structure
from lco_continuation.structure import direct_modes, fictitious_mass_modes

ROOT = Path(__file__).resolve().parents[2]
WING = ROOT / "cases" / "bae2004_wing_freeplay.yaml"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """(case, deck path, the imported case file) of the exported reference wing."""
    out = tmp_path_factory.mktemp("export")
    p = subprocess.run([sys.executable, "-m", "lco_continuation", "export", str(WING),
                        "--nastran", str(out)], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert p.returncode == 0, p.stderr
    deck = out / "bae2004_wing_freeplay.bdf"
    assert deck.is_file() and f"SOL 145 deck: {deck}" in p.stdout
    assert f"modes (OP2): {deck.with_suffix('.op2')}" in p.stdout
    case = load_case(WING)
    spec = {"name": "bae2004_round_trip", "model": "nastran",
            "nastran": {"deck": deck.name, "hinge": {"element": 900001},
                        "n_modes": case.structure.n_modes},
            "hinge": case.hinge.model_dump(), "flight": case.flight.model_dump(),
            # a deck's boxes are its CAERO1's: the extrapolation to a nested grid is the wing case's
            "aero": {**case.aero.model_dump(), "richardson": None}, "rfa": case.rfa.model_dump()}
    imported = out / "round_trip.yaml"
    imported.write_text(yaml.safe_dump(spec))
    return case, deck, imported


@pytest.fixture(scope="module")
def models(exported):
    case, deck, _ = exported
    bulk = read_deck(deck)
    return (case, plate_structure(case.structure), grid_for_case(case), bulk,
            build_structure(bulk, HingeSpec(element=900001)), panel_grid(bulk))


def _signs(a, b):
    return np.where(np.sign(a) == np.sign(b), 1.0, -1.0)


def test_structure_round_trip(models):
    case, s0, _, bulk, s1, _ = models
    K = case.hinge.stiffness
    assert s1.ndof == s0.ndof
    assert bulk.springs["k"][list(bulk.springs["eid"]).index(900001)] == K
    f0, _ = direct_modes(s0, K, 8)
    f1, _ = direct_modes(s1, K, 8)
    np.testing.assert_allclose(f1, f0, rtol=1e-9)
    assert s1.hinge_inertia == pytest.approx(s0.hinge_inertia, rel=1e-9)
    b0, b1 = fictitious_mass_modes(s0, 8), fictitious_mass_modes(s1, 8)
    np.testing.assert_allclose(b1.fm_frequencies_hz[1:], b0.fm_frequencies_hz[1:], rtol=1e-9)
    sg = _signs(b0.hinge_row, b1.hinge_row)
    np.testing.assert_allclose(b1.hinge_row * sg, b0.hinge_row, rtol=1e-8, atol=1e-12)
    S = np.outer(sg, sg)
    np.testing.assert_allclose(b1.GM * S, b0.GM, atol=1e-8)
    np.testing.assert_allclose(b1.GK0 * S, b0.GK0, rtol=1e-8, atol=1e-11 * np.abs(b0.GK0).max())


def test_boxes_round_trip(models):
    case, _, g0, bulk, _, g1 = models
    np.testing.assert_allclose(g1.corners, g0.corners, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(g1.part, g0.part)
    plan = case.structure.planform
    assert 0.5 * bulk.refc == pytest.approx(0.5 * (plan.root_chord + plan.tip_chord) / 2, rel=1e-12)
    assert bulk.symxz == 1 and bulk.control_surface[0] == "FLAP"


def _aligned(a, b):
    """``a`` (m, n) with each row's sign that of ``b``'s largest component."""
    i = np.argmax(np.abs(b), axis=1)
    r = np.arange(a.shape[0])
    return a * np.where(np.sign(a[r, i]) == np.sign(b[r, i]), 1.0, -1.0)[:, None]


def test_modes_op2_round_trip(exported, models):
    """Subcase 1: the imported deck's normal modes at K_theta; subcase 2: its
    fictitious-mass basis; on every grid's six components (PS 126 ones zero)."""
    from pyNastran.op2.op2 import read_op2
    case, deck, _ = exported
    _, s0, _, _, s1, _ = models
    op2 = read_op2(str(deck.with_suffix(".op2")), debug=None, log=None, combine=False)
    vec = {k[0]: v for k, v in op2.eigenvectors.items()}
    assert sorted(vec) == [1, 2]
    n = case.structure.n_modes
    f1, q1 = direct_modes(s1, case.hinge.stiffness, n)
    b1 = fictitious_mass_modes(s1, n)
    for isub, freqs, q in ((1, f1, q1), (2, b1.fm_frequencies_hz, b1.Phi)):
        v = vec[isub]
        assert list(v.node_gridtype[:, 0]) == list(s1.grid_ids)
        want = np.asarray(s1.transform @ q).T[:, :6 * s1.grid_ids.size]   # grids, no SPOINT
        got = np.asarray(v.data, float).reshape(n, -1)
        np.testing.assert_allclose(_aligned(got, want), want, rtol=0, atol=1e-6 * np.abs(want).max())
        lam = (2 * np.pi * freqs) ** 2                # subcase 2's first: the free flap, 0
        np.testing.assert_allclose(v.eigns, lam, rtol=1e-6, atol=1e-12 * lam.max())


def test_box_motion_and_gaf_round_trip(models):
    """The modes at the boxes through the deck's SPLINE3 cards are the plate elements'
    interpolation (aero.gaf.motion_from_structure), and so is the GAF, to 1e-8."""
    case, s0, g0, bulk, s1, g1 = models
    assert len(bulk.box_constraints) == 3 * g1.n and not bulk.splines
    b0, b1 = fictitious_mass_modes(s0, 8), fictitious_mass_modes(s1, 8)
    sg = _signs(b0.hinge_row, b1.hinge_row)
    m0 = motion_from_structure(s0, g0, b0.Phi)
    m1 = spline_motion(bulk, s1, g1, b1.Phi * sg)
    for a, b in ((m1.h_collocation, m0.h_collocation), (m1.slope_collocation, m0.slope_collocation),
                 (m1.h_force, m0.h_force)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-8 * np.abs(b).max())
    k = np.array([0.0, 0.1, 0.5, 1.4])
    table = aic_table(g0.corners, case.flight.mach, k, 0.2158, method="dlm", symmetry="symmetric")
    Q0 = gaf(table, m0, g0.areas).Q
    Q1 = gaf(table, m1, g1.areas).Q
    np.testing.assert_allclose(Q1, Q0, rtol=0, atol=1e-8 * np.abs(Q0).max())


@pytest.mark.slow
def test_flutter_round_trip(exported, tmp_path):
    """Root-locus and p-k flutter of the imported deck against the built-in wing's, both
    with the lag roots fixed (module docstring) and on the case's own box grid (no
    aero.richardson, which a deck's CAERO1 cannot carry), to 1e-8."""
    case, _, imported = exported
    fixed = {"rfa.optimize_lags": False}
    r0 = run_case(changed(case, {**fixed, "aero.richardson": None}), tmp_path / "own", only=["flutter"], quiet=True,
                  log=lambda m: None)["flutter"]
    r1 = run_case(changed(load_case(imported), fixed), tmp_path / "imported", only=["flutter"],
                  quiet=True, log=lambda m: None)["flutter"]
    for a, b in ((r1, r0), (r1["crosscheck"], r0["crosscheck"])):
        assert a["speed"] == pytest.approx(b["speed"], rel=1e-8)
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=1e-8)
