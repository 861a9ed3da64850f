"""Periodic orbits of a continuous piecewise-affine system as a boundary-value problem
in the switching times: the unknowns are the state x_0 at the first switch and the
durations tau_k of the segments between switches (multiple shooting with the switching
times as unknowns; Leine & Nijmeijer 2004, sec. 3.4), for a given
:class:`~lco_continuation.periodic.sequence.SwitchingSequence`.

With ``x_{k+1} = x_eq + e^{A_k tau_k} (x_k - x_eq)`` on segment k's region, the equations
are the phase condition ``C x_0 = L_0`` (the orbit starts on a switching surface), the
switching conditions ``C x_k = L_k`` (k = 1..m-1) and the closing condition
``x_m = x_0`` (``x_m = -x_0`` for the half period of a mirror-symmetric orbit). The
Jacobian is exact: in x_0 the product of the exponentials, in tau_k the vector field
at the segment's end, in the parameter the Frechet derivative of the exponentials and
the equilibria's and breakpoints' derivatives (periodic/flows.py). The monodromy
matrix is the product of the segments' exponentials (saltation matrices are the
identity for a continuous vector field).

:class:`SwitchingProblem` poses it for the generic pseudo-arclength continuation in
scaled unknowns (states by their size on the orbit, durations by the period, the
parameter by a tenth of its range); it knows nothing of what the system models.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..continuation import ContinuationOptions, ContinuationProblem, correct
from .flows import region_flows
from .sequence import SwitchingSequence


@dataclass(frozen=True, eq=False)
class RegionSet:
    """The region flows of the family at one parameter ``value``, the ``breakpoints``
    and, for the parameter column of the Jacobian, the derivatives: per region the
    modal perturbation V^-1 A' V and x_eq', and the breakpoints' b'."""

    value: float
    flows: tuple
    breakpoints: np.ndarray
    dA_modal: tuple
    dx_eq: tuple
    dbreakpoints: np.ndarray

    @property
    def ok(self) -> bool:
        return all(f.ok for f in self.flows)


def region_set(family, value: float, scale=None) -> RegionSet:
    """The :class:`RegionSet` of ``family`` (model.piecewise.PiecewiseFamily) at ``value``."""
    system = family.at(value)
    flows = tuple(region_flows(system, scale=scale))
    dA, dc, dbp = family.derivative(value)
    dAm, dxe, cache = [], [], {}
    for fl, a, c in zip(flows, dA, dc):
        key = (id(fl.V), a.tobytes())
        if key not in cache:
            cache[key] = fl.modal_perturbation(a)
        dAm.append(cache[key])
        dxe.append(fl.equilibrium_derivative(a, c))
    return RegionSet(float(value), flows, np.asarray(system.breakpoints, float), tuple(dAm), tuple(dxe),
                     np.asarray(dbp, float))


@dataclass(frozen=True, eq=False)
class Segments:
    """One evaluation of the switching-time equations: residual ``F`` (N + m), Jacobian
    ``J`` (N + m, N + m + 1; the last column d/dp, physical units), the states at the
    switches ``X`` (m + 1, N) and the product of the segments' exponentials
    ``product`` (the monodromy from x_0, or its half with a mirror sequence)."""

    F: np.ndarray
    J: np.ndarray
    X: np.ndarray
    product: np.ndarray


def segments(regions: RegionSet, sequence: SwitchingSequence, x0, tau, jacobian: bool = True) -> Segments:
    """The switching-time equations (module docstring) at ``(x0, tau)``."""
    flows = regions.flows
    C = flows[0].C
    m, N = sequence.m, C.size
    sign = -1.0 if sequence.mirror else 1.0
    L = regions.breakpoints[list(sequence.levels)]
    dL = regions.dbreakpoints[list(sequence.levels)] if regions.dbreakpoints.size else np.zeros(m)
    X = np.empty((m + 1, N))
    X[0] = x0
    P = np.eye(N)
    D = np.zeros((N, m))                  # d x_k / d tau_j, j < k
    dp = np.zeros(N)                      # d x_k / dp
    J = np.zeros((N + m, N + m + 1))
    F = np.empty(N + m)
    F[0] = C @ x0 - L[0]
    J[0, :N] = C
    J[0, -1] = -dL[0]
    for k, r in enumerate(sequence.regions):
        fl = flows[r]
        Ph = fl.transition(tau[k])
        y = X[k] - fl.x_eq
        X[k + 1] = fl.x_eq + Ph @ y
        if jacobian:
            dxe = regions.dx_eq[r]
            dp = dxe - Ph @ dxe + fl.transition_derivative_times(tau[k], regions.dA_modal[r], y) + Ph @ dp
            D[:, :k] = Ph @ D[:, :k]
            D[:, k] = fl.field(X[k + 1])
        P = Ph @ P
        if k < m - 1:
            F[k + 1] = C @ X[k + 1] - L[k + 1]
            if jacobian:
                J[k + 1, :N] = C @ P
                J[k + 1, N:N + k + 1] = C @ D[:, :k + 1]
                J[k + 1, -1] = C @ dp - dL[k + 1]
    F[m:] = X[m] - sign * x0
    if jacobian:
        J[m:, :N] = P - sign * np.eye(N)
        J[m:, N:N + m] = D
        J[m:, -1] = dp
    return Segments(F, J, X, P)


def _key(u, p) -> bytes:
    return np.append(np.asarray(u, float), float(p)).tobytes()


def same_way_returns(regions: RegionSet, sequence: SwitchingSequence, X, rtol: float = 1e-3) -> list:
    """The segments k that start and end on one breakpoint with theta crossing it the
    same way at both ends, each faster than ``rtol`` of the fastest crossing of the
    orbit. No orbit of the system does that: an excursion beyond a breakpoint (or a
    dip back from it) leaves and returns in opposite directions, or touches it at both
    ends at once where it grazes. A segment of zero length at an ordinary crossing
    satisfies its two switching conditions trivially, and Newton may land there: a
    solution of the equations that is not an orbit."""
    flows = regions.flows
    C = flows[0].C
    m = sequence.m
    start = np.array([C @ flows[r].field(X[k]) for k, r in enumerate(sequence.regions)])
    end = np.array([C @ flows[r].field(X[k + 1]) for k, r in enumerate(sequence.regions)])
    tol = rtol * float(max(np.abs(start).max(), np.abs(end).max()))
    return [k for k in range(m) if sequence.segment(k)[1] == sequence.end_level(k)
            and start[k] * end[k] > 0 and min(abs(start[k]), abs(end[k])) > tol]


@dataclass(frozen=True, eq=False)
class SwitchingOrbit:
    """A solution of the switching-time problem: its ``sequence``, the state ``x0`` at
    the first switch, the ``durations``, the parameter ``value``, the states at the
    switches ``X`` and the segments' ``product`` (see :class:`Segments`), the
    ``regions`` (flows) it was solved with, and the final scaled residual."""

    sequence: SwitchingSequence
    x0: np.ndarray
    durations: np.ndarray
    value: float
    X: np.ndarray
    product: np.ndarray
    regions: RegionSet
    residual: float = 0.0

    @property
    def period(self) -> float:
        return float(np.sum(self.durations)) * (2.0 if self.sequence.mirror else 1.0)


def rotation(orbit: SwitchingOrbit, shift: int):
    """(sequence, x0, durations) of ``orbit`` started ``shift`` segments later
    (0 <= shift < m, or < 2 m for a mirror sequence: from the second half's switches on,
    whose states are the first half's mirrored, -X)."""
    m = orbit.sequence.m
    if not 0 <= shift < (2 * m if orbit.sequence.mirror else m):
        raise ValueError(f"shift {shift} out of range for {m} segments")
    x0 = orbit.X[shift] if shift <= m else -orbit.X[shift - m]
    return orbit.sequence.rotated(shift), np.array(x0, float), np.roll(orbit.durations, -(shift % m))


class SwitchingProblem:
    """The switching-time problem of ``family`` (model.piecewise.PiecewiseFamily: the
    systems along one parameter) with one ``sequence``, posed for
    :func:`~lco_continuation.continuation.continuation` in scaled unknowns
    ``u = [x0 / x_scale, tau / t_scale]`` and ``p = value / p_scale``; residual rows
    scaled by ``theta_scale`` (switching conditions) and ``x_scale`` (closing).
    ``balance_scale``: the states' balancing scale for the eigendecompositions (it does
    not change with the parameter). Region sets are cached by parameter value."""

    def __init__(self, family, sequence: SwitchingSequence, x_scale, t_scale: float, p_scale: float,
                 theta_scale: float, balance_scale=None, cache=None):
        self.family, self.sequence = family, sequence
        self.x_scale = np.asarray(x_scale, float)
        self.t_scale, self.p_scale, self.theta_scale = float(t_scale), float(p_scale), float(theta_scale)
        self.balance_scale = balance_scale
        self._cache = cache if cache is not None else {}
        N, m = self.x_scale.size, sequence.m
        self._col = np.concatenate([self.x_scale, np.full(m, self.t_scale), [self.p_scale]])
        self._row = np.concatenate([np.full(m, self.theta_scale), self.x_scale])
        self.n = N + m
        self._last = (None, None)         # the last evaluation: (key of (u, p), Segments)

    def rescaled(self, x_scale) -> "SwitchingProblem":
        """The same problem with the states scaled by ``x_scale`` (the region cache shared)."""
        return self._with(self.sequence, x_scale)

    def scaled_direction(self, t, other: "SwitchingProblem") -> np.ndarray:
        """The unit direction ``t`` (scaled unknowns and parameter of ``other``) in this
        problem's scaled unknowns."""
        d = np.asarray(t, float) * other._col / self._col
        return d / np.linalg.norm(d)

    def with_sequence(self, sequence: SwitchingSequence) -> "SwitchingProblem":
        """The same family and scales with another sequence (the region cache shared)."""
        return self._with(sequence, self.x_scale)

    def _with(self, sequence: SwitchingSequence, x_scale) -> "SwitchingProblem":
        return SwitchingProblem(self.family, sequence, x_scale, self.t_scale, self.p_scale,
                                self.theta_scale, self.balance_scale, self._cache)

    def regions(self, value: float) -> RegionSet:
        key = float(value)
        rs = self._cache.get(key)
        if rs is None:
            if len(self._cache) > 256:
                self._cache.clear()
            rs = self._cache[key] = region_set(self.family, key, self.balance_scale)
        return rs

    def pack(self, x0, tau, value):
        """Scaled ``(u, p)`` of a state, durations and parameter value."""
        return np.concatenate([np.asarray(x0, float), np.asarray(tau, float)]) / self._col[:-1], \
            float(value) / self.p_scale

    def unpack(self, u, p):
        """``(x0, tau, value)`` from scaled unknowns."""
        z = np.asarray(u, float) * self._col[:-1]
        N = self.x_scale.size
        return z[:N], z[N:], float(p) * self.p_scale

    def evaluate(self, u, p, jacobian: bool = True) -> Segments:
        x0, tau, value = self.unpack(u, p)
        rs = self.regions(value)
        if not rs.ok:
            raise np.linalg.LinAlgError(f"closed-form region flow ill-conditioned at {value:.6g}")
        s = segments(rs, self.sequence, x0, tau, jacobian)
        self._last = (_key(u, p), s)
        return s

    def _solution(self, u, p) -> Segments:
        """The segments at ``(u, p)``: those of the last evaluation where it was there (a
        converged correction ends on an evaluated point), else computed without the
        Jacobian (the states and the product are the same either way)."""
        key, s = self._last
        if key == _key(u, p):
            return s
        x0, tau, value = self.unpack(u, p)
        return segments(self.regions(value), self.sequence, x0, tau, jacobian=False)

    def _residual_and_jacobian(self, u, p):
        # a diverging Newton iterate overflows to inf/NaN, which the continuation reports
        # as a failed correction: no floating-point warnings
        with np.errstate(over="ignore", invalid="ignore"):
            s = self.evaluate(u, p)
            return s.F / self._row, s.J * self._col[None, :] / self._row[:, None]

    def inadmissible(self, u, p) -> str:
        """Why the solution ``(u, p)`` of the equations is not an orbit ("" if it is):
        a segment returning to its breakpoint the way it left (:func:`same_way_returns`)."""
        x0, tau, value = self.unpack(u, p)
        with np.errstate(over="ignore", invalid="ignore"):
            bad = same_way_returns(self.regions(value), self.sequence, self._solution(u, p).X)
        return (f"segment {bad[0]} returns to its breakpoint the way it left it "
                f"(duration {tau[bad[0]]:.3g} s)") if bad else ""

    def continuation_problem(self, name: str = "p") -> ContinuationProblem:
        return ContinuationProblem(lambda u, p: self._residual_and_jacobian(u, p)[0],
                                   lambda u, p: self._residual_and_jacobian(u, p)[1], self.n, name,
                                   residual_and_jacobian=self._residual_and_jacobian,
                                   parameter_scale=self.p_scale, inadmissible=self.inadmissible)

    def orbit(self, u, p, residual: float = 0.0) -> SwitchingOrbit:
        """The :class:`SwitchingOrbit` at scaled ``(u, p)``."""
        x0, tau, value = self.unpack(u, p)
        s = self._solution(u, p)
        rs = self.regions(value)
        return SwitchingOrbit(self.sequence, x0, tau, value, s.X, s.product, rs, float(residual))

    def _plain_newton(self, x0, tau, value, tol):
        opts = ContinuationOptions(newton_tol=tol, step_tol=1e-12, newton_max_iter=30)
        u0, p0 = self.pack(x0, tau, value)
        u, p, ok, res, _ = correct(self.continuation_problem(), u0, p0, opts)
        if not ok:
            return None
        orb = self.orbit(u, p, res)
        return orb if np.all(orb.durations > 0) else None

    def solve(self, x0, tau, value, tol: float = 1e-9, max_iter: int = 40) -> Optional[SwitchingOrbit]:
        """Newton at the fixed parameter ``value`` from ``(x0, tau)``; where full steps
        fail, damped: a step that
        does not reduce the scaled residual is halved (backtracking, Dennis & Schnabel,
        Numerical Methods for Unconstrained Optimization, 1983, sec. 6.3) and no
        duration may shrink by more than 90 % in one step (a rough seed of a short
        excursion). None if it does not converge to ``tol`` (scaled residual) with
        positive durations, or if the region flows at ``value`` have no well-conditioned
        closed form (a seed far outside the family, e.g. at a speed near zero)."""
        if not self.regions(value).ok:
            return None
        plain = self._plain_newton(x0, tau, value, tol)
        if plain is not None:
            return plain
        u, p = self.pack(x0, tau, value)
        N = self.x_scale.size
        F, J = self._residual_and_jacobian(u, p)
        merit = float(np.max(np.abs(F)))
        for _ in range(max_iter):
            if not np.isfinite(merit):
                return None
            if merit <= tol:
                break
            try:
                du = np.linalg.solve(J[:, :-1], -F)
            except np.linalg.LinAlgError:
                return None
            dt = du[N:]
            short = dt < 0
            alpha = min(1.0, float(np.min(0.9 * u[N:][short] / -dt[short]))) if short.any() else 1.0
            for _ in range(30):
                F1, J1 = self._residual_and_jacobian(u + alpha * du, p)
                m1 = float(np.max(np.abs(F1)))
                if np.isfinite(m1) and m1 < merit:
                    break
                alpha *= 0.5
            else:
                return None
            u, F, J, merit = u + alpha * du, F1, J1, m1
        if merit > tol or self.inadmissible(u, p):
            return None
        orb = self.orbit(u, p, merit)
        return orb if np.all(orb.durations > 0) else None


def state_scales(X) -> np.ndarray:
    """The states' scales of an orbit whose states at its switches are ``X`` (rows):
    each state's largest magnitude there, at least 1 % of the largest of all."""
    X = np.asarray(X, float)
    return np.maximum(np.abs(X).max(axis=0), 1e-2 * float(np.abs(X).max()))


def first_harmonic(orbit: SwitchingOrbit) -> complex:
    """theta's first Fourier coefficient c_1 = (2/T) int_0^T theta e^{-i omega t} dt
    (t from the first switch), closed-form: on each segment theta is a sum of
    exponentials. |c_1| is the first-harmonic amplitude."""
    seq, flows = orbit.sequence, orbit.regions.flows
    T = orbit.period
    omega = 2 * np.pi / T
    c1, t = 0j, 0.0
    for k, r in enumerate(seq.regions):
        fl, tau = flows[r], float(orbit.durations[k])
        w = fl.weights(orbit.X[k])
        z = fl.lam - 1j * omega
        seg = np.sum(w * np.expm1(z * tau) / z) + fl.theta_eq * np.expm1(-1j * omega * tau) / (-1j * omega)
        c1 += np.exp(-1j * omega * t) * seg
        t += tau
    if seq.mirror:
        c1 *= 2.0                  # the second half contributes the same
    return complex(2.0 * c1 / T)


def phase_zero_time(orbit: SwitchingOrbit) -> float:
    """The time after the first switch at which theta's first harmonic is at its cosine
    peak (the harmonic balance's phase zero), from :func:`first_harmonic`."""
    omega = 2 * np.pi / orbit.period
    return float((-np.angle(first_harmonic(orbit))) % (2 * np.pi) / omega)


def state_at(orbit: SwitchingOrbit, t: float) -> np.ndarray:
    """The state ``t`` seconds after the first switch (0 <= t < period)."""
    seq, flows = orbit.sequence, orbit.regions.flows
    sign, left = 1.0, float(t)
    for lap in range(2 if seq.mirror else 1):
        for k, r in enumerate(seq.regions):
            tau = float(orbit.durations[k])
            if left <= tau:
                return sign * flows[r].advance(orbit.X[k], left)
            left -= tau
        sign = -1.0
    return orbit.x0.copy()
