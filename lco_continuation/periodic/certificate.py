"""The certificate of a switching-time orbit: proof that each segment between two
switches stays in its region, the extremes of theta over the orbit, and the margin by
which secondary extrema keep inside their regions (zero at grazing).

theta on a segment is a sum of exponentials (periodic/flows.py), so its samples with a
bound of its curvature between them decide whether it leaves the region between
samples; the extremes are refined by Newton iterations on theta' = 0.
"""
from __future__ import annotations

import numpy as np

from .crossings import level_crossing


def certify_segments(flows, X, durations, regions, breakpoints, samples: int = 64,
                     max_depth: int = 14, end_tol: float = 0.0):
    """Proof that each segment of a switching-time orbit stays in its region.

    On segment k the distances of theta to the region's breakpoints, d(t) >= 0, are
    sampled with their derivatives (``samples`` per period of the orbit, at least 8 per
    segment and 8 per cycle of the fastest mode contributing to theta'). On a sample interval [t_a, t_b], |theta''| <= K_ab = sum_j |w_j lam_j^2|
    max(e^{Re lam_j t_a}, e^{Re lam_j t_b}) (theta = theta_eq + Re sum w_j e^{lam_j t},
    :class:`RegionFlow`; the bound of each interval, so fast decaying modes excited at a
    switch count only where they are alive), hence d(t_a + s) >= d(t_a) + d'(t_a) s -
    K_ab s^2 / 2 from either end: the interval is inside when both concave bounds are
    positive up to its midpoint (a segment end on a breakpoint must leave or enter it
    transversally). Intervals that fail are bisected up to ``max_depth`` times;
    ``end_tol`` (rad) is how far from its breakpoint a segment may end (the switching
    residual). Returns ``(certified, (theta_min, theta_max), k)`` with the extremes of
    theta over the orbit (:func:`_segment_extreme`) and the first segment not certified
    (None if all are)."""
    bp = np.asarray(breakpoints, float)
    T = float(np.sum(durations))
    samples_k = []
    for k, r in enumerate(regions):
        fl = flows[r]
        sampled = _segment_samples(fl, X[k], float(durations[k]), T, samples)
        _, w, t, th, dth = sampled
        lo = bp[r - 1] if r > 0 else None
        hi = bp[r] if r < bp.size else None
        for b, sg in ((lo, 1.0), (hi, -1.0)):
            if b is None:
                continue
            if not _inside(fl, w, t, sg * (th - b), sg * dth, b, sg, max_depth, end_tol):
                return False, (np.nan, np.nan), k
        samples_k.append(sampled)
    return True, _extremes(samples_k), None


def _segment_samples(fl, x, tau: float, T: float, samples: int):
    """``(fl, w, t, theta, theta')`` on a segment of duration ``tau`` (s) from the state
    ``x`` in the region flow ``fl``: ``samples`` per period ``T`` of the orbit, at least 8
    per segment and 8 per cycle of the fastest mode that contributes to theta' (a switch
    excites the high modes: ripples near the peak)."""
    w = fl.weights(x)
    wl = np.abs(w * fl.lam)
    sig = wl >= 1e-4 * wl.max() if wl.size and wl.max() > 0 else np.zeros(wl.size, bool)
    fmax = float(np.abs(fl.lam.imag[sig]).max()) / (2 * np.pi) if sig.any() else 0.0
    n = int(min(4096, max(8, np.ceil(samples * tau / T), np.ceil(8 * tau * fmax))))
    t = np.linspace(0.0, tau, n + 1)
    th, dth, _ = fl.theta(w, t)
    return fl, w, t, th, dth


def _extremes(samples_k) -> tuple:
    """(theta_min, theta_max) over the segments' samples (:func:`_segment_samples`),
    refined on the segments whose extreme samples are within 5 % of the range of the
    orbit's extreme samples (the others cannot hold the extreme)."""
    smin = np.array([v[3].min() for v in samples_k])
    smax = np.array([v[3].max() for v in samples_k])
    span = float(smax.max() - smin.min())
    lo_best = min(_segment_extreme(*samples_k[k], False) for k in np.flatnonzero(smin <= smin.min() + 0.05 * span))
    hi_best = max(_segment_extreme(*samples_k[k], True) for k in np.flatnonzero(smax >= smax.max() - 0.05 * span))
    return lo_best, hi_best


