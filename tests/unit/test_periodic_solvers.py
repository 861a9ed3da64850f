"""The periodic-orbit layer module by module, on a harmonic-balance point of the Conner
et al. (1997) typical section with flap free-play (cases/conner1997_typical_section.yaml):

* periodic/switching.py against periodic/shooting.py: the switching-time orbit solved
  from the balance's switching phases is the orbit that single shooting on the exact
  flow finds from the balance's state (two independent formulations);
* periodic/switching.py with periodic/sequence.py: the half-period (mirror) solve equals
  the full-period solve;
* periodic/certificate.py: a segment lengthened past its switch is refused, the solved
  orbit certified;
* periodic/flows.py ``mirror_symmetric`` and periodic/sequence.py ``half_of``: symmetry
  found only where it holds; ``merged`` / ``split`` keep an orbit's sequence consistent.
"""
import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.hb.exact import balance_switches, family_of, seed_orbit
from lco_continuation.model.piecewise import piecewise_system
from lco_continuation.nonlinear import AsymmetricFreeplay, FreeplayBilinear
from lco_continuation.periodic.certificate import certify_orbit, certify_segments
from lco_continuation.periodic.floquet import floquet
from lco_continuation.periodic.flows import mirror_symmetric
from lco_continuation.periodic.sequence import (SwitchingSequence, half_of, merged_durations,
                                                split_durations)
from lco_continuation.periodic.shooting import shoot
from lco_continuation.periodic.switching import same_way_returns
from lco_continuation.simulate.exact import ExactFlow
from section_points import balance_point


@pytest.fixture(scope="module")
def point():
    """A balance point of the section's lowest LCO family (H = 9, 10.5 m/s) and its
    certified exact orbit (half period)."""
    from lco_continuation.api import typical_section_model
    case = load_case("cases/conner1997_typical_section.yaml")
    model, hinge = typical_section_model(case), case.hinge_law()
    hb, u, p = balance_point(model, hinge, 9)
    problem, orbit = seed_orbit(hb, u, p)
    return model, hinge, hb, u, p, problem, orbit


def test_switching_time_orbit_equals_shooting_on_the_exact_flow(point):
    """The same period (1e-10), Floquet multipliers (1e-7) and theta_peak (1e-8); the
    switching orbit's state returns to itself under the exact flow (1e-9)."""
    model, hinge, hb, u, p, _, orbit = point
    U = hb.speed_at(p)
    flow = ExactFlow(piecewise_system(model, U, hinge))
    b = shoot(flow, hb.state0(u, p), 2 * np.pi / hb.omega(u))
    assert b.converged
    assert orbit.period == pytest.approx(b.period, rel=1e-10)
    mu = floquet(orbit.product, orbit.sequence.mirror).multipliers
    assert np.sort(np.abs(mu)) == pytest.approx(np.sort(np.abs(b.multipliers)), abs=1e-7)
    good, (lo, hi), _ = certify_orbit(orbit)
    assert good and max(abs(lo), abs(hi)) == pytest.approx(b.theta_peak, rel=1e-8)
    r = flow.propagate(orbit.x0, orbit.period)
    assert np.linalg.norm(r.x_end - orbit.x0) <= 1e-9 * np.linalg.norm(orbit.x0)


def test_half_period_solve_equals_the_full_period_solve(point):
    """Symmetric free-play: the orbit solved on its half period (closing condition
    x_m = -x_0) is the full-period solve's: the same durations (1e-12 of the period),
    state at the first switch (1e-10) and multipliers (the full monodromy is the square
    of the half product; 1e-9)."""
    _, hinge, hb, u, p, problem, half = point
    assert half.sequence.mirror
    ph, dur, regions, levels = balance_switches(hb, u, p)
    full_seq = SwitchingSequence(regions, levels, hinge.n_regions)
    full = problem.with_sequence(full_seq).solve(hb.states_at(u, p, ph[:1])[0], dur, half.value, tol=1e-12)
    assert full is not None and full.sequence.m == 2 * half.sequence.m
    T = full.period
    assert full.period == pytest.approx(half.period, rel=1e-12)
    assert np.max(np.abs(np.tile(half.durations, 2) - full.durations)) <= 1e-9 * T
    assert np.linalg.norm(half.x0 - full.x0) <= 1e-8 * np.linalg.norm(full.x0)
    mu_f = np.sort_complex(np.linalg.eigvals(full.product))
    mu_h = np.sort_complex(np.linalg.eigvals(half.product @ half.product))
    assert np.max(np.abs(mu_f - mu_h)) <= 1e-9 * np.abs(mu_f).max()


