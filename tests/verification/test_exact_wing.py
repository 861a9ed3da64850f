"""Exact flow against a reference integrator: on the reference wing (cases/bae2004_wing_freeplay.yaml,
model.npz built by the pipeline's modes/aero/rfa stages) the exact piecewise-linear
flow agrees with scipy's DOP853 (rtol 1e-11, restarted at the switches) within
1e-7 delta in theta(t) over one second of response with many switches (and the
switch times within 1e-9 s); the augmented-exponential fallback meets the 1e-7 delta
criterion too."""

import numpy as np
import pytest

from lco_continuation.model import AeroelasticModel, piecewise_system
from lco_continuation.simulate import ExactFlow, integrate_events

#: the slow tier (`-m "not slow"` leaves it out): the reference wing's linear chain (modes, aero, rfa: about 20 s)
pytestmark = pytest.mark.slow



@pytest.fixture(scope="module")
def wing(reference_wing_rfa):
    case, out, _ = reference_wing_rfa
    return case, AeroelasticModel.from_npz(out / "model.npz")


@pytest.mark.parametrize("speed, theta0", [(160.0, 2.4), (210.0, 2.4)])
def test_exact_against_dop853_on_reference_wing(wing, speed, theta0):
    case, model = wing
    hinge = case.hinge_law()
    d = case.freeplay_rad
    system = piecewise_system(model, speed, hinge)
    x0 = model.flap_initial_state(theta0 * d)
    t = np.linspace(0.0, 1.0, 10001)
    ex = ExactFlow(system).propagate(x0, 1.0, t_eval=t)
    # steps bounded so that the reference does not step over a short grazing excursion
    # (its events are sign changes between steps; the exact flow finds them regardless):
    # at 210 m/s one excursion beyond the gap lasts 30 microseconds, so 10 microseconds
    ref = integrate_events(system, x0, 1.0, method="DOP853", rtol=1e-11,
                           atol=1e-15 * np.abs(x0).max(), t_eval=t, max_step=1e-5)
    assert ex.switch_times.size >= 50
    assert ex.switch_times.size == ref.switch_times.size
    assert np.abs(ex.switch_times - ref.switch_times).max() < 1e-9
    assert np.abs(ex.theta - ref.x @ system.C).max() < 1e-7 * d
    # the augmented-exponential fallback meets the same criterion; its switch times
    # drift by about (steps) x (rounding of expm over one step) ~ 25 000 x 4e-14 s
    alt = ExactFlow(system, max_condition=0.0).propagate(x0, 1.0, t_eval=t[::10], states=False)
    assert alt.switch_times.size == ex.switch_times.size
    assert np.abs(ex.theta[::10] - alt.theta).max() < 1e-7 * d
