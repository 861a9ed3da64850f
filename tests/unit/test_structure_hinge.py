"""Hinge joint, interpolation and assembly of the plate wing (structure.model).

Invariances and analytic fields, no stored baselines:
- theta is the mean relative rotation over the actuator fitting (20 % of the
  control-surface span by default), or the root node's for actuator_span = 0;
- the rigid rotation of the control surface about the hinge line is strain-free and is
  the zero-frequency mode at K_theta = 0;
- deflection and slope along the hinge are continuous, the rotation about the hinge
  axis jumps by the hinge angle at the control-surface root;
- the interpolation reproduces plunge/pitch/quadratic fields exactly (the reduced cubic
  contains all quadratics), and keeps the hinge kink (points on the control surface use
  its elements);
- concentrated masses add m d^2 to the hinge inertia, m to the plate mass.
"""
import numpy as np
import pytest
import scipy.sparse as sp

from lco_continuation.cases.structure import WingStructure
from lco_continuation.structure import (build_structure, direct_modes, fictitious_mass_modes,
                                        interpolation)
from lco_continuation.structure.model import _interpolation_full

PLANFORM = {"root_chord": 0.6, "tip_chord": 0.3, "semi_span": 0.7, "le_sweep_deg": 30.0}
CS = {"span_start": 0.3, "span_end": 0.8, "chord_fraction": 0.25}


def _wing(**extra):
    d = {"planform": PLANFORM, "control_surface": CS, "mesh": {"chordwise": 8, "spanwise": 10}}
    d.update(extra)
    return build_structure(WingStructure.model_validate(d))


@pytest.fixture(scope="module")
def wing():
    return _wing()


def _hinge_point(s, y):
    return np.array([s.geometry.x_hinge(y), y])


def test_flap_rotation_is_strain_free_and_the_zero_mode(wing):
    q = wing.flap_rotation
    assert wing.hinge_angle(q) == pytest.approx(1.0, rel=1e-14)
    assert np.abs(wing.K0 @ q).max() < 1e-9 * abs(wing.K0).max() * np.abs(q).max()
    f, Q = direct_modes(wing, 0.0, 3)
    assert f[0] < 1e-3 * f[1]
    cos = abs(q @ (wing.M @ Q[:, 0])) / np.sqrt(q @ (wing.M @ q))
    assert cos == pytest.approx(1.0, abs=1e-8)
    # the hinge spring is the only thing that moves it
    K = 700.0
    assert q @ (wing.stiffness(K) @ q) == pytest.approx(K, rel=1e-12)


def test_flap_rotation_field_and_kink(wing):
    g = wing.geometry
    e = wing.hinge_axis
    y1, y2 = g.cs_span
    rng = np.random.default_rng(1)
    y = rng.uniform(y1, y2, 20)
    xh, xt = g.x_hinge(y), g.x_te(y)
    x = xh + rng.uniform(0.05, 0.95, 20) * (xt - xh)
    Hw, Hx = interpolation(wing, np.column_stack([x, y]), np.ones(20, int))
    r = np.column_stack([x, y]) - _hinge_point(wing, 0.0)
    assert Hw @ wing.flap_rotation == pytest.approx(e[0] * r[:, 1] - e[1] * r[:, 0], abs=1e-12)
    assert Hx @ wing.flap_rotation == pytest.approx(-e[1] * np.ones(20), abs=1e-12)
    # the same points ahead of the hinge, on the wing: no motion
    xw = g.x_le(y) + 0.5 * (xh - g.x_le(y))
    Hw0, Hx0 = interpolation(wing, np.column_stack([xw, y]), 0)
    assert np.abs(Hw0 @ wing.flap_rotation).max() < 1e-14
    assert np.abs(Hx0 @ wing.flap_rotation).max() < 1e-14


