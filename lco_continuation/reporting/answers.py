"""The answers a run gives, drawn from results.json (and the branches stage's summary):
linear flutter at the case's stiffness, the lowest LCO speed as one figure, the LCO
families, the warnings. The report's first screen and the run's closing lines show
these, so both say the same; every figure here is a results.json value, not a new
computation.

Names, numbering and colours of modes and families come from here only
(:func:`mode_name`, :func:`family_label`, :func:`family_color`), so the tables and
every figure agree."""
from __future__ import annotations

import math
from typing import List, Optional, Sequence

from .units import quantity, span
from ..flutter.validity import table_limits, window_text

from ..plotting.style import family_color, family_label, mode_label  # noqa: F401 (one source)


def mode_names(results: dict) -> List[str]:
    """Character of each structural mode (1-based order), e.g. "first bending"; empty
    strings where the modes stage did not name them."""
    chars = (results.get("modes") or {}).get("mode_characters") or []
    return [c.get("label", "") if isinstance(c, dict) else str(c) for c in chars]


def mode_name(results: dict, number: int) -> str:
    """``"mode 2 (first torsion)"`` for the 1-based mode ``number``."""
    names = mode_names(results)
    spoiled = (results.get("modes") or {}).get("fm_spoiled_mode")
    if spoiled is not None and int(spoiled) == number:
        return f"mode {number} (fictitious-mass, not physical)"
    return mode_label(number, names)


def case_line(results: dict, case: dict) -> str:
    """The case in one line: model, hinge, flight condition, speed range."""
    hinge = case.get("hinge") or {}
    flight = case.get("flight") or {}
    sp = flight.get("speeds") or {}
    parts = [f"{results.get('case')}: {str(case.get('model', '')).replace('_', ' ')}"]
    if hinge:
        parts.append(f"hinge K_θ = {quantity(hinge.get('stiffness'), 'N m/rad')}, "
                     f"free-play δ = ±{quantity(hinge.get('freeplay_deg'), '°', 3)}, "
                     f"stiffness ratio in the gap a = {hinge.get('stiffness_ratio', 0):g}")
    else:
        parts.append("no control-surface hinge")
    parts.append(f"Mach {flight.get('mach', 0):g}, ρ = {quantity(flight.get('density'), 'kg/m³')}")
    if sp:
        parts.append(f"speeds {span(sp.get('start'), sp.get('stop'), 'm/s')} "
                     f"(step {quantity(sp.get('step'), 'm/s', 3)})")
    return "; ".join(parts)


def flutter_mechanism(results: dict, crossing: Optional[dict]) -> str:
    """The flutter mode: the root-locus branch it grows from and the modes that take
    part (participation at least 30 % of the largest)."""
    if not crossing:
        return ""
    origin = crossing.get("origin") or ""
    text = f"branch of {mode_name(results, int(origin.split()[1]))}" \
        if origin.startswith("mode ") and origin.split()[1].isdigit() else origin
    part = crossing.get("participation") or []
    big = [i + 1 for i, p in enumerate(part) if p >= 0.3 * max(part)] if part else []
    if len(big) > 1:
        text += "; coupling of " + " and ".join(mode_name(results, i) for i in big)
    return text


def _flutter_crossing(flutter: dict) -> Optional[dict]:
    speed = flutter.get("speed")
    for c in flutter.get("crossings") or []:
        if speed is not None and c.get("speed") == speed:
            return c
    return None


def flutter_answer(results: dict) -> Optional[dict]:
    """Linear flutter at the case's hinge stiffness, both methods (None without a
    flutter section)."""
    fl = results.get("flutter")
    if not isinstance(fl, dict):
        return None
    cc = fl.get("crosscheck") if isinstance(fl.get("crosscheck"), dict) else {}
    return {"speed": fl.get("speed"), "frequency_hz": fl.get("frequency_hz"),
            "method": fl.get("method"), "stiffness": fl.get("stiffness"),
            "mechanism": flutter_mechanism(results, _flutter_crossing(fl)),
            "reason": fl.get("reason"),
            "crosscheck": {"speed": cc.get("speed"), "frequency_hz": cc.get("frequency_hz"),
                           "method": cc.get("method")} if cc else None}


def _edge_of(speed: float, windows: Sequence[Sequence[float]]) -> Optional[list]:
    for w in windows:
        if math.isclose(speed, w[1], rel_tol=1e-6) or math.isclose(speed, w[0], rel_tol=1e-6):
            return list(w)
    return None


