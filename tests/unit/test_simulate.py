"""Time responses and their classification (lco_continuation.simulate.simulation,
.classify) against independent truth: scipy's RK45/DOP853 with events on Conner's
typical section, and analytic signals of known type for the classifier."""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.model import piecewise_system
from lco_continuation.api import typical_section_model
from lco_continuation.simulate.classify import classify, match_branch, spectrum, spectral_peaks
from lco_continuation.simulate.simulation import SimulationResult, simulate

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"


@pytest.fixture(scope="module")
def section():
    case = load_case(CASE)
    return case, typical_section_model(case), case.hinge_law()


def _signal(theta, t, status="completed", switches=None):
    """A SimulationResult holding a given theta(t) (delta = 1 rad)."""
    return SimulationResult(t=t, x=None, theta=theta, theta_dot=np.gradient(theta, t),
                            switch_times=np.asarray(switches if switches is not None else t[::7]),
                            method="exact", status=status, reason="test", speed=1.0,
                            x0=np.zeros(1), duration=float(t[-1]),
                            breakpoints=np.array([-1.0, 1.0]), theta_scale=1.0, theta_limit=1e3)


T = np.linspace(0.0, 20.0, 20001)


@pytest.mark.parametrize("theta, expect, f", [
    (2.0 * np.sin(2 * np.pi * 3.0 * T) + 0.2 * np.sin(2 * np.pi * 9.0 * T), "lco", 3.0),
    (np.sin(2 * np.pi * 3.0 * T) + 0.6 * np.sin(2 * np.pi * 1.5 * T), "periodic", 3.0),
    (np.sin(2 * np.pi * 3.0 * T) + 0.6 * np.sin(2 * np.pi * 3.0 * np.sqrt(2) * T), "aperiodic", 3.0),
    (np.exp(-0.3 * T) * np.sin(2 * np.pi * 3.0 * T), "decay", 3.0),
    (np.exp(+0.3 * T) * np.sin(2 * np.pi * 3.0 * T), "divergent", 3.0),
])
def test_classifier_on_analytic_signals(theta, expect, f):
    """Signals of known type: a one-frequency motion with a harmonic is an LCO at its
    frequency (spectral peak and 1/period within 1e-3 Hz); a subharmonic (3 + 1.5 Hz)
    is periodic with period 1/1.5 s; incommensurate frequencies (3, 3 sqrt 2) are
    aperiodic; exp(-0.3 t) decays (amplitude falls e^1.5 over the window), exp(+0.3 t)
    diverges."""
    r = classify(_signal(theta, T))
    assert r.response == expect
    assert r.frequency_hz == pytest.approx(f, abs=1e-3)
    if expect == "lco":
        assert r.fundamental_hz == pytest.approx(3.0, abs=1e-4)
        assert r.theta_peak == pytest.approx(np.abs(theta).max(), rel=1e-4)
    if expect == "periodic":
        assert r.period == pytest.approx(1 / 1.5, rel=1e-4) and r.period_multiple == 2


RIPPLE = 0.3 * np.sin(2 * np.pi * 39.0 * T)      # a 13th-harmonic ripple: 13 maxima per period


@pytest.mark.parametrize("theta, expect, multiple", [
    (np.sin(2 * np.pi * 3.0 * T) + RIPPLE, "lco", 1),
    (np.sin(2 * np.pi * 3.0 * T) + 0.6 * np.sin(2 * np.pi * 1.5 * T) + RIPPLE, "periodic", 2),
    (np.sin(2 * np.pi * 3.0 * T) + 0.6 * np.sin(2 * np.pi * 3.0 * np.sqrt(2) * T) + RIPPLE, "aperiodic", None),
])
def test_classifier_with_a_ripple_of_many_maxima(theta, expect, multiple):
    """With a 39 Hz ripple on a 3 Hz orbit (13 maxima of similar height per period,
    more than max_multiple), the maxima do not repeat; theta itself is then tested after
    whole periods of the dominant frequency: the 3 Hz orbit is an LCO (fundamental
    within 1e-4 Hz), with a 1.5 Hz subharmonic it is periodic after two periods, with
    an incommensurate 3 sqrt 2 Hz component aperiodic."""
    r = classify(_signal(theta, T))
    assert r.response == expect, r.reason
    assert r.period_multiple == multiple
    if expect == "lco":
        assert r.fundamental_hz == pytest.approx(3.0, abs=1e-4)
        assert "one period of its dominant frequency" in r.reason
    if expect == "periodic":
        assert r.period == pytest.approx(2 / 3.0, rel=1e-4)


def test_classifier_divergence_status_and_rest():
    """A record stopped at the divergence limit is divergent; a motion below 1e-3 delta
    at the end is a decay; a record cut short by a failure is classified as far as it
    goes, with the failure in the reason."""
    th = np.sin(2 * np.pi * T)
    assert classify(_signal(th, T, status="diverged")).response == "divergent"
    tiny = 1e-4 * np.exp(-0.01 * T) * np.sin(2 * np.pi * T)
    assert classify(_signal(tiny, T)).response == "decay"
    cut = classify(_signal(2 * th, T, status="failed"))
    assert cut.response == "lco" and cut.reason.startswith("record cut short")


