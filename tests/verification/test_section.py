"""Typical section with flap (Conner, Tang, Dowell & Virgin 1997, J. Fluids Struct. 11,
89-109; parameters and published figures in docs/references.md) and
Theodorsen's theory with flap (Theodorsen 1935, NACA Report 496)."""
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

from lco_continuation.cases import load_case

from lco_continuation.section import (SectionAerodynamics, section_gaf, section_structure,
                                      theodorsen_function)
from lco_continuation.api import typical_section_model

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"
B = 0.127
K_BETA = 3.895 * 0.52   # C_beta per span x span, N m/rad


@pytest.fixture(scope="module")
def case():
    return load_case(CASE)


@pytest.fixture(scope="module")
def model(case):
    return typical_section_model(case)


def test_theodorsen_function_values():
    """C(k) = F + iG at k = 0.1, 0.5, 1.0 (benchmarks.md, tabulated to 4 decimals)."""
    ref = np.array([0.8319 - 0.1723j, 0.5979 - 0.1507j, 0.5394 - 0.1003j])
    assert np.allclose(theodorsen_function([0.1, 0.5, 1.0]), ref, atol=6e-5)
    assert theodorsen_function(0.0) == 1.0


@pytest.mark.parametrize("k", [0.05, 0.3, 1.0, 2.5])
def test_two_dof_lift_at_mid_chord(k):
    """Without flap motion the lift reduces to the classic 2-DOF forms (benchmarks.md):
    C_l/(h/b) = -pi k^2 + 2 pi i k C(k); C_l/alpha = i pi k + 2 pi C(k)(1 + ik/2), h
    down, alpha about mid-chord. C_l = -P / (rho U^2 b) = -Qt[0, :]."""
    Qt = SectionAerodynamics.from_geometry(0.0, 0.5).dimensionless_gaf(k)[0]
    C = theodorsen_function(k)
    assert -Qt[0, 0] == pytest.approx(-np.pi * k ** 2 + 2j * np.pi * k * C, rel=1e-12)
    assert -Qt[0, 1] == pytest.approx(1j * np.pi * k + 2 * np.pi * C * (1 + 0.5j * k), rel=1e-12)


def test_steady_flap_effectiveness():
    """Steady thin-airfoil flap results (Glauert): C_l,beta = 2(acos c + sqrt(1-c^2)),
    C_m,c/4 = -(1/2) sqrt(1-c^2)(1+c) per rad (exact)."""
    for c in (0.2, 0.5, 0.7):
        Qt = SectionAerodynamics.from_geometry(-0.5, c).dimensionless_gaf(0.0)[0].real
        s = np.sqrt(1 - c * c)
        assert -Qt[0, 2] == pytest.approx(2 * (np.arccos(c) + s), rel=1e-12)
        # M / (q (2b)^2) = Qt / 2
        assert Qt[1, 2] / 2 == pytest.approx(-0.5 * s * (1 + c), rel=1e-12)


def test_flap_hinged_at_leading_edge_is_pitch():
    """Invariance: with hinge and elastic axis both at the leading edge (c = a = -1) the
    flap rotation is the pitch rotation, so the alpha and beta rows and columns of
    Theodorsen's matrices must coincide (exact)."""
    Qt = SectionAerodynamics.from_geometry(-1.0, -1.0).dimensionless_gaf([0.0, 0.2, 1.3])
    assert np.allclose(Qt[:, :, 1], Qt[:, :, 2], atol=1e-12)
    assert np.allclose(Qt[:, 1, :], Qt[:, 2, :], atol=1e-12)


def test_elastic_axis_is_a_change_of_coordinates():
    """Invariance: moving the pitch axis from a2 to a1 is xi_a2 = T xi_a1 with
    h_a2 = h_a1 + b (a2 - a1) alpha, so Q_a1 = T^T Q_a2 T (virtual work; exact)."""
    k = np.array([0.0, 0.1, 0.7, 2.0])
    a1, a2, c = -0.5, 0.3, 0.6
    Q1 = section_gaf(k, B, a1, c)
    Q2 = section_gaf(k, B, a2, c)
    T = np.eye(3)
    T[0, 1] = B * (a2 - a1)
    assert np.allclose(Q1, T.T @ Q2 @ T, rtol=1e-12, atol=1e-12 * np.abs(Q1).max())


