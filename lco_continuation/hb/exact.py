"""Exact orbits for the harmonic balance's branches: each family's branch of exact
periodic orbits (periodic/branch.py) is continued from a certified balance point, and
every balance point reads its exact orbit from that branch at its own parameter.

The balance gives the switching sequence (the phases where its theta crosses a
breakpoint); the switching-time problem solved from it at the balance's parameter is
the seed, certified segment by segment. The exact branch does not depend on the
number of harmonics: one per family serves every H. For the tracer (hb/tracing.py):
the exact branches' settings from the balance branch (:func:`exact_options`), the
orbit per reported point (:func:`exact_points`) and the exact special points as
results.json records (:func:`exact_specials`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from ..model.piecewise import PiecewiseFamily
from ..periodic.branch import ExactBranch, ExactOptions, trace_orbits
from ..periodic.correspondence import OrbitAt, orbits_along
from ..periodic.flows import mirror_symmetric
from ..periodic.certificate import certify_orbit, excursions
from ..periodic.sequence import SwitchingSequence, half_of, split_durations
from ..periodic.switching import SwitchingProblem, phase_zero_time, state_at, state_scales
from . import fourier
from .problem import SPEED


def balance_switches(hb, u, p):
    """The balance's switching sequence over one period: ``(phases, durations, regions,
    levels)`` -- the phases (rad) where theta crosses a breakpoint, the durations (s)
    of the segments that start there, each segment's region and the breakpoint index
    crossed at its start (empty arrays if theta crosses none)."""
    q = hb.coefficients(u)
    bp = np.asarray(hb.hinge_at(p).breakpoints, float)
    ph = fourier.crossing_phases(q, hb.harmonics, bp)
    if ph.size < 2:
        e = np.zeros(0, int)
        return ph, np.zeros(0), e, e
    th = fourier.sample_matrix(hb.harmonics, ph) @ q
    ilev = np.argmin(np.abs(th[:, None] - bp[None, :]), axis=1)
    mid = 0.5 * (ph + np.append(ph[1:], ph[0] + 2 * np.pi))
    regions = np.searchsorted(bp, fourier.sample_matrix(hb.harmonics, mid) @ q)
    return ph, np.diff(np.append(ph, ph[0] + 2 * np.pi)) / hb.omega(u), regions, ilev


def family_of(hb) -> PiecewiseFamily:
    """The piecewise-affine systems along the balance's continuation parameter."""
    return PiecewiseFamily(hb.model, hb.hinge, hb.parameter,
                           float("nan") if hb.parameter == SPEED else float(hb.speed))


def seed_orbit(hb, u, p):
    """The certified exact orbit at the balance point (u, p) with the balance's switching
    sequence (its half period for a symmetric orbit of a symmetric system), and the
    :class:`SwitchingProblem` it solves; None if Newton fails or the certificate does."""
    ph, dur, regions, levels = balance_switches(hb, u, p)
    if ph.size < 2:
        return None
    return orbit_of_switches(hb, (hb.states_at(u, p, ph), dur, regions, levels), 2 * np.pi / hb.omega(u),
                             hb.parameter_value(p))


def orbit_of_switches(hb, switches, period: float, value: float):
    """The certified exact orbit (period about ``period``, s) at the parameter ``value``
    seeded by ``switches`` = ``(X, durations, regions, levels)`` (the states at the
    switches, from the balance or from a time response: periodic.shooting.switches_of),
    on the half period for a symmetric orbit of a symmetric system, with excursions the
    certificate finds inserted into the sequence; and the :class:`SwitchingProblem` it
    solves (on ``hb``'s family and scales). None if Newton fails or the certificate
    does."""
    X, dur, regions, levels = switches
    fam = family_of(hb)
    seq = SwitchingSequence(regions, levels, hb.hinge.n_regions)
    if mirror_symmetric(fam.at(value)):
        half = half_of(seq, dur, rtol=1e-3)
        if half is not None:
            seq, dur = half
    prob = SwitchingProblem(fam, seq, state_scales(X), period, hb.parameter_scale,
                            float(np.max(np.abs(hb.hinge.breakpoints))), hb.balance_scale)
    orb = prob.solve(np.asarray(X[0], float), dur, value)
    for _ in range(4):
        if orb is None:
            return None
        good, kbad = _certificate(orb)
        if good:
            return prob, orb
        refined = _with_excursions(orb, kbad)
        if refined is None:
            return None
        prob = prob.with_sequence(refined[0])
        orb = prob.solve(orb.x0, refined[1], value)
    return None


def _certificate(orbit):
    good, _, kbad = certify_orbit(orbit)
    return good, kbad