def test_no_switch_is_not_an_lco():
    """A steady oscillation that never crosses a breakpoint in the window is linear
    (one region of the hinge law), not a limit cycle: constant or falling amplitude ->
    decay, slowly growing (1.2x over the window) -> divergent."""
    steady = 0.5 * np.sin(2 * np.pi * 3.0 * T)
    r = classify(_signal(steady, T, switches=[]))
    assert r.response == "decay" and "no switch" in r.reason
    grow = 0.5 * np.exp(0.02 * T) * np.sin(2 * np.pi * 3.0 * T)
    assert classify(_signal(grow, T, switches=[])).response == "divergent"
    assert classify(_signal(steady, T)).response == "lco"       # same signal, switching


def test_spectral_peak_estimate():
    """Peak frequency of a sampled sinusoid, 7.3 Hz over 3.7 s (not on a bin), within
    0.1 % by parabolic interpolation."""
    t = np.arange(0, 3.7, 1e-3)
    f, m = spectrum(t, np.sin(2 * np.pi * 7.3 * t + 0.4))
    assert spectral_peaks(f, m)[0] == pytest.approx(7.3, rel=1e-3)


def test_exact_against_rk_methods_on_section(section):
    """Conner's section at 15 m/s (high-frequency LCO): the exact response against
    DOP853 (rtol 1e-11) within 1e-7 delta over the first 2 s, and the RK45 response
    (rtol 1e-8) gives the same classification, frequency (1e-4) and theta_peak (1e-4)."""
    case, model, hinge = section
    d = case.freeplay_rad
    x0 = model.flap_initial_state(2 * d)
    ex = simulate(model, 15.0, hinge, x0, 2.0)
    ref = simulate(model, 15.0, hinge, x0, 2.0, method="DOP853", rtol=1e-11, atol=1e-15)
    assert ex.switch_times.size == ref.switch_times.size > 40
    np.testing.assert_allclose(ex.t, ref.t)
    assert np.abs(ex.theta - ref.theta).max() < 1e-7 * d
    np.testing.assert_allclose(ex.theta_dot, ref.theta_dot, rtol=0,
                               atol=1e-6 * np.abs(ref.theta_dot).max())
    a = classify(simulate(model, 15.0, hinge, x0, 6.0), piecewise_system(model, 15.0, hinge))
    b = classify(simulate(model, 15.0, hinge, x0, 6.0, method="RK45", rtol=1e-8, atol=1e-12))
    assert a.response == b.response == "lco"
    assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-4)
    assert a.theta_peak == pytest.approx(b.theta_peak, rel=1e-4)


def test_divergent_above_flutter(section):
    """Above the linear flutter speed (23.9 m/s theory; the full-stiffness system is
    unstable) the free-play response grows without bound: stopped at 1000 delta."""
    case, model, hinge = section
    sim = simulate(model, 30.0, hinge, model.flap_initial_state(2 * case.freeplay_rad), 20.0)
    assert sim.status == "diverged" and sim.t_end < 20.0
    assert classify(sim).response == "divergent"


def test_stays_in_stable_region_is_decay(section):
    """Started inside the gap at low speed where the in-gap system is stable: no
    switch at all, classified as decay."""
    case, model, hinge = section
    sys_ = piecewise_system(model, 3.0, hinge)
    assert np.linalg.eigvals(sys_.A[1]).real.max() < 0
    sim = simulate(model, 3.0, hinge, model.flap_initial_state(0.5 * case.freeplay_rad), 4.0)
    assert sim.switch_times.size == 0
    assert classify(sim, sys_).response == "decay"


def test_match_branch():
    """An LCO is labelled with the branch whose interpolated point is within 5 % in
    frequency and amplitude; none when no branch is that close."""
    from lco_continuation.simulate.classify import Response
    from lco_continuation.stages.simulate import branch_curves
    r = Response(response="lco", frequency_hz=10.0, frequencies_hz=(10.0,), period=0.1,
                 fundamental_hz=10.0, period_multiple=1, theta_peak=0.02, amplitude_trend=0.0,
                 window=(1.0, 2.0), reason="")
    branches = [{"id": "b1", "family": "LCO 1", "points": [
                    {"speed": 10.0, "frequency_hz": 5.0, "theta_peak": 0.02, "stable": True},
                    {"speed": 12.0, "frequency_hz": 5.2, "theta_peak": 0.022, "stable": True}]},
                {"id": "b2", "family": "LCO 2", "points": [
                    {"speed": 10.0, "frequency_hz": 9.9, "theta_peak": 0.019, "stable": True},
                    {"speed": 12.0, "frequency_hz": 10.3, "theta_peak": 0.023, "stable": True}]}]
    curves = branch_curves(branches)
    m = match_branch(r, 11.0, curves)
    assert m["family"] == "LCO 2" and m["stable"] is True
    assert m["frequency_error"] == pytest.approx(10.0 / 10.1 - 1)
    assert match_branch(r, 11.0, curves[:1]) is None