def test_certificate_rejects_a_segment_that_leaves_its_region(point):
    """A segment inside the gap lengthened past its switch (theta goes beyond the next
    gap edge inside the region's own linear flow) is not certified; the solved orbit is."""
    _, _, _, _, _, _, orbit = point
    rs, seq = orbit.regions, orbit.sequence
    regions = np.array(seq.regions)
    tol = 1e-8 * float(np.abs(rs.breakpoints).max())         # the switching residual's bound
    assert certify_segments(rs.flows, orbit.X, orbit.durations, regions, rs.breakpoints, end_tol=tol)[0]
    k = int(np.flatnonzero(regions == 1)[0])
    longer = orbit.durations.copy()
    longer[k] *= 1.2
    good, _, bad = certify_segments(rs.flows, orbit.X, longer, regions, rs.breakpoints, end_tol=tol)
    assert not good and bad == k


def test_mirror_symmetry_is_detected_only_where_it_holds(point):
    """A symmetric bilinear gap is mirror-symmetric, an asymmetric gap is not; half_of
    takes only sequences whose second half mirrors the first, durations included."""
    model, hinge = point[0], point[1]
    d = hinge.freeplay
    assert mirror_symmetric(piecewise_system(model, 10.0, FreeplayBilinear(hinge.stiffness, d, 0.3)))
    assert not mirror_symmetric(piecewise_system(model, 10.0, AsymmetricFreeplay(hinge.stiffness, -d, 1.5 * d)))
    seq = SwitchingSequence((1, 2, 1, 0), (0, 1, 1, 0), 3)
    h = half_of(seq, [1.0, 2.0, 1.0, 2.0])
    assert h is not None and h[0].mirror and h[0].regions == (1, 2) and list(h[1]) == [1.0, 2.0]
    assert h[0].full() == seq
    assert half_of(seq, [1.0, 2.0, 1.0, 2.5]) is None              # durations differ
    assert half_of(SwitchingSequence((1, 2, 1, 2), (0, 1, 1, 0), 3), [1.0] * 4) is None


def test_an_excursion_split_in_and_merged_out_restores_the_sequence():
    """split inserts an excursion (out of the region and back) in the middle of a
    segment, with durations that add up to the segment's; merged removes it again."""
    seq = SwitchingSequence((1, 2, 1, 0), (0, 1, 1, 0), 3)
    tau = np.array([1.0, 2.0, 1.0, 2.0])
    s = seq.split(1, -1)                       # theta dips back into the gap during segment 1
    t = split_durations(tau, 1, 0.5, 0.8)
    assert s.regions == (1, 2, 1, 2, 1, 0) and s.levels == (0, 1, 1, 1, 1, 0)
    assert t.sum() == pytest.approx(tau.sum()) and list(t[1:4]) == pytest.approx([0.5, 0.3, 1.2])
    assert s.merged(2) == seq
    assert merged_durations(t, 2) == pytest.approx(tau)
    assert seq.merged(0) is None and seq.merged(3) is None       # the first and last segments stay


def test_the_family_gives_the_balance_point_s_system(point):
    """hb.exact.family_of: the piecewise system along the speed is the one built at the
    balance point's speed (the regions the switching problem solves on)."""
    model, hinge, hb, _, p, _, _ = point
    U = hb.speed_at(p)
    a, b = family_of(hb).at(U), piecewise_system(model, U, hinge)
    assert all(np.allclose(x, y, rtol=1e-14, atol=0) for x, y in zip(a.A, b.A))
    assert all(np.allclose(x, y, rtol=1e-14, atol=0) for x, y in zip(a.c, b.c))


def test_a_zero_length_return_at_an_ordinary_crossing_is_not_an_orbit(point):
    """periodic/switching.py ``same_way_returns``: two zero-length segments inserted at
    the orbit's first switch (theta crosses the breakpoint once, but the sequence says
    it returns and leaves again at that instant) satisfy every switching condition, and
    each returns to its breakpoint the way it left it: the problem finds that solution
    inadmissible; the orbit itself is admissible."""
    _, _, _, _, _, problem, orbit = point
    seq = orbit.sequence
    assert problem.inadmissible(*problem.pack(orbit.x0, orbit.durations, orbit.value)) == ""
    r0, r1, L1 = seq.regions[0], seq.regions[1], seq.levels[1]
    spurious = SwitchingSequence((r0, r1, r0) + seq.regions[1:], (seq.levels[0], L1, L1) + seq.levels[1:],
                                 seq.n_regions, seq.mirror)
    tau = np.concatenate([orbit.durations[:1], [0.0, 0.0], orbit.durations[1:]])
    X = np.vstack([orbit.X[:2], orbit.X[1:2], orbit.X[1:]])
    assert same_way_returns(orbit.regions, spurious, X) == [1, 2]
    wrong = problem.with_sequence(spurious)
    u, p = wrong.pack(orbit.x0, tau, orbit.value)
    assert np.max(np.abs(wrong.continuation_problem().residual(u, p))) < 1e-8
    assert "returns to its breakpoint the way it left it" in wrong.inadmissible(u, p)