def _candidate(d: dict, windows, speed_start: float) -> Optional[dict]:
    """One branch's lowest LCO speed with how it is bounded: a fold, the edge of a
    window where the model is not valid, the start of the case's speeds (``speed_start``)
    or another bound of the optimisation."""
    low = d.get("continuation_lowest_point")
    fold = d.get("exact_fold")
    if d.get("success"):
        speed, method = d["speed"], d.get("method", "optimisation")
        bound = d.get("active_bound")
    elif fold is not None and low is not None and fold <= low * (1 + 1e-3):
        # IPOPT failed; the branch's exact orbits turn at a located fold at its low end
        speed, method, bound = fold, "exact", None
    elif low is not None:
        speed, method, bound = d["continuation_lowest_point"], "continuation", "lowest_point"
    else:
        return None
    if bound is None:
        kind = "fold"
    elif bound == "speed_range" and _edge_of(speed, windows):
        kind = "valid_speed_edge"
    elif bound == "speed_range" and math.isclose(speed, speed_start, rel_tol=1e-6):
        kind = "speed_range_start"
    else:
        kind = str(bound)
    return {"speed": float(speed), "branch": d.get("branch"), "method": method, "kind": kind,
            "continuation_fold": d.get("continuation_fold"), "exact_fold": fold}


def _why(best: dict, windows) -> str:
    b, v = best["branch"], quantity(best["speed"], "m/s")
    if best["kind"] == "fold" and best["method"] == "exact":
        return (f"the lowest exact periodic orbit of LCO {b} is a fold of its branch of exact "
                f"orbits (located on the exact orbits): no LCO of it exists below {v}")
    if best["kind"] == "branch_end":
        return (f"the branch of exact orbits of LCO {b} ends at {v} (see its status): the lowest "
                "LCO speed is at most this")
    if best["kind"] == "fold":
        fold, exact = best.get("continuation_fold"), best.get("exact_fold")
        same = f"; the continuation's fold on that branch is {quantity(fold, 'm/s')}" if fold else ""
        if exact is not None:
            same += f", the fold of its exact periodic orbits {quantity(exact, 'm/s')}"
        return (f"the minimum speed on the harmonic-balance equations of LCO {b} (IPOPT) is a fold "
                f"of that family: no LCO of it exists below {v}{same}")
    if best["kind"] == "valid_speed_edge":
        w = _edge_of(best["speed"], windows)
        return (f"LCO {b} still exists at {v}, the edge of the speeds {span(w[0], w[1], 'm/s')} "
                "where the linear model is unstable and the tabulated aerodynamics is not (not "
                "valid): LCOs exist down to this speed and may continue below "
                "it, which this model cannot tell; the lowest LCO speed is at most this")
    if best["kind"] == "speed_range_start":
        return (f"LCO {b} still exists at {v}, the start of the case's speed range: the lowest "
                "LCO speed is at most this (extend flight.speeds to find it)")
    if best["kind"] == "lowest_point":
        return (f"the optimisation did not converge; the lowest point the continuation reached "
                f"on LCO {b}")
    return f"the optimisation on LCO {b} ended at its {best['kind'].replace('_', ' ')} bound"


def lowest_lco_speed(low: Optional[dict], windows: Sequence[Sequence[float]] = (),
                     speed_start: float = 0.0, reason: Optional[str] = None) -> dict:
    """results.json ``lowest_lco_speed``: one figure from the branches stage's
    ``lowest_lco_speed`` summary ``low`` (per-branch IPOPT minima, folds, Tang's rule),
    the lowest over the LCO families of the harmonic balance; ``windows`` are the speed
    windows where the model is not valid, ``speed_start`` the case's lowest speed.
    ``determined`` is false where the figure is a bound (the family continues below
    it), not a fold."""
    low = low or {}
    cands = [c for c in (_candidate(d, windows, speed_start) for d in low.get("per_branch") or [])
             if c is not None]
    tang = low.get("tang_rule")
    others = {"continuation_fold": low.get("continuation_fold"),
              "continuation_lowest_point": low.get("continuation_lowest_point"),
              "tang_rule": tang, "describing_function_lowest": low.get("describing_function_lowest")}
    if not cands:
        return {"speed": None, "determined": False, "method": None, "branch": None, "kind": None,
                "reason": reason or "no harmonic-balance LCO branch in the case's speed range",
                "others": others}
    best = min(cands, key=lambda c: c["speed"])
    return {"speed": best["speed"], "determined": best["kind"] == "fold", "method": best["method"],
            "branch": best["branch"], "kind": best["kind"],
            "reason": _why(best, windows).replace("\u00a0", " "),
            "others": others}


def _runs(points: list, key: str = "stable"):
    """Runs of consecutive points with the same ``key`` value: (value, [points])."""
    runs = []
    for p in points:
        if runs and runs[-1][0] == p.get(key):
            runs[-1][1].append(p)
        else:
            runs.append((p.get(key), [p]))
    return runs


def _ranges(points: list, value, merge: float = 0.01) -> list:
    """Speed ranges (m/s) where consecutive points have stability ``value``, as a union:
    ranges that overlap or lie closer than ``merge`` x the branch's speed span are one."""
    spans_ = sorted([min(p["speed"] for p in pts), max(p["speed"] for p in pts)]
                    for v, pts in _runs(points) if v is value)
    all_s = [p["speed"] for p in points]
    gap = merge * (max(all_s) - min(all_s)) if all_s else 0.0
    out = []
    for lo, hi in spans_:
        if out and lo <= out[-1][1] + gap:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return out


