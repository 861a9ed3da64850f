"""The lowest LCO speed of a model with a free-play hinge, three independent ways:

- per branch, IPOPT minimising the speed subject to the harmonic-balance equations,
  seeded at the branch's lowest located fold or its slowest point
  (:func:`~.optimize.lowest_lco_speed_on_branch`),
  bounded to the branch's side of the speed windows where the model is not valid (a
  branch of exact orbits alone: its lowest point, a located fold or a bound);
- the continuation: the lowest located fold, and the lowest point of any branch;
- Tang, Dowell & Virgin (1998)'s rule on the linear model
  (:func:`~lco_continuation.nonlinear.describing.tang_rule`).

:func:`lowest_lco_speed` returns them in one :class:`LowestSpeed`, with the reasons
the figures may not be the answer (IPOPT failing where the continuation goes lower, a
branch ending at a window where the model is not valid).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from ..nonlinear.describing import tang_rule
from .optimize import lowest_lco_speed_on_branch
from .problem import SPEED

METHOD = ("optimisation: min U subject to the harmonic-balance equations (IPOPT, "
          "hb/optimize.py); continuation_fold: the lowest located fold; tang_rule: lowest "
          "linear flutter speed over hinge stiffnesses between the in-gap and the full one")


@dataclass(frozen=True)
class LowestSpeed:
    """The lowest LCO speed (m/s) by each method: ``optimisation`` the best converged
    IPOPT result (dict of :meth:`~.optimize.LowestSpeedResult.summary` plus ``branch``),
    ``per_branch`` every branch's, ``continuation_fold`` (speed, branch id) of the lowest
    fold, ``continuation_lowest_point``, ``tang_rule`` (speed, stiffness, frequency_hz),
    ``describing_function_lowest``; ``note`` why IPOPT's figure is not the lowest,
    ``invalid_window_warning`` why the lowest speed is not determined (branches ending
    at a window where the model is not valid), or None."""

    optimisation: Optional[dict]
    per_branch: Tuple[dict, ...]
    continuation_fold: Optional[Tuple[float, int]]
    continuation_lowest_point: Optional[float]
    tang_rule: Optional[Tuple[float, float, float]]
    describing_function_lowest: Optional[float]
    note: Optional[str] = None
    invalid_window_warning: Optional[str] = None

    def section(self) -> dict:
        """The ``lowest_lco_speed`` record of ``branches_summary.json``."""
        fold, tang = self.continuation_fold, self.tang_rule
        out = {
            "optimisation": self.optimisation,
            "note": self.note,
            "per_branch": [dict(d) for d in self.per_branch],
            "continuation_fold": None if fold is None else {"speed": fold[0], "branch": fold[1]},
            "continuation_lowest_point": self.continuation_lowest_point,
            "tang_rule": None if tang is None else {"speed": tang[0], "stiffness": tang[1],
                                                    "frequency_hz": tang[2]},
            "describing_function_lowest": self.describing_function_lowest,
            "method": METHOD,
        }
        if self.invalid_window_warning is not None:
            out["artefact_warning"] = self.invalid_window_warning
        return out

    def message(self) -> Optional[str]:
        """One line with the three figures (None without a converged optimisation)."""
        best = self.optimisation
        if best is None:
            return None
        how = "IPOPT" if best.get("method", "optimisation") == "optimisation" else "lowest exact orbit"
        msg = f"lowest LCO speed: {how} {best['speed']:.6g} m/s (branch {best['branch']})"
        if best["active_bound"] == "speed_range":
            msg += (f" (branch {best['branch']} at the bound of the speeds where the model is "
                    "valid: its LCOs continue below it)")
        if self.continuation_fold is not None:
            msg += f", fold {self.continuation_fold[0]:.6g} m/s (branch {self.continuation_fold[1]})"
        if self.tang_rule is not None:
            msg += f", Tang's rule {self.tang_rule[0]:.6g} m/s"
        return msg


def _valid_bounds(branch, speeds, invalid_speeds) -> Tuple[float, float]:
    """The speed range on the branch's side of the windows where the model is not valid."""
    lo = max([speeds[0]] + [w[1] for w in invalid_speeds if w[1] <= branch.speed.min() * (1 + 1e-9)])
    hi = min([speeds[-1]] + [w[0] for w in invalid_speeds if w[0] >= branch.speed.max() * (1 - 1e-9)])
    return lo, hi


def _continuation_folds(branch) -> list:
    """The speeds of the folds the branch's own continuation located: the balance's on a
    balance branch (IPOPT solves the balance; the exact orbits' folds beside them are
    reported apart), the exact orbits' on an exact branch."""
    return _folds(branch, "exact" if branch.method == "exact" else "harmonic_balance")


def _folds(branch, source: str) -> list:
    """The speeds of the branch's folds located by ``source`` (harmonic_balance or exact)."""
    return [sp["speed"] for sp in branch.special_points
            if sp["type"] == "fold" and sp.get("source", "harmonic_balance") == source]


def _on_branch(model, hinge, branch, bounds, amplitude_max) -> dict:
    """IPOPT on one branch, against the continuation's fold (where IPOPT ends on one, no
    bound active) or the branch's lowest point."""
    d = {"branch": branch.id}
    d.update(lowest_lco_speed_on_branch(model, hinge, branch, bounds, amplitude_max).summary())
    folds = _continuation_folds(branch)
    exact = _folds(branch, "exact")
    d["continuation_fold"] = min(folds) if folds else None
    d["exact_fold"] = min(exact) if exact else None
    d["continuation_lowest_point"] = float(np.min(branch.speed))
    ref = d["continuation_fold"] if d["active_bound"] is None and folds else d["continuation_lowest_point"]
    d["relative_difference"] = (d["speed"] / ref - 1.0) if d["success"] and \
        d["active_bound"] != "speed_range" else None
    return d


