"""LCO branches as exact periodic orbits alone (``branches.method: exact``): each
describing-function family seeds a harmonic-balance point (the one-harmonic guess
corrected with more harmonics, :meth:`~.tracing._Tracer.seed`), the certified exact
orbit there seeds the family's branch of exact orbits (periodic/branch.py), continued
both ways over the case's range; where it ends short of the family's speeds (at a
switching-sequence change it cannot follow), the family's points beyond seed further
branches. The balance is not continued. Every point of such a branch is an exact orbit
with its Floquet multipliers, and the branch goes on where the balance converges
slowly (near grazing, where its higher harmonics matter).
"""
from __future__ import annotations

from dataclasses import replace
from typing import List, Sequence

import numpy as np

from ..periodic.branch import BranchEnd, ExactBranch, ExactOptions, trace_orbits
from ..periodic.certificate import certify_orbit
from ..periodic.correspondence import orbits_along
from ..periodic.switching import first_harmonic, phase_zero_time, state_at
from .exact import ExactFamily, exact_specials, seed_orbit
from .problem import SPEED
from .tracing import LCOBranch, LCOEnd, TraceOptions, _label, _Tracer


def trace_exact_branches(model, hinge, speeds: Sequence[float], options: TraceOptions, df,
                         log=lambda m: None) -> List[LCOBranch]:
    """The branches of exact orbits of the describing-function families of ``df``
    (module docstring): per family the first from its seeds (middle outwards), then more
    from its points beyond the speeds those cover (a branch that ends at a switching-
    sequence change it cannot follow leaves the rest of the family to another), at most
    :data:`BRANCHES_PER_FAMILY`; a seed on a branch already traced is skipped. The
    balance seeds use ``options.harmonics`` (9 if None)."""
    tr = exact_tracer(model, hinge, options, speeds)
    opts = tr.opts
    out: List[LCOBranch] = []
    for fam in df.families:
        start = len(out)
        _family_branches(tr, fam, out, log)
        out[start:] = _without_contained(out[start:], opts.amplitude_max * tr.delta, log)
    return _renumbered(out, log)


def exact_tracer(model, hinge, options: TraceOptions, speeds) -> _Tracer:
    """The tracer whose balance seeds the exact branches: ``options.harmonics``, 9 if None."""
    return _Tracer(model, hinge, options if options.harmonics else replace(options, harmonics=9), speeds)


def _renumbered(branches: List[LCOBranch], log) -> List[LCOBranch]:
    """The branches numbered 1, 2, ... in order (the ids of the results), each change
    of a logged branch number logged."""
    out = []
    for i, b in enumerate(branches, start=1):
        if b.id != i:
            log(f"branch {b.id} ({b.family}) is branch {i} of the results")
            b = replace(b, id=i)
        out.append(b)
    return out


def _without_contained(branches: List[LCOBranch], theta_max: float, log) -> List[LCOBranch]:
    """A family's branches less those lying over their whole length (up to the
    amplitude limit ``theta_max``, rad) on a later one of the family (a further branch
    seeded beyond an earlier one's end may trace it again where its orbits' switching
    sequences are written differently, so that it does not join it)."""
    keep = []
    for i, b in enumerate(branches):
        host = next((o for o in branches[i + 1:] if contained(_curve(b), _curve(o), theta_max=theta_max)), None)
        if host is None:
            keep.append(b)
        else:
            log(f"branch {b.id} ({b.family}) lies on branch {host.id} over its whole length "
                f"({np.min(b.speed):.6g}-{np.max(b.speed):.6g} m/s): left out")
    return keep


def _curve(lco: LCOBranch) -> np.ndarray:
    return np.column_stack([lco.parameter_value, lco.theta_peak, lco.frequency_hz])


def contained(a: np.ndarray, b: np.ndarray, tol: float = 1e-4, theta_max: float = np.inf) -> bool:
    """Every point of the curve ``a`` (n, 3: parameter, theta_peak, frequency) lies
    within ``tol`` of the polyline ``b`` (:func:`curve_distance`, frequencies within
    1 %); points beyond ``theta_max`` (a branch's last point, one step past the
    amplitude limit) are not asked to."""
    if len(a) == 0 or len(b) < 2:
        return False
    return all(curve_distance(b, q) <= tol for q in a[a[:, 1] <= theta_max])


