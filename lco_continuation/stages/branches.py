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

import contextlib
import math
import os
import time
from typing import Optional

import numpy as np

from ..flutter import cached_crossings
from ..hb import DEFAULT_HARMONICS
from ..hb.families import PARALLEL_MIN_STATES
from .processes import process_pool


def _df_sections(df, start_id: int):
    """DF families as contract branches (method "describing_function")."""
    return [fam.section(start_id + i, df.freeplay) for i, fam in enumerate(df.families)]


def _invalid_speeds(flutter: Optional[dict]) -> tuple:
    """The speed windows where the model is not valid, from the flutter section: where
    it is unstable and the tabulated aerodynamics is not (flutter.validity)."""
    v = (flutter or {}).get("validity") or {}
    return tuple(tuple(w) for w in v.get("invalid_speeds") or ())


def _not_applicable(ctx, reason: str):
    """The stage's files and return where the case has no LCO branches to trace."""
    ctx.out.write_json("branches_summary.json", {"harmonics": None, "parameter": ctx.case.branches.parameter,
                                                 "reason": reason})
    ctx.log(f"[branches] {reason}")
    return _with_lowest([], None, (), 0.0, reason)


def _parameter_range(case) -> tuple:
    """The range of ``branches.parameter`` (hinge parameter, SI units) to continue in."""
    cfg, h = case.branches, case.hinge
    if cfg.parameter == "freeplay":
        lo, hi = cfg.parameter_range or (0.1 * h.freeplay_deg, 2 * h.freeplay_deg)
        return math.radians(lo), math.radians(hi)
    if cfg.parameter == "stiffness":
        return tuple(cfg.parameter_range or (0.1 * h.stiffness, 2 * h.stiffness))
    return tuple(cfg.parameter_range or (0.0, 1.0))


def _arrays(lcos, df) -> dict:
    """branches.npz: per harmonic-balance branch and per describing-function family."""
    arrays = {}
    for i, b in enumerate(lcos, 1):
        arrays.update({f"b{i}_speed": b.speed, f"b{i}_parameter": b.parameter_value,
                       f"b{i}_frequency_hz": b.frequency_hz, f"b{i}_period": b.period,
                       f"b{i}_theta_peak": b.theta_peak, f"b{i}_theta1": b.theta1,
                       f"b{i}_stable": np.array([-1 if s is None else int(s) for s in b.stable]),
                       f"b{i}_max_floquet_modulus": b.max_floquet_modulus, f"b{i}_state0": b.state0})
    for fam in df.families:
        arrays.update({f"df{fam.id}_amplitude": fam.amplitude, f"df{fam.id}_speed": fam.speed,
                       f"df{fam.id}_frequency_hz": fam.frequency_hz,
                       f"df{fam.id}_stable": fam.stable.astype(int)})
    return arrays


def _workers(ctx) -> int:
    """Local processes for the families: ``--workers``, else one per core."""
    return int(ctx.workers or os.cpu_count() or 1)


def _pool(ctx, tasks: int):
    """A process pool of one process per core (``--workers``) for ``tasks`` independent
    tasks, or a null context (None) where one process does."""
    workers = min(_workers(ctx), tasks)
    return process_pool(workers) if workers > 1 else contextlib.nullcontext(None)


def _trace(ctx, model, hinge, speeds, df, opts, pool=None):
    """The harmonic-balance branches in speed and, where ``branches.parameter`` is a
    hinge parameter, continued from them in that parameter: (speed branches, branches);
    the families traced on ``pool`` (an executor) where given."""
    from ..hb.tracing import trace_in_parameter
    from ..hb.families import trace_branches
    cfg = ctx.case.branches
    def log(text):
        ctx.log(f"[branches] {text}")
    ctx.note(f"harmonic balance: {len(df.families)} describing-function families to trace")
    in_speed, _ = trace_branches(model, hinge, speeds, opts, df=df, log=log, executor=pool)
    if cfg.parameter == "speed":
        return in_speed, in_speed
    U = cfg.speed or 0.5 * (speeds[0] + speeds[-1])
    return in_speed, trace_in_parameter(model, hinge, in_speed, cfg.parameter, U,
                                        _parameter_range(ctx.case), opts, log=log)


def _trace_exact(ctx, model, hinge, speeds, df, opts):
    """The branches of exact orbits alone (``branches.method: exact``)."""
    from ..hb.exact_tracing import trace_exact_branches
    ctx.note(f"exact orbits: {len(df.families)} describing-function families to trace")
    return trace_exact_branches(model, hinge, speeds, opts, df, log=lambda t: ctx.log(f"[branches] {t}"))


