"""The exact periodic orbit at one harmonic-balance point, solved at the point's
parameter (``branches.exact_method: pointwise``): the switching-time problem (state at
the first switch and segment durations as unknowns, closed-form segments on the region
flows of periodic/flows.py) seeded by the balance's switching phases or by the
neighbouring points' orbits along the branch, the sequence adapted where an excursion
beyond a gap edge appears or vanishes, each result certified segment by segment
(periodic/certificate.py). Where Newton fails at the point's parameter (next to a fold)
the parameter is freed with one duration held; where that fails too, a seed relaxed on
the exact flow, and shooting on the exact flow (periodic/shooting.py). Floquet
multipliers: the eigenvalues of the product of the segments' exponentials (the
saltation matrices of a continuous vector field are the identity; Leine & Nijmeijer
2004, sec. 3.5). The family-wide alternative, exact branches continued as a problem of
their own, is periodic/branch.py with hb/exact.py.
"""
from __future__ import annotations

import numpy as np


from ..model.piecewise import piecewise_system
from ..periodic.certificate import certify_segments
from ..periodic.certificate import excursions as _excursions
from ..periodic.flows import mirror_symmetric, region_flows
from ..periodic.floquet import ordered_multipliers as _ordered_multipliers
from ..periodic.orbit import PeriodicOrbit
from ..periodic.shooting import shoot as _shoot_flow
from .exact import balance_switches


def shoot(model, hinge, speed: float, x_guess, period_guess: float, tol: float = 1e-10,
          max_iter: int = 15, flow=None) -> PeriodicOrbit:
    """:func:`~lco_continuation.periodic.shooting.shoot` on the exact flow of ``model``
    with ``hinge`` at ``speed`` (m/s), or on ``flow`` if given."""
    return _shoot_flow(flow if flow is not None else _flow(model, speed, hinge), x_guess, period_guess,
                       tol=tol, max_iter=max_iter)




def _flow(model, speed, hinge):
    from ..simulate.exact import ExactFlow
    return ExactFlow(piecewise_system(model, speed, hinge))


def half_wave(q, harmonics: int, rtol: float = 1e-9) -> bool:
    """Is the harmonic-balance theta (coefficients ``q``) half-wave symmetric,
    theta(t + T/2) = -theta(t) (no mean, no even harmonics)?"""
    q = np.asarray(q, float)
    n = np.concatenate([[0], np.repeat(np.arange(1, harmonics + 1), 2)])
    even = n % 2 == 0
    return bool(np.linalg.norm(q[even]) <= rtol * np.linalg.norm(q))


def half_sequence(durations, regions, levels, n_regions: int, rtol: float = 1e-6):
    """The first half ``(durations, regions, levels)`` of a mirror-symmetric switching
    sequence (its second half the mirror of the first: region r -> R-1-r, breakpoint
    index i -> R-2-i, the same durations within ``rtol`` of the period), else None."""
    tau, reg, lev = (np.asarray(v) for v in (durations, regions, levels))
    m = reg.size
    if m < 2 or m % 2:
        return None
    h = m // 2
    if not (np.array_equal(reg[h:], n_regions - 1 - reg[:h]) and
            np.array_equal(lev[h:], n_regions - 2 - lev[:h])):
        return None
    if np.max(np.abs(tau[h:] - tau[:h])) > rtol * float(np.sum(tau)):
        return None
    return np.asarray(tau[:h], float), reg[:h].astype(int), lev[:h].astype(int)


def full_sequence(X, durations, regions, levels, n_regions: int):
    """The whole period of a mirror-symmetric orbit from its first half: states at the
    switches (2 h + 1, N), durations, regions and breakpoint indices (2 h)."""
    X = np.asarray(X, float)
    Xf = np.concatenate([X[:-1], -X[:-1], X[:1]])
    return (Xf, np.tile(np.asarray(durations, float), 2),
            np.concatenate([regions, n_regions - 1 - np.asarray(regions)]).astype(int),
            np.concatenate([levels, n_regions - 2 - np.asarray(levels)]).astype(int))


def _segments(flows, regions, levels, x0, tau, sign: float = 1.0):
    """Residual F (N + m) of the switching-time equations, its Jacobian in (x0, tau),
    the states at the switches (m + 1, N) and the product of the segments' transition
    matrices. The closing condition is ``x_m = sign x_0`` (``sign = -1``: a half period
    of a mirror-symmetric orbit, see :func:`switching_orbit`)."""
    C = flows[0].C
    m, N = regions.size, C.size
    X = np.empty((m + 1, N))
    X[0] = x0
    P = np.eye(N)
    D = np.zeros((N, m))                    # d x_k / d tau_j, j < k
    J = np.zeros((N + m, N + m))
    F = np.empty(N + m)
    F[0] = C @ x0 - levels[0]
    J[0, :N] = C
    for k, r in enumerate(regions):
        fl = flows[r]
        Ph = fl.transition(tau[k])
        X[k + 1] = fl.x_eq + Ph @ (X[k] - fl.x_eq)
        P = Ph @ P
        D[:, :k] = Ph @ D[:, :k]
        D[:, k] = fl.A @ X[k + 1] + fl.c
        if k < m - 1:
            F[k + 1] = C @ X[k + 1] - levels[k + 1]
            J[k + 1, :N] = C @ P
            J[k + 1, N:N + k + 1] = C @ D[:, :k + 1]
    F[m:] = X[m] - sign * x0
    J[m:, :N] = P - sign * np.eye(N)
    J[m:, N:] = D
    return F, J, X, P


