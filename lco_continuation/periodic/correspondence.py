"""The exact orbits that correspond to the points of an approximate branch (the
harmonic balance's): both branches are curves in the plane (parameter, theta_peak),
matched in order along them, and each approximate point reads its orbit from the exact
branch where the match puts it.

The match is a monotone alignment of the two point sequences (dynamic time warping with
free ends on the exact branch, either orientation: Sakoe & Chiba, IEEE Trans. ASSP 26,
1978): the sum over the approximate points of their distances to their matched exact
points is least over all matches that keep the order of both. Where a branch has several
sheets at one parameter value (folds close together), the order along the curve tells
them apart where a nearest-point rule cannot. An exact branch that is a closed loop (an
isola traced round) is cut where the approximate branch starts and matched over one lap,
so that an approximate isola that starts elsewhere on the loop keeps its order too.

At its matched place each point's orbit is solved by Newton at the point's own parameter
from an interval of the exact branch that brackets it (same sheet, same switching
sequence). Where none does, the exact sheet turns before the approximate point reaches
that parameter (the two branches' folds differ by the approximation's error): the point
reads the exact orbit nearest to it along the branch, solved on the hyperplane normal to
the branch through that place (or, where that Newton fails, the branch's own point at
the nearer end of the interval), at its own parameter value, and says so. A point
nearer to an end of the exact branch than to any of its folds, or whose nearest exact
orbit is more than the tolerance away from it, has no orbit on this branch: it may lie
on another branch of the family (``OrbitAt.beyond_end``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..continuation import ContinuationOptions, correct
from .certificate import certify_orbit
from .floquet import Floquet, floquet
from .switching import SwitchingOrbit


@dataclass(frozen=True, eq=False)
class OrbitAt:
    """The exact orbit of a branch for one point of an approximate branch (``orbit``,
    its ``floquet`` record and theta's range), or None with the ``reason`` there is
    none. ``projected``: the orbit lies on the exact branch next to the point at its own
    parameter value (``orbit.value``), the point's value being beyond the exact sheet's
    fold; ``reason`` then says which. ``bounded``: no orbit because a fold or the
    branch's end bounds it; ``beyond_end``: the branch's end does, or the branch's
    orbit nearest to the point is another orbit (the point may lie on another branch).
    ``distance``: the point's distance from its match in the normalised plane of
    :func:`align`."""

    orbit: Optional[SwitchingOrbit]
    floquet: Optional[Floquet]
    theta_range: Tuple[float, float]
    reason: str = ""
    bounded: bool = False
    projected: bool = False
    distance: float = float("inf")
    beyond_end: bool = False


def _unbounded(branch, value: float, distance: float = float("inf")) -> OrbitAt:
    """No orbit of ``branch`` at ``value``: bounded by its nearest fold or end (:func:`why_not`)."""
    reason, end = why_not(branch, value), _end_nearer(branch, value)
    return OrbitAt(None, None, (np.nan, np.nan), reason, True, False, distance, end)


def align(points, curve) -> Tuple[np.ndarray, float]:
    """Monotone match of ``points`` (n, 2) to the polyline ``curve`` (m, 2): indices
    i_0 <= i_1 <= ... (or >= for the reversed orientation) into ``curve`` minimising the
    sum of the Euclidean distances |points_j - curve_{i_j}|, and that sum."""
    P, E = np.asarray(points, float), np.asarray(curve, float)
    C = np.hypot(P[:, None, 0] - E[None, :, 0], P[:, None, 1] - E[None, :, 1])
    best = None
    for reverse in (False, True):
        Cr = C[:, ::-1] if reverse else C
        idx, cost = _monotone_path(Cr)
        if best is None or cost < best[1]:
            best = (E.shape[0] - 1 - idx if reverse else idx, cost)
    return best


def _monotone_path(C) -> Tuple[np.ndarray, float]:
    """Non-decreasing column per row minimising the summed cost C[j, i_j]: D_j = C_j +
    running minimum of D_{j-1}, then back-tracked."""
    n, _ = C.shape
    D = np.empty_like(C)
    D[0] = C[0]
    for j in range(1, n):
        D[j] = C[j] + np.minimum.accumulate(D[j - 1])
    idx = np.empty(n, int)
    idx[-1] = int(np.argmin(D[-1]))
    for j in range(n - 1, 0, -1):
        idx[j - 1] = int(np.argmin(D[j - 1, :idx[j] + 1]))
    return idx, float(D[-1, idx[-1]])


def orbits_along(branch, values, peaks, periods, value_scale: float, peak_scale: float,
                 tol: float = 0.1, window: int = 2) -> List[OrbitAt]:
    """The exact orbit of ``branch`` (periodic.branch.ExactBranch) for each point
    (``values``, ``peaks`` rad, ``periods`` s) of an approximate branch, in that
    branch's order: matched by :func:`align` in the plane (value / ``value_scale``,
    theta_peak / ``peak_scale``), then solved within ``window`` intervals of the match
    (module docstring; intervals much shorter than the branch's usual one do not count
    towards the window). ``tol``: largest relative difference in theta_peak and period
    between a point and its orbit."""
    values, peaks, periods = (np.atleast_1d(np.asarray(a, float)) for a in (values, peaks, periods))
    if len(branch) < 2:
        return [_unbounded(branch, v) for v in values]
    P = np.column_stack([values / value_scale, peaks / peak_scale])
    E = np.column_stack([branch.value / value_scale, branch.theta_peak / peak_scale])
    out = []
    for j, (i, k) in enumerate(matches(P, E, branch.closed_loop, window)):
        out.append(_at_match(branch, i, k, P[j], values[j], peaks[j], periods[j], E, tol))
    return out


def matches(points, curve, closed: bool = False, window: int = 2) -> List[Tuple[int, np.ndarray]]:
    """Per point of ``points`` (n, 2) its match on the polyline ``curve`` (m, 2) by
    :func:`align` and the curve's intervals within ``window`` significant ones of it:
    ``[(i, k), ...]`` (interval k joins points k and k + 1). A ``closed`` curve (a loop
    traced round) is matched over one lap from a cut of it (:func:`_loop_match`): the
    approximate branch, an isola started elsewhere, passes the curve's first point; the
    laps' junction (the curve's last point to its first) is no interval, and a window
    reaches across it."""
    m = len(curve)
    if closed:
        doubled, match = np.vstack([curve, curve]), _loop_match(points, curve)
    else:
        doubled, match = curve, align(points, curve)[0]
    significant = _significant_intervals(doubled)
    if closed:
        significant[m - 1] = False                  # the junction: a window reaches across it
    out = []
    for i in match:
        lo, hi = _window(significant, int(i), window)
        k = np.arange(lo, hi)
        if closed:
            k = k[k != m - 1] % m                   # the junction is no interval
        out.append((int(i) % m, k))
    return out


def _loop_match(points, curve, cuts: int = 8) -> np.ndarray:
    """The match of ``points`` on the closed ``curve`` as indices into the curve
    traversed twice, spanning one lap at most (each exact orbit matched on one sheet
    only): the loop cut before each of the ``cuts`` places along it nearest to the first
    point (local minima of the distance, one per sheet that passes it), each cut curve
    matched by :func:`align`, the least summed distance kept."""
    d = np.hypot(*(curve - points[0]).T)
    local = np.flatnonzero((d <= np.roll(d, 1)) & (d <= np.roll(d, -1)))
    best = None
    for s in local[np.argsort(d[local], kind="stable")][:cuts]:
        idx, cost = align(points, np.roll(curve, -s, axis=0))
        if best is None or cost < best[1]:
            best = (idx + s, cost)
    return best[0]


def _significant_intervals(E, fraction: float = 0.1) -> np.ndarray:
    """Which intervals of the polyline ``E`` (parameter, theta_peak) count towards a
    match's window: all but those shorter than ``fraction`` of the median interval
    inside a run along which the parameter keeps its direction. Those are the clusters
    of short steps an exact branch takes at a switching-sequence change (1e-4 of its
    usual step), which do not move the branch; short steps through a fold count, so a
    window never reaches across a fold to the other sheet."""
    d = np.diff(E, axis=0)
    L = np.hypot(*d.T)
    scale = np.median(L)
    dv = np.where(np.abs(d[:, 0]) > 1e-9 * scale, np.sign(d[:, 0]), 0.0)
    before, after = np.r_[0.0, dv[:-1]], np.r_[dv[1:], 0.0]
    turns = (dv * before < 0) | (dv * after < 0) | (before * after < 0)
    return (L >= fraction * scale) | turns


def _window(significant, i: int, window: int) -> Tuple[int, int]:
    """The points ``lo`` to ``hi`` within ``window`` significant intervals of point ``i``
    on each side (the short intervals between them included)."""
    lo = hi = i
    for _ in range(window):
        while lo > 0:
            lo -= 1
            if significant[lo]:
                break
        while hi < len(significant):
            hi += 1
            if significant[hi - 1]:
                break
    return lo, hi


def _at_match(branch, i, k, point, value, peak, period, E, tol) -> OrbitAt:
    """The orbit for one point matched to the exact branch's point ``i``, from the
    branch's intervals ``k`` (interval k: points k and k + 1)."""
    distance = float(np.hypot(*(E[i] - point)))
    k = k[branch.piece[k] == branch.piece[k + 1]]
    v = branch.value
    brk = k[(v[k] - value) * (v[k + 1] - value) <= 0]
    if brk.size:
        at = _bracketed(branch, brk, E, point, value, peak, period, tol)
        if at.orbit is not None:
            return replace(at, distance=distance)
    if not k.size or _end_nearer(branch, value):
        # beyond an end of the branch (not a fold of it): the point may lie on another
        # branch of the family, no orbit of this one is its own (unless it is the end's)
        at = _at_end(branch, value, peak, period, tol)
        return replace(at, distance=distance) if at is not None else _unbounded(branch, value, distance)
    at = _projected(branch, k, E, point, value, peak, period, tol)
    return replace(at, projected=at.orbit is not None, distance=distance)


