"""Describing-function LCO prediction (Bae, Inman & Lee 2004, item 7; Tang, Dowell &
Virgin 1998): an LCO of amplitude A (theta = A sin omega t) exists where the linear model
with the hinge stiffness K_eq(A) is neutrally stable, so every flutter crossing of
A0(U) + K_eq(A) B C over the speed range, for every A, is a point (A, U, omega) of an LCO
family (hump modes included: every crossing, destabilizing or restabilizing).

Stability (the equivalent-linear argument): at fixed speed, an amplitude increase
changes the hinge stiffness by K_eq'(A) dA and the real part of the critical root by
(d Re lambda / dK) K_eq'(A) dA; the LCO is stable when that is negative (a larger orbit
is damped, a smaller one grows). d lambda / dK = (w^H B C v) / (w^H v) from the left and
right eigenvectors (first-order eigenvalue perturbation).

Valid for odd laws (no mean motion). For an asymmetric or preloaded law, use harmonic
balance with the mean term and H = 1, which is the dual-input describing-function method.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np
import scipy.linalg as sla


@dataclass(frozen=True, eq=False)
class DescribingFunctionFamily:
    """One LCO family of the describing function: arrays over amplitude ``amplitude``
    (rad), ``stiffness`` K_eq (N m/rad), ``speed`` (m/s), ``frequency_hz``, ``stable``
    (bool), ``dlambda_dK`` (d Re lambda / dK, 1/s per N m/rad), the crossing
    ``direction`` with speed ("destabilizing"/"restabilizing") and the root-locus
    ``mode`` label of its first point."""

    id: int
    amplitude: np.ndarray
    stiffness: np.ndarray
    speed: np.ndarray
    frequency_hz: np.ndarray
    stable: np.ndarray
    dlambda_dK: np.ndarray
    direction: Tuple[str, ...]
    mode: str

    def __len__(self):
        return self.amplitude.size

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz

    def special_points(self, freeplay: float) -> list:
        """Grazing (the first point at the gap edge ``freeplay`` rad) and the folds in speed."""
        s, f, a = self.speed, self.frequency_hz, self.amplitude
        out = []
        if a[0] <= freeplay * (1 + 1e-6):
            out.append({"type": "grazing", "speed": float(s[0]), "frequency_hz": float(f[0]),
                        "theta_peak": float(a[0])})
        for i in range(1, len(s) - 1):
            if (s[i] - s[i - 1]) * (s[i + 1] - s[i]) < 0:
                out.append({"type": "fold", "speed": float(s[i]), "frequency_hz": float(f[i]),
                            "theta_peak": float(a[i])})
        return out

    def section(self, branch_id: int, freeplay: float, amplitude_max: float = 20.0) -> dict:
        """The family as a results.json branch (method "describing_function", one
        harmonic; docs/contract.md); a single point is a completed family only at the
        amplitude limit ``amplitude_max`` theta / delta."""
        pts = [{"speed": float(self.speed[i]), "frequency_hz": float(self.frequency_hz[i]),
                "period": 1.0 / float(self.frequency_hz[i]),
                "theta_peak": float(self.amplitude[i]), "theta1": float(self.amplitude[i]),
                "stable": bool(self.stable[i]), "max_floquet_modulus": None}
               for i in range(len(self))]
        whole = len(self) > 1 or self.amplitude[-1] >= 0.999 * amplitude_max * freeplay
        status = "completed" if whole else "stopped: a single describing-function point"
        return {"id": branch_id, "family": f"DF {self.id}: {self.mode}",
                "method": "describing_function", "harmonics": 1, "status": status,
                "points": pts, "special_points": self.special_points(freeplay)}


@dataclass(frozen=True, eq=False)
class DescribingFunctionResult:
    """All describing-function families of one hinge law over a speed range; ``freeplay``
    delta (rad) for the plots (amplitudes / delta)."""

    families: Tuple[DescribingFunctionFamily, ...]
    freeplay: float
    speeds: np.ndarray

    def plot(self, ax=None):
        """theta / delta against speed, stable solid, unstable dashed."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        for fam in self.families:
            y = fam.amplitude / self.freeplay
            ax.plot(fam.speed, y, ":", label=f"DF {fam.id}")
        ax.set_xlabel("speed (m/s)")
        ax.set_ylabel("theta / delta")
        return ax


def amplitude_for_stiffness(hinge, stiffness: float, amplitude_max: float) -> float:
    """A (rad) with K_eq(A) = stiffness, for an increasing K_eq between delta and
    ``amplitude_max`` (rad)."""
    from scipy.optimize import brentq
    delta = float(hinge.breakpoints[-1])
    f = lambda A: float(hinge.describing_function(A)) - stiffness
    lo, hi = delta * (1 + 1e-12), amplitude_max
    if f(lo) >= 0:
        return lo
    if f(hi) <= 0:
        return hi
    return brentq(f, lo, hi, xtol=1e-14 * delta, rtol=1e-13)