def switching_orbit(flows, x0, durations, regions, levels, tol: float = 1e-11,
                    max_iter: int = 8, parameter=None, mirror: bool = False):
    """Exact periodic orbit of a piecewise-affine system (its :func:`region_flows`) with
    a given switching sequence, by Newton on ``(x0, durations)``.

    Segment k (k = 0..m-1) starts on the breakpoint ``levels[k]`` in region
    ``regions[k]`` and lasts ``durations[k]`` seconds; it ends on ``levels[k + 1]``
    (``levels[m] = levels[0]``). Equations: C x_0 = L_0 (the phase condition: the orbit
    starts on a switching surface), C x_k = L_k at the other switches, x_m = x_0, with
    ``x_{k+1} = x_eq + Phi_k (x_k - x_eq)``, ``Phi_k = expm(A_k tau_k)`` and
    ``d x_{k+1} / d tau_k = A_k x_{k+1} + c_k``. Newton stops when the relative return
    error and the switching residuals are below ``tol``, or below 1e3 tol (at most 1e-9)
    once they no longer fall by a factor 4 per step (the attainable accuracy of a stiff,
    badly scaled orbit); a step that increases them is halved (up to 5 times), and no
    step shrinks a duration by more than 90 % (near grazing the excursions beyond the
    gap are short and the harmonic-balance seed of their durations rough).

    ``parameter = (p0, at, hold[, target])`` frees the system's parameter (near a fold
    the orbit at a fixed parameter is singular or does not exist): ``at(p) -> (flows,
    levels)``, and the duration of segment ``hold`` is held instead, at its seed value or
    at ``target`` (the time spent in one region measures the amplitude); the parameter
    column of the Jacobian is a forward difference.

    ``mirror``: the orbit is symmetric under x -> -x (an odd hinge law, e.g. symmetric
    free-play: theta(t + T/2) = -theta(t)), and the sequence given is its first half;
    the closing condition is ``x_m = -x_0`` (see :func:`half_sequence`). The unknowns
    and the cost are halved, the orbit found is symmetric by construction, and the
    Jacobian stays regular at a symmetry-breaking pitchfork (where the full problem's
    is singular). The full monodromy is then the square of the product returned
    (the mirrored half has the same matrices).

    Returns ``(x0, durations, p (None if not freed), states at the switches
    (m + 1, N), the product of the Phi_k (the monodromy, or its half with ``mirror``:
    the saltation matrices are the identity), converged, relative return error,
    iterations)``."""
    sign = -1.0 if mirror else 1.0
    regions = np.asarray(regions, int)
    L = np.asarray(levels, float)
    N = flows[0].C.size
    m = regions.size
    x0 = np.asarray(x0, float).copy()
    tau = np.asarray(durations, float).copy()
    scale = np.linalg.norm(x0) or 1.0
    lscale = float(np.abs(L).max()) or 1.0
    p = None if parameter is None else float(parameter[0])
    err, it, ok = np.inf, 0, False
    X, P = None, np.eye(N)
    prev = None                  # (x0, tau, p, merit, dz, alpha) of the last accepted iterate
    halvings = 0
    pcol = None                  # the parameter column of the Jacobian (parameter freed)
    with np.errstate(over="ignore", invalid="ignore"):
        for it in range(1, max_iter + 1):
            F, J, X, P = _segments(flows, regions, L, x0, tau, sign)
            if not np.all(np.isfinite(F)):
                merit = np.inf
            else:
                err = float(np.linalg.norm(F[m:]) / scale)
                sw = float(np.max(np.abs(F[:m]))) / lscale
                merit = max(err, sw)
            if merit <= tol:
                ok = True
                if p is None and merit > 1e-3 * tol:
                    # one more (cheap, quadratically convergent) Newton step polishes the
                    # orbit to round-off: the stopping test bounds the residual, and the
                    # state's error is the residual times the problem's condition
                    try:
                        dz = np.linalg.solve(J, -F)
                        x1, t1 = x0 + dz[:N], tau + dz[N:N + m]
                        F1, _, X1, P1 = _segments(flows, regions, L, x1, t1, sign)
                        e1 = float(np.linalg.norm(F1[m:]) / scale)
                        m1 = max(e1, float(np.max(np.abs(F1[:m]))) / lscale)
                        if np.all(t1 > 0) and m1 < merit:
                            x0, tau, X, P, err = x1, t1, X1, P1, e1
                    except np.linalg.LinAlgError:
                        pass                 # keep the converged iterate unpolished
                break
            if prev is not None and merit > prev[3] and halvings < 5:
                # the full step made things worse: halve it (backtracking, Dennis & Schnabel)
                halvings += 1
                x0p, taup, pp, meritp, dzp, alpha = prev
                alpha *= 0.5
                prev = (x0p, taup, pp, meritp, dzp, alpha)
                x0, tau = x0p + alpha * dzp[:N], taup + alpha * dzp[N:N + m]
                if p is not None:
                    p = pp + alpha * float(dzp[-1])
                    flows, L = parameter[1](p)
                    L = np.asarray(L, float)
                continue
            if prev is not None and merit <= max(1e3 * tol, 1e-9) and merit > 0.25 * prev[3]:
                ok = True            # stagnated at the attainable accuracy (stiff, ill-scaled)
                break
            if not np.isfinite(merit):
                break
            halvings = 0
            if p is not None:
                if pcol is None or it % 3 == 1:
                    # the parameter column by a forward difference (two eigendecompositions),
                    # kept for two iterations (a chord: it changes slowly)
                    h = 1e-7 * max(abs(p), 1.0)
                    fl2, L2 = parameter[1](p + h)
                    F2 = _segments(fl2, regions, np.asarray(L2, float), x0, tau, sign)[0]
                    pcol = (F2 - F) / h
                Jx = np.zeros((N + m + 1, N + m + 1))
                Jx[:N + m, :N + m] = J
                Jx[:N + m, -1] = pcol
                Jx[-1, N + parameter[2]] = 1.0
                target = parameter[3] if len(parameter) > 3 and parameter[3] is not None else None
                J, F = Jx, np.append(F, 0.0 if target is None else tau[parameter[2]] - target)
            try:
                dz = np.linalg.solve(J, -F)
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(dz)):
                break
            # fraction to the boundary: no duration may shrink by more than 90 % in a step
            dt = dz[N:N + m]
            shrink = dt < 0
            alpha = min(1.0, float(np.min(0.9 * tau[shrink] / -dt[shrink]))) if shrink.any() else 1.0
            prev = (x0.copy(), tau.copy(), p, merit, dz, alpha)
            x0 = x0 + alpha * dz[:N]
            tau = tau + alpha * dt
            if p is not None:
                p = p + alpha * float(dz[-1])
                flows, L = parameter[1](p)
                L = np.asarray(L, float)
        else:
            # iterations used up: accept a last iterate already within 100 tol (1e-8 at most)
            if np.isfinite(merit) and merit <= max(1e2 * tol, 1e-8) and X is not None:
                F, J, X, P = _segments(flows, regions, L, x0, tau, sign)
                err = float(np.linalg.norm(F[m:]) / scale)
                merit = max(err, float(np.max(np.abs(F[:m]))) / lscale)
                ok = bool(merit <= max(1e2 * tol, 1e-8))
    return x0, tau, p, X, P, ok, err, it