def theta_range(orbit) -> tuple:
    """(theta_min, theta_max) over a switching-time orbit's whole period, its extremes
    refined as :func:`certify_orbit` refines them, without the proof that its segments
    stay in their regions (for orbits that cannot have one: at a grazing point a crossing
    is tangential). A segment of negative duration (a vanishing excursion's, at the
    corrector's tolerance) counts as zero."""
    seq, rs = orbit.sequence, orbit.regions
    T = float(np.sum(orbit.durations))
    return _whole_period(_extremes([_segment_samples(rs.flows[r], orbit.X[k], max(float(orbit.durations[k]), 0.0),
                                                     T, _per_period(seq)) for k, r in enumerate(seq.regions)]), seq)


def certify_orbit(orbit):
    """:func:`certify_segments` of a switching-time orbit (periodic/switching.py
    SwitchingOrbit: its sequence, states at the switches, durations and region flows),
    with its breakpoints' end tolerance (1e-8 of the largest) and, for a half-period
    (mirror) orbit, theta's range over the whole period: ``(certified, (theta_min,
    theta_max), first segment not certified)``."""
    seq, rs = orbit.sequence, orbit.regions
    bp = rs.breakpoints
    good, rng, kbad = certify_segments(rs.flows, orbit.X, orbit.durations, np.array(seq.regions), bp,
                                       samples=_per_period(seq), end_tol=1e-8 * float(np.abs(bp).max()))
    return good, (_whole_period(rng, seq) if good else tuple(rng)), kbad


def _per_period(sequence) -> int:
    """Samples per period of an orbit of ``sequence`` (per half period for a mirror one)."""
    return 32 if sequence.mirror else 64


def _whole_period(rng, sequence) -> tuple:
    """theta's (min, max) over the whole period from ``rng`` over the orbit's segments
    (for a mirror sequence its half period: the other half is mirrored, -theta)."""
    lo, hi = rng
    return (min(lo, -hi), max(hi, -lo)) if sequence.mirror else (lo, hi)


def _segment_extreme(fl, w, t, th, dth, is_max: bool, keep: int = 3) -> float:
    """The largest (``is_max``) or smallest theta on a segment from its samples: the
    end samples and, of the sample intervals where theta' changes sign the right way,
    the ``keep`` with the most extreme samples, each refined by Newton iterations on
    theta' = 0 safeguarded by the shrinking bracket (all at once; a ripple of the high
    modes may put the extreme sample on a neighbouring local extremum)."""
    sg = 1.0 if is_max else -1.0
    y, dy = sg * th, sg * dth
    best = float(max(y[0], y[-1]))
    idx = np.flatnonzero((dy[:-1] > 0) & (dy[1:] < 0))
    if idx.size == 0:
        return sg * float(max(best, y.max()))
    idx = idx[np.argsort(-np.maximum(y[idx], y[idx + 1]))[:keep]]
    best = max(best, float(np.max(y[idx])), float(np.max(y[idx + 1])))
    # theta is stationary at the root: a location error dt changes it by theta'' dt^2 / 2
    x = _stationary(fl, w, t[idx].copy(), t[idx + 1].copy(), sg, iterations=12,
                    tol=1e-9 * max(float(t[-1]), 1e-300))
    return sg * max(best, float(np.max(sg * fl.theta(w, x, order=0)[0])))


def excursions(fl, w, tau, lo, hi, n: int = 4000):
    """Sub-intervals of a segment [0, tau] where theta leaves [lo, hi] (sampled at n
    points, crossings located on the closed form by crossings.level_crossing):
    ``[(t_out, t_back, side)]``, side -1 below lo, +1 above hi; an excursion still out at
    tau is not returned (the segment ends on the breakpoint)."""
    t = np.linspace(0.0, tau, n + 1)
    th = fl.theta(w, t, order=0)[0]
    out = []
    for b, side in ((lo, -1), (hi, 1)):
        if b is None:
            continue
        dist = side * (th - b)                 # > 0 outside
        dist[0] = dist[-1] = -abs(dist[0]) - 1e-300
        s_ = dist > 0
        ups = np.flatnonzero(~s_[:-1] & s_[1:])
        downs = np.flatnonzero(s_[:-1] & ~s_[1:])
        for a in ups:
            c = downs[downs >= a]
            if c.size == 0:
                continue
            c = c[0]
            t1 = level_crossing(fl, w, b, float(t[a]), float(t[a + 1]))
            t2 = level_crossing(fl, w, b, float(t[c]), float(t[c + 1]))
            if t1 is not None and t2 is not None and 0 < t1 < t2 < tau:
                out.append((t1, t2, side))
    return sorted(out)


