"""Linear flutter of Conner's typical section (Conner, Tang, Dowell & Virgin 1997:
23.9 m/s at 6.112 Hz, theory) by the root locus of the state-space model and by the
p-k method on the tabulated Theodorsen GAFs (two independent paths: rational
approximation vs the table itself)."""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.flutter import flutter_analysis, flutter_crossings, pk_flutter, root_locus
from lco_continuation.api import typical_section_model

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"


@pytest.fixture(scope="module")
def case():
    return load_case(CASE)


@pytest.fixture(scope="module")
def model(case):
    return typical_section_model(case)


@pytest.fixture(scope="module")
def result(case, model):
    return flutter_analysis(model, case.hinge.stiffness, case.flight.speeds.values(),
                            tol=1e-4)


def test_flutter_against_conner(result):
    """Within 3 % of Conner et al. (1997) theory: 23.9 m/s, 6.112 Hz (published theory)."""
    assert result.speed == pytest.approx(23.9, rel=0.03)
    assert result.frequency_hz == pytest.approx(6.112, rel=0.03)
    assert result.flutter.origin == "mode 1"      # the plunge branch (Conner: plunge-pitch)


def test_root_locus_and_pk_agree(result):
    """Root locus (rational aerodynamics) and p-k (tabulated Q) agree within 1 % in
    speed and frequency (two independent methods)."""
    c = result.crosscheck
    assert c is not None and c.method == "p-k"
    assert c.speed == pytest.approx(result.speed, rel=0.01)
    assert c.frequency_hz == pytest.approx(result.frequency_hz, rel=0.01)


def test_located_crossing_is_on_the_axis(model, case, result):
    """At the located speed the tracked eigenvalue's real part is zero to the tolerance
    (|d Re / dU| x tol), and the speed is not a grid point."""
    f = result.flutter
    assert abs(f.eigenvalue.real) < 1e-3
    assert np.min(np.abs(case.flight.speeds.values() - f.speed)) > 1e-3


def test_grid_independence(model, case):
    """The crossing does not depend on the speed grid (coarse 3.1 m/s vs fine 0.2 m/s)."""
    K = case.hinge.stiffness
    a = root_locus(model, K, np.arange(2.0, 27.0, 3.1), tol=1e-6).flutter
    b = root_locus(model, K, np.arange(2.0, 27.0, 0.2), tol=1e-6).flutter
    assert a.speed == pytest.approx(b.speed, abs=1e-5)
    assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-6)


def test_hump_mode_crossings_match_pk(model):
    """At a soft flap spring (K = 0.01 N m/rad) the flap branch is a hump mode
    (unstable, then restabilizing) and the pitch-flap branch flutters in between: every
    root-locus crossing, in both directions, matches a p-k crossing within 1 %
    in speed and frequency."""
    U = np.arange(2.0, 40.0, 0.25)
    rl = [c for c in flutter_crossings(model, 0.01, U, tol=1e-4) if c.kind == "flutter"]
    pk = pk_flutter(model, 0.01, U, tol=1e-4).crossings
    assert [c.direction for c in rl].count("restabilizing") >= 1
    assert len(rl) == len(pk)
    for a, b in zip(rl, pk):
        assert a.direction == b.direction
        assert a.speed == pytest.approx(b.speed, rel=0.01)
        assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=0.01)
