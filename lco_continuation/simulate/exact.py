"""Exact integration of a continuous piecewise-affine system (model/piecewise.py).

On region i (theta = C x between the region's breakpoints) the motion is linear,
``x' = A_i x + c_i``, so between switching times it is known in closed form:

* diagonalizable, well-conditioned ``A_i = V diag(lambda) V^-1`` (after diagonal
  balancing): ``x(t) = x_eq + Re(V (exp(lambda t) * u))`` with ``u = V^-1 (x0 - x_eq)``
  and the equilibrium ``x_eq = -A_i^-1 c_i``; the hinge angle
  ``theta(t) = C x_eq + Re(sum_k g_k u_k exp(lambda_k t))``, ``g = C V``, is a sum of
  exponentials that costs O(N) per evaluation;
* otherwise (defective or ill-conditioned eigenvectors, or a singular ``A_i`` with an
  affine term along its null space) the augmented matrix exponential
  ``[x; 1](t) = expm([[A_i, c_i], [0, 0]] t) [x0; 1]`` (Moler & Van Loan 2003,
  "Nineteen dubious ways...", method 3; scipy.linalg.expm, Al-Mohy & Higham 2009).

Switching times are found on this exact solution: theta and theta' are sampled at a
step ``h`` well below the shortest time scale of the region (``2 pi / max |lambda|``
divided by ``samples_per_period``), a sign change of the signed distance to a breakpoint
brackets a crossing, a derivative sign change with the distance near zero brackets an
extremum that is checked for a grazing crossing, and the crossing itself is solved with
a bracketed Newton iteration on the exact theta(t) to machine precision. The motion then restarts in
the neighbouring region from the exact switching state.

Because the hinge moment is continuous in theta, the vector field is continuous across
a switching surface, so the saltation matrix is the identity (Leine & Nijmeijer 2004,
"Dynamics and bifurcations of non-smooth mechanical systems", Sec. 3.5; di Bernardo et
al. 2008, "Piecewise-smooth dynamical systems", Sec. 2.5): the sensitivity
``d x_end / d x0`` is the product of the regions' matrix exponentials
``expm(A_i tau_i)`` in the order the segments are visited.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np
import scipy.linalg as sla

_EPS = np.finfo(float).eps


class FlowStatus(str, enum.Enum):
    """How a propagation ended (:attr:`FlowResult.status`)."""

    COMPLETED = "completed"
    THETA_LIMIT = "theta_limit"      # |theta| exceeded the requested limit: the motion diverges
    FAILED = "failed"                # FlowResult.reason says why


@dataclass(frozen=True, eq=False)
class FlowResult:
    """Result of :meth:`ExactFlow.propagate`.

    ``x_end`` (N,) state at ``t_end``; ``jacobian`` (N, N) ``d x_end / d x0`` (or None);
    ``switch_times`` (s) of the crossings of a breakpoint, increasing; ``regions`` the
    region index of each segment (``len(switch_times) + 1`` entries); ``t`` and ``x``
    ((len(t), N)) the states at the requested ``t_eval`` (None without, or with
    ``states=False``), ``theta`` and ``theta_dot`` (rad, rad/s) the hinge angle and its
    rate there (None without ``t_eval``); ``t_end`` the
    time reached (the requested duration unless stopped); ``status`` a
    :class:`FlowStatus`, with ``reason`` where it failed (too many switches, chattering
    at a grazing point, the reference integrator's failure).
    """

    x_end: np.ndarray
    jacobian: Optional[np.ndarray]
    switch_times: np.ndarray
    regions: np.ndarray
    t: Optional[np.ndarray] = None
    x: Optional[np.ndarray] = None
    t_end: float = 0.0
    status: FlowStatus = FlowStatus.COMPLETED
    theta: Optional[np.ndarray] = None
    theta_dot: Optional[np.ndarray] = None
    reason: str = ""

    def __post_init__(self):
        object.__setattr__(self, "status", FlowStatus(self.status))

    @property
    def segment_durations(self) -> np.ndarray:
        """Time spent in each segment, s."""
        edges = np.concatenate(([0.0], self.switch_times, [self.t_end]))
        return np.diff(edges)


class _EigenRegion:
    """Closed-form flow of ``x' = A x + c`` by the (balanced) eigendecomposition."""

    kind = "eigen"

    def __init__(self, A, c, C, lam, W, Winv, scale, M, h):
        self.lam = lam
        self.V = W * scale[:, None]                 # eigenvectors of A
        self.Vinv = Winv / scale[None, :]
        self.x_eq = np.real(np.linalg.solve(A, -c)) if np.any(c) else np.zeros(A.shape[0])
        self.theta_eq = float(C @ self.x_eq)
        self.g = C @ self.V                         # theta = theta_eq + Re(g . u)
        self.C = C
        self.A = A
        self.c = c
        self.h = h
        self.rate = float(np.abs(lam).max())
        self._L = np.stack([np.ones_like(lam), lam, lam ** 2, lam ** 3], axis=1)
        E = np.exp(np.outer(np.arange(M + 1) * h, lam))   # (M+1, N) grid of exp(lambda t)
        self._W = np.vstack([E, E * lam])           # theta and theta' on the grid
        self._Eblock = E[-1]

    def coords(self, x):
        return self.Vinv @ (x - self.x_eq)

    def state(self, u):
        return self.x_eq + np.real(self.V @ u)

    def states(self, u, tau):
        """States at the times ``tau`` (array) after the coordinates ``u``."""
        return self.x_eq + np.real(np.exp(np.outer(tau, self.lam)) * u @ self.V.T)

    def advance(self, u, tau):
        return u * np.exp(self.lam * tau)

    def thetas(self, u, tau):
        """theta and theta' at the times ``tau`` (array) after ``u``."""
        E = np.exp(np.outer(tau, self.lam))
        w = self.g * u
        return self.theta_eq + (E @ w).real, (E @ (w * self.lam)).real

    def advance_block(self, u):
        return u * self._Eblock

    def weights(self, u):
        """What :meth:`derivs_w` needs of the coordinates ``u`` (g * u)."""
        return self.g * u

    def derivs_w(self, w, tau):
        """theta and its first three derivatives at ``tau`` from :meth:`weights`."""
        d = ((w * np.exp(self.lam * tau)) @ self._L).real
        return self.theta_eq + d[0], d[1], d[2], d[3]

    def derivs(self, u, tau):
        """theta and its first three derivatives at ``tau`` after the coordinates ``u``."""
        return self.derivs_w(self.g * u, tau)

    def theta_scale(self, u):
        return float(np.abs(self.g * u).sum()) + abs(self.theta_eq)

    def grid(self, u):
        """theta and theta' at tau = 0, h, ..., M h."""
        v = np.real(self._W @ (self.g * u))
        m = v.size // 2
        return self.theta_eq + v[:m], v[m:]

    def transition(self, tau):
        return np.real((self.V * np.exp(self.lam * tau)) @ self.Vinv)


class _ExpmRegion:
    """Flow of ``x' = A x + c`` by the augmented matrix exponential (any A), computed in
    diagonally balanced coordinates ``z = D^-1 [x; 1]`` (the states' scales differ by
    orders of magnitude; balancing keeps expm's relative accuracy in every state)."""

    kind = "expm"

    def __init__(self, A, c, C, M, h):
        N = A.shape[0]
        Aa = np.zeros((N + 1, N + 1))
        Aa[:N, :N] = A
        Aa[:N, N] = c
        Ab, (sa, _) = sla.matrix_balance(Aa, permute=False, separate=True)
        self.Aa, self.Ab, self._sa = Aa, Ab, sa
        self.C = C
        self.A = A
        self.c = c
        self.h = h
        self.rate = float(np.abs(np.linalg.eigvals(A)).max())
        # the exponential of one sampling step (|Ab h| small: accurate to rounding; a
        # long-time expm of this stiff, non-normal matrix by scaling and squaring loses
        # accuracy), the grid by products of it
        self._step = sla.expm(Ab * h)
        Phi = np.empty((M + 1, N + 1, N + 1))
        Phi[0] = np.eye(N + 1)
        for j in range(M):
            Phi[j + 1] = self._step @ Phi[j]
        self._Phi = Phi
        self._M = M
        Ca = np.append(C, 0.0)
        # theta^(k) = Ca Aa^k [x; 1] = (Ca Aa^k D) z
        rows = [Ca]
        for _ in range(3):
            rows.append(rows[-1] @ Aa)
        self._Ca, self._Cd, self._Cdd, self._Cddd = (r * sa for r in rows)
        self._Wt = np.einsum("i,jik->jk", self._Ca, self._Phi)   # (M+1, N+1): theta rows
        self._Wd = np.einsum("i,jik->jk", self._Cd, self._Phi)   # theta' rows

    def coords(self, x):
        return np.append(x, 1.0) / self._sa

    def state(self, z):
        return (z * self._sa)[:-1]

    def _expm(self, tau):
        """expm(Ab tau) as grid powers of the step times a short exponential."""
        tau = float(tau)
        n = int(tau // self.h)
        rest = tau - n * self.h
        E = sla.expm(self.Ab * rest) if rest > 0 else np.eye(self.Ab.shape[0])
        M = self._M
        while n > M:
            E = E @ self._Phi[M]
            n -= M
        return E @ self._Phi[n]

    def _many(self, z, tau):
        """Augmented states at the increasing times ``tau`` (vectorized: grid powers
        and a batch of short exponentials)."""
        tau = np.atleast_1d(np.asarray(tau, float))
        out = np.empty((tau.size, z.size))
        if tau.size == 0:
            return out
        n = np.floor(tau / self.h).astype(int)
        rest = tau - n * self.h
        M = self._M
        blk, k = np.divmod(n, M)
        zb = z.copy()
        b_done = 0
        for b in np.unique(blk):
            while b_done < b:
                zb = self._Phi[M] @ zb
                b_done += 1
            for lo in range(0, tau.size, 2048):
                sel = np.flatnonzero(blk[lo:lo + 2048] == b) + lo
                if sel.size == 0:
                    continue
                zn = self._Phi[k[sel]] @ zb                        # (m, N+1)
                E = sla.expm(self.Ab[None] * rest[sel, None, None])
                out[sel] = np.einsum("tij,tj->ti", E, zn)
        return out

    def states(self, z, tau):
        return (self._many(z, tau) * self._sa)[:, :-1]

    def advance(self, z, tau):
        return self._expm(tau) @ z

    def thetas(self, z, tau):
        Z = self._many(z, tau)
        return Z @ self._Ca, Z @ self._Cd

    def advance_block(self, z):
        return self._Phi[-1] @ z

    def weights(self, z):
        return z

    def derivs_w(self, z, tau):
        """theta and its first three derivatives at ``tau`` after the augmented state."""
        zt = self._expm(tau) @ z
        return (float(self._Ca @ zt), float(self._Cd @ zt), float(self._Cdd @ zt),
                float(self._Cddd @ zt))

    derivs = derivs_w

    def theta_scale(self, z):
        return float(np.abs(self._Ca * z).sum())

    def grid(self, z):
        return self._Wt @ z, self._Wd @ z

    def transition(self, tau):
        sa = self._sa[:-1]
        return self._expm(tau)[:-1, :-1] * sa[:, None] / sa[None, :]


def _sampling_step(lam, samples_per_period=16):
    """Sampling step (s): the shortest time scale 2 pi / max|lambda| / samples."""
    rate = float(np.max(np.abs(lam))) if lam.size else 0.0
    return 2 * np.pi / rate / samples_per_period if rate > 0 else 1.0


@dataclass(frozen=True, eq=False)
class ExactFlow:
    """Exact flow of a :class:`~lco_continuation.model.piecewise.PiecewiseAffineSystem`.

    ``block`` samples are evaluated per vectorized step; ``max_condition`` is the largest
    condition number of the (balanced, column-normalized) eigenvector matrix accepted
    for the closed form before the augmented matrix exponential is used.
    """

    system: object
    block: int = 64
    max_condition: float = 1e6
    samples_per_period: int = 16
    _regions: Tuple = field(init=False, repr=False)

    def __post_init__(self):
        regions = []
        C = np.asarray(self.system.C, float)
        for A, c in zip(self.system.A, self.system.c):
            regions.append(_make_region(np.asarray(A, float), np.asarray(c, float), C,
                                        self.block, self.max_condition, self.samples_per_period))
        object.__setattr__(self, "_regions", tuple(regions))

    @property
    def n_states(self) -> int:
        return self.system.n_states

    @property
    def breakpoints(self) -> np.ndarray:
        return np.asarray(self.system.breakpoints, float)

    @property
    def region_kinds(self) -> Tuple[str, ...]:
        """"eigen" (closed form) or "expm" (augmented exponential) for each region."""
        return tuple(r.kind for r in self._regions)

    # ------------------------------------------------------------------------------------
    def initial_region(self, x0) -> int:
        """Region of ``x0`` (see :func:`initial_region`)."""
        return initial_region(self.system, x0)

    def propagate(self, x0, duration: float, jacobian: bool = False, t_eval=None,
                  theta_limit: Optional[float] = None, max_switches: int = 10_000_000,
                  states: bool = True) -> FlowResult:
        """Integrate from ``x0`` over ``duration`` seconds on the exact solution.

        ``jacobian``: also return d x_end / d x0; ``t_eval``: times (s, increasing, in
        [0, duration]) at which to return the states (``states=False``: only theta and
        theta'); ``theta_limit``: stop when |theta| exceeds it (a divergent motion),
        with status ``FlowStatus.THETA_LIMIT``.
        """
        x0 = np.asarray(x0, float).copy()
        if x0.shape != (self.n_states,):
            raise ValueError(f"x0 has shape {x0.shape}, expected ({self.n_states},)")
        duration = float(duration)
        if not duration >= 0:
            raise ValueError("duration must be >= 0")
        te = None
        if t_eval is not None:
            te = np.asarray(t_eval, float)
            if te.ndim != 1 or np.any(np.diff(te) < 0) or (te.size and (te[0] < 0 or te[-1] > duration * (1 + 1e-14))):
                raise ValueError("t_eval must increase within [0, duration]")
            X = np.empty((te.size, self.n_states)) if states else None
            TH = np.empty((te.size, 2))
        bp = self.breakpoints
        nb = bp.size
        region = self.initial_region(x0)
        fresh = None                       # breakpoint index just crossed (distance ~ 0)
        th0 = float(self.system.C @ x0)
        if nb and region > 0 and abs(th0 - bp[region - 1]) <= 4 * _EPS * max(abs(th0), abs(bp[region - 1])):
            fresh = region - 1
        elif nb and region < nb and abs(th0 - bp[region]) <= 4 * _EPS * max(abs(th0), abs(bp[region])):
            fresh = region
        J = np.eye(self.n_states) if jacobian else None
        switches, regions = [], [region]
        t_seg = 0.0                        # start time of the current segment
        x_seg = x0
        status, reason, t_end = FlowStatus.COMPLETED, "", duration
        zero_len = 0
        ie = 0                             # next t_eval index to fill
        while True:
            reg = self._regions[region]
            u_seg = reg.coords(x_seg)
            lo = bp[region - 1] if region > 0 else None
            hi = bp[region] if region < nb else None
            hit = self._next_event(reg, u_seg, duration - t_seg, lo, hi, region, fresh, theta_limit)
            tau, kind, which = hit
            t_stop = t_seg + tau
            if te is not None:
                k1 = int(np.searchsorted(te, t_stop, side="left" if kind == "switch" else "right"))
                if kind == "end":
                    k1 = te.size
                if k1 > ie:
                    dt = np.clip(te[ie:k1] - t_seg, 0.0, tau)
                    if states:
                        X[ie:k1] = reg.states(u_seg, dt)
                        TH[ie:k1, 0] = X[ie:k1] @ self.system.C
                        TH[ie:k1, 1] = X[ie:k1] @ (reg.C @ reg.A) + reg.C @ reg.c
                    else:
                        TH[ie:k1, 0], TH[ie:k1, 1] = reg.thetas(u_seg, dt)
                    ie = k1
            x_new = reg.state(reg.advance(u_seg, tau))
            if J is not None:
                J = reg.transition(tau) @ J
            if kind == "end":
                t_end = duration
                break
            if kind == "limit":
                status, t_end = FlowStatus.THETA_LIMIT, t_stop
                break
            # a switch across breakpoint `which`
            switches.append(t_stop)
            zero_len = zero_len + 1 if tau == 0.0 else 0
            if len(switches) > max_switches or zero_len > 8:
                status = FlowStatus.FAILED
                reason = (f"more than {max_switches} switches" if zero_len <= 8 else
                          f"chattering at a grazing point, t = {t_stop:.17g} s")
                t_end = t_stop
                break
            region = which + 1 if region == which else which
            regions.append(region)
            fresh = which
            t_seg, x_seg = t_stop, x_new
        if te is not None and ie < te.size:
            X = X[:ie] if states else None
            TH = TH[:ie]
            te = te[:ie]
        return FlowResult(x_end=x_new, jacobian=J, switch_times=np.asarray(switches, float),
                          regions=np.asarray(regions, int), t=te,
                          x=X if te is not None else None, t_end=float(t_end), status=status,
                          reason=reason, theta=None if te is None else TH[:, 0].copy(),
                          theta_dot=None if te is None else TH[:, 1].copy())

    # ------------------------------------------------------------------------------------
    def _next_event(self, reg, u0, remaining, lo, hi, region, fresh, theta_limit):
        """First crossing of a region boundary (or the end, or the theta limit) after the
        segment start; returns (tau, "switch" | "end" | "limit", breakpoint index).

        Per block of samples both boundaries are screened at once (signed distances
        s = +-(theta - b), s >= 0 inside): an interval is a candidate if s ends <= 0
        (a crossing) or s has a minimum inside that may reach zero (a grazing
        candidate); only candidates are refined on the exact theta(t)."""
        h, M = reg.h, self.block
        if remaining <= 0.0:
            return 0.0, "end", -1
        idx, bv, sgv = [], [], []
        if lo is not None:
            idx.append(region - 1), bv.append(lo), sgv.append(1.0)
        if hi is not None:
            idx.append(region), bv.append(hi), sgv.append(-1.0)
        bv, sgv = np.array(bv)[:, None], np.array(sgv)[:, None]
        jf = idx.index(fresh) if fresh in idx else -1
        u = u0
        tau_blk = 0.0
        first = True
        grid_taus = np.arange(M + 1) * h
        while True:
            th, dth = reg.grid(u)
            last = tau_blk + M * h >= remaining
            if last:
                # the grid up to the end, plus the end point itself
                rem = remaining - tau_blk
                n_in = int(min(M, np.floor(rem / h)))
                if n_in * h >= rem:
                    n_in -= 1
                th_end, dth_end = reg.derivs(u, rem)[:2]
                taus = np.append(grid_taus[: n_in + 1], rem)
                th = np.append(th[: n_in + 1], th_end)
                dth = np.append(dth[: n_in + 1], dth_end)
                dt = np.diff(taus)
            else:
                taus, dt = grid_taus, h
            S = sgv * (th - bv)
            DS = sgv * dth
            sa, sb, da, db = S[:, :-1], S[:, 1:], DS[:, :-1], DS[:, 1:]
            cross = sb <= 0
            flag = cross | ((da < 0) & (db > 0) & (np.minimum(sa, sb) <= dt * np.maximum(-da, db)))
            hit = None
            if idx and (flag.any() or (first and jf >= 0)):
                hit = self._refine_block(reg, u, taus, S, cross, flag, bv[:, 0], sgv[:, 0], idx,
                                         jf if first else -1)
            if theta_limit is not None:
                over = np.flatnonzero(np.abs(th) > theta_limit)
                if over.size and (hit is None or taus[over[0]] < hit[0]):
                    return tau_blk + taus[over[0]], "limit", -1
            if hit is not None:
                return tau_blk + hit[0], "switch", hit[1]
            if last:
                return remaining, "end", -1
            u = reg.advance_block(u)
            tau_blk += M * h
            first = False

    @staticmethod
    def _refine_block(reg, u, taus, S, cross, flag, bv, sgv, idx, jf):
        """The earliest exact crossing among the candidate intervals of a block, as
        (tau, breakpoint index), or None. ``jf``: the boundary (row) the block starts
        on (just entered), or -1."""
        w = reg.weights(u)
        scale = float(np.abs(w).sum()) if reg.kind == "eigen" else reg.theta_scale(u)
        fns = [_Distance(reg, w, bv[j], sgv[j], scale) for j in range(len(idx))]
        if jf >= 0:
            # on the boundary at tau = 0 (s(0) ~ 0): it may leave again only after having
            # been strictly inside
            f = fns[jf]
            if S.shape[1] > 1 and S[jf, 1] <= 0:
                r = f.leave_from_boundary(taus[1])
                if r is not None:
                    return r, idx[jf]
            cross = cross.copy()
            flag = flag.copy()
            cross[jf, 0] = flag[jf, 0] = False
        for k in np.flatnonzero(flag.any(axis=0)):
            a, c = taus[k], taus[k + 1]
            best = None
            for j in np.flatnonzero(flag[:, k]):
                f = fns[j]
                if cross[j, k]:
                    r = f.root(a, c, S[j, k] if (k or j != jf) else None, S[j, k + 1])
                else:
                    tmin = f.extremum(a, c)
                    r = f.root(a, tmin) if f.s(tmin) < -f.tol else None
                if r is not None and (best is None or r < best[0]):
                    best = (r, idx[j])
            if best is not None:
                return best
        return None


class _Distance:
    """Signed distance s(tau) = sg (theta(tau) - b) of one boundary on the exact
    solution of a segment, with its root and extremum solvers."""

    __slots__ = ("reg", "w", "b", "sg", "tol", "ftol", "dftol")

    def __init__(self, reg, w, b, sg, scale):
        self.reg, self.w, self.b, self.sg = reg, w, float(b), float(sg)
        self.tol = 64 * _EPS * (abs(self.b) + scale)      # grazing: deeper than rounding
        self.ftol = 2 * _EPS * (abs(self.b) + scale)
        self.dftol = self.ftol * reg.rate

    def s(self, t):
        return self.sg * (self.reg.derivs_w(self.w, t)[0] - self.b)

    def s_ds(self, t):
        th, dth, d2th, _ = self.reg.derivs_w(self.w, t)
        sg = self.sg
        return sg * (th - self.b), sg * dth, sg * d2th

    def ds_d2s(self, t):
        _, dth, d2th, d3th = self.reg.derivs_w(self.w, t)
        sg = self.sg
        return sg * dth, sg * d2th, sg * d3th

    def root(self, a, c, fa=None, fc=None):
        """First tau in [a, c] with s <= 0, given s(a) > 0 >= s(c); None if s(c) > 0."""
        fa = self.s(a) if fa is None else fa
        fc = self.s(c) if fc is None else fc
        if fa <= 0:
            return a
        if fc > 0:
            return None
        return _bracketed_newton(self.s_ds, a, c, fa, fc, self.ftol)

    def extremum(self, a, c):
        return _bracketed_newton(self.ds_d2s, a, c, self.ds_d2s(a)[0], self.ds_d2s(c)[0],
                                 self.dftol)

    def leave_from_boundary(self, t1):
        """Starting on the boundary (s(0) ~ 0) with s(t1) <= 0: the exit after a short
        excursion inside, or 0 if the motion leaves at once (a touch, rounding)."""
        d0, d1 = self.ds_d2s(0.0)[0], self.ds_d2s(t1)[0]
        if d0 > 0 > d1:
            tmax = _bracketed_newton(self.ds_d2s, 0.0, t1, d0, d1, self.dftol)
            if self.s(tmax) > 0:
                return self.root(tmax, t1)
        sub = np.linspace(0.0, t1, 33)[1:]
        vals = np.array([self.s(t) for t in sub])
        pos = np.flatnonzero(vals > 0)
        if pos.size == 0:
            return 0.0
        k = pos[0] + int(np.flatnonzero(vals[pos[0]:] <= 0)[0])
        return self.root(sub[k - 1], sub[k])


def _bracketed_newton(fun, a, c, fa, fc, ftol):
    """Root of ``fun(t) -> (f, f', f'')`` in [a, c] with f(a), f(c) of opposite signs:
    Newton steps from the regula-falsi point, kept inside the shrinking bracket
    (bisection otherwise), until |f| <= ``ftol`` (the rounding level of f), or the
    step is below the resolution of t, or the error left after the step, predicted by
    quadratic convergence (|f'' / 2 f'| dt^2), is."""
    if fa == 0.0:
        return a
    if fc == 0.0:
        return c
    res = 2 * _EPS * abs(c - a)
    t = a - fa * (c - a) / (fc - fa)
    pos_a = fa > 0
    for _ in range(100):
        f, df, d2f = fun(t)
        if abs(f) <= ftol:
            return t
        if (f > 0) == pos_a:
            a = t
        else:
            c = t
        tn = t - f / df if df != 0.0 else 0.5 * (a + c)
        lo, hi = (a, c) if a < c else (c, a)
        if not lo < tn < hi:
            tn = 0.5 * (a + c)
        step = tn - t
        tol_t = max(2 * _EPS * abs(tn), res)
        if abs(step) <= tol_t or hi - lo <= 4 * _EPS * max(abs(lo), abs(hi)):
            return tn
        if df != 0.0 and abs(0.5 * d2f / df) * step * step <= tol_t:
            return tn
        t = tn
    return t


def initial_region(system, x0) -> int:
    """Region of ``x0``; on a breakpoint, the side the motion goes to: the sign of the
    first non-zero derivative of theta, theta^(k) = C A^(k-1) (A x + c), the same from
    both sides since the vector field is continuous."""
    x0 = np.asarray(x0, float)
    bp = np.asarray(system.breakpoints, float)
    C = np.asarray(system.C, float)
    th = float(C @ x0)
    i = int(np.searchsorted(bp, th, side="left"))
    on = np.nonzero(np.abs(th - bp) <= 4 * _EPS * np.maximum(np.abs(bp), abs(th)))[0]
    if on.size == 0:
        return i
    j = int(on[0])
    A = np.asarray(system.A[j], float)          # region below breakpoint j
    v = A @ x0 + np.asarray(system.c[j], float)
    for _ in range(x0.size + 1):
        d = float(C @ v)
        if abs(d) > 1e3 * _EPS * float(np.abs(C * v).sum()):
            return j + 1 if d > 0 else j
        v = A @ v
    return i


def _make_region(A, c, C, M, max_condition, samples_per_period):
    """The closed form if the balanced eigenvector matrix is well conditioned and the
    affine term has no part along a (near) null space, else the augmented exponential."""
    B, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
    lam, W = np.linalg.eig(B)
    W = W / np.linalg.norm(W, axis=0)
    cond = np.linalg.cond(W)
    ok = np.isfinite(cond) and cond <= max_condition
    if ok and np.any(c):
        # a (near-)zero eigenvalue with forcing along it makes x_eq ill-defined
        d = np.linalg.solve(W, c / scale)
        small = np.abs(lam) <= 1e-8 * max(np.abs(lam).max(), 1.0)
        ok = not np.any(small & (np.abs(d) > 0))
    h = _sampling_step(lam, samples_per_period)
    if ok:
        return _EigenRegion(A, c, C, lam, W, np.linalg.inv(W), scale, M, h)
    return _ExpmRegion(A, c, C, M, h)