def _at_end(branch, value, peak, period, tol, rtol: float = 1e-7) -> Optional[OrbitAt]:
    """The orbit at an end of ``branch`` if the point's ``value`` is that end's (within
    ``rtol``) and the orbit within ``tol`` of its theta_peak and period, else None."""
    for e in (0, len(branch) - 1):
        if abs(branch.value[e] - value) <= rtol * max(abs(value), 1e-300) and \
                not _off(branch.theta_peak[e], branch.orbits[e].period, peak, period, tol, value):
            return OrbitAt(branch.orbits[e], branch.floquet[e],
                           (float(branch.theta_min[e]), float(branch.theta_max[e])))
    return None


def _bracketed(branch, brk, E, point, value, peak, period, tol) -> OrbitAt:
    """Newton at ``value`` from the bracketing interval nearest to ``point``."""
    v = branch.value
    w = np.clip((value - v[brk]) / np.where(v[brk + 1] != v[brk], v[brk + 1] - v[brk], 1.0), 0.0, 1.0)
    place = E[brk] + w[:, None] * (E[brk + 1] - E[brk])
    j = int(np.argmin(np.hypot(*(place - point).T)))
    i, wi = int(brk[j]), float(w[j])
    a, b = branch.orbits[i], branch.orbits[i + 1]
    g_peak = (1 - wi) * branch.theta_peak[i] + wi * branch.theta_peak[i + 1]
    g_per = (1 - wi) * a.period + wi * b.period
    off = _off(g_peak, g_per, peak, period, tol, value)
    if off:
        return _rejected(branch, value, off)
    dpk = abs(branch.theta_peak[i + 1] - branch.theta_peak[i])
    for wg in _guess_weights(wi):
        sol = branch.problems[branch.piece[i]].solve((1 - wg) * a.x0 + wg * b.x0,
                                                     (1 - wg) * a.durations + wg * b.durations, value)
        at = _checked(sol, g_peak, dpk)
        if at is not None:
            return at
    near = nearest_special(branch, value, types=None)
    where = f"; the nearest special point: {near.type} at {near.value:.6g}" if near is not None else ""
    return OrbitAt(None, None, (np.nan, np.nan),
                   f"Newton at {value:.6g} from the exact branch's points {i}-{i + 1}, which bracket it, "
                   f"did not converge to their orbit{where}")