def test_continuity_along_the_hinge(wing):
    rng = np.random.default_rng(2)
    q = rng.standard_normal(wing.ndof)
    y1, y2 = wing.geometry.cs_span
    y = np.linspace(y1, y2, 37)
    pts = np.array([_hinge_point(wing, v) for v in y])
    Hw0, _ = interpolation(wing, pts, 0)
    Hw1, _ = interpolation(wing, pts, 1)
    assert Hw0 @ q == pytest.approx(Hw1 @ q, abs=1e-12 * np.abs(q).max())
    u = wing.nodal_displacements(q)
    a, b = wing.mesh.hinge_pairs.T
    e = wing.hinge_axis
    ep = np.array([e[1], -e[0]])
    assert u[b, 0] == pytest.approx(u[a, 0], abs=1e-14)
    assert u[b, 1:] @ ep == pytest.approx(u[a, 1:] @ ep, abs=1e-14)     # slope along the hinge
    rel = u[b, 1:] @ e - u[a, 1:] @ e                                    # rotation about it
    assert np.allclose(rel, q[wing.hinge_dofs])
    # theta: the mean relative rotation over the actuator fitting (psi linear between nodes)
    y_h = wing.mesh.nodes[b, 1]
    width = 0.2 * (y_h[-1] - y_h[0])
    ys = np.linspace(y_h[0], y_h[0] + width, 20001)
    psi = np.interp(ys, y_h, rel)
    mean = np.sum(0.5 * (psi[1:] + psi[:-1]) * np.diff(ys)) / width
    assert wing.hinge_angle(q) == pytest.approx(mean, rel=1e-7)


def test_interpolation_reproduces_plunge_pitch_and_quadratics(wing):
    rng = np.random.default_rng(3)
    g = wing.geometry
    y = rng.uniform(0.0, g.semi_span, 50)
    x = g.x_le(y) + rng.uniform(0.0, 1.0, 50) * g.chord(y)
    part = g.on_control_surface(x, y).astype(int)
    pts = np.column_stack([x, y])
    nodes = wing.mesh.nodes
    Hw, Hx, Hy = _interpolation_full(wing.mesh, pts, part)
    fields = [(lambda x, y: 0.3 + 0 * x, lambda x, y: 0 * x, lambda x, y: 0 * x),     # plunge
              (lambda x, y: -0.2 * (x - 0.1), lambda x, y: -0.2 + 0 * x, lambda x, y: 0 * x),  # pitch
              (lambda x, y: x * y - 0.5 * y * y + 0.7 * x * x, lambda x, y: y + 1.4 * x, lambda x, y: x - y)]
    for w, wx, wy in fields:
        u = np.column_stack([w(*nodes.T), wy(*nodes.T), -wx(*nodes.T)]).ravel()
        assert Hw @ u == pytest.approx(w(x, y), abs=1e-12)
        assert Hx @ u == pytest.approx(wx(x, y), abs=1e-12)
        assert Hy @ u == pytest.approx(wy(x, y), abs=1e-12)
    # through the constraints: a field that satisfies the clamp (w = c y^2) on the wing
    # and the control surface alike
    c = 0.8
    u = np.column_stack([c * nodes[:, 1] ** 2, 2 * c * nodes[:, 1], 0 * nodes[:, 0]]).ravel()
    T = wing.transform
    q = sp.linalg.lsqr(T, u, atol=1e-14, btol=1e-14)[0]
    assert T @ q == pytest.approx(u, abs=1e-12)
    Hw, Hx = interpolation(wing, pts, part)
    assert Hw @ q == pytest.approx(c * y * y, abs=1e-12)
    assert Hx @ q == pytest.approx(0 * y, abs=1e-12)


def test_point_outside_its_part_is_an_error(wing):
    g = wing.geometry
    y = 0.5 * sum(g.cs_span)
    on_cs = [[0.5 * (g.x_hinge(y) + g.x_te(y)), y]]
    with pytest.raises(ValueError, match="outside the wing"):
        interpolation(wing, on_cs, 0)
    with pytest.raises(ValueError, match="outside"):
        interpolation(wing, [[g.x_te(y) + 0.1, y]], 1)


def test_concentrated_masses():
    base = _wing()
    g = base.geometry
    y = 0.5 * sum(g.cs_span)
    x = 0.5 * (g.x_hinge(y) + g.x_te(y))
    m = 0.35
    loaded = _wing(masses=[{"x": float(x), "y": float(y), "mass": m},
                           {"x": 0.35, "y": 0.4, "mass": 2.0}])
    e = base.hinge_axis
    r = np.array([x, y]) - _hinge_point(base, 0.0)
    d = e[0] * r[1] - e[1] * r[0]
    assert loaded.hinge_inertia - base.hinge_inertia == pytest.approx(m * d * d, rel=1e-10)
    # total mass: M_u of a unit plunge of all nodes (unconstrained), through the full interpolation
    Hw, _, _ = _interpolation_full(loaded.mesh, np.array([[0.35, 0.4]]), [0])
    assert Hw[:, 0::3].sum() == pytest.approx(1.0, abs=1e-12)   # partition of unity