def test_apparent_mass_symmetric():
    """Theodorsen's non-circulatory mass matrix is symmetric (2 T13 = -(T7 + (c-a)T1))."""
    A = SectionAerodynamics.from_geometry(-0.5, 0.5)
    assert np.allclose(A.M_nc, A.M_nc.T, atol=1e-14)


def test_coupled_frequencies(case):
    """Coupled in-vacuo frequencies within 3 % of Conner et al. (1997) theory 4.455,
    9.218, 19.442 Hz. With benchmarks.md's plunge mass 3.393 kg/m the exact values are
    4.444, 9.209, 19.430 Hz (benchmarks.md's own check), 0.25 % below the paper's; we
    check that too, to 1e-3."""
    st = section_structure(case.typical_section, case.hinge.stiffness)
    f = st.frequencies_hz
    assert f == pytest.approx([4.455, 9.218, 19.442], rel=0.03)
    assert f == pytest.approx([4.444, 9.209, 19.430], rel=1e-3)
    assert st.mode_dofs == ("plunge", "pitch", "flap")


def test_modal_damping_ratios(case):
    """The measured damping ratios are the coupled modes' ratios (Conner et al.)."""
    st = section_structure(case.typical_section, case.hinge.stiffness)
    phi, w = st.mode_shapes, 2 * np.pi * st.frequencies_hz
    C = phi.T @ st.GC @ phi
    assert np.allclose(np.diag(C) / (2 * w), case.typical_section.damping_ratios, rtol=1e-12)
    assert np.allclose(C - np.diag(np.diag(C)), 0, atol=1e-12 * np.abs(C).max())


def _flutter_determinant(case):
    """Flutter of the exact Theodorsen GAFs: det(-w^2 GM + i w GC + GK - q Q(ik)) = 0."""
    ts = case.typical_section
    st = section_structure(ts, case.hinge.stiffness)
    GK = st.stiffness(case.hinge.stiffness)
    rho = case.flight.density

    def f(x):
        U, w = x
        Q = section_gaf([w * B / U], B, ts.elastic_axis, ts.hinge_position, ts.span)[0]
        d = np.linalg.det(-w ** 2 * st.GM + 1j * w * st.GC + GK - 0.5 * rho * U ** 2 * Q)
        d /= np.linalg.det(GK)
        return [d.real, d.imag]
    U, w = fsolve(f, [24.0, 2 * np.pi * 6.1], xtol=1e-12)
    assert np.max(np.abs(f([U, w]))) < 1e-10
    return U, w / (2 * np.pi)


def test_flutter_exact_theodorsen(case):
    """Linear flutter within 3 % of Conner et al. (1997) theory, 23.9 m/s at 6.112 Hz.
    (Exact Theodorsen gives 24.19 m/s, 6.083 Hz; the paper used R. T. Jones's two-lag
    Wagner approximation.)"""
    U, f = _flutter_determinant(case)
    assert U == pytest.approx(23.9, rel=0.03)
    assert f == pytest.approx(6.112, rel=0.03)


def test_state_space_flutter_matches_exact(case, model):
    """The RFA state-space model (AeroelasticModel) flutters where the exact
    frequency-domain equations do: within 1 % in speed and frequency, and
    within 3 % of the paper."""
    K = case.hinge.stiffness
    Ue, fe = _flutter_determinant(case)

    def growth(U):
        return np.linalg.eigvals(model.state_matrix(U, K)).real.max()
    U = brentq(growth, 15.0, 30.0, xtol=1e-6)
    ev = np.linalg.eigvals(model.state_matrix(U, K))
    f = abs(ev[np.argmax(ev.real)].imag) / (2 * np.pi)
    assert U == pytest.approx(Ue, rel=0.01)
    assert f == pytest.approx(fe, rel=0.01)
    assert U == pytest.approx(23.9, rel=0.03) and f == pytest.approx(6.112, rel=0.03)


def test_model_contract(model):
    """hinge_row selects the flap angle; the model is at SI scale of 0.52 m of span."""
    assert np.array_equal(model.hinge_row, [0.0, 0.0, 1.0])
    assert model.n_modes == 3 and model.b_ref == B
    assert model.GM[0, 0] == pytest.approx(3.393 * 0.52)
    assert np.all(model.R < 0)
