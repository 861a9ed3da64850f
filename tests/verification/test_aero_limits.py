"""Limits of the unsteady aerodynamics (two-dimensional strip theory) and the signs of the GAF.

Sources: Theodorsen (1935), NACA Report 496: C(k) = H1(k) / (H1(k) + i H0(k)) (Hankel
functions of the second kind), section lift (h positive down, alpha nose up about the
mid-chord, e^{i omega t}, k = omega b / U; docs/references.md)
C_l / (h/b) = -pi k^2 + 2 pi i k C(k), C_l / alpha = i pi k + 2 pi C(k) (1 + i k/2),
and moment about the mid-chord (nose up; Bisplinghoff, Ashley & Halfman 1955, eq. 5-311
with a = 0), C_m = M / (rho U^2 b^2): C_m / (h/b) = i pi k C(k),
C_m / alpha = pi (k^2/8 - i k/2) + pi C(k) (1 + i k/2); benchmarks.md's C(k) values;
Prandtl-Glauert 2-D slope 2 pi / sqrt(1 - M^2) = 8.798 at M = 0.7.

Tolerances: 0.5 % for k <= 0.5 and 1.5 % at k = 1 (lift), on a wing long enough
to be two-dimensional at mid-span: aspect ratio 500, 32 chordwise boxes, spanwise strips
0.1 chord wide at mid-span growing by 1.3 outboard, symmetric about mid-span. An
aspect-ratio-20 wing cannot meet 0.5 % below k ~ 0.5: its finite span lowers the
mid-span lift by 1.7 % at k = 0.1 (and 5.5 % when steady; lifting-line theory bounds it
by 1/(1 + 2/AR)); test_aspect_ratio_20_* checks what it can and docs/aero.md gives the
numbers. Pitching moments converge more slowly with chordwise boxes (the leading-edge
pressure singularity): 1 % / 2 % (docs/aero.md lists 16, 32 and 64 boxes).
"""
import numpy as np
import pytest
from scipy.special import hankel2

from lco_continuation.aero import aic_table, wing_panels
from lco_continuation.aero.gaf import ModalMotion, gaf, motion_from_functions
from lco_continuation.geometry import WingGeometry

CHORD = 1.0
B = 0.5 * CHORD


def theodorsen(k):
    return hankel2(1, k) / (hankel2(1, k) + 1j * hankel2(0, k))


def section(k):
    """(C_l/(h/b), C_l/alpha, C_m/(h/b), C_m/alpha), Theodorsen, a = 0."""
    C = theodorsen(k)
    return (-np.pi * k ** 2 + 2j * np.pi * k * C, 1j * np.pi * k + 2 * np.pi * C * (1 + 0.5j * k),
            1j * np.pi * k * C, np.pi * (k ** 2 / 8 - 0.5j * k) + np.pi * C * (1 + 0.5j * k))


def stretched_stations(semi_span, first, growth):
    y = [0.0]
    d = first
    while y[-1] + d < semi_span:
        y.append(y[-1] + d)
        d *= growth
    y.append(semi_span)
    return np.array(y)


def long_wing(aspect_ratio, chordwise):
    s = 0.5 * aspect_ratio * CHORD
    ys = stretched_stations(s, 0.1 * CHORD, 1.3)
    return wing_panels(WingGeometry(CHORD, CHORD, s), chordwise, 1, ys.size - 1, stations=ys)


KS = [0.1, 0.3, 0.5, 1.0]
LIFT_TOL = {0.1: 0.005, 0.3: 0.005, 0.5: 0.005, 1.0: 0.015}
MOMENT_TOL = {0.1: 0.01, 0.3: 0.01, 0.5: 0.01, 1.0: 0.02}


@pytest.fixture(scope="module")
def wing2d():
    grid = long_wing(500, 32)
    table = aic_table(grid.corners, 0.0, KS, B, method="dlm", symmetry="symmetric")
    return grid, table


def _section_lift(grid, table, i, k):
    """Mid-span strip C_l in plunge (h/b = 1) and pitch (alpha = 1) from the AIC."""
    xc = grid.collocation_points[:, 0]
    w_plunge = 1j * k * np.ones(grid.n)               # h down: z = -h, w/U = i k h / b
    w_pitch = 1.0 + 1j * k * (xc - 0.5 * CHORD) / B   # z = -(x - x_mid) alpha
    sel = grid.strip == 0
    A = grid.areas[sel]
    return [(table.aic[i] @ w)[sel] @ A / A.sum() for w in (w_plunge, w_pitch)]


def test_theodorsen_function_values():
    """C(k) from Hankel functions equals benchmarks.md's values (4 decimals)."""
    for k, ref in ((0.1, 0.8319 - 0.1723j), (0.5, 0.5979 - 0.1507j), (1.0, 0.5394 - 0.1003j)):
        assert abs(theodorsen(k) - ref) < 6e-5


