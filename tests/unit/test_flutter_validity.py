"""The flutter stage's validity check (flutter.validity): every eigenvalue of the
state-space model against the p-k root of the same mode on the tabulated GAF, on a
model whose answer is known in closed form."""
import numpy as np
import pytest

from lco_continuation.flutter import check_validity, flutter_analysis, pk_flutter, root_locus
from lco_continuation.flutter.validity import MODEL_ONLY, TABLE_ONLY, UNCHECKED, table_limits, window_text
from lco_continuation.model import AeroelasticModel

SPEEDS = np.arange(1.05, 23.0, 0.5)       # 20 m/s (the flutter speed) not on the grid


def _model(table_damping: float, k_max: float = 12.0):
    """Two uncoupled DOFs (tests/unit/test_flutter_tracking.py's): the state space has
    the aerodynamic damping P2_22 = +0.05 on DOF 2 (10 rad/s), so that it flutters at
    U = 2 c2 / (rho b P2_22) = 20 m/s; the table is Q(ik) = P3 + ik diag(0, d) with
    d = ``table_damping`` up to ``k_max`` (exact for the p-k splines: linear in k)."""
    k = np.linspace(0.0, k_max, 13)
    P3 = np.diag([1.0, 0.0])
    Q = P3[None] + 1j * k[:, None, None] * np.diag([0.0, table_damping])[None]
    return AeroelasticModel(GM=np.eye(2), GC=np.diag([0.2, 0.5]), GK0=np.diag([400.0, 100.0]),
                            hinge_row=np.array([0.0, 1.0]), P1=np.zeros((2, 2)),
                            P2=np.diag([0.0, 0.05]), P3=P3, D=np.zeros((2, 0)), E=np.zeros((0, 2)),
                            R=np.zeros(0), b_ref=1.0, density=1.0, k=k, Q=Q)


def _check(model):
    return check_validity(root_locus(model, 0.0, SPEEDS), pk_flutter(model, 0.0, SPEEDS))


def test_an_instability_the_table_does_not_have_is_a_window_with_its_mode():
    """Table dissipative on DOF 2 (d = -0.05): p-k stable at every speed, the model
    unstable from its crossing at 20 m/s: one window 20-23 m/s of DOF 2 ("mode 1", the
    lower in-vacuo mode), the model's instability only."""
    v = _check(_model(-0.05))
    assert len(v.windows) == 1
    w = v.windows[0]
    assert w.kind == MODEL_ONLY and w.modes == ("mode 1",)
    assert w.start == pytest.approx(20.0, abs=1e-3) and w.stop == SPEEDS[-1]
    assert v.invalid_speeds() == ((w.start, w.stop),)


def test_the_same_instability_on_the_table_is_no_window():
    """Table with the model's damping (d = +0.05): p-k flutters at the same 20 m/s, so
    the two agree at every speed; both modes are compared wherever their k lies in the
    table (DOF 1, 20 rad/s: above 2 m/s; DOF 2 at every speed)."""
    v = _check(_model(0.05))
    assert v.windows == () and v.invalid_speeds() == ()
    assert np.all(v.compared[SPEEDS > 2.0] == 2) and np.all(v.compared >= 1)


def test_an_instability_outside_the_table_is_unchecked_and_not_valid():
    """Table ending at k = 0.3: DOF 2's k = 10 / U exceeds it below 33 m/s, so p-k has no
    root of that mode at any speed here; its instability above 20 m/s is unchecked and
    counts as not valid."""
    v = _check(_model(-0.05, k_max=0.3))
    kinds = {w.kind for w in v.windows}
    assert kinds == {UNCHECKED}
    assert v.invalid_speeds()[0][0] == pytest.approx(20.0, abs=1e-3)


def test_an_instability_of_the_table_alone_is_reported_but_valid():
    """The model without aerodynamic damping on DOF 2 (stable), the table destabilizing:
    p-k flutters at 20 m/s, the model not: a window of the table's instability, not in
    invalid_speeds (the branches stage's guard)."""
    m = _model(0.05)
    arrays = m.to_arrays()
    arrays["P2"] = np.zeros((2, 2))
    v = _check(AeroelasticModel.from_arrays(arrays))
    assert [w.kind for w in v.windows] == [TABLE_ONLY]
    assert v.windows[0].start == pytest.approx(20.0, abs=1e-3)
    assert v.invalid_speeds() == ()


def test_flutter_analysis_reports_the_check():
    """flutter_analysis runs the check and results.json's flutter section carries it."""
    sec = flutter_analysis(_model(-0.05), 0.0, SPEEDS).section()["validity"]
    assert [w["kind"] for w in sec["windows"]] == [MODEL_ONLY]
    assert sec["invalid_speeds"][0][0] == pytest.approx(20.0, abs=1e-3)


def test_a_window_carries_its_reduced_frequency_and_says_when_the_table_is_not_resolved():
    """The window of the first test lies at 20-23 m/s on DOF 2 (10 rad/s, lightly damped,
    b_ref = 1): its largest k is 10 / U at its first grid speed, 20.55 m/s (to the
    damping's 0.1 %). Its text names the box grid's resolved k only when k exceeds it, and
    the fictitious-mass mode when that is the window's mode."""
    w = _check(_model(-0.05)).windows[0]
    first = SPEEDS[SPEEDS > 20.0][0]
    assert w.reduced_frequency == pytest.approx(10.0 / first, rel=2e-3)
    d = w.as_dict()
    assert "not resolved" in window_text(d, resolved_k=0.3)
    assert "not resolved" not in window_text(d, resolved_k=1.0)
    assert "fictitious-mass" in window_text(d, spoiled_mode=1)
    assert "fictitious-mass" not in window_text(d, spoiled_mode=2)
    assert window_text(d).startswith(f"{w.start:.2f}-{w.stop:.2f} m/s, mode 1: unstable in model only")
    assert table_limits({"aero": {"resolution": {"resolved_k": 1.5}}, "modes": {"fm_spoiled_mode": 8}}) == (1.5, 8)
    assert table_limits({}) == (None, None)