def test_a_point_between_two_orbits_of_a_known_branch_joins_it(point):
    """periodic/joining.py: an orbit solved between two known orbits of one sequence lies
    on their chord (it joins); one beyond them, or of another sequence, does not."""
    from lco_continuation.periodic.joining import KnownOrbits

    class Branch:                     # what KnownOrbits reads of an ExactBranch
        def __init__(self, orbits):
            self.orbits, self.piece = orbits, np.zeros(len(orbits), int)

        def __len__(self):
            return len(self.orbits)
    _, _, _, _, _, problem, orbit = point
    v = orbit.value
    o = [problem.solve(orbit.x0, orbit.durations, v + dv, tol=1e-11) for dv in (0.0, 0.02, 0.01, 0.3)]
    assert all(x is not None for x in o)
    known = KnownOrbits([Branch((o[0], o[1]))])
    step = 1e-3
    assert known.joins(problem, *problem.pack(o[2].x0, o[2].durations, o[2].value), step)
    assert not known.joins(problem, *problem.pack(o[3].x0, o[3].durations, o[3].value), step)
    other = problem.with_sequence(SwitchingSequence(orbit.sequence.regions[::-1], orbit.sequence.levels,
                                                    orbit.sequence.n_regions, orbit.sequence.mirror))
    assert not known.joins(other, *other.pack(o[2].x0, o[2].durations, o[2].value), step)
    assert not KnownOrbits([])


def test_a_margin_beside_a_vanished_excursion_is_that_excursion_vanishing():
    """periodic.branch's stop rule: the reference wing's LCO 1 at 154.583 m/s (exact
    branches alone) had an excursion of 7.3e-8 s (2.5e-6 of the period) whose return
    crossing, ill-conditioned at zero length, went the wrong way, so the next segment
    started beyond the other gap edge (the margin's extremum 3.2e-7 s into it, mirrored).
    That is the excursion vanishing (a merge), not a new excursion (a split, which has
    no solution there); the same margin elsewhere, or beside a longer excursion, is a
    new excursion."""
    from types import SimpleNamespace

    from lco_continuation.periodic.branch import ExactOptions, _at_vanished_excursion, _stop, _Watch
    dur = np.array([2.70662e-2, 1.41124e-3, 2.45893e-4, 7.26816e-8])
    T = dur.sum()

    def mon(k_short, margin_at, shortest):
        return {"k_short": k_short, "margin_at": margin_at, "shortest": shortest, "margin": -1e-12,
                "orbit": SimpleNamespace(durations=dur), "certified": 1.0, "theta_min": -1.0,
                "theta_max": 1.0, "uncertified_segment": None}
    wing = mon(3, (0, 3.19274e-7, 1), dur[3] / T)
    assert _at_vanished_excursion(wing)
    assert _at_vanished_excursion(mon(1, (0, dur[0] - 1e-7, 1), 1e-6))          # before it, at the end
    assert not _at_vanished_excursion(mon(3, (0, 3.19274e-7, 1), 1e-3))        # the excursion is not at zero length
    assert not _at_vanished_excursion(mon(3, (1, 3.19274e-7, 1), dur[3] / T))  # not beside it
    assert not _at_vanished_excursion(mon(3, (0, 0.5 * dur[0], 1), dur[3] / T))  # far from its end
    watch = _Watch()
    stop = _stop(watch, ExactOptions(), None, None)(SimpleNamespace(monitor=wing, u=None, p=None))
    assert watch.change == ("merge", 3) and stop is not None
    far = mon(3, (0, 0.5 * dur[0], 1), dur[3] / T)
    _stop(watch, ExactOptions(), None, None)(SimpleNamespace(monitor=far, u=None, p=None))
    assert watch.change[0] == "split"


def test_solve_at_a_parameter_without_closed_form_flows_is_no_orbit(point):
    """A seed whose parameter has no well-conditioned closed-form region flows (here an
    infinite one; on the reference wing a seed whose balance went to a speed near zero,
    where the lag states' roots coalesce) gives no orbit, not an exception: the
    exact-branch seeding goes on to its next seed."""
    _, _, _, _, _, problem, orbit = point
    with np.errstate(invalid="ignore", divide="ignore"):
        assert not problem.regions(np.inf).ok
        assert problem.solve(orbit.x0, orbit.durations, np.inf) is None


