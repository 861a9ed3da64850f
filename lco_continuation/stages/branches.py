"""Stage ``branches``: every LCO branch of the case's model and hinge law.

Describing-function families (nonlinear/describing.py) over the case's speed range,
then harmonic-balance branches seeded from them and continued in speed (or in a hinge
parameter, ``branches.parameter``), with the exact periodic orbit and its Floquet
multipliers at every point (hb/tracing.py). Writes results.json ``branches`` (the
contract's list), ``branches.npz`` (arrays per branch), ``branches_summary.json``
(settings, the Tang-rule estimate, timings, or the reason there are no branches) and
the plots ``branches_amplitude.png`` and ``branches_frequency.png``.
"""
from __future__ import annotations

import math
import time

import numpy as np

#: default number of harmonics (docs/nonlinear.md: the convergence study)
DEFAULT_HARMONICS = 9


def _df_sections(df, start_id: int):
    """DF families as contract branches (method "describing_function")."""
    out = []
    for fam in df.families:
        pts = []
        for i in range(len(fam)):
            f = float(fam.frequency_hz[i])
            pts.append({"speed": float(fam.speed[i]), "frequency_hz": f, "period": 1.0 / f,
                        "theta_peak": float(fam.amplitude[i]), "theta1": float(fam.amplitude[i]),
                        "stable": bool(fam.stable[i]), "max_floquet_modulus": None})
        sps = []
        if fam.amplitude[0] <= df.freeplay * (1 + 1e-6):
            sps.append({"type": "grazing", "speed": float(fam.speed[0]),
                        "frequency_hz": float(fam.frequency_hz[0]), "theta_peak": float(fam.amplitude[0])})
        s = fam.speed
        for i in range(1, len(s) - 1):
            if (s[i] - s[i - 1]) * (s[i + 1] - s[i]) < 0:
                sps.append({"type": "fold", "speed": float(s[i]), "frequency_hz": float(fam.frequency_hz[i]),
                            "theta_peak": float(fam.amplitude[i])})
        end = ("completed" if fam.amplitude[-1] >= 0.999 * df.freeplay * 20 or len(fam) > 1
               else "stopped: a single describing-function point")
        out.append({"id": start_id + len(out), "family": f"DF {fam.id}: {fam.mode}",
                    "method": "describing_function", "harmonics": 1, "status": end,
                    "points": pts, "special_points": sps})
    return out


def invalid_speed_windows(flutter: dict) -> tuple:
    """The speed windows (m/s) where the linear model is unstable only through the
    rational approximation's extrapolation beyond the tabulated k: the flutter section's
    ``unstable_windows_with_extrapolation`` less its ``unstable_windows``. The model is
    not valid there (TraceOptions.invalid_speeds)."""
    fl = flutter or {}
    real = fl.get("unstable_windows") or []
    return tuple(tuple(w) for w in fl.get("unstable_windows_with_extrapolation") or [] if w not in real)


def _memo_crossings():
    """flutter_crossings with a cache by (stiffness, speeds, tol): the describing
    function and Tang's rule ask for the same stiffnesses."""
    from ..flutter import flutter_crossings
    cache = {}

    def crossings(model, K, speeds, tol):
        key = (float(K), np.asarray(speeds, float).tobytes(), float(tol))
        if key not in cache:
            cache[key] = flutter_crossings(model, K, speeds, tol)
        return cache[key]
    return crossings


