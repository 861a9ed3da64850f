"""AIC element by element against an independent implementation: DLR's PanelAero
(PyPI ``panelaero``; Voss 2020, DLR-IB-AE-GO-2020-137, shown there to equal MSC
Nastran's AICs), quartic DLM (Rodden, Taylor & McIntosh 1998) and VLM, on the same
boxes (lco_continuation.aero.peers builds its aerogrid from our corners).

Tolerance: max |AIC_ours - AIC_PanelAero| / max |AIC_PanelAero| <= 1e-6
for a rectangular wing, a swept tapered wing, a wing with a control surface and
non-planar cases (a winglet; a wing with a kinked dihedral and an offset tail plane),
Mach 0 to 0.8, k = omega b_ref / U from 0.05 to 2 (PanelAero's k = k / b_ref).
Observed: about 1e-14 (the same formulas, rounding only).

Where PanelAero departs from the published method (test_departure_*), we follow the
published method; docs/aero.md lists the differences.
"""
import numpy as np
import pytest

from lco_continuation.aero import aic, aic_table, wing_panels
from lco_continuation.aero.panels import BoxGeometry
from lco_continuation.aero.peers import panelaero_aic, panelaero_downwash_factors
from lco_continuation.aero.vlm import steady_downwash
from lco_continuation.geometry import WingGeometry

B_REF = 0.5
TOL = 1e-6


def _box(x0, x1, y0, y1, z0=0.0, z1=None, dx0=0.0, dx1=0.0):
    """Corners of one box (streamwise sides), CONTRACT order."""
    z1 = z0 if z1 is None else z1
    return [[x0, y0, z0], [x1, y0, z0], [x1 + dx1, y1, z1], [x0 + dx0, y1, z1]]


def _winglet():
    wing = wing_panels(WingGeometry(1.0, 0.6, 2.0, 25.0), 4, 1, 5)
    tip = wing.corners[wing.strip == wing.n_strips - 1]
    boxes = []
    for p in tip:                      # vertical boxes standing on the tip chord
        for j in range(3):
            z0, z1 = 0.15 * j, 0.15 * (j + 1)
            boxes.append([[p[3, 0], p[3, 1], z0], [p[2, 0], p[2, 1], z0],
                          [p[2, 0], p[2, 1], z1], [p[3, 0], p[3, 1], z1]])
    return np.concatenate([wing.corners, np.array(boxes)])


def _kinked_with_tail():
    boxes = []
    ys = [0.0, 0.4, 0.8, 1.2, 1.6]
    zs = [0.0, 0.0, 0.0, 0.4 * np.tan(np.radians(20.0)), 0.8 * np.tan(np.radians(20.0))]
    for j in range(4):
        for i in range(4):
            boxes.append(_box(0.25 * i, 0.25 * (i + 1), ys[j], ys[j + 1], zs[j], zs[j + 1]))
    for j in range(3):                 # tail plane behind and above
        for i in range(2):
            boxes.append(_box(2.0 + 0.2 * i, 2.2 + 0.2 * i, 0.3 * j, 0.3 * (j + 1), 0.35))
    return np.array(boxes, float)


GEOMETRIES = {
    "rectangular": wing_panels(WingGeometry(1.0, 1.0, 3.0), 5, 1, 6).corners,
    "swept_tapered": wing_panels(WingGeometry(1.2, 0.5, 2.5, 30.0), 5, 1, 6).corners,
    "control_surface": wing_panels(WingGeometry(1.0, 0.6, 2.5, 20.0, (0.8, 1.8), 0.3),
                                   4, 2, 7).corners,
    "winglet": _winglet(),
    "kinked_dihedral_tail": _kinked_with_tail(),
}


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
@pytest.mark.parametrize("mach", [0.0, 0.5, 0.8])
def test_dlm_quartic_matches_panelaero(name, mach):
    """dlm (quartic, Desmarais) vs PanelAero's quartic method: tolerance 1e-6."""
    corners = GEOMETRIES[name]
    ks = [0.05, 0.5, 2.0]
    table = aic_table(corners, mach, ks, B_REF, method="dlm")
    for i, k in enumerate(ks):
        ref = panelaero_aic(corners, mach, k / B_REF, "quartic")
        assert _rel(table.aic[i], ref) <= TOL, (name, mach, k)


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
def test_dlm_parabolic_matches_panelaero(name):
    """The parabolic option (Laschka's series) vs PanelAero's parabolic method."""
    corners = GEOMETRIES[name]
    for mach, k in ((0.0, 1.0), (0.7, 0.3)):
        ours = aic(corners, mach, k, B_REF, method="dlm", integration="parabolic")
        ref = panelaero_aic(corners, mach, k / B_REF, "parabolic")
        assert _rel(ours, ref) <= TOL, (name, mach, k)


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
@pytest.mark.parametrize("mach", [0.0, 0.5, 0.8])
def test_vlm_matches_panelaero(name, mach):
    """vlm (horseshoes, Prandtl-Glauert) vs PanelAero's VLM: tolerance 1e-6."""
    corners = GEOMETRIES[name]
    ours = aic(corners, mach, 0.0, B_REF, method="vlm")
    assert _rel(ours, panelaero_aic(corners, mach, 0.0)) <= TOL