def _guess_weights(w: float) -> Tuple[float, ...]:
    """Interpolation weights of Newton's start inside an interval at the fraction ``w``
    of its parameter: linear, then as the square root from either end. Beside a grazing
    point (a piece's first or last orbit, whose excursion has zero length) the
    excursion's duration and the state grow as the square root of the parameter's
    distance from it (di Bernardo et al., Piecewise-smooth Dynamical Systems, 2008, sec.
    7.4), where a linear start can miss the orbit."""
    return tuple(dict.fromkeys((w, float(np.sqrt(w)), float(1.0 - np.sqrt(1.0 - w)))))


def _projected(branch, k, E, point, value, peak, period, tol) -> OrbitAt:
    """The orbit on ``branch`` nearest to ``point`` among the intervals ``k``: Newton on
    the hyperplane normal to the interval's chord (scaled unknowns) through the point's
    foot on it (``value``: the point's parameter)."""
    d = E[k + 1] - E[k]
    w = np.clip(np.einsum("ij,ij->i", point - E[k], d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300),
                0.0, 1.0)
    foot = E[k] + w[:, None] * d
    j = int(np.argmin(np.hypot(*(foot - point).T)))
    i, wi = int(k[j]), float(w[j])
    if (i == 0 and wi == 0.0) or (i + 1 == len(branch) - 1 and wi == 1.0):
        return _unbounded(branch, value)            # beyond an end
    a, b = branch.orbits[i], branch.orbits[i + 1]
    problem = branch.problems[branch.piece[i]]
    za = np.append(*problem.pack(a.x0, a.durations, a.value))
    zb = np.append(*problem.pack(b.x0, b.durations, b.value))
    z = (1 - wi) * za + wi * zb
    g_peak = (1 - wi) * branch.theta_peak[i] + wi * branch.theta_peak[i + 1]
    off = _off(g_peak, (1 - wi) * a.period + wi * b.period, peak, period, tol, problem.unpack(z[:-1], z[-1])[2])
    if off:
        return _rejected(branch, value, off)
    opts = ContinuationOptions(newton_tol=1e-9, step_tol=1e-12, newton_max_iter=30)
    sol = None
    if np.any(zb != za):
        u, p, ok, res, _ = correct(problem.continuation_problem(), z[:-1], z[-1], opts, constraint=zb - za)
        sol = problem.orbit(u, p, res) if ok else None
    if sol is not None and not np.all(sol.durations > 0):
        sol = None
    at = _checked(sol, g_peak, abs(branch.theta_peak[i + 1] - branch.theta_peak[i]))
    if at is None:
        # Newton on the hyperplane failed: the nearer end of the interval, itself an
        # orbit of the branch, within one step of the foot
        k_end = i if wi <= 0.5 else i + 1
        sol = branch.orbits[k_end]
        at = OrbitAt(sol, branch.floquet[k_end], (float(branch.theta_min[k_end]), float(branch.theta_max[k_end])))
    fold = nearest_special(branch, sol.value)
    where = f"the exact fold at {fold.value:.6g}" if fold is not None else "the exact branch's turn"
    return OrbitAt(at.orbit, at.floquet, at.theta_range,
                   f"the point lies beyond {where}; its orbit is the exact one nearest to it along the "
                   f"branch, at {sol.value:.6g}")


