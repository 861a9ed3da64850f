"""Harmonic balance: CasADi Jacobian against finite differences, exact switching-phase
moment coefficients against fine AFT sampling, one-harmonic balance against the
describing function (seed paper item 7), state reconstruction. Model: the Conner et al.
(1997) typical section built by lco_continuation.section (case file in cases/)."""
import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.continuation import correct
from lco_continuation.hb import HarmonicBalance
from lco_continuation.hb import fourier
from lco_continuation.nonlinear import AsymmetricFreeplay, FreeplayBilinear
from section_points import balance_point


@pytest.fixture(scope="module")
def section():
    from lco_continuation.api import typical_section_model
    case = load_case("cases/conner1997_typical_section.yaml")
    return typical_section_model(case), case.hinge_law()


def _fd_jacobian(hb, u, p, eps=1e-7):
    z = np.append(u, p)
    cols = []
    for j in range(z.size):
        zp, zm = z.copy(), z.copy()
        zp[j] += eps
        zm[j] -= eps
        cols.append((hb.residual_and_jacobian(zp[:-1], zp[-1])[0] - hb.residual_and_jacobian(zm[:-1], zm[-1])[0]) / (2 * eps))
    return np.array(cols).T


@pytest.mark.parametrize("method", ["exact", "aft"])
@pytest.mark.parametrize("parameter", ["speed", "stiffness", "freeplay", "stiffness_ratio"])
def test_jacobian_matches_finite_differences(section, method, parameter):
    model, _ = section
    hinge = FreeplayBilinear(2.0254, np.radians(1.15), 0.1)
    hb = HarmonicBalance(model, hinge, harmonics=5, parameter=parameter, speed=11.0, method=method,
                         omega_scale=66.0)
    rng = np.random.default_rng(3)
    q = np.zeros(hb.n_q)
    q[0], q[1] = 0.1 * hinge.freeplay, 1.7 * hinge.freeplay
    q[3:] = 0.1 * hinge.freeplay * rng.standard_normal(hb.n_q - 3)
    val = 11.0 if parameter == "speed" else hinge.parameters[parameter]
    u, p = hb.pack(q, 66.0, val)
    F, J = hb.residual_and_jacobian(u, p)
    Jfd = _fd_jacobian(hb, u, p)
    assert np.max(np.abs(J - Jfd)) <= 1e-6 * np.max(np.abs(J))


@pytest.mark.parametrize("hinge", [FreeplayBilinear(1.0, 0.4, 0.0), FreeplayBilinear(2.0, 0.3, 0.2),
                                   AsymmetricFreeplay(1.5, -0.1, 0.5, 0.1)])
def test_exact_coefficients_equal_fine_aft(hinge):
    """Exact switching-phase integration vs AFT with 2^17 samples (trapezoidal error for a
    kinked integrand ~ 1/M^2, i.e. ~1e-10 here)."""
    H = 6
    rng = np.random.default_rng(0)
    q = rng.standard_normal(2 * H + 1) / (1 + np.arange(2 * H + 1))
    T, t, ncross = fourier.region_tables(q, H, hinge.breakpoints, hinge.n_regions)
    sig = np.asarray(hinge.slopes) - hinge.reference_stiffness
    g_exact = np.einsum("r,rkm,m->k", sig, T, q) + np.asarray(hinge.offsets) @ t
    E, P = fourier.aft_matrices(H, 2 ** 17)
    th = E @ q
    g_aft = P @ (hinge(th) - hinge.reference_stiffness * th)
    assert ncross >= 2
    assert np.max(np.abs(g_exact - g_aft)) < 1e-8


def test_one_harmonic_balance_equals_describing_function(section):
    """H = 1: the equations are the describing-function ones; the speed at which the
    linear model with K_eq(A) flutters (root locus, located to 1e-6 m/s) equals the HB
    speed at that amplitude within 1e-5 relative, and so does the frequency."""
    from lco_continuation.flutter import flutter_crossings
    model, hinge = section
    A = 1.6 * hinge.freeplay
    K = hinge.describing_function(A)
    cr = [c for c in flutter_crossings(model, K, np.arange(2, 26, 0.25), tol=1e-6)
          if c.destabilizing and c.kind == "flutter"]
    assert cr
    for c in cr:
        hb = HarmonicBalance(model, hinge, harmonics=1, omega_scale=2 * np.pi * c.frequency_hz)
        u0, p0 = hb.seed(A, 2 * np.pi * c.frequency_hz, c.speed * 1.01)
        con = np.zeros(hb.n_unknowns + 1)
        con[1] = 1.0
        u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0, constraint=con)
        assert ok and hb.theta1(u) == pytest.approx(A, rel=1e-12)
        assert hb.speed_at(p) == pytest.approx(c.speed, rel=1e-5)
        assert hb.omega(u) / (2 * np.pi) == pytest.approx(c.frequency_hz, rel=1e-5)
        assert abs(hb.coefficients(u)[0]) < 1e-12   # odd law: no mean