def eigen_sensitivity(model, speed: float, stiffness: float, eigenvalue: complex):
    """(lambda, d lambda / dK) for the root of A0(U) + K B C nearest ``eigenvalue``."""
    A = model.state_matrix(speed, stiffness)
    lam, W, V = sla.eig(A, left=True, right=True)
    i = int(np.argmin(np.abs(lam - eigenvalue)))
    v, w = V[:, i], W[:, i]
    dl = (w.conj() @ np.asarray(model.B)) * (np.asarray(model.C) @ v) / (w.conj() @ v)
    return lam[i], dl


def describing_function_branches(model, hinge, speeds: Sequence[float],
                                 amplitude_max: float = 20.0, count: int = 100,
                                 tol: float = 1e-3, match_tol: float = 0.05,
                                 max_refine: int = 6, crossings=None) -> DescribingFunctionResult:
    """Describing-function LCO families of ``model`` with the odd hinge law ``hinge``
    (``describing_function(A)``, ``breakpoints`` +-delta) over the speed grid ``speeds``
    (m/s), for amplitudes from delta to ``amplitude_max`` x delta.

    The families are the neutral-stability curves of A0(U) + K B C for K between the
    in-gap stiffness and K_eq(amplitude_max delta), sampled on ``count`` stiffnesses
    (uniform in K) and mapped to amplitudes by K = K_eq(A). Crossings at each K come
    from ``crossings(model, K, speeds, tol)`` (default the root locus,
    :func:`lco_continuation.flutter.flutter_crossings`) and are linked between
    neighbouring stiffnesses by their nearest (speed, frequency) with the same
    direction (relative distance at most ``match_tol``); where a crossing has no
    partner, the stiffness interval is bisected up to ``max_refine`` times, so a family
    ends only where its crossing really appears or disappears (a hump mode's fold).
    Crossings above the tabulated reduced frequencies (``outside_table``: the rational
    aerodynamics is extrapolated there) are left out: a family ends where it leaves the
    table."""
    if crossings is None:
        from ..flutter import flutter_crossings as crossings
    delta = _symmetric_gap(hinge)
    speeds = np.asarray(speeds, float)
    uspan = max(float(speeds[-1] - speeds[0]), 1e-9)
    Amax = amplitude_max * delta
    K_lo = float(hinge.describing_function(delta * (1 + 1e-9)))
    K_hi = float(hinge.describing_function(Amax))
    cache = {}

    def at(K):
        if K not in cache:
            cache[K] = [c for c in crossings(model, float(K), speeds, tol)
                        if c.kind == "flutter" and not getattr(c, "outside_table", False)]
        return cache[K]

    def link(c0, c1):
        return _link(c0, c1, uspan, match_tol)

    Ks = _stiffness_grid(np.linspace(K_lo, K_hi, count), at, link, max_refine)
    fams = _linked_families(Ks, at, link, model, hinge, Amax)
    return DescribingFunctionResult(tuple(_as_families(fams)), delta, speeds)


def _symmetric_gap(hinge) -> float:
    """delta of an odd hinge law with a symmetric gap (breakpoints -delta, +delta);
    ValueError for any other law."""
    bp = np.asarray(hinge.breakpoints, float)
    if bp.size != 2 or not np.isclose(bp[0], -bp[1]) or not np.allclose(
            hinge(np.array([-2 * bp[1], -bp[1] / 2])), -hinge(np.array([2 * bp[1], bp[1] / 2]))):
        raise ValueError("the single-input describing function needs an odd law with a "
                         "symmetric gap; use harmonic balance (H = 1 with the mean term: "
                         "the dual-input describing function) for an asymmetric law")
    return float(bp[1])


def _link(c0, c1, uspan: float, match_tol: float):
    """Assignment of crossings c0 -> c1 by their nearest (speed over ``uspan``, frequency
    over the largest) with the same direction, at most ``match_tol`` apart; returns
    (pairs, unmatched in c0, unmatched in c1)."""
    from scipy.optimize import linear_sum_assignment
    if not c0 or not c1:
        return [], set(range(len(c0))), set(range(len(c1)))
    fscale = max([c.frequency_hz for c in c0 + c1] + [1.0])
    cost = np.full((len(c0), len(c1)), 1e6)
    for i, a in enumerate(c0):
        for j, b in enumerate(c1):
            if a.direction == b.direction:
                cost[i, j] = abs(a.speed - b.speed) / uspan + abs(a.frequency_hz - b.frequency_hz) / fscale
    ri, ci = linear_sum_assignment(cost)
    pairs = [(i, j) for i, j in zip(ri, ci) if cost[i, j] <= match_tol]
    return pairs, set(range(len(c0))) - {i for i, _ in pairs}, set(range(len(c1))) - {j for _, j in pairs}