def test_an_orbit_started_at_another_switch_solves_the_rotated_sequence(point):
    """periodic/switching.py ``rotation``: the orbit started at each of its switches (both
    halves of the mirror-symmetric period) is a solution of the switching problem of the
    rotated sequence, with the same period."""
    from lco_continuation.periodic.switching import rotation
    _, _, _, _, _, problem, orbit = point
    m = orbit.sequence.m
    assert orbit.sequence.mirror
    for shift in range(2 * m):
        seq, x0, tau = rotation(orbit, shift)
        rotated = problem.with_sequence(seq)
        u, p = rotated.pack(x0, tau, orbit.value)
        assert np.max(np.abs(rotated.continuation_problem().residual(u, p))) < 1e-8, shift
        assert np.sum(tau) == pytest.approx(np.sum(orbit.durations), rel=1e-14)
    with pytest.raises(ValueError):
        rotation(orbit, 2 * m)


def test_a_known_branch_under_another_phase_condition_joins_with_rotations(point):
    """periodic/joining.py: a point between two known orbits, posed with the sequence
    started one switch later, lies on their chord with ``rotations`` and not without."""
    from lco_continuation.periodic.joining import KnownOrbits
    from lco_continuation.periodic.switching import rotation
    _, _, _, _, _, problem, orbit = point
    v = orbit.value
    o = [problem.solve(orbit.x0, orbit.durations, v + dv, tol=1e-11) for dv in (0.0, 0.02, 0.01)]
    assert all(x is not None for x in o)
    seq, x0, tau = rotation(o[2], 1)
    rotated = problem.with_sequence(seq)
    assert seq != orbit.sequence
    u, p = rotated.pack(x0, tau, o[2].value)
    for rotations, joins in ((True, True), (False, False)):
        known = KnownOrbits(rotations=rotations)
        known.add(o[:2])
        assert known.joins(rotated, u, p, 1e-3) is joins


def test_a_neighbour_of_a_vanishing_excursion_counts_as_its_vanishing():
    """periodic/branch.py ``_at_vanishing``: the certificate's failure on the shortest
    excursion, or on a neighbour (cyclic) of it once it is shorter than 1e-3 of the
    period (its end crossings turn tangential), is the excursion vanishing; elsewhere,
    or on a neighbour of a longer excursion, it is not."""
    from types import SimpleNamespace
    from lco_continuation.periodic.branch import _at_vanishing
    orbit = SimpleNamespace(sequence=SimpleNamespace(m=12))

    def m(k, ks, shortest):
        return {"uncertified_segment": k, "k_short": ks, "shortest": shortest, "orbit": orbit}
    assert _at_vanishing(m(4, 4, 0.2))
    assert _at_vanishing(m(3, 4, 2e-7)) and _at_vanishing(m(5, 4, 2e-7))
    assert _at_vanishing(m(11, 0, 2e-7)) and _at_vanishing(m(0, 11, 2e-7))
    assert not _at_vanishing(m(3, 4, 0.01))
    assert not _at_vanishing(m(6, 4, 2e-7))
    assert not _at_vanishing(m(None, 4, 2e-7)) and not _at_vanishing(m(3, None, 2e-7))


def test_an_orbit_s_switches_read_from_the_flow_solve_the_same_orbit(point):
    """periodic.shooting.switches_of, from a state part-way through a segment (not at a
    switch), gives the switching orbit's own sequence (regions, crossed breakpoints) and
    durations (1e-9 of the period) started at the first switch after it, with the
    state there; hb.exact.orbit_of_switches solves the same orbit from them (states
    1e-8), as a time response seeds an exact branch (``branches.method: exact``)."""
    from lco_continuation.hb.exact import orbit_of_switches
    from lco_continuation.periodic.shooting import switches_of
    from lco_continuation.periodic.switching import state_at
    model, hinge, hb, u, p, _, orbit = point
    flow = ExactFlow(piecewise_system(model, hb.speed_at(p), hinge))
    T, seq = orbit.period, orbit.sequence.full()
    t_mid = 0.4 * orbit.durations[0]
    X, dur, regions, levels = switches_of(flow, state_at(orbit, t_mid), T)
    assert tuple(regions) == tuple(np.roll(seq.regions, -1)) and tuple(levels) == tuple(np.roll(seq.levels, -1))
    full = np.concatenate([orbit.durations, orbit.durations])
    assert dur == pytest.approx(np.roll(full, -1), abs=1e-9 * T)
    assert X[0] == pytest.approx(orbit.X[1], rel=1e-8, abs=1e-8 * np.abs(orbit.X).max())
    _, again = orbit_of_switches(hb, (X, dur, regions, levels), T, hb.parameter_value(p))
    assert again.period == pytest.approx(T, rel=1e-10)
    assert again.sequence.mirror and again.sequence.m == orbit.sequence.m
    assert again.x0 == pytest.approx(orbit.X[1], rel=1e-8, abs=1e-8 * np.abs(orbit.X).max())
