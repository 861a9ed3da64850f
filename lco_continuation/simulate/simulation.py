"""Time responses of the nonlinear aeroelastic model ``x' = A0(U) x + B f(C x)``
(Bae, Inman & Lee 2004, Sec. 4.3: time integration of the state-space model with the
hinge nonlinearity; initial condition: the rigid-flap fictitious-mass mode displaced).

``simulate`` integrates one response with the exact piecewise-linear flow (default) or
with scipy's RK45 / DOP853 restarted at the switches, on a uniform output grid, and
returns an immutable :class:`SimulationResult`.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..model.piecewise import piecewise_system
from .exact import ExactFlow, FlowStatus
from .reference import METHODS as REFERENCE_METHODS
from .reference import integrate_events

METHODS = ("exact",) + REFERENCE_METHODS

#: |theta| above which a response is declared divergent, in units of the hinge scale
#: (the free-play delta; the initial |theta| for a linear hinge)
DIVERGENCE_FACTOR = 1000.0


class SimulationStatus(str, enum.Enum):
    """How a time response ended (:attr:`SimulationResult.status`; results.json's words)."""

    COMPLETED = "completed"
    DIVERGED = "diverged"        # |theta| passed theta_limit, the record ends there
    FAILED = "failed"            # the integration could not continue (``reason``)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One time response.

    ``t`` (n,) s on a uniform grid; ``x`` (n, N) states ``[xi', xi, x_a]`` (None when
    not kept); ``theta``, ``theta_dot`` (n,) hinge angle (rad) and rate (rad/s);
    ``switch_times`` (s) where theta crossed a breakpoint; ``method``; ``status`` a
    :class:`SimulationStatus`, with ``reason``; ``speed`` m/s, ``x0``, ``duration`` s (requested),
    ``breakpoints`` (rad) of the hinge law and ``theta_scale`` (rad, the free-play
    delta or, for a linear hinge, |theta0|) used to normalize plots.
    """

    t: np.ndarray
    x: Optional[np.ndarray]
    theta: np.ndarray
    theta_dot: np.ndarray
    switch_times: np.ndarray
    method: str
    status: SimulationStatus
    reason: str
    speed: float
    x0: np.ndarray
    duration: float
    breakpoints: np.ndarray
    theta_scale: float
    theta_limit: float

    def __post_init__(self):
        object.__setattr__(self, "status", SimulationStatus(self.status))

    @property
    def t_end(self) -> float:
        return float(self.t[-1]) if self.t.size else 0.0

    def output(self, row) -> np.ndarray:
        """A linear output ``row . xi`` (e.g. a wing-tip deflection from the modal
        coordinates xi = x[:, n:2n]) over time; needs the states."""
        if self.x is None:
            raise ValueError("states were not kept (keep_states=False)")
        row = np.asarray(row, float)
        n = row.size
        return self.x[:, n:2 * n] @ row

    def plot(self, response=None, tip_row=None, tip_label="wing-tip deflection", tip_unit="m",
             window=None, family_label=None):
        """Time history of theta/delta (and of ``tip_row . xi`` if given), phase plot
        theta/delta vs theta'/delta, spectrum (see plotting/simulate.py); the matching
        LCO family is named ``family_label`` (default: the response's family text)."""
        from ..plotting.simulate import plot_simulation
        return plot_simulation(self, response=response, tip_row=tip_row, tip_label=tip_label,
                               tip_unit=tip_unit, window=window, family_label=family_label)


def theta_scale_of(hinge, theta0: float = 0.0) -> float:
    """The hinge's angle scale, rad: the smallest non-zero |breakpoint| (the free-play
    delta), else |theta0|, else 1."""
    bp = np.abs(np.asarray(hinge.breakpoints, float))
    bp = bp[bp > 0]
    if bp.size:
        return float(bp.min())
    return abs(float(theta0)) or 1.0


#: highest output sampling rate, Hz (the case's cost estimate bounds the samples of a
#: response by it: cases.limits.MAX_SAMPLE_RATE_HZ, kept equal by a test)
MAX_SAMPLE_RATE_HZ = 20000.0


def sample_rate(flow: ExactFlow, samples_per_period: float = 16.0,
                minimum: float = 400.0, maximum: float = MAX_SAMPLE_RATE_HZ) -> float:
    """Output sampling rate, Hz: ``samples_per_period`` per period of the highest
    damped frequency of the regions' linear systems (within [minimum, maximum])."""
    fmax = max(float(np.abs(np.linalg.eigvals(A).imag).max()) for A in flow.system.A) / (2 * np.pi)
    return float(np.clip(samples_per_period * fmax, minimum, maximum))


def simulate(model, speed: float, hinge, x0, duration: float, method: str = "exact",
             fs: Optional[float] = None, rtol: float = 1e-8, atol: Optional[float] = None,
             theta_limit: Optional[float] = None, keep_states: bool = True,
             flow: Optional[ExactFlow] = None) -> SimulationResult:
    """Integrate the nonlinear model at ``speed`` (m/s) with hinge law ``hinge`` from the
    state ``x0`` over ``duration`` s.

    ``method``: "exact" (piecewise-linear flow, event times to machine precision),
    "RK45" or "DOP853" (scipy, ``rtol``/``atol``, restarted at the switches). ``fs``:
    output rate (Hz, default :func:`sample_rate`); ``theta_limit`` (rad, default
    ``DIVERGENCE_FACTOR`` x the hinge scale): the record stops there with status
    "diverged". ``flow``: a prebuilt :class:`ExactFlow` of the same speed and hinge
    (maps reuse it across initial conditions)."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}")
    x0 = np.asarray(x0, float)
    system = flow.system if flow is not None else piecewise_system(model, speed, hinge)
    if flow is None:
        flow = ExactFlow(system)
    scale = theta_scale_of(hinge, float(system.C @ x0))
    limit = DIVERGENCE_FACTOR * scale if theta_limit is None else float(theta_limit)
    rate = sample_rate(flow) if fs is None else float(fs)
    n = int(np.floor(duration * rate + 1e-9)) + 1
    t = np.arange(n) / rate
    if method == "exact":
        r = flow.propagate(x0, duration, t_eval=t, theta_limit=limit, states=keep_states)
        th, thd = r.theta, r.theta_dot
    else:
        r = integrate_events(system, x0, duration, method=method, rtol=rtol, atol=atol,
                             t_eval=t, theta_limit=limit)
        th = r.x @ system.C
        xdot = r.x @ model.A0(speed).T + np.outer(hinge(th), model.B)
        thd = xdot @ system.C
    status, reason = SimulationStatus.COMPLETED, ""
    if r.status is FlowStatus.THETA_LIMIT:
        status = SimulationStatus.DIVERGED
        reason = (f"|theta| exceeded {limit:.4g} rad ({limit / scale:.4g} x scale) "
                  f"at t = {r.t_end:.4g} s")
    elif r.status is not FlowStatus.COMPLETED:
        status = SimulationStatus.FAILED
        reason = f"{r.reason}; the record ends at t = {r.t_end:.4g} s"
    x = r.x if keep_states else None
    return SimulationResult(t=r.t, x=x, theta=th, theta_dot=thd, switch_times=r.switch_times,
                            method=method, status=status, reason=reason, speed=float(speed),
                            x0=x0.copy(), duration=float(duration),
                            breakpoints=np.asarray(system.breakpoints, float), theta_scale=scale,
                            theta_limit=limit)
