"""Ranges of a case file (flight.speeds, map.speeds): stop is the last value when the
steps reach it exactly and is never exceeded; start > stop and a step larger than the
range are errors."""
import numpy as np
import pytest

from lco_continuation.cases import CaseError, parse_case
from lco_continuation.cases.analysis import SpeedRange


@pytest.mark.parametrize("start, stop, step, expected", [
    (4.0, 22.0, 5.0, [4.0, 9.0, 14.0, 19.0]),            # the steps do not reach 22
    (2.0, 26.0, 16.0, [2.0, 18.0]),
    (10.0, 250.0, 10.0, list(np.arange(10.0, 250.1, 10.0))),
    (2.0, 26.0, 0.25, list(2.0 + 0.25 * np.arange(97))),
    (7.0, 7.0, 1.0, [7.0]),                               # start = stop: one value
])
def test_values_end_at_stop(start, stop, step, expected):
    r = SpeedRange(start=start, stop=stop, step=step)
    v = r.values()
    np.testing.assert_array_equal(v, expected)
    assert r.count() == v.size
    assert v.max() <= stop


def test_stop_reached_through_rounding_is_stop_itself():
    """0.1 + 9 x 0.1 is 0.9999999999999999 in floating point; the range ends at 1.0."""
    r = SpeedRange(start=0.1, stop=1.0, step=0.1)
    v = r.values()
    assert v.size == 10 and v[-1] == 1.0 and np.all(np.diff(v) > 0)
    r = SpeedRange(start=0.3, stop=0.9, step=0.2)     # 0.3 + 3 x 0.2 = 0.9000000000000001
    assert list(r.values())[-1] == 0.9 and r.count() == 4


@pytest.mark.parametrize("start, stop, step, message", [
    (20.0, 10.0, 1.0, "start (20) must not exceed stop (10)"),
    (10.0, 20.0, 10.5, "step (10.5) is larger than the range stop - start (10)"),
])
def test_bad_ranges(start, stop, step, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        SpeedRange(start=start, stop=stop, step=step)


def _case(**sections):
    data = {"name": "t", "model": "typical_section",
            "hinge": {"stiffness": 2.0, "freeplay_deg": 1.0},
            "flight": {"mach": 0.0, "density": 1.2, "speeds": {"start": 2.0, "stop": 20.0, "step": 1.0}},
            "aero": {"method": "theodorsen"}}
    data.update(sections)
    return data


@pytest.mark.parametrize("sections, path", [
    ({"flutter": {"hinge_sweep": {"start": 10.0, "stop": 1.0}}}, "flutter.hinge_sweep: stop (1) must be greater than start (10)"),
    ({"flutter": {"hinge_sweep": {"start": 5.0, "stop": 5.0}}}, "flutter.hinge_sweep: stop (5) must be greater"),
    ({"branches": {"parameter": "stiffness", "parameter_range": [3.0, 1.0]}}, "branches: parameter_range: expected [min, max] with min < max"),
    ({"map": {"speeds": {"start": 5.0, "stop": 4.0, "step": 1.0}, "theta0_over_delta": [1.0]}}, "map.speeds: start (5) must not exceed stop (4)"),
    ({"branches": {"seeds": [{"speed": 10.0, "theta0_over_delta": 2.0}, {"speed": 25.0, "theta0_over_delta": 2.0}]}},
     "branches.seeds.1.speed: 25 m/s is outside flight.speeds (2-20 m/s)"),
    ({"branches": {"parameter": "stiffness", "seeds": [{"speed": 10.0, "theta0_over_delta": 2.0}]}},
     "branches: seeds: branches seeded by time responses are continued in speed"),
    ({"branches": {"method": "describing_function", "seeds": [{"speed": 10.0, "theta0_over_delta": 2.0}]}},
     "branches: seeds: branches seeded by time responses are continued in speed by the harmonic balance or "
     "as exact orbits (parameter 'speed', method 'harmonic_balance', 'both' or 'exact'; got parameter 'speed', "
     "method 'describing_function')"),
])
def test_every_range_is_ordered(sections, path):
    with pytest.raises(CaseError) as e:
        parse_case(_case(**sections))
    assert path in str(e.value)


@pytest.mark.parametrize("method", ["harmonic_balance", "both", "exact"])
def test_seeds_are_taken_by_the_balance_and_by_the_exact_branches(method):
    c = parse_case(_case(branches={"method": method, "seeds": [{"speed": 10.0, "theta0_over_delta": 2.0}]}))
    assert c.branches.method == method and c.branches.seeds[0].speed == 10.0


def test_map_speeds_of_a_case_never_pass_stop():
    c = parse_case(_case(map={"speeds": {"start": 4.0, "stop": 22.0, "step": 5.0},
                              "theta0_over_delta": [1.0]}))
    assert list(c.map.speeds.values()) == [4.0, 9.0, 14.0, 19.0]


@pytest.mark.parametrize("start, stop, step", [(4.0, 22.0, 5.0), (10.0, 300.0, 5.0), (0.1, 0.7, 0.1),
                                               (5.0, 5.0, 1.0), (2.0, 20.0, 18.0)])
def test_last_speed_is_the_last_value_without_building_them(start, stop, step):
    c = parse_case(_case(map={"speeds": {"start": start, "stop": stop, "step": step}, "theta0_over_delta": [1.0]}))
    assert c.map.speeds.last() == c.map.speeds.values()[-1]
