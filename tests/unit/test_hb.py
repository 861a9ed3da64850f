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
    hb = HarmonicBalance(model, hinge, harmonics=7, omega_scale=66.0)
    u0, p0 = hb.seed(1.5 * hinge.freeplay, 66.6, 10.5)
    con = np.zeros(hb.n_unknowns + 1)
    con[1] = 1.0
    u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0, constraint=con)
    assert ok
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


def _hb_point(model, hinge):
    hb = HarmonicBalance(model, hinge, harmonics=9, omega_scale=66.0)
    u0, p0 = hb.seed(1.5 * hinge.freeplay, 66.6, 10.5)
    con = np.zeros(hb.n_unknowns + 1)
    con[1] = 1.0
    u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0, constraint=con)
    assert ok
    return hb, u, p


def test_switching_time_orbit_equals_shooting_on_the_exact_flow(section):
    """hb.floquet.exact_orbit (switching times as unknowns, closed-form segments, product
    of the segments' exponentials) against shoot (Newton on the exact flow map of simulate.exact, its
    Jacobian the monodromy) from the same harmonic-balance point: the same period (1e-10),
    Floquet multipliers (1e-7) and theta_peak (1e-8); state0 on the orbit of the other."""
    from lco_continuation.hb.floquet import _flow, exact_orbit, shoot
    model, hinge = section
    hb, u, p = _hb_point(model, hinge)
    U = hb.speed_at(p)
    a = exact_orbit(hb, u, p)
    b = shoot(model, hinge, U, hb.state0(u, p), 2 * np.pi / hb.omega(u))
    assert a.converged and a.method.startswith("switching") and b.converged
    assert a.period == pytest.approx(b.period, rel=1e-10)
    assert np.sort(np.abs(a.multipliers)) == pytest.approx(np.sort(np.abs(b.multipliers)), abs=1e-7)
    assert a.theta_peak == pytest.approx(b.theta_peak, rel=1e-8)
    r = _flow(model, U, hinge).propagate(a.state0, a.period)
    assert np.linalg.norm(r.x_end - a.state0) <= 1e-9 * np.linalg.norm(a.state0)


def test_certificate_rejects_a_segment_that_leaves_its_region(section):
    """A segment lengthened past its switch (theta goes beyond the next gap edge inside
    the region's own linear flow) is not certified; the solved orbit is."""
    from lco_continuation.hb import floquet as F
    from lco_continuation.model.piecewise import piecewise_system
    model, hinge = section
    hb, u, p = _hb_point(model, hinge)
    bp = np.asarray(hinge.breakpoints)
    xs, dur, regions, ilev = _hb_sequence(hb, u, p, hinge)
    flows = F.region_flows(piecewise_system(model, hb.speed_at(p), hinge))
    x0, tau, _, X, _, ok, _, _ = F.switching_orbit(flows, xs, dur, regions, bp[ilev], tol=1e-11)
    assert ok
    assert F.certify_segments(flows, X, tau, regions, bp, end_tol=1e-12)[0]
    longer = tau.copy()
    k = int(np.flatnonzero(regions == 1)[0])        # a segment inside the gap
    longer[k] *= 1.2
    good, _, bad = F.certify_segments(flows, X, longer, regions, bp, end_tol=1e-12)
    assert not good and bad == k


def _hb_sequence(hb, u, p, hinge):
    """The balance's switching sequence: (state at the first switch, durations,
    regions, breakpoint index of each switch)."""
    from lco_continuation.hb.floquet import balance_switches
    ph, dur, regions, ilev = balance_switches(hb, u, p)
    return hb.states_at(u, p, ph[:1])[0], dur, regions, ilev


def test_half_period_solve_equals_the_full_period_solve(section):
    """Symmetric free-play: the orbit solved on its half period (closing condition
    x_m = -x_0, switching_orbit(mirror=True)) is the full-period solve's orbit: the same
    durations (1e-12 of the period), state at the first switch (1e-10) and multipliers
    (the full monodromy is the square of the half product; 1e-9), and exact_orbit uses it."""
    from lco_continuation.hb import floquet as F
    from lco_continuation.hb.floquet import exact_orbit
    from lco_continuation.model.piecewise import piecewise_system
    model, hinge = section
    hb, u, p = _hb_point(model, hinge)
    system = piecewise_system(model, hb.speed_at(p), hinge)
    assert F.mirror_symmetric(system) and F.half_wave(hb.coefficients(u), hb.harmonics)
    xs, dur, regions, ilev = _hb_sequence(hb, u, p, hinge)
    bp = np.asarray(hinge.breakpoints)
    flows = F.region_flows(system)
    x_f, tau_f, _, _, P_f, ok_f, _, _ = F.switching_orbit(flows, xs, dur, regions, bp[ilev], tol=1e-12)
    h = F.half_sequence(dur, regions, ilev, len(system.A))
    assert h is not None and h[0].size == dur.size // 2
    x_h, tau_h, _, _, P_h, ok_h, _, _ = F.switching_orbit(flows, xs, h[0], h[1], bp[h[2]], tol=1e-12, mirror=True)
    assert ok_f and ok_h
    T = tau_f.sum()
    assert np.max(np.abs(np.tile(tau_h, 2) - tau_f)) <= 1e-12 * T
    assert np.linalg.norm(x_h - x_f) <= 1e-10 * np.linalg.norm(x_f)
    mu_f = np.sort_complex(np.linalg.eigvals(P_f))
    mu_h = np.sort_complex(np.linalg.eigvals(P_h @ P_h))
    assert np.max(np.abs(mu_f - mu_h)) <= 1e-9 * np.abs(mu_f).max()
    assert exact_orbit(hb, u, p).method.startswith("switching (half period")