def test_dlm_at_zero_frequency_equals_vlm():
    """The increment vanishes at k = 0: dlm and dhm equal vlm there (exactly), and the
    DLM is continuous in k (k = 1e-6: the increment is O(k))."""
    grid = wing_panels(WingGeometry(1.0, 0.5, 2.0, 30.0, (0.6, 1.4), 0.3), 5, 2, 8)
    vlm = aic_table(grid.corners, 0.6, [0.0], 0.4, method="vlm").aic[0]
    for method in ("dlm", "dhm"):
        np.testing.assert_array_equal(aic_table(grid.corners, 0.6, [0.0], 0.4, method=method).aic[0], vlm)
    tiny = aic_table(grid.corners, 0.6, [1e-6], 0.4, method="dlm").aic[0]
    assert np.max(np.abs(tiny - vlm)) / np.max(np.abs(vlm)) < 1e-5


def test_section_lift_approaches_theodorsen(wing2d):
    """Mid-span lift of a long wing, plunge and pitch, vs Theodorsen: 0.5 % (k <= 0.5), 1.5 % (k = 1)."""
    grid, table = wing2d
    for i, k in enumerate(KS):
        ref_h, ref_a, _, _ = section(k)
        cl_h, cl_a = _section_lift(grid, table, i, k)
        assert abs(cl_h / ref_h - 1) <= LIFT_TOL[k], (k, cl_h, ref_h)
        assert abs(cl_a / ref_a - 1) <= LIFT_TOL[k], (k, cl_a, ref_a)


def test_gaf_signs_rigid_wing_equal_strip_theodorsen(wing2d):
    """Sign proof of gaf(): rigid plunge h (down, z = -h) and pitch alpha (nose up about
    the mid-chord, z = -(x - x_m) alpha) of the long wing, forces taken by virtual work
    on the mid-span strip (force modes windowed to it). With F = q Q xi:
    Q_hh = -2 s C_l/(h/b), Q_ha = -2 b s C_l/alpha (the force conjugate to a downward h
    is minus the lift), Q_ah = 2 b s C_m/(h/b), Q_aa = 2 b^2 s C_m/alpha (s the strip's
    span). A wrong sign would be off by 200 %; forces at the collocation points instead
    of the doublet points would shift the moments by about 6 %."""
    grid, table = wing2d
    plunge = lambda x, y: (-np.ones_like(x), np.zeros_like(x))
    pitch = lambda x, y: (-(x - 0.5 * CHORD), -np.ones_like(x))
    motion = motion_from_functions(grid, [plunge, pitch])
    window = (grid.strip == 0).astype(float)[:, None]
    forces = ModalMotion(motion.h_collocation * window, motion.slope_collocation * window,
                         motion.h_force * window)
    Q = gaf(table, motion, grid.areas, force_motion=forces).Q
    s = grid.stations[1] - grid.stations[0]
    for i, k in enumerate(KS):
        lh, la, mh, ma = section(k)
        ref = np.array([[-2 * s * lh, -2 * B * s * la], [2 * B * s * mh, 2 * B * B * s * ma]])
        ratio = Q[i] / ref
        assert np.all(np.abs(ratio[0] - 1) <= LIFT_TOL[k]), (k, ratio)
        assert np.all(np.abs(ratio[1] - 1) <= MOMENT_TOL[k]), (k, ratio)
        assert np.all(np.abs(np.angle(ratio, deg=True)) <= 1.0), (k, ratio)


def test_steady_compressible_slope_approaches_prandtl_glauert():
    """Steady M = 0.7 mid-span lift slope -> 2 pi / beta = 8.798 (within 0.5 % at aspect
    ratio 500), and the approach: the aspect-ratio-20 wing is further off (finite span)."""
    ref = 2 * np.pi / np.sqrt(1 - 0.7 ** 2)
    assert abs(ref - 8.798) < 5e-4
    errors = []
    for ar in (20, 500):
        grid = long_wing(ar, 8)
        table = aic_table(grid.corners, 0.7, [0.0], B, method="dlm", symmetry="symmetric")
        sel = grid.strip == 0
        cl = (table.aic[0] @ np.ones(grid.n))[sel] @ grid.areas[sel] / grid.areas[sel].sum()
        errors.append(abs(cl.real / ref - 1))
    assert errors[1] <= 0.005
    assert errors[0] > 5 * errors[1]


def test_aspect_ratio_20_finite_span_effect():
    """An aspect-ratio-20 wing (24 chordwise boxes): at k = 0.5 and 1 its mid-span lift
    meets the long wing's tolerances (0.5 %, 1.5 %); at low k it cannot, its steady slope lying between
    lifting-line theory's elliptic-wing value 2 pi / (1 + 2/AR) and 2 pi."""
    grid = long_wing(20, 24)
    ks = [0.0, 0.5, 1.0]
    table = aic_table(grid.corners, 0.0, ks, B, method="dlm", symmetry="symmetric")
    sel = grid.strip == 0
    cl0 = (table.aic[0] @ np.ones(grid.n))[sel] @ grid.areas[sel] / grid.areas[sel].sum()
    assert 2 * np.pi / (1 + 2 / 20) < cl0.real < 2 * np.pi
    for i, k in ((1, 0.5), (2, 1.0)):
        ref_h, ref_a, _, _ = section(k)
        cl_h, cl_a = _section_lift(grid, table, i, k)
        assert abs(cl_h / ref_h - 1) <= LIFT_TOL[k]
        assert abs(cl_a / ref_a - 1) <= LIFT_TOL[k]
