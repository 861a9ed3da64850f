"""Response maps over air speed and initial flap amplitude theta0/delta (Bae, Inman &
Lee 2004, Figs. 7 and 15: the rigid-flap mode displaced, the response type read from
the time history).

The map is a set of independent rows, one per speed (the exact flow of a speed is
built once and reused for all initial amplitudes). :func:`response_map` runs the rows
through a map-like callable (``map(function, speeds)``, results in the order of the
speeds, as the built-in ``map`` or ``concurrent.futures.Executor.map``), so the caller
chooses serial, process-parallel or distributed work; every row is deterministic, so all
give identical maps. Rows the caller already has (a cache) are passed in and not
computed again.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial
from typing import Callable, Mapping, Optional, Sequence

import numpy as np

from ..model.piecewise import piecewise_system
from .classify import BranchCurve, ClassifierOptions, Response, classify, match_branch
from .exact import ExactFlow
from .simulation import simulate, theta_scale_of

#: label order of the map's colour scale
LABELS = ("decay", "lco", "periodic", "aperiodic", "divergent")


@dataclass(frozen=True, eq=False)
class ResponseMapResult:
    """Response map. ``response[i][j]``, ``theta_peak[i, j]`` (rad),
    ``frequency_hz[i, j]`` (Hz, NaN where the motion is at rest) and ``family[i][j]``
    (branch family of a matched LCO, or None) are for ``speeds[i]`` (m/s) and
    ``theta0_over_delta[j]``; ``delta`` rad is the hinge scale; ``reasons[i][j]`` the
    classification criterion; ``wall_time`` s."""

    speeds: np.ndarray
    theta0_over_delta: np.ndarray
    response: tuple
    theta_peak: np.ndarray
    frequency_hz: np.ndarray
    family: tuple
    reasons: tuple
    delta: float
    duration: float
    wall_time: float = 0.0

    def plot(self, families=None):
        """Labelled colour map of the response type (plotting.simulate.plot_map;
        ``families``: branch family text -> (id, label))."""
        from ..plotting.simulate import plot_map
        return plot_map(self, families)

    def to_section(self) -> dict:
        """The results.json ``map`` section (no NaN: null where undefined)."""
        def num(v):
            return None if not np.isfinite(v) else float(v)
        return {"speeds": [float(s) for s in self.speeds],
                "theta0_over_delta": [float(v) for v in self.theta0_over_delta],
                "response": [list(r) for r in self.response],
                "theta_peak": [[float(v) for v in row] for row in self.theta_peak],
                "theta_peak_over_delta": [[float(v / self.delta) for v in row]
                                          for row in self.theta_peak],
                "frequency_hz": [[num(v) for v in row] for row in self.frequency_hz],
                "family": [list(r) for r in self.family],
                "layout": "response[i][j] is for speeds[i] and theta0_over_delta[j]",
                "duration": float(self.duration),
                "method": "exact",
                "counts": {k: int(sum(r.count(k) for r in self.response)) for k in LABELS}}


def map_row(model, hinge, speed: float, theta0_over_delta: Sequence[float], duration: float,
            fs: Optional[float] = None, options: ClassifierOptions = ClassifierOptions(),
            theta_ref: Optional[float] = None) -> dict:
    """One row of the map (one speed, all initial amplitudes theta0 = theta0_over_delta
    x ``theta_ref``, default the hinge's delta): plain lists, so that a worker process
    returns it cheaply and a cache can store it as JSON."""
    system = piecewise_system(model, speed, hinge)
    flow = ExactFlow(system)
    delta = theta_ref or theta_scale_of(hinge)
    row = {"response": [], "theta_peak": [], "frequency_hz": [], "fundamental_hz": [],
           "reason": [], "n_switches": []}
    for r0 in theta0_over_delta:
        x0 = model.flap_initial_state(float(r0) * delta)
        sim = simulate(model, speed, hinge, x0, duration, fs=fs, keep_states=False, flow=flow)
        res = classify(sim, system, options)
        row["response"].append(res.response)
        row["theta_peak"].append(float(res.theta_peak))
        row["frequency_hz"].append(None if res.frequency_hz is None else float(res.frequency_hz))
        row["fundamental_hz"].append(None if res.fundamental_hz is None else float(res.fundamental_hz))
        row["reason"].append(res.reason)
        row["n_switches"].append(int(sim.switch_times.size))
    return row


def _row_family(row: dict, j: int, speed: float, duration: float, branches) -> Optional[str]:
    """Family of the branch that response ``j`` of ``row`` lies on, or None."""
    if not branches or row["response"][j] not in ("lco", "periodic"):
        return None
    r = Response(response=row["response"][j], frequency_hz=row["frequency_hz"][j],
                 frequencies_hz=(), period=None, fundamental_hz=row["fundamental_hz"][j],
                 period_multiple=None, theta_peak=row["theta_peak"][j], amplitude_trend=0.0,
                 window=(0.0, duration), reason="")
    m = match_branch(r, speed, branches)
    return m["family"] if m else None


def response_map(model, hinge, speeds, theta0_over_delta, duration: float, *,
                 fs: Optional[float] = None, options: ClassifierOptions = ClassifierOptions(),
                 theta_ref: Optional[float] = None, branches: Sequence[BranchCurve] = (),
                 rows: Optional[Mapping[int, dict]] = None, map: Callable = map) -> ResponseMapResult:
    """The response map of ``model`` with ``hinge`` over ``speeds`` (m/s) and
    ``theta0_over_delta``, each response ``duration`` s long.

    ``map(function, speeds)``: how the rows not in ``rows`` (row index -> a
    :func:`map_row` result) are computed (module docstring); ``branches``: the continued
    branches LCOs are labelled with; ``theta_ref`` rad: the angle theta0_over_delta
    multiplies (default: delta)."""
    t_start = time.perf_counter()
    speeds = np.asarray(speeds, float)
    th0 = [float(v) for v in theta0_over_delta]
    done = dict(rows or {})
    todo = [i for i in range(speeds.size) if i not in done]
    row = partial(map_row, model, hinge, theta0_over_delta=th0, duration=duration, fs=fs,
                  options=options, theta_ref=theta_ref)
    done.update(zip(todo, map(row, [float(speeds[i]) for i in todo])))
    rows_ = [done[i] for i in range(speeds.size)]
    n = len(th0)
    peak = np.array([r["theta_peak"] for r in rows_], float).reshape(speeds.size, n)
    freq = np.array([[np.nan if v is None else v for v in r["frequency_hz"]] for r in rows_],
                    float).reshape(speeds.size, n)
    fam = tuple(tuple(_row_family(r, j, float(s), duration, branches) for j in range(n))
                for r, s in zip(rows_, speeds))
    return ResponseMapResult(speeds=speeds, theta0_over_delta=np.asarray(th0),
                             response=tuple(tuple(r["response"]) for r in rows_),
                             theta_peak=peak, frequency_hz=freq, family=fam,
                             reasons=tuple(tuple(r["reason"]) for r in rows_),
                             delta=theta_ref or theta_scale_of(hinge), duration=float(duration),
                             wall_time=time.perf_counter() - t_start)