def _stiffness_grid(grid, at, link, max_refine: int) -> list:
    """The stiffnesses ``grid``, each interval bisected (up to ``max_refine`` times)
    where a crossing at one end has no partner at the other."""
    grid = list(grid)
    out = [grid[0]]
    for K1 in grid[1:]:
        stack = [(out[-1], K1, 0)]
        while stack:
            a, b, depth = stack.pop()
            _, u0, u1 = link(at(a), at(b))
            if (u0 or u1) and depth < max_refine:
                m = 0.5 * (a + b)
                stack.append((m, b, depth + 1))
                stack.append((a, m, depth + 1))
            else:
                out.append(b)
    return out


def _linked_families(Ks, at, link, model, hinge, Amax: float) -> list:
    """The crossings at the stiffnesses ``Ks`` linked into families (dicts of lists):
    a linked crossing continues its family, an unmatched one starts a family, a family
    whose crossing has no partner at the next stiffness ends."""
    fams_open, fams_done = {}, []
    prev = None
    for K in Ks:
        cr = at(K)
        A = amplitude_for_stiffness(hinge, K, Amax)
        h = 1e-7 * A
        slope = (float(hinge.describing_function(A + h)) - float(hinge.describing_function(A - h))) / (2 * h)
        new_open = {}
        if prev is None:
            pairs, u1 = [], set(range(len(cr)))
        else:
            pairs, _, u1 = link(at(prev), cr)
        for i, jj in pairs:
            fam = fams_open.pop(i)
            _append(fam, cr[jj], model, K, slope, A)
            new_open[jj] = fam
        fams_done.extend(fams_open.values())
        for jj in u1:
            fam = {"A": [], "K": [], "speed": [], "f": [], "stable": [], "dl": [],
                   "direction": [], "mode": cr[jj].mode}
            _append(fam, cr[jj], model, K, slope, A)
            new_open[jj] = fam
        fams_open = new_open
        prev = K
    return fams_done + list(fams_open.values())


def _as_families(fams) -> list:
    """The families as :class:`DescribingFunctionFamily`, numbered in order of their
    first amplitude and speed."""
    out = []
    for fam in sorted(fams, key=lambda f: (f["A"][0], f["speed"][0])):
        out.append(DescribingFunctionFamily(
            len(out) + 1, np.array(fam["A"]), np.array(fam["K"]), np.array(fam["speed"]),
            np.array(fam["f"]), np.array(fam["stable"], bool), np.array(fam["dl"]),
            tuple(fam["direction"]), fam["mode"]))
    return out


def _append(fam, c, model, K, dK, A):
    _, dl = eigen_sensitivity(model, c.speed, float(K), c.eigenvalue)
    fam["A"].append(float(A))
    fam["K"].append(float(K))
    fam["speed"].append(float(c.speed))
    fam["f"].append(float(c.frequency_hz))
    fam["dl"].append(float(dl.real))
    fam["stable"].append(bool(dl.real * dK < 0))
    fam["direction"].append(c.direction)


def tang_rule(model, hinge, speeds, stiffnesses: Optional[Sequence[float]] = None, tol: float = 1e-3,
              crossings=None, refine: bool = True):
    """Tang, Dowell & Virgin (1998): the lowest LCO speed is the lowest linear flutter
    speed over hinge stiffnesses between the in-gap a K_theta and K_theta. Returns
    ``(speed, stiffness, frequency_hz)`` of the lowest destabilizing crossing (within
    the tabulated reduced frequencies) on the ``stiffnesses`` grid (default 120 values,
    dense at the low end) or None; with
    ``refine``, the minimum over stiffness is then located by bounded Brent iterations
    between the grid neighbours of the best value (speeds located to ``tol`` m/s)."""
    from scipy.optimize import minimize_scalar
    if crossings is None:
        from ..flutter import flutter_crossings as crossings
    lo = min(hinge.slopes)
    hi = max(hinge.slopes)
    if stiffnesses is None:
        x = np.linspace(0.0, 1.0, 120) ** 2
        stiffnesses = lo + (hi - lo) * x
    K = np.asarray(stiffnesses, float)
    speeds = np.asarray(speeds, float)

    def lowest(k):
        best = None
        for c in crossings(model, float(k), speeds, tol):
            if c.kind == "flutter" and c.destabilizing and not getattr(c, "outside_table", False) \
                    and (best is None or c.speed < best[0]):
                best = (float(c.speed), float(k), float(c.frequency_hz))
        return best

    vals = [lowest(k) for k in K]
    found = [j for j, v in enumerate(vals) if v is not None]
    if not found:
        return None
    j = min(found, key=lambda i: vals[i][0])
    best = vals[j]
    if refine and K.size > 2:
        a, b = K[max(j - 1, 0)], K[min(j + 1, K.size - 1)]
        res = minimize_scalar(lambda k: (lowest(k) or (np.inf,))[0], bounds=(a, b), method="bounded",
                              options={"xatol": 1e-10 * max(abs(b), 1e-300)})
        r = lowest(res.x)
        if r is not None and r[0] < best[0]:
            best = r
    return best