def test_pointwise_series_on_an_unstructured_grid_matches_panelaero():
    """A grid whose boxes share no lateral distances (random spanwise edges per chordwise
    row) takes the point-by-point series path; it agrees as well (1e-6)."""
    rng = np.random.default_rng(3)
    boxes = []
    for i in range(4):
        ys = np.concatenate([[0.0], np.sort(rng.uniform(0.1, 1.9, 4)), [2.0]])
        for j in range(5):
            boxes.append(_box(0.25 * i, 0.25 * (i + 1), ys[j], ys[j + 1]))
    corners = np.array(boxes, float)
    for mach, k in ((0.0, 0.5), (0.6, 1.5)):
        ours = aic(corners, mach, k, B_REF)
        assert _rel(ours, panelaero_aic(corners, mach, k / B_REF)) <= TOL


def test_departure_vlm_row_zeroing_on_a_trailing_vortex_line():
    """PanelAero's VLM departs from Biot-Savart when a collocation point lies on a
    trailing-vortex line (VLM.py: ``np.where(mask)[0]`` keeps row indices only, so it
    zeroes every trailing leg's influence on that receiver, its own horseshoe's
    included). The published method: only the leg lying on that line induces nothing
    (a straight vortex induces no velocity on its own line; the value is also the mean
    of the limits from both sides). Grid: two front boxes with an edge at y = 0.5, one
    rear box spanning 0 <= y <= 1 (collocation point at y = 0.5)."""
    corners = np.array([_box(0, 0.5, 0, 0.5), _box(0, 0.5, 0.5, 1.0), _box(0.5, 1.0, 0, 1.0)], float)
    g = BoxGeometry.from_corners(corners)
    ours = steady_downwash(g, g, 0.3)
    pa = panelaero_downwash_factors(corners, 0.3, 0.0)
    np.testing.assert_allclose(ours[:2], pa[:2], rtol=1e-12)        # unaffected rows agree
    assert abs(ours[2, 2] - pa[2, 2]) > 0.3 * abs(ours[2, 2])          # PanelAero's row is wrong
    # ours is the mean of the one-sided limits (receiver moved by +-eps in y; the leg's
    # singular 1/eps parts cancel, the rest converges as eps^2)
    eps = 1e-5
    rows = []
    for s in (+1.0, -1.0):
        moved = corners.copy()
        moved[:, :, 1] += s * eps
        rows.append(steady_downwash(BoxGeometry.from_corners(moved), g, 0.3)[2])
    np.testing.assert_allclose(ours[2], 0.5 * (rows[0] + rows[1]), rtol=0, atol=1e-7)


def test_departure_absolute_thresholds_break_scale_invariance():
    """PanelAero's VLM drops terms below absolute thresholds (1e-5 m for distances and
    1e-5 m^2 for |r1 x r2|), so the AIC of a millimetre-sized model changes. The AIC is
    dimensionless: it depends on the geometry only through ratios, so scaling the grid
    and b_ref by the same factor must leave it unchanged (ours: relative thresholds)."""
    corners = GEOMETRIES["control_surface"]
    s = 2e-3
    ours = aic(corners, 0.5, 0.5, B_REF)
    ours_small = aic(corners * s, 0.5, 0.5, B_REF * s)
    assert _rel(ours_small, ours) <= 1e-12
    pa = panelaero_aic(corners, 0.5, 0.5 / B_REF)
    pa_small = panelaero_aic(corners * s, 0.5, 0.5 / (B_REF * s))
    assert _rel(pa, ours) <= TOL
    assert _rel(pa_small, pa) > 1e-3
