"""The ``simulate`` and ``map`` stages: time responses of the case's ``simulate`` list and
the response map of its ``map`` section, from model.npz and the case's hinge law.

Files: ``sim_<i>.npz`` (t, x, theta, theta_dot, switch_times, tip) and ``sim_<i>.png``
per simulation; ``map.png``, ``map.npz`` and the resumable row cache ``.cache/map/``.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

from ..simulate.classify import BranchCurve, ClassifierOptions, classify, match_branch
from ..simulate.exact import ExactFlow
from ..simulate.maps import response_map
from ..simulate.simulation import simulate
from ..model.piecewise import piecewise_system
from ..structure.model import tip_deflection_row
from .map_rows import RowCache, WorkersLost, dask_map, row_key, serial_map

#: initial angle unit when the hinge is linear (freeplay 0): theta0 = theta0_over_delta x 1 deg
LINEAR_REFERENCE_ANGLE = math.radians(1.0)

NO_HINGE = ("not run: the case has no control-surface hinge (clean wing); time responses "
            "and maps are driven by the hinge angle")


def _delta(case) -> Tuple[float, str]:
    d = case.freeplay_rad
    if d > 0:
        return d, "delta"
    return LINEAR_REFERENCE_ANGLE, "1 deg (linear hinge: theta0_over_delta is in degrees)"


def branch_curves(branches) -> list:
    """:class:`BranchCurve` of each branch in a results.json ``branches`` list (points
    without a speed, frequency or theta_peak carry NaN there)."""
    def column(points, name):
        return np.array([np.nan if p.get(name) is None else float(p[name]) for p in points])
    out = []
    for b in branches or []:
        pts = b.get("points") or []
        out.append(BranchCurve(family=b.get("family"), branch=b.get("id"),
                               speed=column(pts, "speed"),
                               frequency_hz=column(pts, "frequency_hz"),
                               theta_peak=column(pts, "theta_peak"),
                               stable=tuple(p.get("stable") for p in pts)))
    return out


def _branches(ctx):
    br = ctx.results.get("branches")
    return br if isinstance(br, list) else None


def tip_output(ctx, model) -> Tuple[Optional[np.ndarray], str, str]:
    """(row, label, unit) of the tip deflection in modal coordinates, or (None, ...):
    the plunge for the typical section; for a wing, the out-of-plane deflection w at the
    tip (structure.model.tip_deflection_row), from structure.npz (``modes``, ``dof_map``
    and ``nodes``)."""
    if ctx.case.model == "typical_section":
        row = np.zeros(model.n_modes)
        row[0] = 1.0
        return row, "plunge h (down)", "m"
    if not ctx.out.exists("structure.npz"):
        return None, "", ""
    st = ctx.out.load_npz("structure.npz")
    modes, dof_map = st.get("modes"), st.get("dof_map")
    nodes = st.get("nodes", st.get("node_xy", st.get("node_xyz")))
    if modes is None or dof_map is None or nodes is None or modes.shape[1] != model.n_modes:
        return None, "", ""
    row = tip_deflection_row(modes, dof_map, nodes)
    return (None, "", "") if row is None else (row, "wing-tip deflection w (up)", "m")


def _family_names(ctx) -> dict:
    """Branch family text -> (id, "LCO <id> (<band> Hz)") of the harmonic-balance
    branches (plotting.style names)."""
    from ..plotting.style import family_label
    out = {}
    for b in _branches(ctx) or []:
        f = [p["frequency_hz"] for p in b.get("points") or [] if p.get("frequency_hz") is not None]
        if b.get("method") == "harmonic_balance" and f:
            out[b["family"]] = (int(b["id"]), family_label(b["id"], min(f), max(f)))
    return out


def run_simulate(ctx) -> list:
    """Time responses of ``case.simulate`` (results.json ``simulations``)."""
    case = ctx.case
    if not case.simulate:
        return []
    if not case.has_hinge:
        return [{"speed": s.speed, "theta0_over_delta": s.theta0_over_delta, "response": None,
                 "frequency_hz": None, "theta_peak": None, "file": None, "status": NO_HINGE}
                for s in case.simulate]
    model = ctx.model()
    hinge = case.hinge_law()
    delta, unit = _delta(case)
    branches = branch_curves(_branches(ctx))
    tip_row, tip_label, tip_unit = tip_output(ctx, model)
    names = _family_names(ctx)
    out = []
    for i, spec in enumerate(ctx.progress(case.simulate, total=len(case.simulate), desc="simulate")):
        system = piecewise_system(model, spec.speed, hinge)
        flow = ExactFlow(system)
        theta0 = spec.theta0_over_delta * delta
        x0 = model.flap_initial_state(theta0)
        sim = simulate(model, spec.speed, hinge, x0, spec.duration, method=spec.method, flow=flow)
        res = classify(sim, system)
        match = match_branch(res, spec.speed, branches) if branches else None
        res = res.with_family(match)
        arrays = dict(t=sim.t, x=sim.x, theta=sim.theta, theta_dot=sim.theta_dot,
                      switch_times=sim.switch_times, x0=sim.x0)
        if tip_row is not None:
            arrays["tip"] = sim.output(tip_row)
        name = f"sim_{i}.npz"
        ctx.out.save_npz(name, **arrays)
        label = names.get(res.family, (None, None))[1] if res.family else None
        ctx.out.savefig(f"sim_{i}.png", sim.plot(response=res, tip_row=tip_row, tip_label=tip_label,
                                                 tip_unit=tip_unit, family_label=label))
        entry = {"speed": spec.speed, "theta0_over_delta": spec.theta0_over_delta,
                 "response": res.response, "frequency_hz": res.frequency_hz,
                 "theta_peak": res.theta_peak, "file": name,
                 "plot": f"sim_{i}.png", "theta0": theta0, "theta_scale": unit,
                 "theta_peak_over_delta": res.theta_peak / delta,
                 "frequencies_hz": list(res.frequencies_hz),
                 "fundamental_hz": res.fundamental_hz, "period": res.period,
                 "period_multiple": res.period_multiple, "reason": res.reason,
                 "status": sim.status if sim.status == "completed" else f"{sim.status}: {sim.reason}",
                 "duration": spec.duration, "method": sim.method,
                 "n_switches": int(sim.switch_times.size),
                 "analysis_window": list(res.window)}
        if tip_row is not None:
            sel = sim.t >= res.window[0]
            entry["tip_peak"] = float(np.abs(arrays["tip"][sel]).max())
            entry["tip_output"] = tip_label
        if match:
            entry["family"] = match["family"]
            entry["branch_match"] = match
        out.append(entry)
        ctx.log(f"[simulate] U = {spec.speed:g} m/s, theta0/delta = {spec.theta0_over_delta:g}: "
                f"{res.response}" + (f" {res.frequency_hz:.4g} Hz" if res.frequency_hz else ""))
    return out


def run_map(ctx) -> Optional[dict]:
    """Response map of ``case.map`` (results.json ``map``), map.png and map.npz."""
    case = ctx.case
    spec = case.map
    if spec is None:
        return None
    if not case.has_hinge:
        return {"speeds": [], "theta0_over_delta": [], "response": [], "theta_peak": [],
                "status": NO_HINGE}
    model = ctx.model()
    hinge = case.hinge_law()
    delta, unit = _delta(case)
    speeds = spec.speeds.values()
    th0 = [float(v) for v in spec.theta0_over_delta]
    options = ClassifierOptions()
    cache = RowCache(ctx.out / ".cache" / "map",
                     lambda s: row_key(model, hinge, s, th0, spec.duration, None, options, delta))
    rows = cache.rows(speeds, len(th0))
    if rows:
        ctx.log(f"[map] {len(rows)} of {len(speeds)} rows reused from {cache.folder}")
    if ctx.workers or ctx.scheduler:
        mapper = dask_map(cache.store, workers=ctx.workers, scheduler=ctx.scheduler,
                          progress=ctx.progress)
    else:
        mapper = serial_map(cache.store, progress=ctx.progress)
    try:
        result = response_map(model, hinge, speeds, th0, spec.duration, options=options,
                              theta_ref=delta, branches=branch_curves(_branches(ctx)),
                              rows=rows, map=mapper)
    except WorkersLost as e:
        from ..pipeline import StageFailure
        kept = len(cache.rows(speeds, len(th0)))
        raise StageFailure(f"map: {e.why}: {kept} of {len(speeds)} map rows are done and kept "
                           f"in {cache.folder}, rerun with a worker to complete") from None
    ctx.out.savefig("map.png", result.plot(_family_names(ctx)))
    ctx.out.save_npz("map.npz", speeds=result.speeds, theta0_over_delta=np.asarray(th0, float),
                     theta_peak=result.theta_peak, frequency_hz=result.frequency_hz,
                     response=np.array(result.response, dtype="U10"))
    sec = result.to_section()
    sec["theta_scale"] = unit
    ctx.log(f"[map] {len(speeds)} x {len(th0)} responses in {result.wall_time:.1f} s")
    return sec