def _inside(fl, w, t, d, dd, b, sg, depth, end_tol):
    """Are the distances d(t) (>= 0 wanted, 0 only at a segment end, within
    ``end_tol``) positive between the samples t? (Concave bounds with the interval's
    curvature bound from both ends of each interval, all intervals at once; the
    undecided ones are bisected.)"""
    tol = 64 * np.finfo(float).eps * (abs(b) + float(np.abs(w).sum()) + abs(fl.theta_eq))
    end_tol = max(end_tol, tol)
    if d[0] < -end_tol or d[-1] < -end_tol or (d.size > 2 and np.any(d[1:-1] <= tol)):
        return False
    a2 = np.abs(w) * np.abs(fl.lam) ** 2
    rl = fl.lam.real
    ta, tb, da, db, pa, pb = t[:-1], t[1:], d[:-1], d[1:], dd[:-1], dd[1:]
    for _ in range(depth + 1):
        half = 0.5 * (tb - ta)
        # |theta''| on [ta, tb]: each mode's |w lam^2| e^{Re lam t} at its larger end
        K = np.exp(np.minimum(np.where(rl > 0, tb[:, None], ta[:, None]) * rl[None, :], 700.0)) @ a2
        qa = da + pa * half - 0.5 * K * half * half
        qb = db - pb * half - 0.5 * K * half * half
        open_ = ~((qa > 0) & (qb > 0))
        if not open_.any():
            return True
        ta, tb, da, db, pa, pb, half = (x[open_] for x in (ta, tb, da, db, pa, pb, half))
        tm = ta + half
        thm, dthm, _ = fl.theta(w, tm)
        dm, pm = sg * (thm - b), sg * dthm
        if np.any(dm <= tol):
            return False
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
        pa, pb = np.concatenate([pa, pm]), np.concatenate([pm, pb])
    return False


def segment_times(fl, w, tau: float, period: float, samples: int = 64) -> np.ndarray:
    """Sample times on a segment: ``samples`` per ``period``, at least 8 per segment and
    8 per cycle of the fastest mode that contributes to theta' (a switch excites the
    structure's high modes: ripples near the extrema)."""
    wl = np.abs(w * fl.lam)
    sig = wl >= 1e-4 * wl.max() if wl.size and wl.max() > 0 else np.zeros(wl.size, bool)
    fmax = float(np.abs(fl.lam.imag[sig]).max()) / (2 * np.pi) if sig.any() else 0.0
    n = int(min(4096, max(8, np.ceil(samples * tau / period), np.ceil(8 * tau * fmax))))
    return np.linspace(0.0, tau, n + 1)


def _stationary(fl, w, lo, hi, sg: float, iterations: int = 30, tol=None):
    """Times in the brackets (lo, hi) (arrays) where sg theta' goes from + to -:
    Newton on theta' = 0 safeguarded by the shrinking bracket, to ``tol`` (s; default
    1e-13 of the latest bracket end: theta is stationary there, so a time error dt moves
    it by theta'' dt^2 / 2, far below round-off); each bracket iterates until its own
    step (or its bracket) is below ``tol``."""
    lo, hi = np.array(lo, float), np.array(hi, float)
    _, dlo, _ = fl.theta(w, lo)
    _, dhi, _ = fl.theta(w, hi)
    dlo, dhi = sg * dlo, sg * dhi
    x = lo - dlo * (hi - lo) / np.where(dhi != dlo, dhi - dlo, 1.0)
    tol = 1e-13 * max(float(np.max(hi)), 1e-300) if tol is None else tol
    act = np.arange(x.size)
    for _ in range(iterations):
        xa, la, ha = x[act], lo[act], hi[act]
        _, d1, d2 = fl.theta(w, xa)
        d1, d2 = sg * d1, sg * d2
        left = d1 > 0
        la, ha = np.where(left, xa, la), np.where(left, ha, xa)
        mid = 0.5 * (la + ha)
        nz = d2 != 0
        xn = np.where(nz, xa - d1 / np.where(nz, d2, 1.0), mid)
        bad = ~np.isfinite(xn) | (xn <= la) | (xn >= ha)
        xn[bad] = mid[bad]
        flat = d1 == 0
        done = (np.abs(xn - xa) <= tol) | (ha - la <= tol) | flat
        xn[flat] = xa[flat]
        x[act], lo[act], hi[act] = xn, la, ha
        act = act[~done]
        if act.size == 0:
            break
    return x


