"""The doublet-hybrid method against the doublet-lattice method.

DHM (Ueda & Dowell 1982; Eversman & Pitt 1991; Bae, Inman & Lee 2004): DLM line
integration for box pairs within ``near_field_strips`` strips, one doublet-point kernel
evaluation beyond. Acceptance: on the reference wing (cases/bae2004_wing_freeplay.yaml,
its fictitious-mass modes and its default aero grid, M = 0.7, the default k table,
symmetric about the root) the GAF of "dhm" with the default near-field width stays
within 0.2 % of "dlm": max_ij |Q_dhm - Q_dlm| / max_ij |Q_dlm| at every k. The saved
kernel evaluations are reported (docs/aero.md: about 59 %).
"""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.aero import aic_table, grid_for_case
from lco_continuation.aero.aic import DEFAULT_NEAR_FIELD
from lco_continuation.aero.gaf import gaf, motion_from_structure
from lco_continuation.cases import load_case
from lco_continuation.stages.aero_wing import reference_semichord
from lco_continuation.structure import build_structure, fictitious_mass_modes

CASE = Path(__file__).resolve().parents[2] / "cases" / "bae2004_wing_freeplay.yaml"


@pytest.fixture(scope="module")
def reference():
    case = load_case(CASE)
    st = build_structure(case.structure)
    basis = fictitious_mass_modes(st, case.structure.n_modes)
    grid = grid_for_case(case)
    motion = motion_from_structure(st, grid, basis.Phi)
    k = np.array(case.aero.reduced_frequencies)
    b = reference_semichord(case)
    return case, grid, motion, k, b


def _gaf(reference, method, **kw):
    case, grid, motion, k, b = reference
    t = aic_table(grid.corners, case.flight.mach, k, b, method=method,
                  symmetry=case.aero.symmetry, **kw)
    return t, gaf(t, motion, grid.areas).Q


def test_dhm_default_within_0p2_percent_of_dlm_on_reference_wing(reference):
    case = reference[0]
    assert case.aero.near_field_strips == DEFAULT_NEAR_FIELD
    _, Q = _gaf(reference, "dlm")
    t, Qh = _gaf(reference, "dhm", near_field_strips=case.aero.near_field_strips)
    err = max(np.max(np.abs(Qh[i] - Q[i])) / np.max(np.abs(Q[i])) for i in range(Q.shape[0]))
    s = t.summary()
    print(f"dhm({DEFAULT_NEAR_FIELD}) GAF error {err:.3%}, kernel evaluations saved "
          f"{s['kernel_evaluations_saved']} of {s['line_integration_evaluations']} "
          f"({s['kernel_evaluations_saved_fraction']:.1%})")
    assert err <= 0.002
    assert s["kernel_evaluations_saved_fraction"] > 0.5
    # the narrower field is worse (the default is the narrowest that meets 0.2 %)
    _, Qn = _gaf(reference, "dhm", near_field_strips=DEFAULT_NEAR_FIELD - 1)
    err_n = max(np.max(np.abs(Qn[i] - Q[i])) / np.max(np.abs(Q[i])) for i in range(Q.shape[0]))
    assert err_n > 0.002


def test_dhm_with_everything_near_is_dlm():
    """A near field wider than the wing: every pair is line-integrated, dhm == dlm."""
    from lco_continuation.aero import wing_panels
    from lco_continuation.geometry import WingGeometry
    grid = wing_panels(WingGeometry(1.0, 0.5, 2.0, 30.0, (0.6, 1.4), 0.3), 4, 2, 6)
    a = aic_table(grid.corners, 0.5, [0.3, 1.0], 0.4, method="dlm")
    b = aic_table(grid.corners, 0.5, [0.3, 1.0], 0.4, method="dhm", near_field_strips=100)
    np.testing.assert_allclose(b.aic, a.aic, rtol=0, atol=1e-13 * np.abs(a.aic).max())
    assert b.far_pairs == 0