def _lowest_speed(model, hinge, lcos, df, speeds, amplitude_max, crossings, log, artefact=()):
    """The lowest LCO speed three ways: IPOPT on the HB equations (seeded at each
    branch's slowest point), the folds located by continuation, Tang's rule. The
    optimisation is bounded to the branch's side of the ``artefact`` speed windows (where
    the linear model is unstable only through the RFA's extrapolation; the branches end
    at their edges)."""
    from ..hb.optimize import lowest_lco_speed_on_branch
    from ..nonlinear.describing import tang_rule
    per = []
    for b in lcos:
        if b.parameter != "speed":
            continue
        # not into a window where the model is not valid (the branch ended at its edge)
        lo = max([speeds[0]] + [w[1] for w in artefact if w[1] <= b.speed.min() * (1 + 1e-9)])
        hi = min([speeds[-1]] + [w[0] for w in artefact if w[0] >= b.speed.max() * (1 - 1e-9)])
        r = lowest_lco_speed_on_branch(model, hinge, b, (lo, hi), amplitude_max)
        d = {"branch": b.id}
        d.update(r.summary())
        # the same speed from the continuation: the branch's lowest fold and lowest point
        bf = [sp["speed"] for sp in b.special_points if sp["type"] == "fold"]
        d["continuation_fold"] = min(bf) if bf else None
        d["continuation_lowest_point"] = float(np.min(b.speed))
        # against the fold where IPOPT ends on one (no bound active), else the lowest point
        # (none at the speed bound: the branch ended at a window where the model is not valid)
        ref = d["continuation_fold"] if d["active_bound"] is None and bf else d["continuation_lowest_point"]
        d["relative_difference"] = (d["speed"] / ref - 1.0) if d["success"] and \
            d["active_bound"] != "speed_range" else None
        per.append(d)
    ok = [d for d in per if d["success"]]
    best = min(ok, key=lambda d: d["speed"]) if ok else None
    folds = [(sp["speed"], b.id) for b in lcos for sp in b.special_points if sp["type"] == "fold"]
    fold = min(folds) if folds else None
    K_lo = float(hinge.describing_function(hinge.breakpoints[-1] * (1 + 1e-9)))
    K_hi = float(hinge.describing_function(amplitude_max * hinge.breakpoints[-1]))
    grid = np.append(np.linspace(K_lo, K_hi, 100), max(hinge.slopes))
    tang = tang_rule(model, hinge, speeds, stiffnesses=grid, crossings=crossings)
    lowest_pt = min((float(b.speed.min()) for b in lcos), default=None)
    note = None
    failed = [d for d in per if not d["success"]]
    if best is not None and lowest_pt is not None and best["speed"] > lowest_pt * 1.01 and failed:
        note = (f"IPOPT did not converge on branch(es) {[d['branch'] for d in failed]} "
                f"({'; '.join(d['status'] for d in failed)}); the continuation reaches down to "
                f"{lowest_pt:.6g} m/s there, below the optimisation's {best['speed']:.6g} m/s")
    out = {
        "optimisation": best,
        "note": note,
        "per_branch": per,
        "continuation_fold": None if fold is None else {"speed": float(fold[0]), "branch": fold[1]},
        "continuation_lowest_point": lowest_pt,
        "tang_rule": None if tang is None else {"speed": tang[0], "stiffness": tang[1], "frequency_hz": tang[2]},
        "describing_function_lowest": min((float(f.speed.min()) for f in df.families), default=None),
        "method": ("optimisation: min U subject to the harmonic-balance equations (IPOPT, "
                   "hb/optimize.py); continuation_fold: the lowest located fold; tang_rule: lowest "
                   "linear flutter speed over hinge stiffnesses between the in-gap and the full one"),
    }
    if best is not None:
        msg = f"[branches] lowest LCO speed: IPOPT {best['speed']:.6g} m/s"
        if best["active_bound"] == "speed_range":
            msg += (f" (branch {best['branch']} at the bound of the speeds where the model is "
                    "valid: its LCOs continue below it)")
        if fold is not None:
            msg += f", fold {fold[0]:.6g} m/s"
        if tang is not None:
            msg += f", Tang's rule {tang[0]:.6g} m/s"
        log(msg)
    return out


