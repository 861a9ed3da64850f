"""Branches seeded by a known periodic orbit instead of a describing-function family.

The describing function reaches the families that grow out of a flutter crossing of the
equivalent linear system; an isola (a closed branch in speed, born in a pair of folds)
or a sheet joined to a family only through its higher harmonics has no such seed. Given
one of its orbits (from a time response, solved by shooting: stages/branches.py), its
theta's Fourier coefficients seed the balance at the orbit's speed; the balance is
corrected there with H harmonics (the case's, or the first of the ladder whose balance
is within 0.5 % of the orbit's theta_peak) and continued both ways, and its exact orbits
read as for any family (:func:`.tracing._to_lco`). With ``branches.method: exact`` the
orbit's own switching sequence seeds its branch of exact orbits, and the balance is not
used (:func:`trace_exact_from_orbit`). A seed whose orbit lies on a branch already traced
(:func:`holds_orbit`) is reported as such, not traced again.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional, Sequence, Tuple

import numpy as np

from ..continuation import correct
from ..periodic.branch import trace_orbits
from ..periodic.shooting import switches_of
from ..simulate.classify import BranchCurve, match_orbit
from . import fourier
from .exact import orbit_of_switches
from .exact_tracing import branch_options, exact_lco, exact_tracer
from .families import HARMONICS_LADDER, _stalled, chosen_harmonics
from .tracing import LCOBranch, TraceOptions, _Tracer, _to_lco, hb_error

#: the balance's theta_peak within this of the seeding orbit's picks H (as a family's
#: seeds do against their exact orbits: families._seed_harmonics)
SEED_TOLERANCE = 0.005


@dataclass(frozen=True)
class OrbitSeed:
    """A periodic orbit to seed a branch from: ``speed`` (m/s), ``period`` (s), ``theta``
    (rad) at equally spaced times over one period (the end point left out),
    ``theta_peak`` (rad), a ``label`` (the branch's family name) and ``state0``, the
    state at the first of those times (needed by :func:`trace_exact_from_orbit`)."""

    speed: float
    period: float
    theta: np.ndarray
    theta_peak: float
    label: str
    state0: Optional[np.ndarray] = None


@dataclass(frozen=True)
class SeedOutcome:
    """What became of an :class:`OrbitSeed`: the ``branch`` it seeded (``traced``) or
    lies on, and why (``text``)."""

    label: str
    branch: Optional[int]
    traced: bool
    text: str


def _corrected(tr: _Tracer, seed: OrbitSeed, harmonics: int):
    """(hb, u, p) of the balance with ``harmonics`` corrected at the seed's speed from
    the orbit's coefficients, or None where Newton fails."""
    q = fourier.coefficients_of_samples(seed.theta, harmonics)
    omega = 2.0 * np.pi / seed.period
    hb = tr.problem(omega_scale=omega, harmonics=harmonics)
    u0, p0 = hb.pack(q, omega, seed.speed)
    hold = np.zeros(hb.n_unknowns + 1)
    hold[-1] = 1.0                                  # the parameter (speed) held
    u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0, tr.options(hb).with_(newton_max_iter=20),
                             constraint=hold)
    return (hb, u, p) if ok else None


def _seed_error(hb, u, seed: OrbitSeed) -> float:
    return abs(hb.theta_peak(u) - seed.theta_peak) / seed.theta_peak


def seeded_balance(model, hinge, speeds, seed: OrbitSeed, options: TraceOptions,
                   ladder: Sequence[int] = HARMONICS_LADDER) -> Tuple[Optional[tuple], str, tuple]:
    """``((tracer, hb, u, p), text, record)``: the balance at the seed's orbit, at
    ``options.harmonics``, or, where that is None, the first H of ``ladder`` within
    :data:`SEED_TOLERANCE` of the orbit's theta_peak (else the closest); ``record``
    each H tried with its ``seed_error``; ``(None, reason, ())`` where no H converges."""
    Hs = [options.harmonics] if options.harmonics is not None else list(ladder)
    best, record = None, []
    for H in Hs:
        tr = _Tracer(model, hinge, replace(options, harmonics=H), speeds)
        got = _corrected(tr, seed, H)
        if got is None:
            continue
        err = _seed_error(got[0], got[1], seed)
        record.append({"harmonics": int(H), "seed_error": float(err)})
        if best is None or err < best[0]:
            best = (err, (tr,) + got)
        if err <= SEED_TOLERANCE:
            break
    if best is None:
        return None, f"the balance did not converge at the orbit with H = {', '.join(map(str, Hs))}", ()
    err, found = best
    return found, f"seeded at H = {found[0].opts.harmonics}, theta_peak within {err:.2%} of the orbit's", tuple(record)


#: a seeding orbit lies on a branch whose theta_peak and frequency, interpolated at its
#: speed, are both within this of its own (the criterion that matches a time response's
#: LCO to a branch: simulate.classify.match_branch)
ON_BRANCH_TOLERANCE = 0.01


def holds_orbit(branch: LCOBranch, seed: OrbitSeed, tol: float = ON_BRANCH_TOLERANCE) -> bool:
    """Does ``branch`` pass through the seed's orbit: theta_peak (the exact orbits' where
    known) and frequency, interpolated at the seed's speed between two of its points,
    both within ``tol`` of the orbit's (simulate.classify.match_orbit)? (Not the family
    seeds' test, :func:`.families.landed`, in theta1 and frequency: on the wing with
    a = 0.1 two LCO 3 orbits at 210 m/s pass it, their theta_peak 1.90 and 2.01 delta.)"""
    curve = BranchCurve(None, None, np.asarray(branch.speed, float), np.asarray(branch.frequency_hz, float),
                        np.asarray(branch.theta_peak, float), (None,) * len(branch.speed))
    return match_orbit(seed.speed, 1.0 / seed.period, seed.theta_peak, [curve], tolerance=tol) is not None


