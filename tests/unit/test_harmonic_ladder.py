"""hb.families.chosen_harmonics: which branch of the harmonic ladder a family keeps. A
branch whose continuation stopped on numerical trouble (step-size collapse) misses part
of the family, so a branch traced to its ends is kept before it whatever their errors
(on the dissipative 12-lag reference wing, LCO 1 at H = 51 came closest to its exact
orbits, 1.18 %, but collapsed at 57.3 m/s, while H = 15 runs through 35-155 m/s)."""
from dataclasses import dataclass

import numpy as np

from lco_continuation.hb.families import chosen_harmonics


@dataclass
class _Branch:
    harmonics: int
    completed: bool
    has_exact_orbit: np.ndarray

    def __len__(self):
        return self.has_exact_orbit.size


def _branch(H, completed=True, points=100, exact=100):
    return _Branch(H, completed, np.arange(points) < exact)


def test_the_last_branch_within_the_tolerance_is_kept():
    c = [(0.03, _branch(9)), (0.008, _branch(15)), (0.004, _branch(21))]
    assert chosen_harmonics(c, 0.01).harmonics == 21


def test_above_the_tolerance_the_closest_is_kept():
    c = [(0.0134, _branch(9)), (0.0144, _branch(15)), (0.0118, _branch(51))]
    assert chosen_harmonics(c, 0.01).harmonics == 51


def test_a_stopped_branch_is_kept_only_when_no_branch_was_traced_to_its_ends():
    c = [(0.0134, _branch(9)), (0.0144, _branch(15)), (0.0118, _branch(51, completed=False))]
    assert chosen_harmonics(c, 0.01).harmonics == 9
    c = [(0.02, _branch(9)), (0.005, _branch(15, completed=False)), (0.012, _branch(21))]
    assert chosen_harmonics(c, 0.01).harmonics == 21
    c = [(0.02, _branch(9, completed=False)), (0.015, _branch(15, completed=False))]
    assert chosen_harmonics(c, 0.01).harmonics == 15


def test_an_unknown_error_counts_as_within():
    c = [(0.03, _branch(9)), (-1.0, _branch(15))]
    assert chosen_harmonics(c, 0.01).harmonics == 15


def test_the_ladder_stalls_where_a_larger_h_brings_no_improvement():
    from lco_continuation.hb.families import _stalled
    assert _stalled([(0.0157, _branch(21)), (0.0160, _branch(27))])
    assert not _stalled([(0.0193, _branch(51)), (0.0031, _branch(63))])
    assert not _stalled([(0.0157, _branch(21)), (0.0160, _branch(27, completed=False))])
    assert not _stalled([(0.0157, _branch(21))])


def test_above_the_tolerance_a_branch_with_exact_orbits_at_its_points_is_kept():
    """The error is measured where a point has its exact orbit: on the a = 0.2 wing the
    flutter-mode family at H = 51 came within 3.67 % at 368 of its 417 points, H = 63
    within 3.73 % at all 424; H = 63 is kept. A single point without one (the balance's
    last point a step beyond a grazing end) does not count against a branch."""
    c = [(0.0367, _branch(51, points=417, exact=368)), (0.0373, _branch(63, points=424, exact=424))]
    assert chosen_harmonics(c, 0.01).harmonics == 63
    c = [(0.0147, _branch(15, points=153, exact=152)), (0.0158, _branch(21, points=198, exact=197))]
    assert chosen_harmonics(c, 0.01).harmonics == 15
    c = [(0.008, _branch(51, points=417, exact=368)), (0.0373, _branch(63))]
    assert chosen_harmonics(c, 0.01).harmonics == 51          # within the tolerance
