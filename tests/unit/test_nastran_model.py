"""The imported model's pieces by invariances and exact limits: a grid-pair hinge is the
same hinge as the CELAS2 between those grids; a spring left in the deck makes the grid
pair's rotation resisted (refused); infinite-plate and beam splines reproduce the rigid
motions they must (planes; linear deflection, slope and twist) to round-off; the deck's
digest follows its bytes."""
import numpy as np
import pytest

from lco_continuation.nastran import (DeckError, HingeSpec, beam_spline, build_structure,
                                      deck_digest, ips, read_deck)
from lco_continuation.structure import direct_modes, fictitious_mass_modes
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DECK = ROOT / "cases" / "nastran" / "plate_flap.bdf"


def test_grid_pair_hinge_is_the_celas_hinge(tmp_path):
    """CELAS2 9001 joins R2 of 531 (flap) and 34 (wing): the grid pair (34, 531) about +y
    without that spring is the same hinge, so K(K_theta) and the fictitious-mass basis are
    the same."""
    text = DECK.read_text()
    line = [ln for ln in text.splitlines() if ln.startswith("CELAS2  9001")][0]
    (tmp_path / "no_spring.bdf").write_text(text.replace(line + "\n", ""))
    s_el = build_structure(read_deck(DECK), HingeSpec(element=9001))
    s_gp = build_structure(read_deck(tmp_path / "no_spring.bdf"),
                           HingeSpec(grids=(34, 531), axis=(0.0, 2.0, 0.0)))
    for K in (0.0, 30.0, 3000.0):
        np.testing.assert_allclose(direct_modes(s_gp, K, 6)[0], direct_modes(s_el, K, 6)[0],
                                   rtol=1e-10, atol=1e-9)
    assert s_gp.hinge_inertia == pytest.approx(s_el.hinge_inertia, rel=1e-12)
    b_el, b_gp = fictitious_mass_modes(s_el, 6), fictitious_mass_modes(s_gp, 6)
    np.testing.assert_allclose(b_gp.fm_frequencies_hz, b_el.fm_frequencies_hz, rtol=1e-9, atol=1e-7)


def test_grid_pair_hinge_with_the_spring_left_in_is_refused():
    with pytest.raises(DeckError, match="still resists the hinge rotation"):
        build_structure(read_deck(DECK), HingeSpec(grids=(34, 531), axis=(0.0, 1.0, 0.0)))


def test_infinite_plate_spline_reproduces_planes():
    rng = np.random.default_rng(1)
    grid = rng.uniform(0, 1, (15, 2))
    pts = rng.uniform(-0.2, 1.2, (40, 2))
    G, Gx = ips(grid, pts)
    w = 0.3 - 1.7 * grid[:, 0] + 0.4 * grid[:, 1]
    np.testing.assert_allclose(G @ w, 0.3 - 1.7 * pts[:, 0] + 0.4 * pts[:, 1], atol=1e-12)
    np.testing.assert_allclose(Gx @ w, -1.7, atol=1e-11)
    # and passes through the grids' values
    np.testing.assert_allclose(ips(grid, grid)[0], np.eye(15), atol=1e-10)


@pytest.mark.parametrize("dthx", [0.0, -1.0])
def test_beam_spline_reproduces_linear_motion(dthx):
    """w = a + b s with slope b and a linear twist: exact inside and outside the grids,
    with the slopes attached (DTHX 0) or not (DTHX < 0); the twist is piecewise linear
    between the grids and reproduces a linear one."""
    s = np.array([0.0, 0.4, 1.1, 1.5, 2.6])
    p = np.linspace(-0.5, 3.0, 23)
    wts = beam_spline(s, p, dthx=dthx)
    a, b, t0, t1 = 0.2, -0.7, 0.05, 0.3
    w = wts["w_w"] @ (a + b * s) + wts["w_s"] @ np.full(s.size, b)
    np.testing.assert_allclose(w, a + b * p, atol=1e-12)
    np.testing.assert_allclose(wts["ws_w"] @ (a + b * s) + wts["ws_s"] @ np.full(s.size, b), b,
                               atol=1e-12)
    inside = (p >= s[0]) & (p <= s[-1])
    np.testing.assert_allclose((wts["t_t"] @ (t0 + t1 * s))[inside], (t0 + t1 * p)[inside],
                               atol=1e-12)


def test_beam_spline_interpolates_a_cubic_with_its_slopes():
    """With the slopes attached, the grids' deflections and slopes are met exactly."""
    s = np.array([0.0, 0.5, 1.0, 2.0])
    wts = beam_spline(s, s)
    w, d = s ** 3 - s, 3 * s ** 2 - 1
    np.testing.assert_allclose(wts["w_w"] @ w + wts["w_s"] @ d, w, atol=1e-12)
    np.testing.assert_allclose(wts["ws_w"] @ w + wts["ws_s"] @ d, d, atol=1e-11)


def test_deck_digest_follows_the_bytes(tmp_path):
    a = tmp_path / "a.bdf"
    a.write_text(DECK.read_text())
    d1 = deck_digest(read_deck(a))
    a.write_text(DECK.read_text().replace("0.02    -0.005", "0.03    -0.005"))
    assert deck_digest(read_deck(a)) != d1
