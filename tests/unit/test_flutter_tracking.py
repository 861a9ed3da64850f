"""Root-locus branch tracking and crossing location on models with known answers."""
import numpy as np
import pytest

from lco_continuation.flutter import flutter_crossings, root_locus
from lco_continuation.model import AeroelasticModel


def _decoupled(n_lags=0):
    """Two uncoupled DOFs: mode 1 softened by the 'aerodynamic stiffness' P3 (its
    frequency w1^2 = (k1 - q p3)/m falls through mode 2's), mode 2 unaffected;
    a small negative aerodynamic damping on mode 2 makes it flutter at a known speed:
    c2 - rho U b P2_22 / 2 = 0  ->  U = 2 c2 / (rho b P2_22)."""
    GM = np.eye(2)
    GK0 = np.diag([400.0, 100.0])
    GC = np.diag([0.2, 0.5])
    P3 = np.diag([1.0, 0.0])
    P2 = np.diag([0.0, 0.05])
    return AeroelasticModel(GM=GM, GC=GC, GK0=GK0, hinge_row=np.array([0.0, 1.0]),
                            P1=np.zeros((2, 2)), P2=P2, P3=P3, D=np.zeros((2, n_lags)),
                            E=np.zeros((n_lags, 2)), R=-np.ones(n_lags), b_ref=1.0, density=1.0)


def test_branches_keep_identity_through_a_frequency_crossing():
    """Mode 1's frequency falls through mode 2's near U = 24.5 m/s; eigenvector tracking
    keeps each branch on its own DOF (frequency sorting would swap them)."""
    m = _decoupled()
    rl = root_locus(m, 0.0, np.linspace(1.0, 27.0, 53))
    j1 = rl.labels.index("mode 2")       # mode 2 at K = 0 is the 20 rad/s DOF 1
    j2 = rl.labels.index("mode 1")
    w1 = np.sqrt(400.0 - 0.5 * rl.speeds ** 2)
    assert np.allclose(np.abs(rl.eigenvalues[:, j1].imag), np.sqrt(w1 ** 2 - 0.01), rtol=1e-6)
    assert np.allclose(np.abs(rl.eigenvalues[:, j2].imag), 10.0, rtol=1e-2)


def test_crossing_located_to_tolerance_not_read_off_the_grid():
    """Mode 2 (DOF 2) flutters at U = 2 c2 / (rho b P2) = 20 m/s exactly; the crossing
    is found within the tolerance on grids that do not contain 20 m/s, and the same on
    a coarse and a fine grid."""
    m = _decoupled()
    for grid in (np.arange(1.3, 40.0, 3.7), np.arange(1.05, 40.0, 0.5)):
        cs = [c for c in flutter_crossings(m, 0.0, grid, tol=1e-6) if c.kind == "flutter"]
        assert len(cs) == 1
        assert cs[0].speed == pytest.approx(20.0, abs=1e-5)
        assert cs[0].direction == "destabilizing"
        assert cs[0].frequency_hz == pytest.approx(np.sqrt(100.0) / (2 * np.pi), rel=1e-9)


def test_divergence_is_reported():
    """DOF 1 diverges where k1 = q p3: U = sqrt(2 * 400) = 28.28 m/s (real eigenvalue
    through zero, frequency 0)."""
    m = _decoupled()
    cs = flutter_crossings(m, 0.0, np.linspace(1.0, 35.0, 60), tol=1e-7)
    div = [c for c in cs if c.kind == "divergence"]
    assert len(div) == 1
    assert div[0].speed == pytest.approx(np.sqrt(800.0), abs=1e-6)
    assert div[0].frequency_hz == 0.0


def test_crossing_above_the_table_is_flagged_not_flutter():
    """A crossing whose reduced frequency k = omega b / U lies above the tabulated k
    range (the rational aerodynamics extrapolated) is listed with outside_table and is
    not the flutter result; the same crossing inside the table is."""
    base = _decoupled()
    arrays = base.to_arrays()
    w = np.sqrt(100.0)                        # mode 2 flutters at 20 m/s, 10 rad/s
    k_c = w * 1.0 / 20.0                      # = 0.5
    for k_max, expect in ((0.3, True), (1.0, False)):
        k = np.linspace(0.0, k_max, 5)
        arrays.update(k=k, Q=np.zeros((k.size, 2, 2), complex))
        m = AeroelasticModel.from_arrays(arrays)
        rl = root_locus(m, 0.0, np.arange(1.3, 26.0, 1.1), tol=1e-6)
        c = [x for x in rl.crossings if x.kind == "flutter"][0]
        assert c.reduced_frequency == pytest.approx(k_c, rel=1e-6)
        assert c.outside_table is expect
        assert (rl.flutter is None) is expect


def test_cached_crossings_are_the_crossings_computed_once():
    """cached_crossings gives flutter_crossings' answer (the analytic 20 m/s flutter of
    the decoupled model) and computes it once per (stiffness, speeds, tol)."""
    from lco_continuation.flutter import cached_crossings
    m = _decoupled()
    grid = np.arange(1.3, 40.0, 3.7)
    crossings = cached_crossings()
    first = crossings(m, 0.0, grid, 1e-6)
    assert crossings(m, 0.0, list(grid), 1e-6) is first
    assert crossings(m, 0.0, grid, 1e-7) is not first
    assert [(c.kind, c.speed) for c in first] == [(c.kind, c.speed) for c in flutter_crossings(m, 0.0, grid, tol=1e-6)]
    assert any(c.kind == "flutter" and c.speed == pytest.approx(20.0, abs=1e-5) for c in first)
