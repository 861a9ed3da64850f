"""The grazing point where an orbit's last excursion vanishes and the orbit is left in
one region: there it is a periodic orbit of that region's affine flow, x(t) = x_eq +
Re(a v e^{i omega t}), which exists only where a pair of the region matrix's eigenvalues
lies on the imaginary axis (the region's own linear flutter point), with its extremum of
theta on the breakpoint. It is located as that crossing (Brent's method on the
eigenvalue's real part) and built in closed form where the continuation's event
location does not converge: the switching problem is singular there (the excursion's
two crossings coincide at a tangency). periodic/branch.py calls it at such an end.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from scipy.optimize import brentq

from .switching import SwitchingOrbit, SwitchingProblem

#: the crossing is searched up to this fraction of the parameter beyond the last orbit
SEARCH = 0.05


def leaving_orbit(problem: SwitchingProblem, last: SwitchingOrbit, previous: SwitchingOrbit,
                  k: int, residual_tol: float = 1e-7) -> Optional[SwitchingOrbit]:
    """The orbit of ``problem``'s two-segment sequence at the grazing point where its
    excursion (segment k) has vanished, beyond ``last`` in the direction from
    ``previous`` to it: segment k of zero length, the other the region's half period
    (mirror) or period; None where the sequence is not of two segments, no eigenvalue
    crossing is bracketed, or the orbit built there does not solve the problem (scaled
    residual above ``residual_tol``)."""
    seq = last.sequence
    if seq.m != 2:
        return None
    j = 1 - k
    region = seq.regions[j]
    omega = 2.0 * np.pi / last.period
    value = _crossing(problem, region, omega, last.value, last.value - previous.value)
    if value is None:
        return None
    rs = problem.regions(value)
    x0, w = _tangent_state(rs.flows[region], float(rs.breakpoints[seq.levels[j]]), omega)
    if x0 is None:
        return None
    tau = np.zeros(2)
    tau[j] = (np.pi if seq.mirror else 2.0 * np.pi) / w
    u, p = problem.pack(x0, tau, value)
    F = problem.evaluate(u, p, jacobian=False).F
    if not np.all(np.isfinite(F)) or float(np.max(np.abs(F))) > residual_tol:
        return None
    return problem.orbit(u, p, float(np.max(np.abs(F))))


def _growth(problem: SwitchingProblem, region: int, omega: float, value: float) -> float:
    """Real part of the eigenvalue of the region's matrix at ``value`` nearest to i omega."""
    lam = np.linalg.eigvals(np.asarray(problem.family.at(value).A[region], float))
    return float(lam[np.argmin(np.abs(lam - 1j * omega))].real)


def _crossing(problem, region, omega, start: float, step: float) -> Optional[float]:
    """The parameter beyond ``start`` (in the direction of ``step``) where the growth of
    the region's eigenvalue nearest i omega changes sign, found by steps doubling from
    |step| up to :data:`SEARCH` of the parameter, then Brent's method to 1e-13 of it;
    None if not bracketed."""
    if not step:
        return None
    g0 = _growth(problem, region, omega, start)
    h, limit = abs(step), SEARCH * max(abs(start), 1.0)
    while h <= limit:
        end = start + np.sign(step) * h
        if np.sign(_growth(problem, region, omega, end)) != np.sign(g0):
            lo, hi = sorted((start, end))
            return float(brentq(lambda v: _growth(problem, region, omega, v), lo, hi,
                                xtol=1e-13 * max(abs(start), 1.0), rtol=4 * np.finfo(float).eps))
        h *= 2.0
    return None


def _tangent_state(flow, level: float, omega: float):
    """(state, frequency) of the region's periodic orbit x_eq + Re(a v e^{i w t}) (on the
    :class:`~.flows.RegionFlow` ``flow``: v the eigenvector of the eigenvalue nearest
    i omega, w its imaginary part) at its extremum of theta = C x on ``level``:
    theta(0) = level, theta'(0) = 0; (None, None) where theta_eq lies on the level or
    the mode does not move theta."""
    i = int(np.argmin(np.abs(flow.lam - 1j * omega)))
    v, w = flow.V[:, i], float(abs(flow.lam[i].imag))
    cv = complex(flow.g[i])
    span = level - flow.theta_eq
    if not abs(cv) > 0 or span == 0.0:
        return None, None
    a = span * np.conj(cv) / abs(cv) ** 2
    return flow.x_eq + np.real(a * v), w