def run(ctx) -> list:
    from ..hb.tracing import TraceOptions, trace_branches, trace_in_parameter
    from ..nonlinear.describing import describing_function_branches
    case = ctx.case
    cfg = case.branches
    summary = {"harmonics": None, "parameter": cfg.parameter}
    if not case.has_hinge:
        summary["reason"] = "no control-surface hinge (clean wing): no hinge nonlinearity, no LCO branches"
        ctx.out.write_json("branches_summary.json", summary)
        ctx.log(f"[branches] {summary['reason']}")
        return _with_lowest([], None, (), 0.0, summary["reason"])
    if case.hinge.freeplay_deg == 0.0:
        summary["reason"] = "free-play 0: the hinge is linear, no LCO branches (see the flutter section)"
        ctx.out.write_json("branches_summary.json", summary)
        ctx.log(f"[branches] {summary['reason']}")
        return _with_lowest([], None, (), 0.0, summary["reason"])
    t0 = time.perf_counter()
    model = ctx.model()
    hinge = case.hinge_law()
    speeds = case.flight.speeds.values()
    crossings = _memo_crossings()
    ctx.note("describing function")
    df = describing_function_branches(model, hinge, speeds, amplitude_max=cfg.amplitude_max,
                                      crossings=crossings)
    t_df = time.perf_counter() - t0
    # H None: by convergence, per family, against the exact orbit (hb.tracing.trace_branches)
    H = cfg.harmonics if cfg.harmonics else (None if cfg.floquet else DEFAULT_HARMONICS)
    # speed windows where the linear model is unstable only through the rational
    # approximation's extrapolation (flutter stage): the model is not valid there, a
    # branch ends at their edge
    artefact = invalid_speed_windows(ctx.results.get("flutter"))
    opts = TraceOptions(harmonics=H, amplitude_max=cfg.amplitude_max, max_points=cfg.max_points,
                        exact_method=cfg.exact_method,
                        floquet=cfg.floquet, invalid_speeds=artefact)
    sections = []
    lcos = []
    speed_branches = []
    if cfg.method in ("harmonic_balance", "both"):
        ctx.note(f"harmonic balance: {len(df.families)} describing-function families to trace")
        lcos, _ = trace_branches(model, hinge, speeds, opts, df=df, log=ctx.log)
        speed_branches = lcos
        if cfg.parameter != "speed":
            if cfg.parameter == "freeplay":
                lo, hi = cfg.parameter_range or (0.1 * case.hinge.freeplay_deg, 2 * case.hinge.freeplay_deg)
                rng = (math.radians(lo), math.radians(hi))
            elif cfg.parameter == "stiffness":
                rng = tuple(cfg.parameter_range or (0.1 * case.hinge.stiffness, 2 * case.hinge.stiffness))
            else:
                rng = tuple(cfg.parameter_range or (0.0, 1.0))
            U = cfg.speed or 0.5 * (speeds[0] + speeds[-1])
            lcos = trace_in_parameter(model, hinge, lcos, cfg.parameter, U, rng, opts, log=ctx.log)
            summary["speed"] = U
        sections = [b.section(i + 1) for i, b in enumerate(lcos)]
    t_hb = time.perf_counter() - t0 - t_df
    Hs = sorted({int(b.harmonics) for b in lcos if b.harmonics})
    summary["harmonics"] = (Hs[0] if len(Hs) == 1 else Hs) if Hs else H
    if cfg.method in ("describing_function", "both") and cfg.parameter == "speed":
        sections += _df_sections(df, len(sections) + 1)
    t1 = time.perf_counter()
    ctx.note("lowest LCO speed (IPOPT per branch, Tang's rule)")
    lowest = _lowest_speed(model, hinge, speed_branches, df, speeds, cfg.amplitude_max, crossings,
                           ctx.log, artefact)
    ended = [b.id for b in speed_branches if "entered the speed window" in b.status]
    if ended:
        lowest["artefact_warning"] = (
            f"branch(es) {ended} end where they enter a speed window where the linear model is "
            f"unstable only through the RFA's extrapolation beyond the tabulated k "
            f"({', '.join(f'{lo:.2f}-{hi:.2f}' for lo, hi in artefact)} m/s): "
            "their LCOs may continue below that window's edge, where this model cannot tell "
            "(tabulate higher k, or rfa.dissipative); the lowest LCO speed is not determined there")
        ctx.log(f"[branches] warning: {lowest['artefact_warning']}")
    t_low = time.perf_counter() - t1
    npts = int(sum(len(b) for b in lcos))
    summary.update({
        "reason": None if sections else "no flutter crossing of the linear model for any hinge "
                  "stiffness between the in-gap and the full one in the speed range: no LCO",
        "lowest_lco_speed": lowest,
        "tang_rule": lowest["tang_rule"],
        "lowest_lco_speed_hb": lowest["continuation_lowest_point"],
        "time_describing_function_s": t_df, "time_harmonic_balance_s": t_hb,
        "time_lowest_speed_s": t_low,
        "points": npts,
        "points_with_exact_orbit": int(sum(int(np.sum(b.shooting_converged)) for b in lcos)),
        "branch_ends": [{"branch": i + 1, "status": b.status} for i, b in enumerate(lcos)]})
    ctx.out.write_json("branches_summary.json", summary)
    arrays = {}
    for i, b in enumerate(lcos, 1):
        arrays[f"b{i}_speed"] = b.speed
        arrays[f"b{i}_parameter"] = b.parameter_value
        arrays[f"b{i}_frequency_hz"] = b.frequency_hz
        arrays[f"b{i}_period"] = b.period
        arrays[f"b{i}_theta_peak"] = b.theta_peak
        arrays[f"b{i}_theta1"] = b.theta1
        arrays[f"b{i}_stable"] = np.array([-1 if s is None else int(s) for s in b.stable])
        arrays[f"b{i}_max_floquet_modulus"] = b.max_floquet_modulus
        arrays[f"b{i}_state0"] = b.state0
    for fam in df.families:
        arrays[f"df{fam.id}_amplitude"] = fam.amplitude
        arrays[f"df{fam.id}_speed"] = fam.speed
        arrays[f"df{fam.id}_frequency_hz"] = fam.frequency_hz
        arrays[f"df{fam.id}_stable"] = fam.stable.astype(int)
    ctx.out.save_npz("branches.npz", freeplay=np.array(hinge.breakpoints[-1]), **arrays)
    flutter_speed = (ctx.results.get("flutter") or {}).get("speed")
    _plots(ctx, lcos, df if cfg.parameter == "speed" and cfg.method != "harmonic_balance" else None, case,
           flutter_speed if cfg.parameter == "speed" else None,
           ", ".join(str(h) for h in Hs) if Hs else str(H), artefact)
    return _with_lowest(sections, lowest, artefact, float(speeds[0]), summary["reason"])


def _with_lowest(sections, lowest, artefact, speed_start, reason):
    """The stage's return: its results.json ``branches`` list and the top-level
    ``lowest_lco_speed`` section (one figure, reporting.answers.lowest_lco_speed)."""
    from ..pipeline import Sections
    from ..reporting.answers import lowest_lco_speed
    return Sections(sections, {"lowest_lco_speed": lowest_lco_speed(lowest, artefact, speed_start, reason)})


def _plots(ctx, lcos, df, case, flutter_speed=None, harmonics=str(DEFAULT_HARMONICS), invalid_speeds=()):
    import matplotlib.pyplot as plt
    from ..plotting.branches import plot_amplitude
    for name, q in (("branches_amplitude.png", "amplitude"), ("branches_frequency.png", "frequency")):
        fig, ax = plt.subplots(figsize=(12.5, 8.5), layout="constrained")
        plot_amplitude(lcos, df, ax=ax, quantity=q, flutter_speed=flutter_speed, invalid_speeds=invalid_speeds,
                       title=f"{case.name}: LCO {'amplitude' if q == 'amplitude' else 'frequency'} "
                             f"(harmonic balance, H = {harmonics})")
        ctx.out.savefig(name, fig)
