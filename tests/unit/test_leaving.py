"""periodic/leaving.py: the grazing point where an exact branch's last excursion
vanishes and the orbit is left inside the gap, on the Conner et al. (1997) typical
section with flap free-play (cases/conner1997_typical_section.yaml). There the orbit is
the neutral oscillation of the in-gap linear system, so the point lies at that system's
flutter speed; checked against the flutter package's root locus at the in-gap stiffness
(flutter_crossings at K = 0: an independent computation), and the orbit against the
exact flow (simulate.exact)."""
import numpy as np
import pytest

from lco_continuation.flutter import flutter_crossings
from lco_continuation.hb.exact_tracing import trace_exact_branches
from lco_continuation.hb.tracing import TraceOptions
from lco_continuation.model.piecewise import piecewise_system
from lco_continuation.periodic.branch import BranchEnd
from lco_continuation.simulate.exact import ExactFlow
from section_points import section_families

SPEEDS = np.arange(2.0, 26.01, 0.25)


@pytest.fixture(scope="module")
def section():
    model, hinge, df = section_families(SPEEDS)
    return model, hinge, trace_exact_branches(model, hinge, SPEEDS, TraceOptions(harmonics=9), df)


def _leaving_ends(branches):
    """The located grazing points at the ends of the exact branches where no excursion
    is left."""
    out = []
    for b in branches:
        eb = b.exact.branches[0]
        for (end, _), v in zip(eb.ends, (eb.value[0], eb.value[-1])):
            if end is BranchEnd.GRAZING:
                out.append(min(eb.special_points, key=lambda sp: abs(sp.value - v) + (sp.type != "grazing")))
    return out


def test_each_grazing_end_is_located_at_the_in_gap_flutter_speed(section):
    """Every branch end where no excursion is left is a located grazing point, theta_peak
    = delta to 1e-9 delta, at a flutter speed of the in-gap linear system (root locus at
    K = 0, located to 1e-9) to 1e-7 relative."""
    model, hinge, branches = section
    ends = _leaving_ends(branches)
    assert len(ends) >= 3
    born = [c.speed for c in flutter_crossings(model, 0.0, SPEEDS, tol=1e-9) if c.kind == "flutter"]
    delta = hinge.breakpoints[-1]
    for sp in ends:
        assert sp.located, sp.value
        assert max(abs(t) for t in sp.theta_range) == pytest.approx(delta, abs=1e-9 * delta)
        assert min(abs(sp.value - u) for u in born) <= 1e-7 * sp.value, (sp.value, born)


def test_the_grazing_end_s_orbit_closes_under_the_exact_flow(section):
    """The orbit at such a point returns to its state after one period under the exact
    flow (1e-9), crossing no breakpoint, with its largest |theta| on the gap's edge
    (1e-9 delta, 20001 samples)."""
    model, hinge, branches = section
    delta = hinge.breakpoints[-1]
    for sp in _leaving_ends(branches):
        o = sp.orbit
        r = ExactFlow(piecewise_system(model, sp.value, hinge)).propagate(
            o.x0, o.period, t_eval=np.linspace(0.0, o.period, 20001), states=False)
        assert np.linalg.norm(r.x_end - o.x0) <= 1e-9 * np.linalg.norm(o.x0)
        assert np.abs(r.theta).max() == pytest.approx(delta, abs=1e-9 * delta)