def exact_orbit(hb, u, p, tol: float = 1e-10, flow=None, refine_harmonics: int = 27,
                previous=None, expected_peak=None, previous_parameter=None,
                check_balance: bool = True, near_fold: bool = False) -> PeriodicOrbit:
    """Exact periodic orbit near the harmonic-balance point ``(u, p)`` of ``hb``, with
    its Floquet multipliers (see :func:`_exact_orbit`). If it is not found from the
    balance with H harmonics, the balance is solved again at the same parameter with
    ``refine_harmonics`` (near grazing the switching times of the truncated balance can
    be too rough a seed) and the search repeated from there. ``previous``: the
    :attr:`PeriodicOrbit.sequence` of a nearby point's orbit (along a branch), tried
    first as the seed (e.g. predicted from the last orbits along the branch); the orbit
    it gives is kept if its period is within 0.5 % of the balance's and its theta_peak
    within 1 % of the balance's or, with ``expected_peak = (value, tolerance[,
    balance's change])`` (rad), within the tolerance of the neighbour's value (where
    the truncated balance is rough, the exact orbit continued from its neighbours is the
    branch's) -- and, if the balance's theta_peak changed from the neighbour's by the
    third entry and that is more than 1 % of it, the orbit's by at least a tenth of it
    (not the neighbour's orbit found again).
    ``previous_parameter``: the (scaled) parameter of ``previous``; if Newton from it
    fails, the orbit is carried from there to ``p`` in substeps
    (:func:`_parameter_homotopy`). An orbit continued from ``previous`` that is not
    within 1 % of the balance is kept only if the balance's own seed gives none that
    is (near a fold the neighbour's seed may find the other orbit of the same speed);
    ``check_balance=False`` skips that trial (the tracer's choice where the neighbour's
    orbit was not within 1 % of its balance either: the balance is rough there).
    ``near_fold``: the branch is steep in the parameter here (the tracer's secant), so
    that a failed solve from ``previous`` is retried with the parameter free before the
    homotopy in it."""
    orb = _exact_orbit(hb, u, p, tol, flow, previous, expected_peak=expected_peak,
                       previous_parameter=previous_parameter, check_balance=check_balance,
                       near_fold=near_fold)
    if orb.converged or hb.harmonics >= refine_harmonics:
        return orb
    from dataclasses import replace
    from ..continuation import ContinuationOptions, correct
    big = replace(hb, harmonics=refine_harmonics)
    q = np.zeros(big.n_q)
    q[: hb.n_q] = hb.coefficients(u)
    u0, p0 = big.pack(q, hb.omega(u), hb.parameter_value(p))
    c = np.zeros(big.n_unknowns + 1)
    c[-1] = 1.0                                  # at the point's parameter
    ub, pb, ok, _, _ = correct(big.continuation_problem(), u0, p0,
                               ContinuationOptions(newton_max_iter=12, newton_tol=1e-9), constraint=c)
    if not ok:
        return orb
    orb2 = _exact_orbit(big, ub, pb, tol, flow, fallbacks=False)
    if orb2.converged:
        object.__setattr__(orb2, "method", orb2.method + f" (seeded with H = {refine_harmonics})")
        return orb2
    return orb