def _lying_on(out: Sequence[LCOBranch], seed: OrbitSeed) -> Optional[SeedOutcome]:
    """The outcome of a seed whose orbit lies on a branch of ``out`` (:func:`holds_orbit`),
    or None."""
    on = [b.id for b in out if holds_orbit(b, seed)]
    if not on:
        return None
    return SeedOutcome(seed.label, on[0], False, f"lies on branch {on[0]} (theta_peak and "
                       f"frequency within {ON_BRANCH_TOLERANCE:.0%} at {seed.speed:g} m/s)")


def trace_from_orbit(model, hinge, speeds, seed: OrbitSeed, options: TraceOptions, out: Sequence[LCOBranch],
                     bid: int, ladder: Sequence[int] = HARMONICS_LADDER) -> Tuple[Optional[LCOBranch], SeedOutcome]:
    """The branch through the orbit ``seed`` (id ``bid``), continued both ways in speed,
    unless the orbit lies on a branch of ``out`` (:func:`holds_orbit`): ``(branch or
    None, outcome)``.
    Where ``options.harmonics`` is None, H starts at the seed's (:func:`seeded_balance`)
    and climbs ``ladder`` while the branch is not within 1 % of its exact orbits, as a
    family's does (:func:`.families.chosen_harmonics`, :func:`.families._stalled`)."""
    lying = _lying_on(out, seed)
    if lying is not None:
        return None, lying
    found, text, record = seeded_balance(model, hinge, speeds, seed, options, ladder)
    if found is None:
        return None, SeedOutcome(seed.label, None, False, text)
    tr, hb, u, p = found
    H0 = tr.opts.harmonics
    Hs = [H0] if options.harmonics is not None else [H for H in ladder if H >= H0]
    cands, record, exact_cache, why = [], list(record), {}, ""
    for H in Hs:
        if H != H0:
            tr = _Tracer(model, hinge, replace(options, harmonics=H), speeds)
            got = _corrected(tr, seed, H)
            if got is None:
                why = f"; H = {H}: the balance did not converge at the orbit"
                break
            hb, u, p = got
        br = tr.trace(hb, u, p)
        if len(br) < 2:
            why = f"; H = {H}: no continuation from the seed ({br.reason})"
            break
        lco = _to_lco(tr, hb, br, bid, seed.label, exact_cache)
        err = hb_error(lco)
        record.append({"harmonics": int(H), "branch_error": err if np.isfinite(err) else None, "points": len(lco),
                       "exact_orbits": int(np.sum(lco.has_exact_orbit)), "completed": bool(lco.completed)})
        cands.append((err if np.isfinite(err) else -1.0, lco))
        if not np.isfinite(err) or (err <= 0.01 and lco.completed) or _stalled(cands):
            break
    if not cands:
        return None, SeedOutcome(seed.label, None, False, f"no branch from the seed ({text}{why})")
    lco = replace(chosen_harmonics(cands), harmonic_convergence=tuple(record))
    return lco, SeedOutcome(seed.label, bid, True,
                            f"branch {bid} (H = {lco.harmonics}): {len(lco)} points, {lco.status} ({text})")


def trace_exact_from_orbit(model, hinge, speeds, seed: OrbitSeed, options: TraceOptions, out: Sequence[LCOBranch],
                           bid: int, flow) -> Tuple[Optional[LCOBranch], SeedOutcome]:
    """The branch of exact orbits through the orbit ``seed`` (id ``bid``; ``flow`` the
    exact flow at the seed's speed, simulate.exact.ExactFlow), continued both ways in
    speed, unless the orbit lies on a branch of ``out`` (:func:`holds_orbit`): the
    orbit's switching sequence read from the flow (periodic.shooting.switches_of) seeds
    the switching-time problem, and the branch is traced as a family's in
    ``branches.method: exact`` (.exact_tracing)."""
    lying = _lying_on(out, seed)
    if lying is not None:
        return None, lying
    switches = switches_of(flow, seed.state0, seed.period)
    if switches is None:
        return None, SeedOutcome(seed.label, None, False, "theta crosses no breakpoint on the orbit: no branch")
    tr = exact_tracer(model, hinge, options, speeds)
    hb = tr.problem(omega_scale=2.0 * np.pi / seed.period)
    found = orbit_of_switches(hb, switches, seed.period, seed.speed)
    if found is None:
        return None, SeedOutcome(seed.label, None, False, "the switching-time problem from the orbit's switches "
                                 "did not converge or its orbit was not certified: no branch")
    problem, orbit = found
    known = [b for lco in out if lco.exact is not None for b in lco.exact.branches]
    eb = trace_orbits(problem, orbit, branch_options(tr, orbit.value), known=known)
    lco = exact_lco(tr, eb, bid, seed.label)
    return lco, SeedOutcome(seed.label, bid, True, f"branch {bid} (exact orbits): {len(lco)} points, {lco.status} "
                            f"(seeded by the orbit's {orbit.sequence.m} switches"
                            f"{' per half period' if orbit.sequence.mirror else ''})")
