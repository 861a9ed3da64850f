"""Periodic orbits by single shooting on the exact piecewise-linear flow
(simulate/exact.py), Newton on the state and the period (Seydel, Practical Bifurcation
and Stability Analysis, 3rd ed., sec. 7.3): ``phi_T(x0) - x0 = 0`` with the phase
condition ``(x0 - x_ref) . f(x_ref) = 0``, the monodromy (the product of the regions'
exponentials: the saltation matrices of a continuous vector field are the identity)
in the Jacobian. Independent of the switching-time problem (switching.py): it needs no
switching sequence, and checks it.
"""
from __future__ import annotations

import numpy as np

from ..simulate.exact import FlowStatus
from .floquet import ordered_multipliers
from .orbit import PeriodicOrbit


def orbit_theta(flow, x0, period, samples: int = 512):
    """(min, max) of theta over one period of the exact flow (see :func:`theta_extremes`)."""
    t = np.linspace(0.0, period, samples + 1)
    res = flow.propagate(x0, period, t_eval=t, states=False)
    return theta_extremes(res.t, res.theta, res.theta_dot)


def theta_extremes(t, theta, theta_dot):
    """(min, max) of theta from samples of theta and theta' over one period: at the
    extreme sample, the cubic Hermite interpolant on the neighbouring interval where
    theta' changes sign is maximized (error O(h^4))."""
    out = []
    for sgn in (-1.0, 1.0):
        y = sgn * theta
        j = int(np.argmax(y[:-1]))
        best = y[j]
        for a in (j - 1, j):
            b = a + 1
            if a < 0 or b >= y.size:
                continue
            da, db = sgn * theta_dot[a], sgn * theta_dot[b]
            if not (da >= 0 >= db):
                continue
            h = t[b] - t[a]
            # Hermite cubic p(s), s in [0, 1]: p' = 0 from a quadratic
            ya, yb, ma, mb = y[a], y[b], h * da, h * db
            c1, c2 = ma, 3 * (yb - ya) - 2 * ma - mb
            c3 = 2 * (ya - yb) + ma + mb
            roots = np.roots([3 * c3, 2 * c2, c1]) if abs(c3) + abs(c2) > 0 else np.array([])
            for s_ in roots:
                if abs(s_.imag) < 1e-12 and 0 <= s_.real <= 1:
                    s_ = s_.real
                    best = max(best, ya + c1 * s_ + c2 * s_ ** 2 + c3 * s_ ** 3)
        out.append(sgn * best)
    return out[0], out[1]


def shoot(flow, x_guess, period_guess: float, tol: float = 1e-10, max_iter: int = 15) -> PeriodicOrbit:
    """Exact periodic orbit of the exact flow ``flow`` (simulate.exact.ExactFlow) near
    ``(x_guess, period_guess)``; Newton converges when the relative return error is
    below ``tol``."""
    sys = flow.system
    N = sys.n_states
    xref = np.asarray(x_guess, float).copy()
    fref = sys.rhs(xref)
    x, T = xref.copy(), float(period_guess)
    scale = np.linalg.norm(xref) or 1.0
    res_norm, it, reason = np.inf, 0, ""
    Mono = None
    for it in range(1, max_iter + 1):
        r = flow.propagate(x, T, jacobian=True, states=False)
        if r.status is not FlowStatus.COMPLETED:
            reason = f"the flow stopped ({r.status.value}{': ' + r.reason if r.reason else ''})"
            break
        Mono = r.jacobian
        res = r.x_end - x
        res_norm = float(np.linalg.norm(res) / scale)
        if res_norm < tol:
            break
        fT = sys.rhs(r.x_end)
        Jac = np.zeros((N + 1, N + 1))
        Jac[:N, :N] = Mono - np.eye(N)
        Jac[:N, N] = fT
        Jac[N, :N] = fref
        rhs = -np.concatenate([res, [fref @ (x - xref)]])
        try:
            d = np.linalg.solve(Jac, rhs)
        except np.linalg.LinAlgError:
            reason = "singular shooting Jacobian"
            break
        # damp steps that would change the period by more than 20 %
        lam = min(1.0, 0.2 * T / abs(d[N])) if d[N] != 0 else 1.0
        x = x + lam * d[:N]
        T = T + lam * d[N]
        if not T > 0:
            reason = "the period became negative"
            break
    else:
        reason = f"no convergence in {max_iter} Newton iterations (residual {res_norm:.3g})"
    converged = res_norm < tol
    if converged:
        reason = ""
    if Mono is None or not np.all(np.isfinite(Mono)):
        mult = np.full(N, np.nan + 0j)
        if converged:
            converged, reason = False, "the monodromy overflowed"
    else:
        mult = ordered_multipliers(Mono)
    maxmod = float(np.max(np.abs(mult[1:]))) if N > 1 else 0.0
    try:
        rng = orbit_theta(flow, x, T) if converged else (np.nan, np.nan)
    except ValueError:
        rng = (np.nan, np.nan)
    return PeriodicOrbit(x, T, mult, maxmod, bool(maxmod < 1.0), float(max(abs(rng[0]), abs(rng[1]))),
                         rng, converged, res_norm, it, reason, "flow", Mono)


def switches_of(flow, x0, period: float):
    """The switching sequence of the periodic orbit through ``x0`` (period s) of the exact
    flow ``flow``, for the switching-time problem (switching.py): ``(X, durations, regions,
    levels)`` -- the states (rows) at its crossings of a breakpoint, in order from the
    first after t = 0, the durations (s) of the segments that start at each crossing, each
    segment's region and the index of the breakpoint crossed at its start; None where
    theta crosses no breakpoint or the flow stops."""
    one = flow.propagate(x0, period, states=False)
    ts = np.asarray(one.switch_times, float)
    if one.status is not FlowStatus.COMPLETED or ts.size < 2:
        return None
    at = flow.propagate(x0, float(ts[-1]), t_eval=ts)
    bp = flow.breakpoints
    levels = np.argmin(np.abs(at.theta[:, None] - bp[None, :]), axis=1)
    durations = np.diff(np.append(ts, ts[0] + period))
    return at.x, durations, np.asarray(one.regions[1:], int), levels