def curve_distance(line: np.ndarray, point: np.ndarray, frequency_tol: float = 0.01) -> float:
    """Distance of ``point`` (parameter, theta_peak, frequency) from the polyline
    ``line`` (n, 3) in the plane scaled by the point's own parameter and theta_peak, over
    the segments whose start lies within ``frequency_tol`` of its frequency (inf where
    none). Beside a fold, theta_peak at a given parameter is ill-conditioned; this
    distance is not."""
    if len(line) < 2:
        return float(np.inf)
    X, D = line[:-1, :2] / point[:2], np.diff(line[:, :2], axis=0) / point[:2]
    t = np.clip(np.einsum("ij,ij->i", 1.0 - X, D) / np.maximum(np.einsum("ij,ij->i", D, D), 1e-300), 0, 1)
    dist = np.linalg.norm(X + t[:, None] * D - 1.0, axis=1)
    same = np.abs(line[:-1, 2] - point[2]) <= frequency_tol * point[2]
    return float(np.min(np.where(same, dist, np.inf)))


#: the most branches of exact orbits one describing-function family seeds
BRANCHES_PER_FAMILY = 4


def _family_branches(tr: _Tracer, fam, out: List[LCOBranch], log) -> None:
    """The family's branches of exact orbits, appended to ``out``. The first from its
    seeds (where that lies on a branch of ``out``, the family is that branch's, and only
    its points beyond that branch's speeds may seed); then from its points outside the
    speed ranges its branches cover, by an orbit outside them too and off the branches
    of ``out``, until none certifies or
    :data:`BRANCHES_PER_FAMILY` are traced; each ends where it joins a branch traced
    before it."""
    covered: List[tuple] = []
    tried: set = set()
    seed = _seed(tr, fam, _seed_points(fam, covered, tr.opts.seeds_per_family, tried))
    if seed is None:
        log(f"{_label(fam)}: no certified exact orbit at its seeds: no branch")
    else:
        # where the family's seed lies on a branch traced before, its points beyond that
        # branch's speeds may still hold orbits that no branch has
        covered = [(float(np.min(b.speed)), float(np.max(b.speed))) for b in out if _on(b, seed[1], tr)]
        if covered:
            seed = _further_seed(tr, fam, out, covered, tried)
    while seed is not None:
        problem, orbit = seed
        known = [b for lco in out if lco.exact is not None for b in lco.exact.branches]
        eb = trace_orbits(problem, orbit, branch_options(tr, orbit.value), known=known)
        lco = exact_lco(tr, eb, len(out) + 1, _label(fam))
        log(f"branch {lco.id} ({lco.family}, exact orbits): {len(lco)} points, {lco.status}")
        out.append(lco)
        covered.append((float(np.min(eb.value)), float(np.max(eb.value))) if len(eb) else
                       (orbit.value, orbit.value))
        seed = _further_seed(tr, fam, out, covered, tried) if len(covered) < BRANCHES_PER_FAMILY else None


def _further_seed(tr: _Tracer, fam, out: List[LCOBranch], covered, tried):
    """A certified orbit of the family outside the ``covered`` speeds and off the branches
    of ``out``, from its points beyond them not yet ``tried`` (marked tried), or None."""
    for j in _seed_points(fam, covered, tr.opts.seeds_per_family, tried):
        tried.add(j)
        found = _seed(tr, fam, [j])
        if found is not None and not any(lo <= found[1].value <= hi for lo, hi in covered) \
                and not any(_on(b, found[1], tr) for b in out):
            return found
    return None


def _seed_points(fam, covered, count: int, tried) -> List[int]:
    """Up to ``count`` of the family's points not yet ``tried`` to seed a branch: with
    no branch yet, spread from the middle outwards; else those outside the ``covered``
    speed ranges, nearest to a covered end first."""
    n = len(fam)
    if not covered:
        order = np.argsort(np.abs(np.arange(n) - 0.5 * (n - 1)))
        picks = order[np.linspace(0, n - 1, min(count, n)).astype(int)]
        return [int(j) for j in picks if int(j) not in tried]
    U = np.asarray(fam.speed, float)
    inside = np.zeros(n, bool)
    for lo, hi in covered:
        inside |= (U >= lo) & (U <= hi)
    ends = np.array([e for c in covered for e in c])
    gap = np.min(np.abs(U[:, None] - ends[None, :]), axis=1)
    return [int(j) for j in np.argsort(gap, kind="stable") if not inside[j] and int(j) not in tried][:count]