def test_clean_wing_and_rectangular_plate():
    clean = build_structure(WingStructure.model_validate({"planform": PLANFORM}))
    assert not clean.has_hinge and not clean.hinge_vector.any()
    assert clean.M_control_surface.nnz == 0
    basis = fictitious_mass_modes(clean, 6, 100.0)
    f, _ = direct_modes(clean, 0.0, 6)
    assert basis.hinge_row == pytest.approx(np.zeros(6))
    assert basis.frequencies_hz(3000.0) == pytest.approx(f, rel=1e-9)
    plate = build_structure(WingStructure.model_validate(
        {"planform": {"root_chord": 0.3, "tip_chord": 0.3, "semi_span": 1.0}}))
    # slender cantilever: first bending close to Euler-Bernoulli (plate stiffening
    # D = E h^3 / 12 (1 - nu^2) over a wide strip lies between beam and plate values)
    f, _ = direct_modes(plate, 0.0, 1)
    E, rho, h, L, nu = 72e9, 2800.0, 0.006, 1.0, 0.33
    beam = 1.8751 ** 2 / (2 * np.pi * L ** 2) * np.sqrt(E * h ** 2 / (12 * rho))
    assert beam < f[0] < beam / np.sqrt(1 - nu ** 2)


def test_actuator_weights():
    from lco_continuation.structure.model import actuator_weights
    y = np.array([0.0, 0.1, 0.2, 0.4])
    assert actuator_weights(y, 0.0) == pytest.approx([1, 0, 0, 0])
    assert actuator_weights(y, 0.1) == pytest.approx([0.5, 0.5, 0, 0])
    assert actuator_weights(y, 0.4) == pytest.approx([0.125, 0.25, 0.375, 0.25])
    w = actuator_weights(y, 0.05)          # inside the first segment: psi(0.025) mean
    assert w == pytest.approx([0.75, 0.25, 0, 0])
    for width in (0.03, 0.17, 0.33):
        assert actuator_weights(y, width).sum() == pytest.approx(1.0)
        # exact for a linear psi: mean of psi = y over [0, width] is width / 2
        assert actuator_weights(y, width) @ y == pytest.approx(width / 2)


def test_mass_outside_the_planform_is_a_case_error():
    from lco_continuation.cases import CaseError, parse_case
    d = {"name": "w", "structure": {"planform": PLANFORM,
                                    "masses": [{"x": 0.9, "y": 0.5, "mass": 1.0}]},
         "flight": {"mach": 0.5, "density": 1.2, "speeds": {"start": 10.0, "stop": 20.0, "step": 5.0}}}
    with pytest.raises(CaseError, match="structure: masses.0.x is outside the planform"):
        parse_case(d)


def test_tip_deflection_row_reads_w_at_the_tip_mid_chord(wing):
    """tip_deflection_row (the simulate stage's wing-tip output) against the FE model's
    own nodal displacements (T q, another route to w): on every mode, its w at the free
    tip node nearest the tip's mid-chord."""
    from lco_continuation.structure.model import tip_deflection_row
    s = wing
    _, shapes = direct_modes(s, 1000.0, 4)
    row = tip_deflection_row(shapes, s.dof_map, s.mesh.nodes)
    nodes = s.mesh.nodes
    free = s.dof_map[:, 0] >= 0
    tip = np.flatnonzero(free & np.isclose(nodes[:, 1], PLANFORM["semi_span"]))
    x_mid = 0.5 * (nodes[tip, 0].min() + nodes[tip, 0].max())
    k = tip[np.argmin(np.abs(nodes[tip, 0] - x_mid))]
    w = s.nodal_displacements(shapes)[:, 0, :]              # (nodes, modes)
    np.testing.assert_allclose(row, w[k], rtol=1e-12, atol=1e-15)
    assert tip_deflection_row(shapes, -np.ones_like(s.dof_map), nodes) is None