def families(results: dict, freeplay_rad: float) -> List[dict]:
    """One row per LCO family: the harmonic-balance branches (the describing-function
    ones where there are none), with frequency band, speed range, stable and unstable
    speed ranges (Floquet), theta_peak / delta range, H and how the branch ended."""
    br = results.get("branches") if isinstance(results.get("branches"), list) else []
    hb = [b for b in br if b.get("method") == "harmonic_balance"]
    rows = []
    for b in hb or br:
        pts = [p for p in b.get("points") or [] if p.get("speed") is not None]
        if not pts:
            continue
        f = [p["frequency_hz"] for p in pts if p.get("frequency_hz") is not None]
        a = [p["theta_peak"] / freeplay_rad for p in pts if p.get("theta_peak") is not None] \
            if freeplay_rad > 0 else []
        s = [p["speed"] for p in pts]
        rows.append({"id": b.get("id"), "label": family_label(b.get("id"), min(f, default=None),
                                                               max(f, default=None)),
                     "method": b.get("method"), "harmonics": b.get("harmonics"),
                     "frequency_hz": [min(f), max(f)] if f else None,
                     "speed": [min(s), max(s)],
                     "stable": _ranges(pts, True), "unstable": _ranges(pts, False),
                     "undetermined": _ranges(pts, None),
                     "theta_peak_over_delta": [min(a), max(a)] if a else None,
                     "exact_orbits": sum(1 for p in pts if p.get("exact_orbit")),
                     "points": len(pts), "status": b.get("status", "")})
    return rows


def warnings(results: dict, summary: Optional[dict] = None) -> List[str]:
    """What limits the answers: the model's validity, artefacts, notes of the stages."""
    out = []
    fl = results.get("flutter") if isinstance(results.get("flutter"), dict) else {}
    if fl.get("speed") is None and fl.get("reason"):
        out.append(f"Linear flutter: {fl['reason']}")
    resolved_k, spoiled = table_limits(results)
    for w in ((fl.get("validity") or {}).get("windows") or []):
        out.append(f"Linear flutter: {window_text(w, resolved_k, spoiled)}")
    low = (summary or {}).get("lowest_lco_speed") or {}
    for key in ("artefact_warning", "note"):
        if low.get(key):
            out.append(f"Lowest LCO speed: {low[key]}")
    if (summary or {}).get("reason"):
        out.append(f"LCO branches: {summary['reason']}")
    note = (results.get("modes") or {}).get("note") if isinstance(results.get("modes"), dict) else None
    if note:
        out.append(f"Modes: {note}")
    aero = results.get("aero") if isinstance(results.get("aero"), dict) else {}
    if aero.get("resolution_warning"):
        out.append(f"Aerodynamics: {aero['resolution_warning']}")
    return out


def without_exact_orbits(results: dict) -> List[str]:
    """Per balance branch, its points without an exact periodic orbit and why (the
    located bifurcation or the end of the exact branch that bounds them)."""
    out = []
    for b in results.get("branches") or [] if isinstance(results.get("branches"), list) else []:
        pts = b.get("points") or []
        miss = sum(1 for p in pts if b.get("method") == "harmonic_balance" and not p.get("exact_orbit"))
        if miss:
            why = (b.get("exact_orbits") or {}).get("reasons") or {}
            out.append(f"LCO {b.get('id')}: {miss} of {len(pts)} points (the balance's values are shown "
                       "there)" + "".join(f"; {r} ({n} point{'s' if n > 1 else ''})" for r, n in why.items()))
    return out


def unconverged(results: dict, summary: Optional[dict] = None) -> List[str]:
    """Solvers that stopped short of their tolerance, with their own message."""
    out = []
    rfa = results.get("rfa") if isinstance(results.get("rfa"), dict) else {}
    if rfa and rfa.get("converged") is False:
        out.append("Rational approximation: the final least-squares refit stopped before its "
                   f"tolerance (converged: false); its record: {rfa.get('message', '')}")
    status = rfa.get("lag_optimization_status")
    if status and status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
        out.append(f"Rational approximation: IPOPT on the lag roots ended with {status} (the fit is the "
                   "iterate it stopped at, not a converged optimum: another machine's round-off gives "
                   "a slightly different fit)")
    for d in ((summary or {}).get("lowest_lco_speed") or {}).get("per_branch") or []:
        if not d.get("success"):
            out.append(f"Lowest LCO speed on LCO {d.get('branch')}: IPOPT {d.get('status')}")
    for s in results.get("simulations") or [] if isinstance(results.get("simulations"), list) else []:
        st = s.get("status")
        if st and st != "completed":
            out.append(f"Time response at {quantity(s.get('speed'), 'm/s')}: {st}")
    return out