def _orbit_seed(model, hinge, spec, delta):
    """(OrbitSeed or None, text, the exact flow at the seed's speed): the periodic orbit a
    time response of ``spec`` (a case's ``branches.seeds`` entry) settles on, solved by
    shooting on the exact flow from the response's last state with the classifier's
    period."""
    from ..hb.orbit_seeds import OrbitSeed
    from ..model.piecewise import piecewise_system
    from ..periodic.shooting import shoot
    from ..simulate.classify import classify
    from ..simulate.exact import ExactFlow
    from ..simulate.simulation import simulate
    system = piecewise_system(model, spec.speed, hinge)
    flow = ExactFlow(system)
    sim = simulate(model, spec.speed, hinge, model.flap_initial_state(spec.theta0_over_delta * delta),
                   spec.duration, flow=flow)
    res = classify(sim, system)
    if res.response not in ("lco", "periodic"):
        return None, f"the response is {res.response} ({res.reason}): no periodic orbit to seed from", flow
    orbit = shoot(flow, sim.x[-1], res.period)
    if not orbit.converged:
        return None, f"shooting from the response's end did not converge ({orbit.reason})", flow
    n = SEED_SAMPLES
    theta = flow.propagate(orbit.state0, orbit.period, t_eval=np.linspace(0.0, orbit.period, n + 1),
                           states=False).theta[:n]
    label = f"orbit at {spec.speed:g} m/s from theta0/delta = {spec.theta0_over_delta:g}"
    return OrbitSeed(spec.speed, orbit.period, np.asarray(theta), orbit.theta_peak, label, orbit.state0), "", flow


#: samples of theta over the seeding orbit's period (its harmonics up to 63 resolved)
SEED_SAMPLES = 2048


def _trace_seeds(ctx, model, hinge, speeds, opts, lcos, exact: bool = False) -> tuple:
    """The branches seeded by the case's ``branches.seeds`` (time responses), after
    ``lcos``: (new branches, one record per seed for branches_summary.json); ``exact``:
    branches of exact orbits alone (``branches.method: exact``)."""
    from ..hb.orbit_seeds import trace_exact_from_orbit, trace_from_orbit
    new, records = [], []
    for spec in ctx.case.branches.seeds:
        ctx.note(f"branch seeded by the response at {spec.speed:g} m/s from {spec.theta0_over_delta:g} delta")
        seed, text, flow = _orbit_seed(model, hinge, spec, ctx.case.freeplay_rad)
        branch, traced = None, False
        if seed is not None:
            bid = len(lcos) + len(new) + 1
            lco, outcome = trace_exact_from_orbit(model, hinge, speeds, seed, opts, lcos + new, bid, flow) if exact \
                else trace_from_orbit(model, hinge, speeds, seed, opts, lcos + new, bid)
            text, branch, traced = outcome.text, outcome.branch, outcome.traced
            if lco is not None:
                new.append(lco)
        ctx.log(f"[branches] seed at {spec.speed:g} m/s from {spec.theta0_over_delta:g} delta: {text}")
        records.append({"speed": spec.speed, "theta0_over_delta": spec.theta0_over_delta,
                        "duration": spec.duration, "branch": branch, "traced": traced, "outcome": text})
    return new, records