def test_state_reconstruction_is_consistent(section):
    model, hinge = section
    hb, u, p = balance_point(model, hinge, 7)
    x0 = hb.state0(u, p)
    assert model.C @ x0 == pytest.approx(float(hb.theta(u, [0.0])[0]), rel=1e-10)
    # the reconstructed orbit satisfies x' = A0 x + B f(theta) in the mean (n = 0):
    X = hb.state_coefficients(u, p)
    A0 = model.A0(hb.speed_at(p))
    Bv = np.asarray(model.B)
    g0 = hb.moment_coefficients(u, p)[0] + hinge.reference_stiffness * hb.coefficients(u)[0]
    assert np.allclose(A0 @ X[0].real + Bv * g0, 0.0, atol=1e-9 * np.abs(A0).max() * np.abs(X).max())


@pytest.mark.parametrize("method", ["exact", "aft"])
@pytest.mark.parametrize("parameter", ["speed", "stiffness"])
def test_numpy_and_casadi_backends_agree(section, method, parameter):
    """The analytic numpy Jacobian (modal resolvent) against CasADi's AD of the same
    residual through lapacklu solves: two independent implementations, 1e-11."""
    model, _ = section
    hinge = FreeplayBilinear(2.0254, np.radians(1.15), 0.1)
    kw = dict(harmonics=6, parameter=parameter, speed=11.0, method=method, omega_scale=66.0)
    a = HarmonicBalance(model, hinge, **kw)
    b = HarmonicBalance(model, hinge, backend="casadi", **kw)
    rng = np.random.default_rng(5)
    q = np.zeros(a.n_q)
    q[0], q[1] = 0.05 * hinge.freeplay, 1.6 * hinge.freeplay
    q[3:] = 0.1 * hinge.freeplay * rng.standard_normal(a.n_q - 3)
    u, p = a.pack(q, 66.0, 11.0 if parameter == "speed" else hinge.stiffness)
    ra, Ja = a.residual_and_jacobian(u, p)
    rb, Jb = b.residual_and_jacobian(u, p)
    assert np.max(np.abs(ra - rb)) <= 1e-11 * np.max(np.abs(rb))
    assert np.max(np.abs(Ja - Jb)) <= 1e-11 * np.max(np.abs(Jb))


def test_theta_peak_gradient_matches_finite_differences(section):
    """d theta_peak / du (the lowest-speed optimisation's constraint, hb/optimize.py)
    against central differences of theta_peak, and theta_peak against a dense sampling
    of theta; omega's entry is zero (theta_peak depends on the coefficients only)."""
    model, hinge = section
    hb = HarmonicBalance(model, hinge, harmonics=7, omega_scale=66.0)
    rng = np.random.default_rng(5)
    d = hb.theta_scale
    for _ in range(4):
        q = d * np.concatenate([[0.1], [2.0, 0.0], 0.3 * rng.standard_normal(2 * 7 - 2)])
        u, _ = hb.pack(q, 60.0, 10.0)
        tau = np.linspace(0, 2 * np.pi, 200001)
        dense = np.max(np.abs(fourier.sample_matrix(7, tau) @ q))
        # the refined extreme is at least the sampled one and within the sampling's
        # O((H dtau)^2) error of it
        assert dense * (1 - 1e-13) <= hb.theta_peak(u) <= dense * (1 + 1e-8)
        g = hb.theta_peak_gradient(u)
        assert g[-1] == 0.0
        eps = 1e-7
        fd = np.array([(hb.theta_peak(u + eps * e) - hb.theta_peak(u - eps * e)) / (2 * eps)
                       for e in np.eye(u.size)])
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-7 * d)


def test_coefficients_of_samples_recover_a_trigonometric_polynomial_up_to_its_phase():
    """Sampled theta of known coefficients, its time origin shifted: the coefficients come
    back with b_1 = 0 and a_1 > 0 (the balance's phase condition), i.e. those of the
    same curve shifted by the phase of its first harmonic; harmonics above H are left
    out, not aliased (samples > 2H); too few samples are refused."""
    H, m = 5, 64
    rng = np.random.default_rng(3)
    q = rng.normal(size=fourier.n_coefficients(H)) / np.arange(1, 2 * H + 2)
    q[1], q[2] = 1.0, 0.0                             # phase zero: b_1 = 0, a_1 > 0
    shift = 0.7
    tau = 2 * np.pi * np.arange(m) / m
    theta = fourier.sample_matrix(H, tau + shift) @ q
    np.testing.assert_allclose(fourier.coefficients_of_samples(theta, H), q, atol=1e-13)
    np.testing.assert_allclose(fourier.coefficients_of_samples(theta, 3), q[:7], atol=1e-13)
    with pytest.raises(ValueError, match="cannot resolve"):
        fourier.coefficients_of_samples(theta[:10], H)
