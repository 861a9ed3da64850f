"""Blair's box benchmark (Blair 1992, "A compilation of the mathematics leading to the
doublet lattice method", WL-TR-92-3028; docs/references.md).

Rectangular wing of aspect ratio 2, symmetric about its root, 3 x 3 boxes on the half
span, M = 0.5, k = omega b / U = 1 (b the half chord), uniform downwash: Blair's
w/U = -i (kernel sign: the induced normal velocity, positive up), which is +i in the
NASTRAN/PanelAero downwash convention of our AIC (the relative wind from below).
Published for the ORIGINAL doublet-lattice method (whole kernel, parabolic spanwise
fit with Laschka's series, no vortex-lattice steady part): |C_L| = 3.7901 at
131.347 deg, |Re C_L| = 2.5038.

- formulation="original", integration="parabolic": reproduces the four published
  digits (tolerance 5e-5 on |C_L|, 1e-3 deg on the phase).
- the incremental method (the one we use, as NASTRAN and PanelAero) replaces the
  parabolic approximation of the steady kernel by the exact horseshoe vortices, so on
  3 x 3 boxes it differs (|C_L| 3.516 quartic, 3.643 parabolic); the two formulations
  differ only in the steady part's discretization error, so their difference shrinks
  under box refinement (checked on 3, 6, 12 boxes; docs/aero.md tabulates to 24).
"""
import numpy as np

from lco_continuation.aero import aic_table, wing_panels
from lco_continuation.geometry import WingGeometry

CHORD = 2.0
B = 1.0


def lift_coefficient(n_boxes, formulation, integration):
    grid = wing_panels(WingGeometry(CHORD, CHORD, CHORD), n_boxes, 1, n_boxes)
    table = aic_table(grid.corners, 0.5, [1.0], B, method="dlm", symmetry="symmetric",
                      integration=integration, formulation=formulation)
    w = 1j * np.ones(grid.n)
    return (table.aic[0] @ w) @ grid.areas / grid.areas.sum()


def test_blair_original_formulation_reproduces_published_value():
    CL = lift_coefficient(3, "original", "parabolic")
    assert abs(abs(CL) - 3.7901) < 5e-5
    assert abs(np.angle(CL, deg=True) - 131.347) < 1e-3
    assert abs(abs(CL.real) - 2.5038) < 5e-5


def test_incremental_and_original_formulations_converge_together():
    gaps = []
    for n in (3, 6, 12):
        orig = lift_coefficient(n, "original", "parabolic")
        incr = lift_coefficient(n, "incremental", "quartic")
        gaps.append(abs(incr - orig) / abs(orig))
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[0] > 0.05 and gaps[2] < 0.04