def _per_branch(model, hinge, branches, speeds, invalid_speeds, amplitude_max, executor) -> list:
    """Per branch, :func:`_on_branch` (harmonic balance) or :func:`_on_exact_branch`: a
    dict, or with ``executor`` a future of one for the harmonic-balance branches
    (submitted in order of decreasing harmonics, the costliest first)."""
    out = [None] * len(branches)
    order = sorted(range(len(branches)), key=lambda i: -(branches[i].harmonics or 0))
    for i in order:
        b = branches[i]
        bounds = _valid_bounds(b, speeds, invalid_speeds)
        if b.method != "harmonic_balance":
            out[i] = _on_exact_branch(b, bounds)
        elif executor is None:
            out[i] = _on_branch(model, hinge, b, bounds, amplitude_max)
        else:
            out[i] = executor.submit(_on_branch, model, hinge, b, bounds, amplitude_max)
    return out


def _on_exact_branch(branch, bounds) -> dict:
    """A branch of exact orbits (``branches.method: exact``): its lowest point, a fold
    where it is the branch's located fold, else bounded by the speeds (or a window's
    edge) or where the branch ends."""
    low = float(np.min(branch.speed))
    folds = [sp["speed"] for sp in branch.special_points if sp["type"] == "fold"]
    at_fold = bool(folds) and min(folds) <= low * (1 + 1e-6)      # a located fold lies between points
    at_bound = any(abs(b - low) <= 1e-7 * max(abs(b), 1.0) for b in bounds)
    return {"branch": branch.id, "method": "exact", "success": True, "speed": min([low] + folds),
            "active_bound": None if at_fold else ("speed_range" if at_bound else "branch_end"),
            "continuation_fold": min(folds) if folds else None, "continuation_lowest_point": low,
            "relative_difference": None}


def _tang(model, hinge, speeds, amplitude_max, crossings):
    """Tang's rule over hinge stiffnesses from the in-gap describing function to the full one."""
    K_lo = float(hinge.describing_function(hinge.breakpoints[-1] * (1 + 1e-9)))
    K_hi = float(hinge.describing_function(amplitude_max * hinge.breakpoints[-1]))
    grid = np.append(np.linspace(K_lo, K_hi, 100), max(hinge.slopes))
    return tang_rule(model, hinge, speeds, stiffnesses=grid, crossings=crossings)


def _ipopt_note(per, best, lowest_point) -> Optional[str]:
    failed = [d for d in per if not d["success"]]
    if best is None or lowest_point is None or best["speed"] <= lowest_point * 1.01 or not failed:
        return None
    return (f"IPOPT did not converge on branch(es) {[d['branch'] for d in failed]} "
            f"({'; '.join(d['status'] for d in failed)}); the continuation reaches down to "
            f"{lowest_point:.6g} m/s there, below the optimisation's {best['speed']:.6g} m/s")


def _window_warning(branches, invalid_speeds) -> Optional[str]:
    ended = [b.id for b in branches if b.entered_invalid_window]
    if not ended:
        return None
    return (f"branch(es) {ended} end where they enter a speed window where the linear model is "
            f"unstable and the tabulated aerodynamics is not (flutter.validity; "
            f"{', '.join(f'{lo:.2f}-{hi:.2f}' for lo, hi in invalid_speeds)} m/s): "
            "their LCOs may continue below that window's edge, where this model cannot tell "
            "(a fit with dissipative lags, more lags or a table to higher k); the lowest LCO "
            "speed is not determined there")


def lowest_lco_speed(model, hinge, branches: Sequence, df, speeds, amplitude_max: float = 20.0,
                     crossings=None, invalid_speeds=(), executor=None) -> LowestSpeed:
    """The lowest LCO speed of ``model`` with ``hinge`` from its traced ``branches``
    (:class:`~lco_continuation.hb.tracing.LCOBranch`, those in speed are used; IPOPT
    on the harmonic-balance ones, the lowest point of the exact ones), the
    describing-function families ``df``, over ``speeds`` (m/s), up to ``amplitude_max``
    theta_peak / delta; ``crossings`` a (memoised) flutter_crossings; ``invalid_speeds``
    the windows (m/s) where the model is not valid. ``executor`` (a
    ``concurrent.futures`` executor, or None: here) runs the branches' IPOPT problems,
    the one of most harmonics first, while Tang's rule is computed here."""
    in_speed = [b for b in branches if b.parameter == SPEED]
    per = _per_branch(model, hinge, in_speed, speeds, invalid_speeds, amplitude_max, executor)
    tang = _tang(model, hinge, speeds, amplitude_max, crossings)
    per = tuple(d if isinstance(d, dict) else d.result() for d in per)
    ok = [d for d in per if d["success"]]
    best = min(ok, key=lambda d: d["speed"]) if ok else None
    folds = [(float(u), b.id) for b in in_speed for u in _continuation_folds(b)]
    lowest_point = min((float(b.speed.min()) for b in in_speed), default=None)
    return LowestSpeed(
        optimisation=best, per_branch=per,
        continuation_fold=min(folds) if folds else None,
        continuation_lowest_point=lowest_point,
        tang_rule=tang,
        describing_function_lowest=min((float(f.speed.min()) for f in df.families), default=None),
        note=_ipopt_note(per, best, lowest_point),
        invalid_window_warning=_window_warning(in_speed, invalid_speeds))