def _with_excursions(orbit, k):
    """The sequence and durations of ``orbit`` with the excursions that segment k makes
    beyond its region inserted (theta crossing a breakpoint and back between two
    switches), or None if none is found."""
    seq, rs = orbit.sequence, orbit.regions
    fl = rs.flows[seq.regions[k]]
    lo, hi = seq.region_bounds(k, rs.breakpoints)
    exc = excursions(fl, fl.weights(orbit.X[k]), float(orbit.durations[k]), lo, hi)
    if not exc:
        return None
    tau = orbit.durations
    for t1, t2, side in reversed(exc):
        tau = split_durations(tau, k, t1, t2)
        seq = seq.split(k, side)
        # the later excursions stay in the first part of segment k: split it again
    return seq, tau


@dataclass(frozen=True, eq=False)
class ExactFamily:
    """The exact branches found for one balance branch (``branches``), if none could be
    seeded the ``reason``, and the exact orbit read for each of the balance points the
    family was built for (``orbits``, :class:`OrbitAt`, in their order)."""

    branches: tuple
    reason: str = ""
    orbits: tuple = ()


def exact_family(hb, points: Sequence, options: ExactOptions, max_branches: int = 3,
                 known: ExactFamily = ExactFamily(())) -> ExactFamily:
    """Exact branches through the balance ``points`` [(u, p), ...] (in branch order):
    the ``known`` family's, then new ones seeded at points not yet explained by a branch
    (spread along it, then from the middle outwards), at most ``max_branches`` new ones;
    with each point's exact orbit read from them."""
    n = len(points)
    order = np.argsort(np.abs(np.arange(n) - 0.5 * (n - 1)), kind="stable")
    # the tries spread along the branch first (points crowd where it turns, and a stretch
    # of it may hold no certified orbit), then the rest from the middle outwards
    spread = order[np.unique(np.linspace(0, n - 1, min(n, 12)).astype(int))] if n else order
    order = np.concatenate([spread, order[~np.isin(order, spread)]])
    found: List[ExactBranch] = list(known.branches)
    reason = known.reason or "no balance point gave a certified exact orbit to start from"
    per_branch = [_along(b, hb, points) for b in found]
    covered = np.array([any(_covered(ats[j]) for ats in per_branch) for j in range(n)], bool)
    max_branches += len(found)
    tries = 0
    for i in order:
        if covered[i] or len(found) >= max_branches or tries >= 12:
            continue
        tries += 1
        u, p = points[i]
        seed = seed_orbit(hb, u, p)
        if seed is None:
            continue
        br = trace_orbits(seed[0], seed[1], options, known=found)
        found.append(br)
        per_branch.append(_along(br, hb, points))
        covered |= np.array([_covered(a) for a in per_branch[-1]])
    reason = "" if found else reason
    return ExactFamily(tuple(found), reason, _best(per_branch, n, reason))


def _along(branch: ExactBranch, hb, points) -> List[OrbitAt]:
    """The exact orbits of ``branch`` for the balance ``points`` (periodic.correspondence),
    matched in the balance's own continuation metric (theta in units of the gap, the
    parameter in units of its scale)."""
    vals = [hb.parameter_value(p) for _, p in points]
    peaks = [hb.theta_peak(u) for u, _ in points]
    periods = [2 * np.pi / hb.omega(u) for u, _ in points]
    return orbits_along(branch, vals, peaks, periods, hb.parameter_scale,
                        float(np.max(np.abs(hb.hinge.breakpoints))))


def _covered(at: OrbitAt) -> bool:
    """The point needs no other exact branch: it has an orbit, or a fold of this branch
    bounds it (beyond an end it may lie on another branch of the family)."""
    return at.orbit is not None or (at.bounded and not at.beyond_end)


def _best(per_branch, n: int, reason: str) -> tuple:
    """Per point the orbit of the branch matched nearest (orbits at the point's own
    parameter before those projected next to a fold), else the reason of the branch
    matched nearest among those whose ends do not leave the point out (the branch it
    lies on says why it has no orbit there, not one that ends far from it)."""
    if not per_branch:
        return tuple(OrbitAt(None, None, (np.nan, np.nan), reason) for _ in range(n))
    out = []
    for ats in zip(*per_branch):
        good = [a for a in ats if a.orbit is not None]
        out.append(min(good, key=lambda a: (a.projected, a.distance)) if good else
                   min(ats, key=lambda a: (a.beyond_end, a.distance)))
    return tuple(out)


def phase_zero_state(at: OrbitAt) -> np.ndarray:
    """The orbit's state at the balance's phase zero (theta's first harmonic a cosine)."""
    return state_at(at.orbit, phase_zero_time(at.orbit))

