"""The state-space model checked against the tabulated aerodynamics: at every speed of
the root locus, every eigenvalue against the p-k solution on the tabulated GAF
(:mod:`lco_continuation.flutter.pk`) of the same mode.

At each grid speed the root locus's eigenvalues on the upper half plane are paired with
the p-k roots converged there (one per structural mode whose reduced frequency lies in
the table) by the assignment (Hungarian) minimizing |lambda - s| / |s|. A disagreement
is a pair whose real parts have opposite signs, or an unstable eigenvalue of the model
with no p-k root to compare (its mode outside the table there, a real eigenvalue or an
aerodynamic lag root): the tabulated aerodynamics does not show that instability.
Runs of disagreeing grid speeds are the windows; each end is moved to the located
crossing (root locus or p-k) of the modes involved in the adjacent grid interval. Each
window carries the largest reduced frequency of its modes' root-locus branches over its
grid speeds: above the box grid's resolved k (aero ``resolution.resolved_k``) the table
itself is not to be trusted there (:func:`window_text`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
from scipy.optimize import linear_sum_assignment

from .sweep import flag_runs

#: the kinds of disagreement, as results.json names them
MODEL_ONLY = "unstable_in_model_only"       # model unstable, p-k on the table stable
UNCHECKED = "unstable_outside_table"        # model unstable, no p-k root to compare
TABLE_ONLY = "unstable_on_table_only"       # p-k unstable, model stable


@dataclass(frozen=True)
class ValidityWindow:
    """Speeds ``start``-``stop`` (m/s) where the model and the table disagree in the
    way ``kind`` names, for the root-locus branches ``modes`` (their origin labels);
    ``reduced_frequency`` the largest k = |Im lambda| b_ref / U of those branches at the
    window's grid speeds."""

    start: float
    stop: float
    kind: str
    modes: Tuple[str, ...]
    reduced_frequency: Optional[float] = None

    def as_dict(self) -> dict:
        return {"start": self.start, "stop": self.stop, "kind": self.kind, "modes": list(self.modes),
                "reduced_frequency": self.reduced_frequency}


def table_limits(results: dict) -> Tuple[Optional[float], Optional[int]]:
    """(the box grid's resolved k, the fictitious-mass mode's number) from a run's
    results.json sections ``aero.resolution`` and ``modes``; None where absent."""
    def section(name):
        v = results.get(name)
        return v if isinstance(v, dict) else {}
    resolved = (section("aero").get("resolution") or {}).get("resolved_k")
    return resolved, section("modes").get("fm_spoiled_mode")


def window_text(window: dict, resolved_k: Optional[float] = None,
                spoiled_mode: Optional[int] = None) -> str:
    """One line for a results.json validity window: its speeds, modes and kind, and why
    the table may be the one in error there: the window's reduced frequency above the box
    grid's ``resolved_k``, or its mode the fictitious-mass one (``spoiled_mode``, not a
    physical mode)."""
    why = []
    k = window.get("reduced_frequency")
    if k is not None and resolved_k is not None and k > resolved_k:
        why.append(f"at k up to {k:.3g}, above the k <= {resolved_k:.3g} the box grid resolves: "
                   f"the table is not resolved there")
    if spoiled_mode is not None and f"mode {int(spoiled_mode)}" in window["modes"]:
        why.append(f"mode {int(spoiled_mode)} is the fictitious-mass mode, not a physical one")
    return (f"{window['start']:.2f}-{window['stop']:.2f} m/s, {', '.join(window['modes'])}: "
            f"{window['kind'].replace('_', ' ')} (the state-space model against p-k on the table"
            + "".join(f"; {w}" for w in why) + ")")


@dataclass(frozen=True, eq=False)
class ValidityCheck:
    """``windows`` (:class:`ValidityWindow`, by speed), ``compared`` (nU,) pairs compared
    at each speed, ``max_damping_difference`` the largest |g_model - g_pk| of a pair
    (g = 2 Re / |Im|; p-k's damping is exact only at g = 0, so this is large for heavily
    damped roots: on the reference wing, cases/bae2004_wing_freeplay.yaml, the largest is
    0.20, the first bending root's at 300 m/s, g = -1.49 vs -1.29; the signs, which the
    windows compare, are what p-k gets right)."""

    windows: Tuple[ValidityWindow, ...]
    compared: np.ndarray
    max_damping_difference: float

    def invalid_speeds(self) -> Tuple[Tuple[float, float], ...]:
        """The windows where the model is unstable and the table does not say so."""
        return tuple((w.start, w.stop) for w in self.windows if w.kind != TABLE_ONLY)

    def section(self) -> dict:
        """results.json ``flutter.validity``."""
        return {"windows": [w.as_dict() for w in self.windows],
                "invalid_speeds": [list(w) for w in self.invalid_speeds()],
                "pairs_compared": int(np.sum(self.compared)),
                "max_damping_difference": self.max_damping_difference,
                "method": "every root-locus eigenvalue against the p-k root of the same mode on "
                          "the tabulated GAF, at every speed"}


