"""The lowest LCO speed by optimisation: minimize the speed U over the
harmonic-balance solutions,

    min U   subject to   R(q, omega, U) = 0,   theta_peak >= delta,   theta1 <= amplitude_max delta,

with IPOPT (Waechter & Biegler 2006, interior point) through ``casadi.nlpsol``. The
equations are :class:`~lco_continuation.hb.problem.HarmonicBalance`'s residual with its
exact Jacobian, given to CasADi as a :class:`casadi.Callback` (the exact moment
coefficients depend on the switching phases, which are not CasADi expressions), with
theta_peak and its gradient (the basis at the peak's phase). The lower bound is on
theta_peak, the condition for the orbit to reach the gap edges: a bound theta1 >= delta
would cut the branches where higher harmonics carry theta over the edges with
theta1 < delta (the reference wing's LCO 1: theta1 = delta at 103 m/s with theta_peak
1.03 delta), and from seeds below it IPOPT wanders off. The Hessian of the Lagrangian
is limited-memory BFGS, and where that does not succeed CasADi's finite differences of
the analytic Jacobian. IPOPT is a local method: seeded far from the fold (e.g. at a
coarse describing-function point) it may step across the fold into the region without
solutions, so it is seeded on a traced branch (:func:`lowest_lco_speed_on_branch`: at
its lowest located fold, else its slowest point) with a small initial barrier parameter
(so that it stays there rather than first moving into the interior). Seeded at the
fold, IPOPT checks that the continuation's fold is a local minimum of U on the balance
(it would move on to a lower point or a bound); it does not find the fold by itself.
On the one-dimensional solution curve a local minimum of U is either a fold (the LCO onset speed of that
family: dU/ds = 0, the turning point that continuation locates) or the grazing end
(theta_peak = delta: the branch is born at the in-gap flutter speed with U increasing
with amplitude). Tang, Dowell & Virgin (1998)'s rule (nonlinear/describing.py
``tang_rule``) estimates the same speed from the linear model.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..continuation import ContinuationOptions, correct
from . import fourier
from .problem import HarmonicBalance


_ACCEPTED = ("Solve_Succeeded", "Solved_To_Acceptable_Level", "Search_Direction_Becomes_Too_Small")


@dataclass(frozen=True, eq=False)
class LowestSpeedResult:
    """``speed`` (m/s), ``frequency_hz``, ``theta1`` and ``theta_peak`` (rad, of the
    harmonic-balance orbit) at the minimum; ``success`` and IPOPT's ``status`` and
    ``iterations``; ``active`` names a bound that holds at the minimum ("grazing":
    theta_peak = delta, "amplitude_max", "speed_range") or is None (a fold), or
    "table_k_max" (then not a success) where the minimum lies beyond the tabulated
    reduced frequencies;
    ``coefficients`` q (rad) of theta; ``harmonics``."""

    speed: float
    frequency_hz: float
    theta1: float
    theta_peak: float
    success: bool
    status: str
    iterations: int
    active: Optional[str]
    coefficients: np.ndarray
    harmonics: int

    def summary(self) -> dict:
        return {"speed": self.speed, "frequency_hz": self.frequency_hz, "theta1": self.theta1,
                "theta_peak": self.theta_peak, "success": self.success, "status": self.status,
                "iterations": self.iterations, "active_bound": self.active,
                "harmonics": self.harmonics}


def _constraints(hb: HarmonicBalance, z):
    """[R(z); theta_peak / delta] and its Jacobian (z = [u, p] scaled)."""
    u, p = z[:-1], z[-1]
    R, J = hb.residual_and_jacobian(u, p)
    d = hb.theta_scale
    g = np.append(R, hb.theta_peak(u) / d)
    G = np.vstack([J, np.append(hb.theta_peak_gradient(u) / d, 0.0)])
    return g, G


def _callbacks(hb: HarmonicBalance):
    """CasADi Callbacks g(z) and dg/dz: the scaled harmonic-balance residual R and
    theta_peak / delta (bounded below by 1: the orbit reaches the gap edges). IPOPT asks
    for both at the same z and one evaluation gives both: the last is kept."""
    import casadi as ca
    nz, nr = hb.n_unknowns + 1, hb.n_unknowns + 1
    last = {}

    def evaluate(arg):
        z = np.array(arg[0], float).ravel()
        key = z.tobytes()
        if last.get("key") != key:
            last["key"], last["value"] = key, _constraints(hb, z)
        return last["value"]

    class Jac(ca.Callback):
        def __init__(self, name, opts={}):
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self):
            return 2

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(nz, 1) if i == 0 else ca.Sparsity(nr, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(nr, nz)

        def eval(self, arg):
            return [evaluate(arg)[1]]

    class Res(ca.Callback):
        def __init__(self, name, opts={}):
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(nz, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(nr, 1)

        def eval(self, arg):
            return [evaluate(arg)[0]]

        def has_jacobian(self):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            # second derivatives (the Lagrangian's Hessian) by CasADi's finite
            # differences of the analytic Jacobian
            self._jac = Jac(name, dict(opts, enable_fd=True))
            return self._jac

    return Res("hb_residual")


def lowest_lco_speed(model, hinge, seed: Sequence[float], harmonics: int = 9,
                     speed_range: Sequence[float] = (0.0, np.inf), amplitude_max: float = 20.0,
                     tol: float = 1e-10, max_iter: int = 300, coefficients=None,
                     max_iter_exact_hessian: int = 40) -> LowestSpeedResult:
    """The lowest speed (m/s) of the LCO family through ``seed = (amplitude rad,
    omega rad/s, speed m/s)``, with ``harmonics`` H, speeds within ``speed_range``,
    theta_peak at least delta and theta1 at most ``amplitude_max`` delta. IPOPT runs
    with limited-memory BFGS first (at most ``max_iter`` iterations), then where that
    fails with the finite-difference Hessian (at most ``max_iter_exact_hessian``
    iterations: a bound on the work, not on the time, so that the result does not depend
    on the machine's load; about 2 s per iteration at H = 51-63 on the reference wing).
    A minimum is accepted with IPOPT's tolerance or its acceptable level, and the
    balance's residual within :func:`_feasible`'s. The seed (the one-harmonic orbit of
    that amplitude, or theta's ``coefficients`` q if given, e.g. a point of a traced
    branch) is first corrected to a harmonic-balance solution at its amplitude."""
    A, w, U = (float(x) for x in seed)
    lo, hi = float(speed_range[0]), float(speed_range[1])
    span = (hi - lo) if np.isfinite(hi - lo) and hi > lo else max(U, 1.0)
    hb = HarmonicBalance(model, hinge, harmonics, omega_scale=w, parameter_scale=span / 10.0)
    u0, p0 = _seed_point(hb, A, w, U, coefficients, harmonics)
    con = np.zeros(hb.n_unknowns + 1)
    con[1] = 1.0                                 # hold theta1 while correcting
    u, p, ok, res, _ = correct(hb.continuation_problem(), u0, p0,
                               ContinuationOptions(newton_max_iter=30, newton_tol=1e-9), constraint=con)
    if not ok:
        return LowestSpeedResult(np.nan, np.nan, np.nan, np.nan, False,
                                 f"seed not on a harmonic-balance solution (residual {res:.3g})", 0,
                                 None, hb.coefficients(u0), harmonics)
    nz = hb.n_unknowns + 1
    lbx = np.full(nz, -np.inf)
    ubx = np.full(nz, np.inf)
    lbx[1], ubx[1] = 0.0, amplitude_max          # theta1 / delta (b_1 = 0, a_1 >= 0)
    lbx[-2], ubx[-2] = 0.25, 4.0                 # omega / omega_seed
    lbx[-1] = lo / hb.parameter_scale
    ubx[-1] = hi / hb.parameter_scale if np.isfinite(hi) else np.inf
    u, p, success, status, iterations = _minimise_speed(hb, np.clip(np.append(u, p), lbx, ubx), lbx, ubx,
                                                        tol, max_iter, max_iter_exact_hessian)
    active, success, status = _active_bound(model, hb, u, p, lbx, ubx, amplitude_max, success, status)
    return LowestSpeedResult(hb.speed_at(p), hb.omega(u) / (2 * np.pi), hb.theta1(u), hb.theta_peak(u),
                             success, status, iterations,
                             active, hb.coefficients(u), harmonics)


def _seed_point(hb, A, w, U, coefficients, harmonics):
    """The balance's unknowns at the seed: theta's ``coefficients`` q, else the
    one-harmonic orbit of amplitude A (at least just beyond the gap)."""
    if coefficients is None:
        return hb.seed(max(A, hb.theta_scale * (1 + 1e-6)), w, U)
    q = np.array(coefficients, float)
    if q.size != hb.n_q:
        raise ValueError(f"coefficients need {hb.n_q} entries (H = {harmonics})")
    return hb.pack(q, w, U)


def _minimise_speed(hb, z0, lbx, ubx, tol, max_iter, max_iter_exact_hessian):
    """IPOPT from ``z0`` within the bounds: (u, p, success, status, iterations)."""
    import casadi as ca
    X = ca.MX.sym("z", z0.size)
    # the balance's equations, and theta_peak >= delta: the orbit reaches the gap edges
    # (a bound theta1 >= delta instead cut the branches where the higher harmonics carry
    # theta over the edge with theta1 < delta); the upper bound is on theta1 (smooth;
    # theta_peak's location jumps between ripples at large amplitude)
    lbg = np.append(np.zeros(hb.n_unknowns), 1.0)
    ubg = np.append(np.zeros(hb.n_unknowns), np.inf)
    res_cb = _callbacks(hb)         # referenced while the solver lives (a CasADi callback)
    nlp = {"x": X, "f": X[-1], "g": res_cb(X)}
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": tol,
            "ipopt.constr_viol_tol": 1e-10, "ipopt.max_iter": max_iter,
            # seeded at (or next to) the minimum: a small initial barrier keeps IPOPT
            # there instead of pushing the iterate into the interior first
            "ipopt.mu_init": 1e-6, "ipopt.bound_push": 1e-9, "ipopt.bound_frac": 1e-9}
    iterations = 0
    for hessian in ("limited-memory", "exact"):
        # limited-memory BFGS first (no second derivatives: ~0.1 s); where it does not
        # succeed, the Lagrangian's Hessian by CasADi's finite differences of the
        # analytic Jacobian (one Jacobian per unknown per iteration: seconds at H = 51),
        # bounded in iterations (IPOPT then says Maximum_Iterations_Exceeded)
        solver = ca.nlpsol("lowest_lco_speed", "ipopt", nlp,
                           dict(opts, **{"ipopt.hessian_approximation": hessian},
                                **({"ipopt.max_iter": max_iter_exact_hessian} if hessian == "exact" else {})))
        sol = solver(x0=z0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        st = solver.stats()
        iterations += int(st.get("iter_count", 0))
        status = str(st.get("return_status", ""))
        z = np.array(sol["x"]).ravel()
        u, p = z[:-1], z[-1]
        # at an active bound with a kinked residual (grazing) IPOPT may end on "search
        # direction too small": a feasible point it cannot improve
        success = status in _ACCEPTED and _feasible(hb, u, p)
        if success:
            break
    return u, p, success, status, iterations


def _feasible(hb, u, p) -> bool:
    """The balance's scaled residual at most 1e-8 of the unknowns' size (at least 1):
    the residual's round-off grows with the amplitude (on the reference wing's
    flutter-mode family at theta1 = 20 delta, Newton stalls at 9e-8 and IPOPT ends at
    2-5e-8)."""
    viol = float(np.max(np.abs(hb.residual_and_jacobian(u, p)[0])))
    return viol <= 1e-8 * max(1.0, float(np.max(np.abs(u))))


def _active_bound(model, hb, u, p, lbx, ubx, amplitude_max, success, status):
    """The bound that holds at the minimum (None: a fold), and the verdict: beyond the
    tabulated reduced frequencies (the rational approximation extrapolates) the
    minimum is not a result (an inequality constraint there made IPOPT fail from good
    seeds)."""
    active = None
    if hb.theta_peak(u) / hb.theta_scale <= 1.0 + 1e-6:
        active = "grazing"
    elif u[1] >= amplitude_max - 1e-6:
        active = "amplitude_max"
    elif p <= lbx[-1] + 1e-9 or p >= ubx[-1] - 1e-9:
        active = "speed_range"
    k_max = None if getattr(model, "k", None) is None else float(np.max(model.k))
    if k_max is not None and hb.omega(u) * model.b_ref / hb.speed_at(p) > k_max * (1 + 1e-9):
        return "table_k_max", False, status + " (minimum beyond the tabulated reduced frequencies)"
    return active, success, status


def lowest_lco_speed_on_branch(model, hinge, branch, speed_range=(0.0, np.inf),
                               amplitude_max: float = 20.0) -> LowestSpeedResult:
    """:func:`lowest_lco_speed` seeded on a traced harmonic-balance branch
    (:class:`~lco_continuation.hb.tracing.LCOBranch`; its harmonics, its coefficients
    there) at its lowest located fold where that lies at or below the branch's slowest
    point, else at that point (:func:`_branch_seed`)."""
    H = branch.harmonics
    theta1, w, U, q = _branch_seed(branch)
    return lowest_lco_speed(model, hinge, (theta1, w, U), H, speed_range, amplitude_max, coefficients=q)


def _branch_seed(branch):
    """(theta1 rad, omega rad/s, speed m/s, theta's coefficients q rad) of the seed on
    ``branch``: the lowest fold its continuation located among its points, if not above
    its slowest point (seeded there, IPOPT's limited-memory BFGS converges in tens of
    iterations; from the slowest point beside it, 0.2 % above on the reference wing's
    LCO 1 at H = 63, it did not in 300), else the slowest point."""
    cb = branch.continuation
    ci = branch.continuation_index
    j = int(np.argmin(branch.speed))
    k = int(ci[j]) if ci is not None else j
    u, w, U = cb.u[k], float(cb.monitor["omega"][k]), float(cb.monitor["speed"][k])
    own = set(int(i) for i in (ci if ci is not None else range(len(cb.p))))
    folds = [sp for sp in cb.special_points if sp.type == "fold" and sp.located
             and {sp.index, sp.index + 1} <= own and float(sp.monitor["speed"]) <= U]
    if folds:
        sp = min(folds, key=lambda f: float(f.monitor["speed"]))
        u, w, U = sp.u, float(sp.monitor["omega"]), float(sp.monitor["speed"])
    q = _theta_coefficients(branch, u)
    return float(np.hypot(q[1], q[2])), w, U, q


def _theta_coefficients(branch, u) -> np.ndarray:
    """Theta's coefficients q (rad) of the branch's continuation unknowns ``u`` (scaled
    by delta, b_1 = 0 left out, omega last)."""
    return fourier.from_unknowns(u, branch.harmonics, branch.freeplay)
