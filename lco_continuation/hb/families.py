"""The LCO branches of a model, family by family: each describing-function family
seeds one branch of the harmonic balance (:class:`.tracing._Tracer`), traced serially
or on worker processes (:mod:`.family_pool`) with the serial result; a family whose
seeds land on a branch kept before it is dropped. Where the case leaves H to
convergence, each family climbs the harmonic ladder until its balance is within 1 % of
its exact orbits (:func:`hb_error`)."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..periodic.certificate import certify_orbit
from .exact import seed_orbit
from .tracing import LCOBranch, TraceOptions, _label, _on_branch, _to_lco, _Tracer, hb_error


def trace_branches(model, hinge, speeds: Sequence[float], options: TraceOptions = TraceOptions(),
                   df=None, log=lambda m: None, executor=None) -> Tuple[List[LCOBranch], object]:
    """Every LCO branch in speed of ``model`` with ``hinge`` over ``speeds`` (m/s):
    seeds from the describing-function families ``df`` (computed if None), each
    corrected with H harmonics at fixed first-harmonic amplitude and continued both
    ways; a seed that lands on a branch already traced is skipped. Returns
    ``(branches, df)``. Given an ``executor`` (a :class:`concurrent.futures.Executor`
    of processes), the families of a model of at least :data:`PARALLEL_MIN_STATES`
    states are traced on it, with the same branches (:mod:`.family_pool`).

    ``options.harmonics = None``: H by convergence, per family (:func:`_converged_family`):
    the first H of :data:`HARMONICS_LADDER` whose balance at three seeds of the family is
    within 0.5 % of the exact orbit in theta_peak, raised (up to the ladder's end) while
    the traced branch is not within 1 % (where the exact orbit is known) or stopped on
    numerical trouble; each branch records its H and the errors found
    (``harmonic_convergence``; ``hb_error``; :func:`chosen_harmonics`); the ladder
    stops where a larger H brings no improvement (:func:`_stalled`). Where
    the ladder ends before 1 %, the branch of the H that came closest (of those with an
    exact orbit at all but 1 % of their points, where there are any) is kept and its
    ``hb_error`` says how far it is: its reported theta_peak, period, state and
    stability are the exact orbit's in any case."""
    from ..nonlinear.describing import describing_function_branches
    if df is None:
        df = describing_function_branches(model, hinge, speeds, amplitude_max=options.amplitude_max)
    families = [fam for fam in df.families if len(fam)]
    out: List[LCOBranch] = []

    def decide(fam, lco, checks, logs):
        if lco is not None and landed(out, checks, speeds):
            return                              # its seeds lie on a branch kept before it
        for line in logs:
            log(line)
        if lco is not None:
            lco = replace(lco, id=len(out) + 1)
            log(f"branch {lco.id} ({lco.family}, H = {lco.harmonics}): {len(lco)} points, {lco.status}")
            out.append(lco)
        elif all(options.invalid_window(U) is not None for U in fam.speed):
            log(f"DF {fam.id} ({fam.mode}) lies wholly in the speed windows where the model "
                f"is not valid ({', '.join(f'{lo:.2f}-{hi:.2f}' for lo, hi in options.invalid_speeds)} m/s): no branch")

    if executor is not None and len(families) > 1 and model.n_states >= PARALLEL_MIN_STATES:
        from .family_pool import trace_families
        trace_families(family_branch, executor, model, hinge, speeds, families, options, decide,
                       lambda fam: landed(out, [c for _, c in family_picks(fam, options, speeds)][:1], speeds),
                       lambda: [footprint(b) for b in out])
    else:
        for fam in families:
            logs, checks = [], []
            lco = family_branch(model, hinge, speeds, fam, options, out, logs.append, checks)
            decide(fam, lco, checks, logs)
    return out, df


@dataclass(frozen=True)
class Footprint:
    """What :func:`landed` reads of a branch (its points' speed, theta1 and frequency,
    and the gap): sent to worker processes instead of the branch itself."""

    speed: np.ndarray
    theta1: np.ndarray
    frequency_hz: np.ndarray
    freeplay: float


def footprint(b: LCOBranch) -> Footprint:
    return Footprint(np.asarray(b.speed), np.asarray(b.theta1), np.asarray(b.frequency_hz), float(b.freeplay))


#: the smallest model (states) whose families are traced on an executor's processes
#: where one is given: a smaller one's trace in a second or two, less than a worker
#: costs to start
PARALLEL_MIN_STATES = 16


def family_branch(model, hinge, speeds, fam, options: TraceOptions, out, log, checks=None) -> Optional[LCOBranch]:
    """The branch of one describing-function family (None if none: its seeds failed,
    or they land on a branch of ``out``), at ``options.harmonics`` or, where that is
    None, with H by convergence; ``checks`` as in :func:`_trace_family`."""
    if options.harmonics is not None:
        return _trace_family(_Tracer(model, hinge, options, speeds), fam, out, speeds, checks=checks)
    return _converged_family(model, hinge, speeds, fam, out, options, log, checks=checks)


def landed(out, checks, speeds) -> bool:
    """Does one of the seeding points ``checks`` ((speed, theta1, frequency) each) lie
    on a branch of ``out``?"""
    uscale = 0.1 * float(np.ptp(speeds)) or 1.0
    return any(_on_branch(b, *c, speed_scale=uscale) for c in checks for b in out)


def family_picks(fam, opts: TraceOptions, speeds) -> list:
    """The family's points tried as seeds, in order, as (index, (speed, theta1,
    frequency)); those inside a window where the model is not valid are left out."""
    n = len(fam)
    order = np.argsort(np.abs(np.arange(n) - 0.5 * (n - 1)))
    picks = order[np.linspace(0, n - 1, min(opts.seeds_per_family, n)).astype(int)]
    return [(int(j), (float(fam.speed[j]), float(fam.amplitude[j]), float(fam.frequency_hz[j])))
            for j in picks if opts.invalid_window(fam.speed[j]) is None]


def _trace_family(tr: "_Tracer", fam, out, speeds, exact_cache=None, checks=None) -> Optional[LCOBranch]:
    """The branch of one describing-function family (None if its seeds fail or land
    on a branch of ``out``); ``checks``, a list if given, receives every seeding point
    tested against ``out`` (:func:`landed`)."""
    checks = [] if checks is None else checks
    n = len(fam)
    for j, point in family_picks(fam, tr.opts, speeds):
        A, U, w = fam.amplitude[j], fam.speed[j], fam.omega[j]
        checks.append(point)
        if landed(out, [point], speeds):
            return None
        # hold the speed where the family is steep in amplitude (scaled: amplitude in
        # delta, speed in tenths of the range), else the amplitude
        jj = [max(j - 1, 0), min(j + 1, n - 1)]
        dA = abs(fam.amplitude[jj[1]] - fam.amplitude[jj[0]]) / tr.delta
        dU = abs(fam.speed[jj[1]] - fam.speed[jj[0]]) / (0.1 * max(float(np.ptp(speeds)), 1e-9))
        seed = tr.seed(A, w, U, hold_parameter=bool(dU > dA))
        if seed is None:
            seed = tr.seed(A, w, U, hold_parameter=not bool(dU > dA))
        if seed is None:
            continue
        hb, u, p = seed
        if not (speeds[0] <= hb.speed_at(p) <= speeds[-1]) or \
                abs(hb.omega(u) - w) > 0.1 * w or tr.opts.invalid_window(hb.speed_at(p)) is not None:
            continue                     # not the family's orbit (another branch), or not valid
        checks.append((hb.speed_at(p), hb.theta1(u), hb.omega(u) / 2 / np.pi))
        if landed(out, checks[-1:], speeds):
            return None
        br = tr.trace(hb, u, p)
        if len(br) < 2:
            continue
        return _to_lco(tr, hb, br, len(out) + 1, _label(fam), exact_cache)
    return None


#: the harmonics tried where the case leaves H to convergence (a case may set more)
HARMONICS_LADDER = (9, 15, 21, 27, 39, 51, 63)


def _seed_harmonics(model, hinge, speeds, fam, ladder, tol, invalid_speeds=()):
    """The first H of ``ladder`` whose balance is within ``tol`` of the exact orbit in
    theta_peak at three seeds of the family (a quarter, half and three quarters along
    it), and the largest error met at each H tried: ``(H, [(H, error)])`` (the last H
    tried if none is)."""
    n = len(fam)
    opts0 = TraceOptions(invalid_speeds=tuple(invalid_speeds))
    valid = [j for j in range(n) if opts0.invalid_window(fam.speed[j]) is None]
    m = len(valid)
    picks = sorted({valid[m // 4], valid[m // 2], valid[(3 * m) // 4]}) if m else []
    errs = []
    for H in ladder:
        tr = _Tracer(model, hinge, TraceOptions(harmonics=H, invalid_speeds=tuple(invalid_speeds)), speeds)
        worst = None
        for j in picks:
            A, U, w = fam.amplitude[j], fam.speed[j], fam.omega[j]
            seed = tr.seed(A, w, U) or tr.seed(A, w, U, hold_parameter=True)
            if seed is None:
                continue
            hb, u, p = seed
            if abs(hb.omega(u) - w) > 0.1 * w or not (speeds[0] <= hb.speed_at(p) <= speeds[-1]) or \
                    opts0.invalid_window(hb.speed_at(p)) is not None:
                continue                     # not the family's orbit, or not valid (as in _trace_family)
            peak = _certified_peak(hb, u, p)
            if peak is not None:
                e = abs(hb.theta_peak(u) - peak) / peak
                worst = e if worst is None else max(worst, e)
        if worst is None:
            continue
        errs.append((H, worst))
        if worst <= tol:
            return H, errs
    return (errs[-1][0] if errs else ladder[0]), errs


def _certified_peak(hb, u, p) -> Optional[float]:
    """theta_peak (rad) of the certified exact orbit at the balance point (u, p) with the
    balance's switching sequence (:func:`.exact.seed_orbit`), None if there is none."""
    try:
        seed = seed_orbit(hb, u, p)
    except (ValueError, np.linalg.LinAlgError):
        return None
    if seed is None:
        return None
    _, (lo, hi), _ = certify_orbit(seed[1])
    return float(max(abs(lo), abs(hi)))


def _converged_family(model, hinge, speeds, fam, out, options, log, ladder=HARMONICS_LADDER,
                      seed_tol: float = 0.005, branch_tol: float = 0.01, checks=None) -> Optional[LCOBranch]:
    """The family's branch with H by convergence (see :func:`trace_branches`). (The
    switches excite the structure's high modes: where one of them lies near the n-th
    harmonic of the LCO, theta carries a ripple that the balance needs about n
    harmonics to represent.) A branch whose continuation stopped on numerical trouble
    (step-size collapse, no convergence) is missing part of the family: the ladder goes
    on past it, and a branch traced to its ends is preferred to it whatever their errors."""
    H0, seed_errs = _seed_harmonics(model, hinge, speeds, fam, ladder, seed_tol, options.invalid_speeds)
    record = [{"harmonics": int(h), "seed_error": float(e)} for h, e in seed_errs]
    cands = []
    exact_cache = {}              # the family's exact branches serve every H
    for H in ladder[ladder.index(H0):]:
        tr = _Tracer(model, hinge, replace(options, harmonics=H), speeds)
        cand = _trace_family(tr, fam, out, speeds, exact_cache, checks)
        if cand is None:
            break
        err = hb_error(cand)
        record.append({"harmonics": int(H), "branch_error": err if np.isfinite(err) else None,
                       "points": len(cand), "exact_orbits": int(np.sum(cand.has_exact_orbit)),
                       "completed": bool(cand.completed)})
        log(f"{cand.family}: H = {H}, {_error_text(err, cand)}"
            + ("" if cand.completed else f" ({cand.status})"))
        cands.append((err if np.isfinite(err) else -1.0, cand))
        if not np.isfinite(err) or (err <= branch_tol and cand.completed) or _stalled(cands):
            break
    if not cands:
        return None
    lco = chosen_harmonics(cands, branch_tol)
    object.__setattr__(lco, "harmonic_convergence", tuple(record))
    return lco


def _error_text(err: float, branch: LCOBranch) -> str:
    """The balance's error against the exact orbits, as the progress line says it."""
    n, total = int(np.sum(branch.has_exact_orbit)), len(branch)
    if not np.isfinite(err):
        return f"no exact orbit at the balance's own speed to compare with ({n} of {total} points have one)"
    return f"theta_peak of the balance within {err:.2%} of the exact orbits' over {n} of {total} points"


def _stalled(candidates) -> bool:
    """The last two branches were traced to their ends and the larger H did not bring
    the balance closer to the exact orbits: its error there is not its truncation in H
    (near grazing of a secondary extremum the balance converges slowly and not
    monotonically), and a still larger H would cost more for no gain."""
    if len(candidates) < 2:
        return False
    (e0, b0), (e1, b1) = candidates[-2:]
    return bool(b0.completed and b1.completed and e0 >= 0 and e1 >= e0)


def chosen_harmonics(candidates, branch_tol: float = 0.01, uncovered: float = 0.01):
    """Of the branches traced up the harmonic ladder, ``[(error, LCOBranch), ...]`` in the
    order tried (error: :func:`hb_error`, -1 where unknown), the one kept: branches
    traced to their ends before those stopped on numerical trouble; among them the last
    within ``branch_tol``, else, of those with an exact orbit at all but ``uncovered``
    of their points (the error is measured on those only), the one that came
    closest."""
    def key(item):
        j, (err, lco) = item
        within = err <= branch_tol
        return (not lco.completed, not within, not within and _uncovered(lco) > uncovered,
                0.0 if within else err, -j)
    return min(enumerate(candidates), key=key)[1][1]


def _uncovered(lco) -> float:
    """The fraction of the branch's points without an exact orbit."""
    n = len(lco)
    return float(1.0 - np.sum(lco.has_exact_orbit) / n) if n else 1.0