def _exact_orbit(hb, u, p, tol: float = 1e-10, flow=None, previous=None,
                 fallbacks: bool = True, expected_peak=None, previous_parameter=None,
                 check_balance: bool = True, near_fold: bool = False) -> PeriodicOrbit:
    """Exact periodic orbit near the harmonic-balance point ``(u, p)`` of ``hb``
    (:class:`~lco_continuation.hb.problem.HarmonicBalance`), with its Floquet
    multipliers.

    The harmonic balance gives the switching phases phi_k, the segments' regions and
    durations (phi_{k+1} - phi_k) / omega and the state at the first switch; then
    :func:`switching_orbit` on the regions' closed-form flows, and
    :func:`certify_segments` proves that the switching sequence is the orbit's (and
    gives theta_peak). ``state0`` is the exact orbit at the harmonic-balance phase zero
    (theta's first harmonic at its cosine peak), carried onto the exact orbit in
    proportion to the last segment's duration. If Newton does not converge at the
    point's parameter (near a fold, where the exact orbit at that parameter is singular
    or absent), the parameter is freed and the longest segment's duration held: the
    orbit's ``parameter_value`` then differs from the point's (by the harmonic-balance
    truncation error). Where the closed form is unreliable or the certificate fails,
    :func:`shoot` on the exact flow (simulate.exact.ExactFlow; ``flow``: one, or a
    callable that makes it) from the harmonic-balance state is used instead
    (``method`` "flow" rather than "switching").

    With a mirror-symmetric system (:func:`mirror_symmetric`) and a half-wave balance
    (:func:`half_wave`) the orbit is solved on its half period (``switching_orbit``'s
    ``mirror``): the symmetric counterpart of the balance, also where a symmetric orbit
    has lost stability to a pair of asymmetric ones (symmetry-breaking pitchfork)."""
    hinge = hb.hinge_at(p)
    U = hb.speed_at(p)
    q = hb.coefficients(u)
    w = hb.omega(u)
    bp = np.asarray(hinge.breakpoints, float)
    system = piecewise_system(hb.model, U, hinge)
    N = system.n_states
    if flow is None:
        def flow():                              # made only if a fallback needs it
            return _flow(hb.model, U, hinge)
    if not (np.isfinite(w) and w > 0 and np.all(np.isfinite(q))):
        return PeriodicOrbit(np.full(N, np.nan), np.nan, np.full(N, np.nan + 0j), np.nan, False, np.nan,
                             (np.nan, np.nan), False, np.inf, 0, "no harmonic-balance orbit (omega <= 0)",
                             "switching")
    ph, dur, regions, ilev = balance_switches(hb, u, p)
    reason = ""
    A_ref, md = hb.reference_modes(p)
    flows = region_flows(system, known={A_ref.tobytes(): md}, scale=hb.balance_scale) if ph.size >= 2 else None
    if flows is not None and all(f.ok for f in flows):
        xs = hb.states_at(u, p, ph[:1])[0]
        R = bp.size + 1
        mirror = half_wave(q, hb.harmonics) and mirror_symmetric(system)
        half = half_sequence(dur, regions, ilev, R) if mirror else None
        mirror = half is not None

        def prepared(xs, dur, regions, ilev):
            if not mirror:
                return xs, np.asarray(dur, float), np.asarray(regions), np.asarray(ilev)
            h = half_sequence(dur, regions, ilev, R)
            return None if h is None else (xs,) + h
        seeds = [prepared(xs, dur, regions, ilev)]
        previous_dtau = None
        previous_neighbour = None
        if previous is not None:
            # a nearby point's exact orbit first (its sequence may be refined beyond the
            # balance's; the high modes make the switching-time problem strongly
            # nonlinear in the durations, so the closer seed matters)
            x_p, tau_p, reg_p, lev_p = previous[:4]
            if abs(np.sum(tau_p) - np.sum(dur)) <= 0.05 * np.sum(dur):
                sp = prepared(np.array(x_p, float), np.array(tau_p, float), np.array(reg_p), np.array(lev_p))
                if sp is not None:
                    seeds.insert(0, sp)
                    # the durations' change along the branch (a secant), if given
                    dtau = None if len(previous) < 5 or previous[4] is None else np.asarray(previous[4], float)
                    if dtau is not None:
                        dtau = dtau[:sp[1].size] if dtau.size in (sp[1].size, 2 * sp[1].size) else None
                    previous_dtau = dtau
                    # the neighbour's durations and the balance's sequence at its point
                    nb = previous[5] if len(previous) > 5 else None
                    if nb is not None:
                        tb, db, rb = (np.asarray(v) for v in nb)
                        if mirror:
                            h2 = rb.size // 2
                            nb = (tb[:tb.size // 2], db[:h2], rb[:h2]) if rb.size % 2 == 0 and \
                                np.array_equal(rb[h2:], R - 1 - rb[:h2]) else None
                    previous_neighbour = nb

        def at(pp, ilev):
            h = hb.hinge_at(pp)
            return (region_flows(piecewise_system(hb.model, hb.speed_at(pp), h), scale=hb.balance_scale),
                    np.asarray(h.breakpoints, float)[ilev])
        flows0, bp0 = flows, bp
        balance_seq = seeds[-1]
        it = 0
        candidate = None
        for iseed, (xs, dur, regions, ilev) in enumerate(seeds):
            from_balance = iseed == len(seeds) - 1
            for _round in range(4):
                flows, bp = flows0, bp0
                if near_fold and not from_balance and _round == 0:
                    # next to a fold the neighbour's orbit is continued with the parameter
                    # free (at the point's parameter the exact orbit may not exist)
                    hold, targets = _hold(dur, regions, balance_seq, previous_dtau, hinge, previous_neighbour)
                    x0, tau, pf, X, Mono, ok, err, it1 = _freed(flows, xs, dur, regions, ilev, bp, p, tol, mirror,
                                                                lambda pp, ilev=ilev: at(pp, ilev), hold, targets)
                    if ok:
                        flows, _ = at(pf, ilev)
                        bp = np.asarray(hb.hinge_at(pf).breakpoints, float)
                    else:
                        pf = None
                else:
                    # a neighbour's orbit is a close seed: Newton may take more (damped) steps
                    x0, tau, pf, X, Mono, ok, err, it1 = switching_orbit(flows, xs, dur, regions, bp[ilev],
                                                                         tol=tol, mirror=mirror,
                                                                         max_iter=8 if from_balance else 16)
                it += it1
                if not ok and np.all(tau > 0) and from_balance and candidate is None:
                    # the parameter free, the balance's longest segment held (the time in
                    # one region measures the amplitude of this point, not another's)
                    x0, tau, pf, X, Mono, ok, err, it2 = _freed(flows, xs, dur, regions, ilev, bp, p, tol, mirror,
                                                                lambda pp, ilev=ilev: at(pp, ilev), int(np.argmax(dur)))
                    it += it2
                    if ok:
                        flows, _ = at(pf, ilev)
                        bp = np.asarray(hb.hinge_at(pf).breakpoints, float)
                    else:
                        pf = None
                if not ok:
                    coarse = _without_vanishing(flows, xs, dur, tau, regions, ilev, mirror)
                    if coarse is not None:
                        xs, regions, ilev, dur = coarse
                        continue
                    if from_balance or previous_parameter is None:
                        break
                    # the neighbour's orbit carried to this point's parameter in substeps,
                    # or, past a fold of the exact orbits (offset from the balance's), the
                    # parameter free and the duration that varies most along the branch
                    # held; near a fold of the balance (``near_fold``) the latter first
                    hold, targets = _hold(dur, regions, balance_seq, previous_dtau, hinge, previous_neighbour)
                    found = None
                    for how in (("freed", "homotopy") if near_fold else ("homotopy", "freed")):
                        if how == "homotopy":
                            hom = _parameter_homotopy(hb, (xs, dur, regions, ilev), previous_parameter, p, tol,
                                                      mirror)
                            if hom is not None:
                                found = hom[:6] + (None,) + hom[6:]
                        else:
                            x0, tau_f, pf, X, Mono, ok_f, err, it2 = _freed(
                                flows, xs, dur, regions, ilev, bp, p, tol, mirror,
                                lambda pp, ilev=ilev: at(pp, ilev), hold, targets)
                            it += it2
                            if ok_f:
                                found = (at(pf, ilev)[0], X, tau_f, regions, ilev, Mono, pf, err, 0)
                        if found is not None:
                            break
                    if found is None:
                        break
                    flows, X, tau, regions, ilev, Mono, pf_found, err, it2 = found
                    it += it2
                    ok = True
                    pf = pf_found            # None: at the point's parameter (homotopy)
                    if pf is not None:
                        bp = np.asarray(hb.hinge_at(pf).breakpoints, float)
                good, rng, kbad = certify_segments(flows, X, tau, regions, bp, samples=32 if mirror else 64,
                                                   end_tol=10 * tol * float(np.abs(bp).max()))
                if good:
                    if mirror:
                        rng = (min(rng[0], -rng[1]), max(rng[1], -rng[0]))
                        Xf, tauf, regf, levf = full_sequence(X, tau, regions, ilev, R)
                        Monof = Mono @ Mono
                    else:
                        Xf, tauf, regf, levf, Monof = X, tau, regions, ilev, Mono
                    orb = _switching_result(flows, Xf, tauf, regf, levf, Monof, ph, N, err, it, pf, hb, rng,
                                            half=Mono if mirror else None)
                    if mirror:
                        object.__setattr__(orb, "method", "switching (half period, symmetric)")
                    near = abs(orb.theta_peak / hb.theta_peak(u) - 1) <= 1e-2
                    if from_balance:
                        # the balance's own orbit, unless it is not within 1 % of the
                        # balance and the one continued from the neighbour is kept
                        return orb if (near or candidate is None) else candidate
                    if abs(orb.period * w / (2 * np.pi) - 1) <= 5e-3:
                        if near:
                            return orb
                        moved = expected_peak is None or len(expected_peak) < 3 or \
                            expected_peak[2] <= 0.01 * expected_peak[0] or \
                            abs(orb.theta_peak - expected_peak[0]) >= 0.1 * expected_peak[2]
                        if expected_peak is not None and moved and \
                                abs(orb.theta_peak - expected_peak[0]) <= expected_peak[1]:
                            # continued from the neighbour but not within 1 % of the
                            # balance: where the balance is rough this is the branch's
                            # orbit; near a fold it may be the other orbit of this speed,
                            # so the balance's seed is tried too and wins if it is within 1 %
                            candidate = orb
                            if not check_balance:
                                return orb
                    break
                # the orbit of this sequence leaves a region between two switches: add the
                # excursions (theta crossing a gap edge and back, as near grazing of a
                # secondary extremum) to the sequence and solve again
                refined = _refined_sequence(flows, X, tau, regions, ilev, kbad, bp)
                if refined is None:
                    break
                regions, ilev, dur = refined
                xs = X[0]
        if candidate is not None:
            return candidate
        if ok:
            reason = "switching sequence of the harmonic balance not certified (excursions beyond the gap edges)"
        elif np.all(tau > 0):
            # the sequence held (no segment vanished) but Newton failed, with the
            # parameter free too: shooting on the flow from the same seed is the same
            # problem; only a seed relaxed on the flow may help
            reason = f"switching-time Newton: no convergence (return {err:.3g}, parameter free)"
            if callable(flow) and fallbacks:
                flow = flow()
            orb = _relaxed_orbit(hb, u, p, flow, system, tol) if fallbacks else None
            if orb is not None:
                return orb
            return PeriodicOrbit(hb.state0(u, p), 2 * np.pi / w, np.full(N, np.nan + 0j), np.nan,
                                 False, np.nan, (np.nan, np.nan), False, err, it,
                                 reason + "; from the flow-relaxed seed neither", "switching")
        else:
            reason = "a segment of the harmonic-balance switching sequence vanished"
    elif flows is not None:
        reason = "closed-form region flow ill-conditioned"
    if not fallbacks:
        return PeriodicOrbit(hb.state0(u, p), 2 * np.pi / w, np.full(N, np.nan + 0j), np.nan, False,
                             np.nan, (np.nan, np.nan), False, np.inf, 0, reason or "not found", "switching")
    if callable(flow):
        flow = flow()
    orb = _relaxed_orbit(hb, u, p, flow, system, tol) if flows is not None and all(f.ok for f in flows) else None
    if orb is not None:
        return orb
    orb = shoot(hb.model, hinge, U, hb.state0(u, p), 2 * np.pi / w, tol=tol, flow=flow)
    if orb.converged and flows is not None and all(f.ok for f in flows):
        # the found orbit's own switching sequence (certified), a seed for the next point
        sw = _relaxed_orbit(hb, u, p, flow, system, tol, periods=0, start=(orb.state0, orb.period))
        if sw is not None and abs(sw.period / orb.period - 1) <= 1e-6:
            object.__setattr__(sw, "method", "switching (from shooting)")
            return sw
    if reason and not orb.converged:
        object.__setattr__(orb, "reason", f"{reason}; {orb.reason}")
    return orb


def _relaxed_orbit(hb, u, p, flow, system, tol, periods: int = 2, start=None):
    """The switching-time orbit seeded from the exact flow instead of the harmonic
    balance: ``periods`` periods of integration from the harmonic-balance state (or
    from ``start = (x, T)``, e.g. an orbit found by :func:`shoot`) let the modes above
    the H-th harmonic (free oscillations excited at each switch, which the truncated
    balance does not carry) settle; the next period's switch times, regions and state
    at the first switch seed :func:`switching_orbit`. None if that fails."""
    T = 2 * np.pi / hb.omega(u) if start is None else float(start[1])
    x = hb.state0(u, p) if start is None else np.asarray(start[0], float)
    try:
        if periods:
            r = flow.propagate(x, periods * T, states=False)
            if r.status != "completed":
                return None
            x = r.x_end
        r = flow.propagate(x, 1.6 * T, states=False)
    except (RuntimeError, ValueError):
        return None
    sw, reg = r.switch_times, r.regions
    if sw.size < 3:
        return None
    lev = np.minimum(reg[:-1], reg[1:])          # breakpoint crossed at each switch
    up = reg[1:] > reg[:-1]
    # one period: from the first switch to the switch of the same kind nearest T later
    same = np.flatnonzero((lev == lev[0]) & (up == up[0]))[1:]
    if same.size == 0:
        return None
    e = int(same[np.argmin(np.abs(sw[same] - sw[0] - T))])
    if abs(sw[e] - sw[0] - T) > 0.2 * T:
        return None
    dur = np.diff(sw[: e + 1])
    regions = reg[1:e + 1]
    ilev = lev[:e]
    try:
        xs = flow.propagate(x, sw[0], states=False).x_end
    except (RuntimeError, ValueError):
        return None
    A_ref, md = hb.reference_modes(p)
    flows = region_flows(system, known={A_ref.tobytes(): md}, scale=hb.balance_scale)
    bp = np.asarray(system.breakpoints, float)
    x0, tau, _, X, Mono, ok, err, it = switching_orbit(flows, xs, dur, regions, bp[ilev], tol=tol)
    if not ok:
        return None
    for _round in range(3):
        good, rng, kbad = certify_segments(flows, X, tau, regions, bp,
                                           end_tol=10 * tol * float(np.abs(bp).max()))
        if good:
            break
        refined = _refined_sequence(flows, X, tau, regions, ilev, kbad, bp)
        if refined is None:
            return None
        regions, ilev, dur = refined
        x0, tau, _, X, Mono, ok, err, it2 = switching_orbit(flows, X[0], dur, regions, bp[ilev], tol=tol)
        it += it2
        if not ok:
            return None
    if not good:
        return None
    N = system.n_states
    mult = _ordered_multipliers(Mono)
    maxmod = float(np.max(np.abs(mult[1:]))) if N > 1 else 0.0
    return PeriodicOrbit(X[0], float(tau.sum()), mult, maxmod, bool(maxmod < 1.0),
                         float(max(abs(rng[0]), abs(rng[1]))), tuple(rng), True, err, it,
                         "", "switching (flow-seeded)", Mono, None,
                         (X[0].copy(), tau.copy(), np.array(regions), np.array(ilev)))




def balance_sequence(hb, u, p):
    """``(durations, regions)`` of :func:`balance_switches`."""
    _, dur, regions, _ = balance_switches(hb, u, p)
    return dur, regions


def _hold(dur, regions, balance_seq, dtau, hinge, neighbour=None):
    """Which duration a parameter-free solve from a neighbour's orbit holds, and the
    values tried for it: ``(k, [target, ...])``, None meaning its seed value. Where the
    neighbour's switching sequence is the balance's, k is the longest segment outside
    the gap (the region of least hinge stiffness); else the duration that varies most
    along the branch (``dtau``), or the longest. Targets: first the neighbour's
    duration plus the balance's change of it from the neighbour's point to this one
    (``neighbour = (its durations, the balance's durations and regions there)``, same
    sequences: the exact orbit moves as the balance does, also where the branch is
    vertical in the parameter or at a fold), then the seed value, then the balance's
    own duration."""
    reg = np.asarray(regions)
    same = balance_seq is not None and np.array_equal(reg, balance_seq[2])
    if same:
        gap = int(np.argmin(np.abs(np.asarray(hinge.slopes, float))))
        out = np.flatnonzero(reg != gap)
        k = int(out[np.argmax(np.asarray(dur)[out])]) if out.size else int(np.argmax(dur))
    elif dtau is not None and np.asarray(dtau).size == np.asarray(dur).size and np.any(dtau):
        k = int(np.argmax(np.abs(dtau)))
    else:
        k = int(np.argmax(dur))
    targets = []
    if neighbour is not None and same:
        tau_b, dur_bal_b, reg_bal_b = (np.asarray(v) for v in neighbour)
        if np.array_equal(reg_bal_b[:reg.size], reg) and tau_b.size >= reg.size and dur_bal_b.size >= reg.size:
            targets.append(float(tau_b[k] + (balance_seq[1][k] - dur_bal_b[k])))
    targets.append(None)
    if same:
        targets.append(float(balance_seq[1][k]))
    return k, targets


def _freed(flows, xs, dur, regions, ilev, bp, p, tol, mirror, at, hold, targets=(None,)):
    """:func:`switching_orbit` with the parameter free and segment ``hold``'s duration
    held at each of ``targets`` in turn (None: its seed value) until one converges,
    from the seed (xs, dur);
    not converged if the parameter moved by more than 0.5 % (then it is not the exact
    counterpart of the point), or, held at the seed value, if the seed itself solved the
    equations at another parameter (the seed's own orbit again, which nothing ties to
    this point)."""
    its = 0
    for tgt in targets:
        x0, tau, pf, X, Mono, ok, err, it = switching_orbit(flows, xs, dur, regions, bp[ilev], tol=tol, max_iter=12,
                                                            parameter=(float(p), at, hold, tgt), mirror=mirror)
        its += it
        if ok and abs(pf - p) > 0.005 * max(abs(p), 1e-12):
            ok = False
        if ok and tgt is None and np.max(np.abs(tau - dur)) <= 1e-7 * float(np.sum(dur)) and \
                abs(pf - p) > 1e-6 * max(abs(p), 1e-12):
            ok = False       # the seed's own orbit found again: nothing ties it to this point
        if ok:
            break
    return x0, tau, pf, X, Mono, ok, err, its


def _solve_sequence(flows, xs, dur, regions, ilev, bp, tol, mirror, max_iter=16, rounds=4):
    """:func:`switching_orbit` at a fixed parameter with the switching sequence adapted:
    a vanishing excursion removed (:func:`_without_vanishing`), one that appears added
    (:func:`_refined_sequence`), until :func:`certify_segments` proves the sequence.
    Returns ``(X, durations, regions, levels, product of transitions, return error,
    iterations)`` or None."""
    its = 0
    for _ in range(rounds):
        x0, tau, _, X, Mono, ok, err, it = switching_orbit(flows, xs, dur, regions, bp[ilev], tol=tol,
                                                           mirror=mirror, max_iter=max_iter)
        its += it
        if not ok:
            coarse = _without_vanishing(flows, xs, dur, tau, regions, ilev, mirror)
            if coarse is None:
                return None
            xs, regions, ilev, dur = coarse
            continue
        good, _, kbad = certify_segments(flows, X, tau, regions, bp, samples=32 if mirror else 64,
                                         end_tol=10 * tol * float(np.abs(bp).max()))
        if good:
            return X, tau, regions, ilev, Mono, err, its
        refined = _refined_sequence(flows, X, tau, regions, ilev, kbad, bp)
        if refined is None:
            return None
        regions, ilev, dur = refined
        xs = X[0]
    return None


def _parameter_homotopy(hb, seq, p_from, p_to, tol, mirror, substeps=(4, 12)):
    """The switching-time orbit ``seq`` = (state at the first switch, durations,
    regions, levels) of the balance's parameter ``p_from`` (scaled) carried to ``p_to``
    in equal substeps (4, then 12 if that fails), each seeded by the previous one's
    orbit extrapolated along the secant of the last two, the switching sequence adapted
    on the way (:func:`_solve_sequence`): a local continuation of the exact orbit where
    a single Newton solve from the neighbour fails (the durations depend strongly and
    nonlinearly on the parameter where an excursion grows or vanishes). Returns
    ``(flows, X, durations, regions, levels, product of transitions, return error,
    iterations)`` at ``p_to`` or None."""
    its = 0
    for n in substeps:
        xs, dur, reg, lev = (np.asarray(v) for v in seq)
        xs, dur = xs.astype(float), dur.astype(float)
        last = None
        for j in range(1, n + 1):
            pp = p_from + (p_to - p_from) * j / n
            h = hb.hinge_at(pp)
            flows = region_flows(piecewise_system(hb.model, hb.speed_at(pp), h), scale=hb.balance_scale)
            if not all(f.ok for f in flows):
                return None
            x_seed, d_seed = xs, dur
            if last is not None and np.array_equal(last[2], reg) and last[1].size == dur.size:
                x_seed, d_seed = 2 * xs - last[0], 2 * dur - last[1]
                if np.any(d_seed <= 0):
                    x_seed, d_seed = xs, dur
            res = _solve_sequence(flows, x_seed, d_seed, reg, lev, np.asarray(h.breakpoints, float), tol, mirror)
            if res is None:
                break
            X, tau, reg2, lev2, Mono, err, it = res
            its += it
            last = (xs, dur, reg) if np.array_equal(reg2, reg) else None
            xs, dur, reg, lev = X[0], tau, reg2, lev2
        else:
            return flows, X, tau, reg, lev, Mono, err, its
    return None


def _without_vanishing(flows, xs, seed_dur, tau, regions, ilev, mirror: bool = False,
                       shrink: float = 0.5, short: float = 0.05):
    """The switching sequence with its vanishing excursion removed: a segment k whose
    neighbours (cyclically; across the half period, the mirrored first segment, with
    ``mirror``) lie in the same region beyond the same breakpoint (theta crossing a gap
    edge and back: a secondary extremum), shorter than ``short`` of the period in the
    seed ``seed_dur``, which Newton shrank below ``shrink`` of its seed length (``tau``:
    the last iterate) -- the excursion has disappeared (grazing of the secondary
    extremum). Segments k-1, k, k+1 become one with the seed's total duration; the
    sequence is first rotated (the start moved to a later switch, the seed state ``xs``
    advanced on ``flows``) so that k is not at either end. Returns ``(state at the
    first switch, regions, levels, durations)`` or None."""
    d0, tau = np.asarray(seed_dur, float), np.asarray(tau, float)
    reg, lev = np.asarray(regions, int), np.asarray(ilev, int)
    m = reg.size
    if m < 3:
        return None
    R = len(flows)
    T = float(d0.sum())
    x = np.asarray(xs, float)

    def nb(k):          # (region, level) of segment k, cyclic (mirrored beyond the half)
        j, flip = k % m, (k // m) % 2 == 1 and mirror
        return (R - 1 - reg[j], R - 2 - lev[j]) if flip else (reg[j], lev[j])
    cand = [k for k in range(m)
            if nb(k - 1)[0] == nb(k + 1)[0] and nb(k)[1] == nb(k + 1)[1] and d0[k] < short * T and
            tau[k] < shrink * d0[k]]
    if not cand:
        return None
    k = min(cand, key=lambda j: tau[j] / d0[j])
    # rotate so that the excursion sits at index 1
    shift = (k - 1) % m
    for _ in range(shift):
        x = flows[reg[0]].advance(x, d0[0])
        r0, l0 = nb(m)
        reg, lev = np.append(reg[1:], r0), np.append(lev[1:], l0)
        d0, tau = np.append(d0[1:], d0[0]), np.append(tau[1:], tau[0])
    keep = np.r_[0:1, 3:m]
    dur = d0[keep].copy()
    dur[0] = d0[0] + d0[1] + d0[2]
    return x, reg[keep], lev[keep], dur


def _switching_result(flows, X, tau, regions, ilev, Mono, ph, N, err, it, pf, hb, rng, half=None):
    """The PeriodicOrbit of a certified switching-time solution, with state0 at the
    harmonic-balance phase zero: (2 pi - phi_0) / omega after the first switch in
    harmonic-balance time, in proportion on the exact orbit. ``half``: the half-period
    product of a mirror-symmetric orbit (Mono is its square): the multipliers are the
    squares of its eigenvalues, which are kept as ``half_multipliers``."""
    T = float(tau.sum())
    t_star = (2 * np.pi - ph[0]) / (2 * np.pi) * T
    starts = np.concatenate([[0.0], np.cumsum(tau)[:-1]])
    j = int(np.clip(np.searchsorted(starts, t_star, side="right") - 1, 0, tau.size - 1))
    fl = flows[regions[j]]
    x_star = fl.advance(X[j], t_star - starts[j])
    Pa = np.eye(N)
    for i in range(j):
        Pa = flows[regions[i]].transition(tau[i]) @ Pa
    Pa = fl.transition(t_star - starts[j]) @ Pa
    # the monodromy from state0: Pa M Pa^-1 (similar: same multipliers)
    Mono0 = Pa @ np.linalg.solve(Pa.T, Mono.T).T
    nu = None if half is None else np.linalg.eigvals(half)
    mult = _ordered_multipliers(Mono0, None if nu is None else nu * nu)
    maxmod = float(np.max(np.abs(mult[1:]))) if N > 1 else 0.0
    return PeriodicOrbit(x_star, T, mult, maxmod, bool(maxmod < 1.0),
                         float(max(abs(rng[0]), abs(rng[1]))), tuple(rng), True, err,
                         it, "", "switching", Mono0,
                         None if pf is None else hb.parameter_value(pf),
                         (X[0].copy(), tau.copy(), np.array(regions), np.array(ilev)), nu)


def _refined_sequence(flows, X, tau, regions, ilev, kbad, bp):
    """The switching sequence with segment ``kbad``'s excursions beyond its region
    added (:func:`_excursions`), or None if none is found."""
    r = regions[kbad]
    exc = _excursions(flows[r], flows[r].weights(X[kbad]), tau[kbad],
                      bp[r - 1] if r > 0 else None, bp[r] if r < bp.size else None)
    if not exc:
        return None
    new_reg, new_lev, new_dur = [], [], []
    for k in range(regions.size):
        if k != kbad:
            new_reg.append(regions[k]), new_lev.append(ilev[k]), new_dur.append(tau[k])
            continue
        t_prev, lev_prev = 0.0, ilev[k]
        for t1, t2, side in exc:
            ib = r if side > 0 else r - 1
            new_reg += [r, r + side]
            new_lev += [lev_prev, ib]
            new_dur += [t1 - t_prev, t2 - t1]
            t_prev, lev_prev = t2, ib
        new_reg.append(r), new_lev.append(lev_prev), new_dur.append(tau[k] - t_prev)
    return np.array(new_reg), np.array(new_lev), np.array(new_dur)


