"""Hinge laws: time-domain moment, describing functions (single and dual input),
symbolic pieces. Truth: scipy quadrature of the defining integrals, the closed form of
Bae, Inman & Lee (2004) item 7, the grazing asymptote N ~ (8 sqrt2 / 3 pi) eps^1.5 K
(docs/nonlinear.md, the free-play describing function) and a shift invariance."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad

from lco_continuation.nonlinear import AsymmetricFreeplay, FreeplayBilinear, PiecewiseLinearHinge


def _quad_df(f, b, A):
    """Mean and first sine harmonic gain of f(b + A sin t) by adaptive quadrature between
    the kinks (where b + A sin t crosses a breakpoint of f)."""
    kinks = []
    for bp in f.breakpoints:
        r = (bp - b) / A
        if abs(r) < 1:
            t = np.arcsin(r)
            kinks += [t % (2 * np.pi), (np.pi - t) % (2 * np.pi)]
    edges = np.unique(np.concatenate([[0.0, 2 * np.pi], kinks]))
    F0 = N1 = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        F0 += quad(lambda t: f(b + A * np.sin(t)), lo, hi, epsabs=1e-14, epsrel=1e-13)[0]
        N1 += quad(lambda t: f(b + A * np.sin(t)) * np.sin(t), lo, hi, epsabs=1e-14, epsrel=1e-13)[0]
    return F0 / (2 * np.pi), N1 / (np.pi * A)


@pytest.mark.parametrize("a", [0.0, 0.1, 0.2])
def test_closed_form_equals_generic_and_quadrature(a):
    h = FreeplayBilinear(3000.0, np.radians(0.125), a)
    d = h.freeplay
    A = d * np.array([0.5, 1.0, 1.0001, 1.3, 2.0, 7.0, 40.0])
    closed = h.describing_function(A)
    generic = PiecewiseLinearHinge.describing_function(h, A)
    quadr = np.array([_quad_df(h, 0.0, x)[1] for x in A])
    assert np.allclose(closed, generic, rtol=1e-12, atol=1e-9)
    assert np.allclose(closed, quadr, rtol=1e-9, atol=1e-8)
    assert closed[0] == pytest.approx(a * 3000.0)
    assert np.all(np.diff(closed[1:]) > 0) and closed[-1] < 3000.0


def test_grazing_asymptote():
    """N(A)/K ~ (8 sqrt 2 / (3 pi)) eps^(3/2) for A = delta (1 + eps), pure gap: rel. 1e-3
    at eps = 1e-6 (next term is O(eps^2.5))."""
    h = FreeplayBilinear(1.0, 0.01, 0.0)
    eps = 1e-6
    assert h.describing_function(0.01 * (1 + eps)) == pytest.approx(
        8 * np.sqrt(2) / (3 * np.pi) * eps ** 1.5, rel=1e-3)


@pytest.mark.parametrize("lower, upper, b, A", [(-0.01, 0.02, 0.0, 0.03), (0.005, 0.02, 0.001, 0.03),
                                                (-0.01, 0.02, 0.004, 0.012), (-0.01, 0.02, 0.05, 0.01)])
def test_dual_input_describing_function_against_quadrature(lower, upper, b, A):
    h = AsymmetricFreeplay(2500.0, lower, upper, 0.15)
    F0, N1 = h.dual_input_describing_function(b, A)
    qF0, qN1 = _quad_df(h, b, A)
    assert F0 == pytest.approx(qF0, rel=1e-9, abs=1e-9)
    assert N1 == pytest.approx(qN1, rel=1e-9, abs=1e-9)


def test_asymmetric_law_is_a_shifted_symmetric_law():
    """K(theta - (1-a) clip(theta, c-d, c+d)) = f_sym(theta - c) + a K c: the dual-input
    DF shifts accordingly; with c = 0 it is the symmetric law (F0 = 0, N1 = K_eq)."""
    K, d, a, c = 3000.0, 0.002, 0.1, 0.0015
    sym = FreeplayBilinear(K, d, a)
    asym = AsymmetricFreeplay(K, c - d, c + d, a)
    th = np.linspace(-0.01, 0.01, 101)
    assert np.allclose(asym(th), sym(th - c) + a * K * c)
    F0, N1 = asym.dual_input_describing_function(0.003, 0.004)
    S0, S1 = sym.dual_input_describing_function(0.003 - c, 0.004)
    assert F0 == pytest.approx(S0 + a * K * c, rel=1e-12) and N1 == pytest.approx(S1, rel=1e-12)
    z = AsymmetricFreeplay(K, -d, d, a)
    assert z.dual_input_describing_function(0.0, 0.005) == pytest.approx((0.0, sym.describing_function(0.005)), abs=1e-9)
    # preloaded (both stops above zero): the moment at theta = 0 is -(1-a) K lower
    pre = AsymmetricFreeplay(K, 0.001, 0.003, a)
    assert pre(0.0) == pytest.approx(-(1 - a) * K * 0.001)


def test_symbolic_pieces_and_moment():
    h = FreeplayBilinear(3000.0, 0.002, 0.1)
    K, d, a = ca.SX.sym("K"), ca.SX.sym("d"), ca.SX.sym("a")
    th = ca.SX.sym("th")
    bp, sl, of = h.symbolic_pieces(stiffness=K, freeplay=d, stiffness_ratio=a)
    f = ca.Function("f", [th, K, d, a], [PiecewiseLinearHinge.symbolic_moment_from_pieces(th, bp, sl, of)])
    x = np.linspace(-0.01, 0.01, 41)
    assert np.allclose(np.array(f(x, 3000.0, 0.002, 0.1)).ravel(), h(x))
    assert h.with_parameters(stiffness_ratio=0.2) == FreeplayBilinear(3000.0, 0.002, 0.2)
    assert h.reference_stiffness == 3000.0