def _damping(z) -> float:
    return 2.0 * z.real / abs(z.imag)


def _classify(lam, labels, roots):
    """Disagreements at one speed: {kind: set of branch labels}, pairs compared, the
    largest damping difference. ``lam`` (N,) root-locus eigenvalues, ``roots`` (m,)
    converged p-k roots (upper half plane)."""
    found = {MODEL_ONLY: set(), UNCHECKED: set(), TABLE_ONLY: set()}
    up = np.flatnonzero(lam.imag > 0)
    paired = set()
    dg = 0.0
    if roots.size and up.size:
        cost = np.abs(lam[up][:, None] - roots[None]) / np.abs(roots)[None]
        rows, cols = linear_sum_assignment(cost)
        for r, c in zip(rows, cols):
            j, s = up[r], roots[c]
            paired.add(j)
            dg = max(dg, abs(_damping(lam[j]) - _damping(s)))
            if lam[j].real > 0 >= s.real:
                found[MODEL_ONLY].add(labels[j])
            elif s.real > 0 >= lam[j].real:
                found[TABLE_ONLY].add(labels[j])
    for j in np.flatnonzero((lam.real > 0) & (lam.imag >= 0)):
        if j not in paired:
            found[UNCHECKED].add(labels[j])
    return found, len(paired), dg


def _edges(U, i, j, crossings) -> Tuple[float, float]:
    """Window ends of the grid run i..j moved to the crossings in the adjacent intervals."""
    a = U[i] if i == 0 else max([c for c in crossings if U[i - 1] <= c <= U[i]], default=U[i])
    b = U[j] if j == U.size - 1 else min([c for c in crossings if U[j] <= c <= U[j + 1]], default=U[j])
    return float(a), float(b)


def _windows(U, flags, crossings_of):
    """Runs of speeds flagged for one kind: (start, stop, modes, grid indices)."""
    out = []
    for i, j in flag_runs(flags):
        modes = tuple(sorted(set().union(*flags[i:j + 1])))
        out.append((*_edges(U, i, j, crossings_of(modes)), modes, slice(i, j + 1)))
    return out


def check_validity(rl, pk) -> ValidityCheck:
    """Compare root locus ``rl`` (:class:`~lco_continuation.flutter.RootLocus`) with the
    p-k solution ``pk`` (:class:`~lco_continuation.flutter.PKResult`) on the same speeds
    (module docstring)."""
    U = rl.speeds
    if pk.speeds.shape != U.shape or np.any(pk.speeds != U):
        raise ValueError("the root locus and the p-k solution must share their speeds")
    labels = tuple(lb.rstrip("*") for lb in rl.labels)
    per_speed, compared, dg = [], np.zeros(U.size, int), 0.0
    for i in range(U.size):
        found, compared[i], d = _classify(rl.eigenvalues[i], labels, pk.s[pk.valid[:, i], i])
        per_speed.append(found)
        dg = max(dg, d)

    def crossings_of(modes):
        return ([c.speed for c in rl.crossings if labels[c.branch] in modes]
                + [c.speed for c in pk.crossings if c.origin in modes])
    kr = rl.reduced_frequency

    def k_of(modes, rows):
        cols = [j for j, lb in enumerate(labels) if lb in modes]
        return float(np.max(kr[rows][:, cols])) if cols else None
    windows = []
    for kind in (MODEL_ONLY, UNCHECKED, TABLE_ONLY):
        flags = [f[kind] for f in per_speed]
        windows += [ValidityWindow(a, b, kind, m, k_of(m, rows))
                    for a, b, m, rows in _windows(U, flags, crossings_of)]
    windows.sort(key=lambda w: (w.start, w.kind))
    return ValidityCheck(windows=tuple(windows), compared=compared, max_damping_difference=float(dg))