def _seed(tr: _Tracer, fam, picks):
    """A certified exact orbit of the family at one of its points ``picks`` (indices, in
    order; those inside the windows where the model is not valid left out): the balance
    seeded there, then its switching problem solved; with more harmonics (15, 27) where
    none certifies (near grazing the balance's switching phases need them). An orbit
    outside the case's speeds, or more than 10 % off the family's frequency there, is
    not the family's."""
    for H in [tr.opts.harmonics] + [h for h in (15, 27) if h > tr.opts.harmonics]:
        trh = tr if H == tr.opts.harmonics else _Tracer(tr.model, tr.hinge, replace(tr.opts, harmonics=H), tr.speeds)
        for j in picks:
            U = float(fam.speed[j])
            if tr.opts.invalid_window(U) is not None:
                continue
            for hold in (False, True):
                s = trh.seed(fam.amplitude[j], fam.omega[j], U, hold_parameter=hold)
                if s is None or not tr.speeds[0] <= s[0].parameter_value(s[2]) <= tr.speeds[-1]:
                    continue
                found = seed_orbit(*s)
                if found is not None and tr.speeds[0] <= found[1].value <= tr.speeds[-1] and \
                        abs(2 * np.pi / found[1].period - fam.omega[j]) <= 0.1 * fam.omega[j]:
                    return found
    return None


def branch_options(tr: _Tracer, value: float) -> ExactOptions:
    """The case's speed range, cut at the edges of the windows where the model is not
    valid next to ``value``; the amplitude limit of the case."""
    p_min, p_max = float(tr.speeds[0]), float(tr.speeds[-1])
    for lo, hi in tr.opts.invalid_speeds:
        if hi <= value:
            p_min = max(p_min, hi)
        elif lo >= value:
            p_max = min(p_max, lo)
    return ExactOptions(p_min=p_min, p_max=p_max, theta_max=tr.opts.amplitude_max * tr.delta)


def _on(lco: LCOBranch, orbit, tr: _Tracer) -> bool:
    """``orbit`` lies on ``lco``'s exact branch (within 1 % in theta_peak and period)."""
    _, rng, _ = certify_orbit(orbit)
    peak = max(abs(rng[0]), abs(rng[1]))
    at = orbits_along(lco.exact.branches[0], orbit.value, peak, orbit.period, tr.parameter_scale(), tr.delta,
                      tol=0.01)[0]
    return at.orbit is not None and not at.projected


def _ends(tr: _Tracer, eb: ExactBranch) -> tuple:
    """The branch's ends as :class:`LCOEnd` where they are the case's (amplitude,
    grazing, the edge of a window where the model is not valid)."""
    edges = [e for w in tr.opts.invalid_speeds for e in w]
    out = []
    for (end, _), v in zip(eb.ends, (eb.value[0], eb.value[-1])):
        if end is BranchEnd.AMPLITUDE_LIMIT:
            out.append(LCOEnd.AMPLITUDE_LIMIT)
        elif end is BranchEnd.GRAZING:
            out.append(LCOEnd.GRAZING)
        elif end is BranchEnd.PARAMETER_RANGE and any(abs(v - e) <= 1e-9 * max(abs(e), 1.0) for e in edges):
            out.append(LCOEnd.INVALID_SPEED_WINDOW)
    return tuple(out)


def exact_lco(tr: _Tracer, eb: ExactBranch, bid: int, family: str) -> LCOBranch:
    """The :class:`LCOBranch` (method "exact") of an exact branch."""
    n, N = len(eb), tr.model.n_states
    period = np.array([o.period for o in eb.orbits])
    theta1 = np.array([abs(first_harmonic(o)) for o in eb.orbits])
    state0 = np.array([state_at(o, phase_zero_time(o)) for o in eb.orbits]) if n else np.empty((0, N))
    mm = eb.max_modulus
    stable = np.array([bool(m < 1.0) for m in mm], dtype=object)
    fam = ExactFamily((eb,))
    sps = exact_specials(tr, fam, -np.inf, np.inf)
    sps.sort(key=lambda d: d["speed"])
    bad = [f"{side} end: {end.value} ({msg})" for side, (end, msg) in zip(("one", "other"), eb.ends)
           if end in (BranchEnd.STEP_COLLAPSE, BranchEnd.NOT_CERTIFIED, BranchEnd.START_FAILED,
                      BranchEnd.MAX_POINTS, BranchEnd.SEQUENCE_CHANGES)]
    speed = eb.value if tr.parameter == SPEED else np.full(n, float(tr.fixed_speed))
    return LCOBranch(bid, family, "exact", None, tr.parameter, not bad, "; ".join(bad),
                     np.asarray(speed, float), np.asarray(eb.value, float), 1.0 / period, period,
                     eb.theta_peak, np.full(n, np.nan), theta1, stable, mm, state0, np.ones(n, bool),
                     tuple(sps), tr.delta, None, None, exact_reason=np.array([""] * n, object),
                     exact=fam, stop_ends=_ends(tr, eb))
