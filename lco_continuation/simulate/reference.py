"""Reference integration of a piecewise-affine system with scipy's explicit Runge-Kutta
methods (RK45: Dormand & Prince 1980; DOP853: Hairer, Norsett & Wanner 1993, Sec. II.5)
and event location at the switches.

Each region is integrated as the smooth linear system ``x' = A_i x + c_i`` up to the
first crossing of one of its boundaries (a terminal event, located by scipy on the dense
output), and the integration restarts in the neighbouring region from the event state:
the integrator never steps across the kink of the hinge law. Events are directional
(leaving the region only) and fire ``hysteresis`` (1e-12 of the breakpoint) outside the
region: after a restart on a boundary the event function is then clearly non-zero at
the start of the step, so that a quick exit within the first step (a short excursion
near grazing) is located at the exit and not at the restart point, as a root solver
may do when the event function has zeros at both ends of the step.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from scipy.integrate import solve_ivp

from .exact import FlowResult, FlowStatus, initial_region

METHODS = ("RK45", "DOP853")


def integrate_events(system, x0, duration: float, method: str = "DOP853",
                     rtol: float = 1e-8, atol: Optional[float] = None, t_eval=None,
                     theta_limit: Optional[float] = None, max_switches: int = 1_000_000,
                     max_step: float = np.inf, hysteresis: float = 1e-12) -> FlowResult:
    """Integrate ``system`` (a PiecewiseAffineSystem) from ``x0`` over ``duration`` s
    with solve_ivp ``method`` and restart at each switch; returns a
    :class:`~lco_continuation.simulate.exact.FlowResult` (no Jacobian).

    ``atol`` defaults to ``rtol`` times the largest |x0| entry per state group (at least
    1e-300); ``theta_limit`` stops the integration when |theta| exceeds it;
    ``max_step`` (s) bounds the step: events are found from sign changes between steps,
    so a grazing excursion across a breakpoint shorter than a step is missed unless the
    step is bounded below its duration."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}")
    x = np.asarray(x0, float).copy()
    duration = float(duration)
    C = np.asarray(system.C, float)
    bp = np.asarray(system.breakpoints, float)
    nb = bp.size
    if atol is None:
        atol = rtol * max(float(np.abs(x).max()), 1e-300) * 1e-3
    te = None if t_eval is None else np.asarray(t_eval, float)
    X = [] if te is not None else None
    region = initial_region(system, x)
    t = 0.0
    switches, regions = [], [region]
    status, reason, t_end = FlowStatus.COMPLETED, "", duration
    while True:
        A = np.asarray(system.A[region], float)
        c = np.asarray(system.c[region], float)
        events = []
        if region > 0:
            b = bp[region - 1]
            events.append(_event(C, b - hysteresis * max(abs(b), 1e-300), -1.0))
        if region < nb:
            b = bp[region]
            events.append(_event(C, b + hysteresis * max(abs(b), 1e-300), +1.0))
        if theta_limit is not None:
            events.append(_limit_event(C, theta_limit))
        sol = solve_ivp(lambda _t, y: A @ y + c, (t, duration), x, method=method, rtol=rtol,
                        atol=atol, events=events, dense_output=te is not None,
                        max_step=max_step)
        if sol.status < 0:
            status, reason = FlowStatus.FAILED, f"solve_ivp at t = {sol.t[-1]:.6g} s: {sol.message}"
            t_end, x = float(sol.t[-1]), sol.y[:, -1]
            break
        t_stop = sol.t[-1]
        if sol.status == 1:
            hit = [k for k, e in enumerate(sol.t_events) if len(e)][0]
            t_stop = float(sol.t_events[hit][0])
            x_new = np.asarray(sol.y_events[hit][0], float)
        else:
            x_new = sol.y[:, -1]
        if te is not None:
            sel = te[(te >= t) & ((te < t_stop) if sol.status == 1 else (te <= t_stop))]
            if sel.size:
                X.append(sol.sol(sel).T)
        if sol.status == 0:
            x = x_new
            break
        kind = _event_kind(region, nb, hit, theta_limit)
        if kind == "limit":
            status, t_end, x = FlowStatus.THETA_LIMIT, t_stop, x_new
            break
        which = region - 1 if kind == "lower" else region
        region = which if kind == "lower" else which + 1
        switches.append(t_stop)
        regions.append(region)
        if len(switches) > max_switches:
            status, t_end, x = FlowStatus.FAILED, t_stop, x_new
            reason = f"more than {max_switches} switches"
            break
        t, x = t_stop, x_new
    Xa = None
    if te is not None:
        Xa = np.vstack(X) if X else np.empty((0, x.size))
        te = te[: Xa.shape[0]]
    return FlowResult(x_end=x, jacobian=None, switch_times=np.asarray(switches, float),
                      regions=np.asarray(regions, int), t=te, x=Xa, t_end=float(t_end),
                      status=status, reason=reason)


def _event(C, b, direction):
    def ev(_t, y):
        return float(C @ y) - b
    ev.terminal = True
    ev.direction = direction
    return ev


def _limit_event(C, limit):
    def ev(_t, y):
        return abs(float(C @ y)) - limit
    ev.terminal = True
    ev.direction = 1.0
    return ev


def _event_kind(region, nb, hit, theta_limit):
    kinds = []
    if region > 0:
        kinds.append("lower")
    if region < nb:
        kinds.append("upper")
    if theta_limit is not None:
        kinds.append("limit")
    return kinds[hit]