def exact_options(tr, values) -> ExactOptions:
    """The exact branch's settings: the parameter range of the balance branch's points
    ``values`` with 2 % of the case's range beyond each end (the exact orbits' folds and
    grazing points lie near the balance's), within the case's range and outside the
    speed windows where the model is not valid; the amplitude limit a tenth above the
    balance's (whose last point may lie one step beyond it)."""
    if tr.parameter == SPEED:
        lo, hi = float(tr.speeds[0]), float(tr.speeds[-1])
    else:
        lo, hi = (float(x) for x in tr.parameter_range)
    margin = 0.02 * (hi - lo)
    v_lo, v_hi = float(np.min(values)), float(np.max(values))
    p_min, p_max = max(lo, v_lo - margin), min(hi, v_hi + margin)
    if tr.parameter == SPEED:
        for w_lo, w_hi in tr.opts.invalid_speeds:
            if w_hi <= v_lo:
                p_min = max(p_min, w_hi)
            elif w_lo >= v_hi:
                p_max = min(p_max, w_lo)
    return ExactOptions(p_min=p_min, p_max=p_max, theta_max=1.1 * tr.opts.amplitude_max * tr.delta)


@dataclass
class ExactPoints:
    """The exact orbit read at each reported balance point; ``value``: its parameter
    (the balance point's, or the orbit's own where it was projected next to a fold)."""

    found: np.ndarray
    max_modulus: np.ndarray
    theta_peak: np.ndarray
    period: np.ndarray
    state0: np.ndarray
    reason: np.ndarray
    value: np.ndarray


def exact_points(tr, hb, br, keep, family: ExactFamily) -> ExactPoints:
    n, N = keep.size, tr.model.n_states
    out = ExactPoints(np.zeros(n, bool), np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan),
                       np.empty((n, N)), np.empty(n, object), np.empty(n))
    points = [(br.u[i], float(br.p[i])) for i in keep]
    orbits = family.orbits or tuple(OrbitAt(None, None, (np.nan, np.nan), family.reason) for _ in points)
    for j, ((u, p), at) in enumerate(zip(points, orbits)):
        out.value[j] = hb.parameter_value(p)
        out.reason[j] = at.reason
        if at.orbit is None:
            out.period[j] = 2 * np.pi / hb.omega(u)
            out.state0[j] = hb.state0(u, p)
            continue
        out.found[j] = True
        if at.projected:
            out.value[j] = at.orbit.value
        out.max_modulus[j] = at.floquet.max_modulus
        out.theta_peak[j] = max(abs(at.theta_range[0]), abs(at.theta_range[1]))
        out.period[j] = at.orbit.period
        out.state0[j] = phase_zero_state(at)
    return out


def exact_specials(tr, family: ExactFamily, lo: float, hi: float) -> list:
    """The located special points of the family's exact branches between the parameter
    values ``lo`` and ``hi`` (the balance branch's span, a little widened), as
    results.json dicts."""
    out, seen = [], set()
    for eb in family.branches:
        grazes = [g.value for g in eb.special_points if g.type == "grazing"]
        for sp in eb.special_points:
            if not lo <= sp.value <= hi:
                continue
            if sp.type in ("fold", "branch_point") and any(abs(sp.value - g) <= 1e-7 * max(abs(g), 1.0)
                                                          for g in grazes):
                continue          # the switching problem's singular turn at a grazing point
            key = (sp.type, round(sp.value, 6))
            if key in seen:
                continue
            seen.add(key)
            orb = sp.orbit
            rng = sp.theta_range
            d = {"type": sp.type, "source": "exact", "speed": speed_of(tr, sp.value),
                 "exact_speed": speed_of(tr, sp.value), "frequency_hz": 1.0 / orb.period,
                 "theta_peak": float(max(abs(rng[0]), abs(rng[1]))), "located": bool(sp.located)}
            if sp.type == "grazing":
                d["detail"] = sp.detail
                if np.isfinite(sp.theta):
                    d["theta"] = float(sp.theta)
            if tr.parameter != SPEED:
                d[tr.parameter] = float(sp.value)
            if np.all(np.isfinite(sp.floquet.multipliers)):
                mu = sp.floquet.critical()
                d["critical_multiplier"] = [float(mu.real), float(mu.imag)]
            out.append(d)
    return out


def speeds_of(tr, values) -> np.ndarray:
    """The speeds (m/s) at the continuation parameter ``values`` (physical units)."""
    return np.array([speed_of(tr, v) for v in values], float)


def speed_of(tr, value: float) -> float:
    """The speed (m/s) at the continuation parameter ``value`` (physical units)."""
    return float(value) if tr.parameter == SPEED else float(tr.fixed_speed)