def run(ctx) -> list:
    from ..hb.lowest_speed import lowest_lco_speed
    from ..hb.tracing import TraceOptions
    from ..nonlinear.describing import describing_function_branches
    case = ctx.case
    cfg = case.branches
    if not case.has_hinge:
        return _not_applicable(ctx, "no control-surface hinge (clean wing): no hinge nonlinearity, no LCO branches")
    if case.hinge.freeplay_deg == 0.0:
        return _not_applicable(ctx, "free-play 0: the hinge is linear, no LCO branches (see the flutter section)")
    summary = {"harmonics": None, "parameter": cfg.parameter}
    t0 = time.perf_counter()
    model = ctx.model()
    hinge = case.hinge_law()
    speeds = case.flight.speeds.values()
    crossings = cached_crossings()
    ctx.note("describing function")
    df = describing_function_branches(model, hinge, speeds, amplitude_max=cfg.amplitude_max,
                                      crossings=crossings)
    t_df = time.perf_counter() - t0
    # H None: by convergence, per family, against the exact orbit (hb.families.trace_branches)
    H = cfg.harmonics if cfg.harmonics else (None if cfg.floquet else DEFAULT_HARMONICS)
    # speed windows where the linear model is unstable and the tabulated aerodynamics is
    # not (the flutter stage's validity check): the model is not valid there, a branch
    # ends at their edge
    artefact = _invalid_speeds(ctx.results.get("flutter"))
    opts = TraceOptions(harmonics=H, amplitude_max=cfg.amplitude_max, max_points=cfg.max_points,
                        floquet=cfg.floquet, invalid_speeds=artefact)
    speed_branches, lcos = [], []
    with _pool(ctx, len(df.families)) as pool:        # its processes start at the first task sent
        if cfg.method in ("harmonic_balance", "both"):
            speed_branches, lcos = _trace(ctx, model, hinge, speeds, df, opts, pool)
            if cfg.seeds:
                seeded, summary["seeds"] = _trace_seeds(ctx, model, hinge, speeds, opts, lcos)
                lcos = speed_branches = lcos + seeded          # seeds: in speed only
            if cfg.parameter != "speed":
                summary["speed"] = cfg.speed or 0.5 * (speeds[0] + speeds[-1])
        elif cfg.method == "exact":
            lcos = _trace_exact(ctx, model, hinge, speeds, df, opts)
            if cfg.seeds:
                seeded, summary["seeds"] = _trace_seeds(ctx, model, hinge, speeds, opts, lcos, exact=True)
                lcos = lcos + seeded
        t_hb = time.perf_counter() - t0 - t_df
        t1 = time.perf_counter()
        ctx.note("lowest LCO speed (IPOPT per branch, Tang's rule)")
        found = lowest_lco_speed(model, hinge, lcos if cfg.method == "exact" else speed_branches, df, speeds,
                                 cfg.amplitude_max, crossings, artefact,
                                 executor=pool if model.n_states >= PARALLEL_MIN_STATES else None)
    sections = [b.section(i + 1) for i, b in enumerate(lcos)]
    Hs = sorted({int(b.harmonics) for b in lcos if b.harmonics})
    summary["harmonics"] = (Hs[0] if len(Hs) == 1 else Hs) if Hs else H
    if cfg.method in ("describing_function", "both") and cfg.parameter == "speed":
        sections += _df_sections(df, len(sections) + 1)
    lowest = found.section()
    if found.message():
        ctx.log(f"[branches] {found.message()}")
    if found.invalid_window_warning:
        ctx.log(f"[branches] warning: {found.invalid_window_warning}")
    t_low = time.perf_counter() - t1
    summary.update({
        "reason": None if sections else "no flutter crossing of the linear model for any hinge "
                  "stiffness between the in-gap and the full one in the speed range: no LCO",
        "lowest_lco_speed": lowest,
        "tang_rule": lowest["tang_rule"],
        "lowest_lco_speed_hb": lowest["continuation_lowest_point"],
        "time_describing_function_s": t_df, "time_harmonic_balance_s": t_hb,
        "time_lowest_speed_s": t_low,
        "points": int(sum(len(b) for b in lcos)),
        "points_with_exact_orbit": int(sum(int(np.sum(b.has_exact_orbit)) for b in lcos)),
        "branch_ends": [{"branch": i + 1, "status": b.status} for i, b in enumerate(lcos)]})
    ctx.out.write_json("branches_summary.json", summary)
    ctx.out.save_npz("branches.npz", freeplay=np.array(hinge.breakpoints[-1]), **_arrays(lcos, df))
    flutter_speed = (ctx.results.get("flutter") or {}).get("speed")
    _plots(ctx, lcos, df if cfg.parameter == "speed" and cfg.method != "harmonic_balance" else None, case,
           flutter_speed if cfg.parameter == "speed" else None,
           "exact periodic orbits" if cfg.method == "exact" else
           f"harmonic balance, H = {', '.join(str(h) for h in Hs) if Hs else H}", artefact)
    return _with_lowest(sections, lowest, artefact, float(speeds[0]), summary["reason"])


def _with_lowest(sections, lowest, artefact, speed_start, reason):
    """The stage's return: its results.json ``branches`` list and the top-level
    ``lowest_lco_speed`` section (one figure, reporting.answers.lowest_lco_speed)."""
    from ..pipeline import Sections
    from ..reporting.answers import lowest_lco_speed
    return Sections(sections, {"lowest_lco_speed": lowest_lco_speed(lowest, artefact, speed_start, reason)})


def _plots(ctx, lcos, df, case, flutter_speed, method: str, invalid_speeds):
    """branches_amplitude.png and branches_frequency.png; ``method`` names how the branches
    were traced (in the titles)."""
    import matplotlib.pyplot as plt
    from ..plotting.branches import plot_amplitude
    for name, q in (("branches_amplitude.png", "amplitude"), ("branches_frequency.png", "frequency")):
        fig, ax = plt.subplots(figsize=(12.5, 8.5), layout="constrained")
        plot_amplitude(lcos, df, ax=ax, quantity=q, flutter_speed=flutter_speed, invalid_speeds=invalid_speeds,
                       title=f"{case.name}: LCO {'amplitude' if q == 'amplitude' else 'frequency'} ({method})")
        ctx.out.savefig(name, fig)