def test_mirror_symmetry_is_detected_only_where_it_holds(section):
    """An asymmetric gap, or a balance with a mean (a biased orbit), is not solved on the
    half period."""
    from lco_continuation.hb import floquet as F
    from lco_continuation.model.piecewise import piecewise_system
    model, hinge = section
    d = hinge.freeplay
    assert F.mirror_symmetric(piecewise_system(model, 10.0, FreeplayBilinear(hinge.stiffness, d, 0.3)))
    assert not F.mirror_symmetric(piecewise_system(model, 10.0, AsymmetricFreeplay(hinge.stiffness, -d, 1.5 * d)))
    q = np.zeros(fourier.n_coefficients(5))
    q[1], q[5] = d, 0.1 * d                     # first and third harmonics: half-wave
    assert F.half_wave(q, 5)
    q[0] = 1e-3 * d                             # a mean
    assert not F.half_wave(q, 5)
    q[0], q[3] = 0.0, 1e-3 * d                  # a second harmonic
    assert not F.half_wave(q, 5)
    assert F.half_sequence(np.array([1.0, 2.0, 1.0, 2.5]), np.array([1, 0, 1, 2]), np.array([1, 0, 0, 1]), 3) is None


def test_a_vanishing_excursion_is_removed_across_the_half_period(section):
    """_without_vanishing: an excursion (theta back across a gap edge for a short time)
    whose duration Newton drives to zero is merged with its neighbours, also where it
    sits at the end of a half-period sequence (its successor the mirrored first
    segment): the sequence is rotated, the seed state advanced to the new first switch."""
    from lco_continuation.hb import floquet as F
    from lco_continuation.model.piecewise import piecewise_system
    model, hinge = section
    flows = F.region_flows(piecewise_system(model, 10.0, hinge))
    x = np.linspace(-1, 1, model.n_states) * 1e-3
    # half period: gap, below, gap excursion ... , below (short, vanishing), then the mirror
    reg, lev = np.array([1, 0, 1, 0]), np.array([1, 0, 0, 0])
    seed = np.array([3.0, 3.2, 0.3, 0.2])
    shrunk = np.array([3.0, 3.2, 0.3, 0.01])
    out = F._without_vanishing(flows, x, seed, shrunk, reg, lev, mirror=True)
    assert out is not None
    x1, reg1, lev1, dur1 = out
    # rotated to start at segment 2 (the excursion first after it), the excursion
    # (segment 3) merged with segment 2 and the mirrored segment 0: the half sequence
    # (region 1 from the lower gap edge up to the upper one, region 2)
    assert reg1.tolist() == [1, 2] and lev1.tolist() == [0, 1]
    assert dur1 == pytest.approx([0.3 + 0.2 + 3.0, 3.2])
    assert np.allclose(x1, flows[0].advance(flows[1].advance(x, 3.0), 3.2), rtol=1e-12, atol=0)
    # nothing vanishes: no change
    assert F._without_vanishing(flows, x, seed, seed, reg, lev, mirror=True) is None
    # an interior excursion into the gap (segment 2, region 1 between two region-0
    # segments): merged in place after a rotation by one
    seed2 = np.array([3.0, 0.5, 0.04, 3.3])
    out = F._without_vanishing(flows, x, seed2, np.array([3.0, 0.5, 0.01, 3.3]), reg, lev, mirror=True)
    assert out is not None
    x2, reg2, lev2, dur2 = out
    # (start moved to segment 1: below the gap for 0.5 + 0.04 + 3.3, then the mirrored
    # first segment, inside the gap from the lower edge, for 3.0)
    assert reg2.tolist() == [0, 1] and lev2.tolist() == [0, 0]
    assert dur2 == pytest.approx([0.5 + 0.04 + 3.3, 3.0])
    assert np.allclose(x2, flows[1].advance(x, 3.0), rtol=1e-12, atol=0)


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
