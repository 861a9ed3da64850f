"""hb.orbit_seeds.holds_orbit: whether a traced branch passes through a seeding orbit
(theta_peak and frequency interpolated at the orbit's speed, both within 1 %)."""
from types import SimpleNamespace

import numpy as np

from lco_continuation.hb.orbit_seeds import OrbitSeed, holds_orbit

#: a branch folding back at 220 m/s: lower sheet 1.0 -> 1.2 delta, upper 1.2 -> 2.0 delta
BRANCH = SimpleNamespace(speed=np.array([200.0, 210.0, 220.0, 210.0, 200.0]),
                         frequency_hz=np.array([80.0, 81.0, 82.0, 81.5, 81.0]),
                         theta_peak=np.array([1.0, 1.1, 1.2, 1.6, 2.0]))


def _seed(speed, peak, freq):
    return OrbitSeed(speed, 1.0 / freq, np.zeros(8), peak, "seed")


def test_an_orbit_on_either_sheet_is_held_within_one_percent():
    assert holds_orbit(BRANCH, _seed(205.0, 1.05, 80.5))             # lower sheet, midway
    assert holds_orbit(BRANCH, _seed(205.0, 1.8 * 1.009, 81.25))     # upper sheet, 0.9 % off
    assert holds_orbit(BRANCH, _seed(220.0, 1.2, 82.0))              # at the fold point


def test_an_orbit_off_the_branch_is_not_held():
    assert not holds_orbit(BRANCH, _seed(205.0, 1.8 * 1.02, 81.25))  # 2 % off in theta_peak
    assert not holds_orbit(BRANCH, _seed(205.0, 1.05, 80.5 * 1.02))  # 2 % off in frequency
    assert not holds_orbit(BRANCH, _seed(225.0, 1.2, 82.0))          # beyond the fold
    assert not holds_orbit(SimpleNamespace(speed=np.array([205.0]), frequency_hz=np.array([80.5]),
                                           theta_peak=np.array([1.05])), _seed(205.0, 1.05, 80.5))