def _rejected(branch, value: float, off: str) -> OrbitAt:
    """No orbit: the nearest orbit of ``branch`` is ``off`` the point, and the fold or
    end that bounds the branch there (:func:`_unbounded`) says why; the point may lie
    on another branch (``beyond_end``)."""
    at = _unbounded(branch, value)
    return replace(at, reason=f"{off}; {at.reason}", beyond_end=True)


def _off(g_peak, g_per, peak, period, tol, value) -> str:
    dist = max(abs(g_peak / peak - 1), abs(g_per / period - 1))
    if dist > tol:
        return (f"the exact orbit at {value:.6g} is {dist:.1%} off the balance's theta_peak or period "
                f"(more than {tol:.0%})")
    return ""


def _checked(sol, g_peak, dpk) -> Optional[OrbitAt]:
    """``sol`` as an :class:`OrbitAt` if it is certified and continues the interval's
    theta_peak (within twice the interval's change, or 0.1 %), else None."""
    if sol is None:
        return None
    ok, rng, _ = certify_orbit(sol)
    pk = max(abs(rng[0]), abs(rng[1]))
    if ok and abs(pk - g_peak) <= 2 * dpk + 1e-3 * pk:
        return OrbitAt(sol, floquet(sol.product, sol.sequence.mirror), rng)
    return None


def nearest_special(branch, value: float, types: Optional[Sequence[str]] = ("fold",)):
    """The special point of ``branch`` of one of ``types`` (None: of any type) nearest
    to ``value``, or None."""
    sps = [s for s in branch.special_points if types is None or s.type in types]
    return min(sps, key=lambda s: abs(s.value - value)) if sps else None


def _end_nearer(branch, value: float) -> bool:
    """An end of ``branch`` lies nearer to ``value`` than any of its folds (or it has no
    points). A closed loop has no ends (both lie on its own chords): a fold of it bounds
    a point beside it."""
    if not len(branch):
        return True
    fold = nearest_special(branch, value)
    if fold is not None and branch.closed_loop:
        return False
    v_end = min((branch.value[0], branch.value[-1]), key=lambda v: abs(v - value))
    return fold is None or abs(fold.value - value) > abs(v_end - value)


def why_not(branch, value: float) -> str:
    """Why ``branch`` has no orbit at ``value``: the fold or the end that bounds it (or
    how it ended where it has no points)."""
    lo_end, hi_end = branch.ends
    if not len(branch):
        return "the exact branch has no points (" + "; ".join(
            f"{end.name.lower()}: {msg}" for end, msg in dict.fromkeys((lo_end, hi_end))) + ")"
    fold = nearest_special(branch, value)
    ends = [(branch.value[0], lo_end), (branch.value[-1], hi_end)]
    v_end, (end, msg) = min(ends, key=lambda e: abs(e[0] - value))
    if not _end_nearer(branch, value):
        return (f"beyond the fold of the exact orbits at {fold.value:.6g} (the harmonic balance's "
                f"point lies at {value:.6g})")
    return f"beyond the end of the exact branch at {v_end:.6g} ({end.name.lower()}: {msg})"
