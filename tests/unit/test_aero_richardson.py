"""Richardson's extrapolation of the GAF from nested box grids (aero/richardson.py,
aero.panels.refined_grid_for_case): exact for errors of the assumed form, the fine
table kept where the case's grid does not resolve the wavelength, the refined grid
nested in the case's. The stage: tests/stages/test_aero_wing_stage.py; the reference
wing's flutter speed on the extrapolated table against the grid study's Richardson
estimate: tests/verification/test_flutter_wing.py."""
import numpy as np
import pytest

from lco_continuation.aero import grid_for_case, refined_grid_for_case
from lco_continuation.aero.richardson import change_summary, extrapolated
from lco_continuation.cases import parse_case


def test_exact_for_an_error_of_the_assumed_order():
    """Tables Q* + C h^p on grids h and h / r: the extrapolation returns Q* to round-off
    for the right p and not for a wrong one; unresolved k keep the fine table."""
    rng = np.random.default_rng(1)
    Qs = rng.normal(size=(5, 3, 3)) + 1j * rng.normal(size=(5, 3, 3))
    C = rng.normal(size=(5, 3, 3)) + 1j * rng.normal(size=(5, 3, 3))
    for r, p in ((2, 1.0), (3, 2.0), (2, 0.8)):
        h = 0.1
        Qc, Qf = Qs + C * h ** p, Qs + C * (h / r) ** p
        np.testing.assert_allclose(extrapolated(Qc, Qf, r, p), Qs, rtol=0, atol=1e-13)
        assert np.abs(extrapolated(Qc, Qf, r, 2 * p) - Qs).max() > 1e-3
    resolved = np.array([True, True, True, False, False])
    Q = extrapolated(Qc, Qf, 2, 0.8, resolved)
    np.testing.assert_array_equal(Q[3:], Qf[3:])
    np.testing.assert_allclose(Q[:3], Qs[:3], rtol=0, atol=1e-13)
    s = change_summary(Qc, Qf, Q, resolved)
    assert s["largest_change_fine_to_extrapolated"] == pytest.approx(
        s["largest_change_case_to_fine"] / (2 ** 0.8 - 1), rel=1e-12)
    with pytest.raises(ValueError, match="differ in shape"):
        extrapolated(Qc[:2], Qf, 2, 1.0)


def _wing(chordwise=4, cs=2, spanwise=8):
    return parse_case({
        "name": "w", "structure": {"planform": {"root_chord": 0.6, "tip_chord": 0.25, "semi_span": 0.6,
                                                "le_sweep_deg": 25.0},
                                   "mesh": {"chordwise": 8, "spanwise": 12}, "n_modes": 5,
                                   "control_surface": {"span_start": 0.2, "span_end": 0.6,
                                                       "chord_fraction": 0.25}},
        "hinge": {"stiffness": 1000.0, "freeplay_deg": 0.125},
        "flight": {"mach": 0.6, "density": 1.1, "speeds": {"start": 10.0, "stop": 50.0, "step": 10.0}},
        "aero": {"chordwise_boxes": chordwise, "control_surface_chordwise_boxes": cs,
                 "spanwise_boxes": spanwise, "richardson": {}}})


def test_refined_grid_is_nested():
    """Every box of the case's grid is the union of r x r boxes of the refined one:
    the same strip and chordwise edges among the finer ones, r^2 times the boxes, the
    same total area, the hinge line and control-surface ends on box edges."""
    case = _wing()
    g = grid_for_case(case)
    for r in (2, 3):
        f = refined_grid_for_case(case, r)
        assert f.n == r * r * g.n
        np.testing.assert_allclose(f.stations[::r], g.stations, rtol=0, atol=1e-15)
        np.testing.assert_allclose(f.chord_fractions[::r], g.chord_fractions, rtol=0, atol=1e-15)
        np.testing.assert_allclose(f.areas.sum(), g.areas.sum(), rtol=1e-13)
        assert np.sum(f.part == 1) == r * r * np.sum(g.part == 1)