def interior_margin(flows, X, durations, sequence, breakpoints, samples: int = 64):
    """How far the interior extrema of theta keep inside their segments' regions: the
    smallest distance (rad) from an interior local maximum to the region's upper
    breakpoint or from an interior local minimum to its lower one, over the segments of
    ``sequence`` (periodic/sequence.py). It passes through zero where an excursion beyond
    a breakpoint appears (grazing) and is negative beyond. Returns ``(margin, k, t,
    side)``: the segment, the time after its start and the side (+1 upper, -1 lower) of
    the smallest; ``(inf, None, None, 0)`` if no segment has an interior extremum facing a
    breakpoint."""
    bp = np.asarray(breakpoints, float)
    period = float(np.sum(durations))
    best = (np.inf, None, None, 0)
    for k in range(sequence.m):
        fl = flows[sequence.regions[k]]
        tau = float(durations[k])
        if not tau > 0:
            continue
        w = fl.weights(X[k])
        # |theta''| <= sum_j |w_j lam_j^2| max(1, e^(Re lam_j tau)) on the segment
        curvature = float(np.abs(w * fl.lam ** 2) @ np.maximum(1.0, np.exp(fl.lam.real * tau)))
        t, th_t, dth = _lobes_resolved(fl, w, segment_times(fl, w, tau, period, samples), curvature)
        lo, hi = sequence.region_bounds(k, bp)
        for b, sg in ((hi, 1.0), (lo, -1.0)):
            if b is None:
                continue
            d = sg * dth
            idx = np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0))
            if idx.size == 0:
                continue
            tol = 1e-13 * max(float(t[idx[-1] + 1]), 1e-300)
            idx = _candidates(idx, sg * (b - th_t), d, np.diff(t), curvature, best[0])
            if idx.size == 0:
                continue
            ts = _stationary(fl, w, t[idx], t[idx + 1], sg, tol=tol)
            th = fl.theta(w, ts, order=0)[0]
            gaps = sg * (b - th)
            j = int(np.argmin(gaps))
            if gaps[j] < best[0]:
                best = (float(gaps[j]), k, float(ts[j]), int(sg))
    return best


def _lobes_resolved(fl, w, t, curvature: float, depth: int = 10):
    """The samples ``t`` with midpoints added (up to ``depth`` times) in every interval
    where theta' keeps one sign at both ends but could change it twice in between: with
    |theta''| <= ``curvature``, |theta'| stays above zero on [t_a, t_b] unless
    |theta'_a| + |theta'_b| < curvature (t_b - t_a). (A switch into a region where theta'
    is small starts the segment with such a lobe of a fast mode: a pair of extrema inside
    one sample interval.) Returns (t, theta, theta') at the samples."""
    th, d, _ = fl.theta(w, t)
    for _ in range(depth):
        h = np.diff(t)
        hidden = (d[:-1] * d[1:] > 0) & (np.abs(d[:-1]) + np.abs(d[1:]) < curvature * h)
        if not hidden.any():
            break
        mid = t[:-1][hidden] + 0.5 * h[hidden]
        thm, dm, _ = fl.theta(w, mid)
        order = np.argsort(np.concatenate([t, mid]), kind="stable")
        t = np.concatenate([t, mid])[order]
        th, d = np.concatenate([th, thm])[order], np.concatenate([d, dm])[order]
    return t, th, d


def _candidates(idx, gap, slope, dt, curvature: float, best: float) -> np.ndarray:
    """The brackets ``idx`` (sample intervals where the slope towards the breakpoint goes
    from + to -) whose extremum may come nearer the breakpoint than ``best`` and than
    every other bracket's sampled extremum. By Taylor's theorem from either end, with
    ``curvature`` a bound of |theta''| on the segment, the extremum exceeds an end's value
    by at most that end's slope times the interval plus curvature x interval^2 / 2; and a
    sampled end is no nearer than its bracket's extremum. A bracket whose bound stays
    farther than the nearest sampled end, or than ``best``, cannot hold the margin."""
    if idx.size <= 1:
        return idx
    h = dt[idx]
    lower = np.maximum(gap[idx] - slope[idx] * h, gap[idx + 1] + slope[idx + 1] * h) - 0.5 * curvature * h * h
    nearest = float(np.min(np.minimum(gap[idx], gap[idx + 1])))
    return idx[lower <= min(nearest, best)]


def excursion_times(fl, w, tau: float, level: float, side: int, t_near: float):
    """The times (t_out, t_back) around ``t_near`` on a segment [0, tau] between which theta
    is beyond ``level`` on ``side`` (+1 above, -1 below), by bracketing outwards from
    t_near and crossings.level_crossing on the closed form; None if theta is not beyond
    the level at t_near."""
    def f(t):
        return side * (fl.theta(w, [t], order=0)[0][0] - level)
    if not f(t_near) > 0:
        return None
    out = []
    for end in (0.0, tau):
        a, b = t_near, t_near
        step = 1e-3 * tau
        while True:
            b = a + (step if end > t_near else -step)
            b = min(max(b, 0.0), tau)
            if f(b) <= 0:
                break
            if b == end:
                return None
            a, step = b, 2 * step
        r = level_crossing(fl, w, level, min(a, b), max(a, b))
        if r is None:
            return None
        out.append(r)
    return out[0], out[1]
