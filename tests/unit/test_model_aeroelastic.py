"""AeroelasticModel (seed-paper item 5) verified against the equations it implements:
its eigenvalues are roots of the frequency-domain flutter determinant with the same
rational aerodynamics, its quasi-steady limit is the quadratic eigenproblem, the hinge
channel B f(C x) equals the hinge spring in GK, and the CasADi right-hand side equals
the numpy one."""
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eig

from lco_continuation.cases import load_case
from lco_continuation.model import AeroelasticModel
from lco_continuation.nonlinear import FreeplayBilinear
from lco_continuation.api import typical_section_model

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"


@pytest.fixture(scope="module")
def model():
    return typical_section_model(load_case(CASE))


@pytest.mark.parametrize("U", [5.0, 18.0, 30.0])
def test_eigenvalues_are_roots_of_the_flutter_determinant(model, U):
    """Every eigenvalue s of A(U, K) satisfies det(GM s^2 + GC s + GK - q Q~(s b/U)) = 0
    with Q~ the model's own rational approximation (the state-space realization is
    exact for the rational form); relative to the matrix scale, to 1e-9."""
    K = 2.0254
    q = 0.5 * model.density * U ** 2
    GK = model.generalized_stiffness(K)
    lam = np.linalg.eigvals(model.state_matrix(U, K))
    for s in lam:
        Z = model.GM * s ** 2 + model.GC * s + GK - q * model.rfa_Q(s * model.b_ref / U)[0]
        scale = np.linalg.norm(model.GM * s ** 2) + np.linalg.norm(GK) + np.linalg.norm(model.GC * s)
        sv = np.linalg.svd(Z, compute_uv=False)
        assert sv[-1] / scale < 1e-9


def test_quasi_steady_limit():
    """With no lag states (D, E empty) the model is the quadratic eigenproblem
    (GM - rho b^2 P1/2) s^2 + (GC - rho U b P2/2) s + (GK - q P3) = 0 (scipy's
    generalized eig of the companion pencil as the independent solver)."""
    rng = np.random.default_rng(3)
    n = 3
    A = rng.normal(size=(n, n))
    GM = A @ A.T + n * np.eye(n)
    GK0 = np.diag([10.0, 40.0, 0.0])
    GC = 0.01 * np.eye(n)
    P1, P2, P3 = (0.1 * rng.normal(size=(n, n)) for _ in range(3))
    h = np.array([0.0, 0.0, 1.0])
    m = AeroelasticModel(GM=GM, GC=GC, GK0=GK0, hinge_row=h, P1=P1, P2=P2, P3=P3,
                         D=np.zeros((n, 0)), E=np.zeros((0, n)), R=np.zeros(0),
                         b_ref=0.5, density=1.2)
    U, K = 7.0, 5.0
    Mb = GM - 0.5 * 1.2 * 0.25 * P1
    Cb = GC - 0.5 * 1.2 * U * 0.5 * P2
    Kb = GK0 + K * np.outer(h, h) - 0.5 * 1.2 * U ** 2 * P3
    Z, I = np.zeros((n, n)), np.eye(n)
    ref = eig(np.block([[Z, I], [-Kb, -Cb]]), np.block([[I, Z], [Z, Mb]]), right=False)
    got = np.linalg.eigvals(m.state_matrix(U, K))
    # the same eigenvalues (matched by distance: a conjugate pair's order is arbitrary)
    d = np.abs(got[:, None] - ref[None, :])
    assert got.size == ref.size
    assert d.min(axis=0).max() <= 1e-10 and d.min(axis=1).max() <= 1e-10


def test_hinge_channel_equals_hinge_spring(model):
    """A(U, K) = A0(U) + K B C is the model with GK = GK0 + K h^T h (seed paper item 6):
    the hinge moment enters as -h^T f(theta), theta = h xi."""
    U, K = 12.0, 3.3
    n = model.n_modes
    A = model.state_matrix(U, K)
    Mi = np.linalg.inv(model.Mbar)
    Kbar = model.generalized_stiffness(K) - 0.5 * model.density * U ** 2 * model.P3
    assert np.allclose(A[:n, n:2 * n], -Mi @ Kbar, rtol=1e-12, atol=1e-12)
    x = np.random.default_rng(0).normal(size=model.n_states)
    lin = FreeplayBilinear(K, 0.0, 0.0)
    assert np.allclose(model.rhs(x, U, lin), A @ x, rtol=1e-12, atol=1e-12)


def test_casadi_rhs_equals_numpy(model):
    """CasADi rhs(x, U, K, delta, a) equals the numpy rhs with the free-play law, in and
    out of the gap."""
    f = model.casadi_rhs()
    rng = np.random.default_rng(1)
    law = FreeplayBilinear(2.0, np.radians(1.15), 0.1)
    for theta in (0.001, 0.05, -0.05):
        x = rng.normal(size=model.n_states) * 0.01
        x[model.n_modes + 2] = theta
        ref = model.rhs(x, 15.0, law)
        got = np.asarray(f(x, 15.0, 2.0, np.radians(1.15), 0.1)).ravel()
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-12)


def test_lag_states_realize_the_rational_form(model):
    """The lag equations x_a' = (U/b) R x_a + E xi' give, at s = i omega,
    D x_a = D (pI - R)^-1 E p xi (p = s b / U): the state-space transfer from xi to
    the aerodynamic force equals q Q~(p) (model.rfa_Q) at any frequency."""
    U = 20.0
    b = model.b_ref
    for w in (3.0, 40.0):
        s = 1j * w
        p = s * b / U
        xa = np.linalg.solve(s * np.eye(model.n_lags) - (U / b) * np.diag(model.R), model.E * s)
        lag = model.D @ xa
        Q = model.P1 * p ** 2 + model.P2 * p + model.P3 + lag
        assert np.allclose(Q, model.rfa_Q(p)[0], rtol=1e-12, atol=1e-12)


def test_round_trip_arrays(model, tmp_path):
    np.savez(tmp_path / "m.npz", **model.to_arrays())
    m2 = AeroelasticModel.from_npz(tmp_path / "m.npz")
    assert np.array_equal(m2.state_matrix(9.0, 2.0), model.state_matrix(9.0, 2.0))
    assert np.array_equal(m2.Q, model.Q)
