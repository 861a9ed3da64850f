"""Condensed harmonic balance of the aeroelastic model with one nonlinear hinge.

The model ``x' = A0(U) x + B f(theta)``, ``theta = C x`` (model/aeroelastic.py) is split
with a reference stiffness, ``f = K_ref theta + g(theta)`` (K_ref: the law's outer slope,
so g is bounded for free-play and bilinear laws), ``A_ref = A0(U) + K_ref B C``. For a
periodic motion of frequency omega the linear part is exact harmonic by harmonic:
``Theta_n = G(i n omega) g_n`` with the hinge-moment-to-hinge-angle transfer function
``G(s) = C (s I - A_ref)^-1 B`` (regular on the imaginary axis, n = 0 included, below the
flutter speed of the full stiffness). The unknowns are theta's real Fourier coefficients
(fourier.py), omega, and the continuation parameter; the phase condition is b_1 = 0
(theta's first harmonic is a pure cosine). Residual, per harmonic n = 0..H::

    Theta_n - G(i n omega) g_n(Theta) = 0        (2H + 1 real equations)

g_n are computed either exactly from the switching phases (``method="exact"``) or by
alternating frequency-time sampling (``method="aft"``, Cameron & Griffin 1989).

Two implementations of the same residual and Jacobian (``backend``):

* ``"numpy"`` (default): all harmonics at once. One batched LU solve gives the right and
  left resolvent vectors ``v_n = (s_n I - A_ref)^-1 B`` and ``w_n = (s_n I - A_ref)^-T C^T``
  (s_n = i n omega), hence ``G_n = C v_n``, ``dG/ds = -w_n . v_n`` and
  ``dG/dp = w_n^T (dA_ref/dp) v_n`` (the resolvent identity); with dg/dq the exact
  Toeplitz slope matrix (phase derivatives vanish, fourier.py) the Jacobian is analytic.
  Parameter derivatives of the law's pieces are taken by complex step (exact for the
  affine pieces of free-play and bilinear laws).
* ``"casadi"``: one CasADi Function (AD through ``lapacklu`` solves of the real 2N
  systems); the exact method passes the region tables as inputs. Kept as the
  independent check of the analytic Jacobian (tests/unit/test_hb.py) and for problems
  one wants to differentiate further.

The continuation sees scaled unknowns u = [a_0, a_1, a_2, b_2, ..., b_H] /
theta_scale + [omega / omega_scale] and p = parameter / parameter_scale.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Optional

import numpy as np

from ..continuation import ContinuationProblem
from . import fourier
from ..model import modal

#: continuation parameters: the model's speed or a parameter of the hinge law
SPEED = "speed"

#: harmonics H of the balance unless told (docs/nonlinear.md: the convergence study)
DEFAULT_HARMONICS = 9


@dataclass(frozen=True, eq=False)
class HarmonicBalance:
    """Harmonic-balance problem of ``model`` (AeroelasticModel) with hinge law ``hinge``
    (a PiecewiseLinearHinge with ``symbolic_pieces``), ``harmonics`` H, continuation
    ``parameter`` ("speed" or one of ``hinge.parameter_names``), ``speed`` (m/s) fixed
    when the parameter is a hinge parameter, ``method`` "exact" or "aft" (with
    ``aft_samples`` phases), ``backend`` "numpy" or "casadi" (module docstring). Scales:
    ``theta_scale`` (rad; default the largest |breakpoint|), ``omega_scale`` (rad/s),
    ``parameter_scale`` (units of the parameter)."""

    model: object
    hinge: object
    harmonics: int = DEFAULT_HARMONICS
    parameter: str = SPEED
    speed: Optional[float] = None
    method: str = "exact"
    aft_samples: int = 512
    theta_scale: Optional[float] = None
    omega_scale: float = 100.0
    parameter_scale: Optional[float] = None
    backend: str = "numpy"
    #: the last evaluation's moment coefficients and resolvent vectors (a cache, not state)
    _last: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _modes: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _ranges: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _scale: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.harmonics < 1:
            raise ValueError("harmonics must be at least 1")
        if self.method not in ("exact", "aft"):
            raise ValueError("method must be 'exact' or 'aft'")
        if self.backend not in ("numpy", "casadi"):
            raise ValueError("backend must be 'numpy' or 'casadi'")
        if self.parameter != SPEED and self.parameter not in self.hinge.parameter_names:
            raise ValueError(f"parameter must be 'speed' or one of {self.hinge.parameter_names}")
        if self.parameter != SPEED and self.speed is None:
            raise ValueError("speed is required when the continuation parameter is a hinge parameter")
        if self.theta_scale is None:
            bp = np.abs(np.asarray(self.hinge.breakpoints, float))
            object.__setattr__(self, "theta_scale", float(bp.max()) if bp.size and bp.max() > 0 else 1e-3)
        if self.parameter_scale is None:
            ref = 100.0 if self.parameter == SPEED else abs(float(self.hinge.parameters[self.parameter])) or 1.0
            object.__setattr__(self, "parameter_scale", ref)

    # -- sizes and packing --------------------------------------------------------------
    @property
    def n_q(self) -> int:
        return fourier.n_coefficients(self.harmonics)

    @property
    def n_unknowns(self) -> int:
        """2H Fourier unknowns (b_1 = 0 removed) + omega."""
        return self.n_q

    @cached_property
    def _free(self):
        return fourier.free_index(self.harmonics)

    def coefficients(self, u) -> np.ndarray:
        """q (2H + 1, rad) from scaled unknowns u."""
        return fourier.from_unknowns(u, self.harmonics, self.theta_scale)

    def omega(self, u) -> float:
        """rad/s"""
        return float(u[-1]) * self.omega_scale

    def parameter_value(self, p) -> float:
        return float(p) * self.parameter_scale

    def pack(self, q, omega: float, value: float):
        """(u, p) from coefficients q (b_1 must be 0), omega (rad/s), parameter value."""
        q = np.asarray(q, float)
        if abs(q[2]) > 1e-12 * (1 + np.abs(q).max()):
            raise ValueError("the phase condition needs b_1 = 0")
        u = np.append(q[self._free] / self.theta_scale, omega / self.omega_scale)
        return u, value / self.parameter_scale

    def seed(self, amplitude: float, omega: float, value: float, bias: float = 0.0):
        """(u, p) of the one-harmonic guess theta = bias + amplitude cos(omega t)."""
        q = np.zeros(self.n_q)
        q[0], q[1] = bias, amplitude
        return self.pack(q, omega, value)

    # -- physical parameters at a point -------------------------------------------------
    def hinge_parameters(self, p) -> dict:
        par = dict(self.hinge.parameters)
        if self.parameter != SPEED:
            par[self.parameter] = self.parameter_value(p)
        return par

    def hinge_at(self, p):
        """The hinge law at parameter p."""
        if self.parameter == SPEED:
            return self.hinge
        return self.hinge.with_parameters(**self.hinge_parameters(p))

    def speed_at(self, p) -> float:
        return self.parameter_value(p) if self.parameter == SPEED else float(self.speed)

    # -- CasADi residual -----------------------------------------------------------------
    @cached_property
    def _function(self):
        import casadi as ca
        H, nq = self.harmonics, self.n_q
        m = self.model
        N = m.n_states
        nr = self.hinge.n_regions
        v = ca.MX.sym("v", nq - 1)
        w = ca.MX.sym("omega")
        p = ca.MX.sym("p")
        q = ca.vertcat(v[0:2], ca.MX(0), v[2:])
        if self.parameter == SPEED:
            U = p
            bp, sl, of = self.hinge.symbolic_pieces()
        else:
            U = float(self.speed)
            bp, sl, of = self.hinge.symbolic_pieces(**{self.parameter: p})
        Kref = sl[-1]
        P0, P1, P2 = m._speed_polynomial
        Bv, Cv = np.asarray(m.B), np.asarray(m.C)
        A = ca.DM(P0) + U * ca.DM(P1) + U ** 2 * ca.DM(P2) + Kref * ca.DM(np.outer(Bv, Cv))
        # hinge-moment coefficients of g = f - K_ref theta
        if self.method == "exact":
            T = ca.MX.sym("T", nq, nq * nr)
            t = ca.MX.sym("t", nq, nr)
            g = ca.MX.zeros(nq, 1)
            for r in range(nr):
                g = g + (sl[r] - Kref) * ca.mtimes(T[:, r * nq:(r + 1) * nq], q) + of[r] * t[:, r]
            extra = [T, t]
        else:
            E, Proj = fourier.aft_matrices(H, self.aft_samples)
            th = ca.mtimes(ca.DM(E), q)
            f = self.hinge.symbolic_moment_from_pieces(th, bp, sl, of)
            g = ca.mtimes(ca.DM(Proj), f - Kref * th)
            extra = []
        I = ca.DM.eye(N)
        Bz = ca.DM(np.concatenate([Bv, np.zeros(N)]))
        res = []
        x0 = ca.solve(-A, ca.DM(Bv), "lapacklu", {})
        G0 = ca.mtimes(ca.DM(Cv).T, x0)
        res.append(q[0] - G0 * g[0])
        for n in range(1, H + 1):
            nu = n * w
            M = ca.vertcat(ca.horzcat(-A, -nu * I), ca.horzcat(nu * I, -A))
            x = ca.solve(M, Bz, "lapacklu", {})
            Gr = ca.mtimes(ca.DM(Cv).T, x[:N])
            Gi = ca.mtimes(ca.DM(Cv).T, x[N:])
            a_n, b_n = q[2 * n - 1], q[2 * n]
            ga, gb = g[2 * n - 1], g[2 * n]
            res.append(a_n - (Gr * ga + Gi * gb))
            res.append(b_n + Gi * ga - Gr * gb)
        r = ca.vertcat(*res)
        z = ca.vertcat(v, w, p)
        J = ca.jacobian(r, z)
        return ca.Function("hb_residual", [v, w, p] + extra, [r, J])

    def _tables(self, q, p):
        hinge = self.hinge_at(p)
        T, t, _ = fourier.region_tables(q, self.harmonics, hinge.breakpoints, hinge.n_regions)
        return np.concatenate(list(T), axis=1), t.T

    def _casadi_residual_and_jacobian(self, q, w, val, p):
        args = [q[self._free], w, val]
        if self.method == "exact":
            args += list(self._tables(q, p))
        r, J = self._function(*args)
        return np.array(r).ravel(), np.array(J)

    # -- numpy residual -------------------------------------------------------------------
    @cached_property
    def _harmonic_index(self):
        """n = 0..H, and the rows of the cosine / sine coefficients of n >= 1."""
        H = self.harmonics
        return np.arange(H + 1), np.arange(1, 2 * H, 2), np.arange(2, 2 * H + 1, 2)

    def pieces(self, p):
        """``(breakpoints, slopes, offsets)`` of the law at parameter p and the slopes'
        and offsets' derivatives with respect to the physical parameter (complex step;
        zero in speed)."""
        if self.parameter == SPEED:
            h = self.hinge
            z = np.zeros(h.n_regions)
            return (np.asarray(h.breakpoints, float), np.asarray(h.slopes, float),
                    np.asarray(h.offsets, float), z, z)
        val = self.parameter_value(p)
        step = 1e-30 * max(abs(val), 1.0)
        bp, sl, of = self.hinge.symbolic_pieces(**{self.parameter: val + 1j * step})
        bp, sl, of = (np.asarray(x, complex) * np.ones(1) for x in (bp, sl, of))
        return bp.real, sl.real, of.real, sl.imag / step, of.imag / step

    def _moment_and_slope(self, q, bp, sl, of, dsl, dof):
        """Coefficients g of g = f - K_ref theta, dg/dq (nq, nq) and dg/dp (nq,) at fixed
        regions (exact: the switching phases' contributions cancel, f being continuous)."""
        Kref, dKref = sl[-1], dsl[-1]
        sig, dsig = sl - Kref, dsl - dKref
        if self.method == "exact":
            # the tables are linear in the region integrals: combine those first
            chi, _ = fourier.region_integrals(q, self.harmonics, bp, sl.size)
            S = fourier.gram(sig @ chi, self.harmonics)
            g = S @ q + fourier.gram(of @ chi, self.harmonics)[:, 0]
            if np.any(dsig) or np.any(dof):
                dg = fourier.gram(dsig @ chi, self.harmonics) @ q + fourier.gram(dof @ chi, self.harmonics)[:, 0]
            else:
                dg = np.zeros_like(g)
            return g, S, dg
        E, Proj = self._aft
        th = E @ q
        r = np.searchsorted(bp, th)
        g = Proj @ (sig[r] * th + of[r])
        S = (Proj * sig[r][None, :]) @ E
        dg = Proj @ (dsig[r] * th + dof[r])
        return g, S, dg

    @cached_property
    def _aft(self):
        return fourier.aft_matrices(self.harmonics, self.aft_samples)

    @property
    def balance_scale(self):
        """The balancing scale of the state matrices (modal.balancing of the first
        reference matrix; the states' scales do not change with the parameter)."""
        if self._scale.get("d") is None:
            self.reference_modes(self._scale.get("p0", 1.0))
        return self._scale["d"]

    def reference_modes(self, p):
        """(A_ref, its :class:`~lco_continuation.model.modal.Modes`) at parameter p (the last
        few are kept: the corrector and the exact orbit ask for the same p)."""
        key = float(p)
        hit = self._modes.get(key)
        if hit is None:
            bp, sl, of, dsl, dof = self.pieces(p)
            A = self.model.A0(self.speed_at(p)) + sl[-1] * self._BC
            if self._scale.get("d") is None:
                self._scale["d"] = modal.balancing(A)
            hit = (A, modal.modes(A, self._scale["d"]))
            if len(self._modes) >= 8:
                self._modes.pop(next(iter(self._modes)))
            self._modes[key] = hit
        return hit

    def resolvent(self, omega: float, p, derivatives: bool = True):
        """Harmonics n = 0..H of the transfer function ``G(i n omega)`` and, with
        ``derivatives``, dG/ds and dG/dp (p the physical parameter), plus the right
        resolvent vectors ``v_n = (i n omega I - A_ref)^-1 B`` (H + 1, N).

        In modal form (A_ref = V diag(lam) V^-1, modal.py): with r_nj = 1 / (s_n - lam_j),
        ``G_n = sum_j (C V)_j (V^-1 B)_j r_nj``, ``dG/ds = -sum_j (C V)_j (V^-1 B)_j r_nj^2``,
        ``dG/dp = sum_jk (C V)_j r_nj (V^-1 A' V)_jk r_nk (V^-1 B)_k``; where the
        eigenvectors are ill-conditioned (cond > 1e6) or A_ref is nearly singular, by
        batched LU solves of the right and left systems instead."""
        m = self.model
        U = self.speed_at(p)
        A, md = self.reference_modes(p)
        n = self._harmonic_index[0]
        s_n = 1j * omega * n
        Bv, Cv = np.asarray(m.B), np.asarray(m.C)
        lam = md.lam
        if md.usable(1e6) and np.min(np.abs(lam)) > 1e-10 * np.max(np.abs(lam)):
            r = 1.0 / (s_n[:, None] - lam[None, :])
            cV, Vb = Cv @ md.V, md.Vinv @ Bv
            rb = r * Vb
            G = rb @ cV
            v = rb @ md.V.T
            if not derivatives:
                return G, None, None, v
            dGds = -(r * rb) @ cV
            if self.parameter == SPEED:
                _, A1, A2 = m._speed_polynomial
                At = md.Vinv @ ((A1 + 2 * U * A2) @ md.V)
                dGdp = np.einsum("nj,jk,nk->n", r * cV, At, rb)
            else:
                dGdp = self.pieces(p)[3][-1] * G * G
            return G, dGds, dGdp, v
        N = A.shape[0]
        sI = s_n[:, None, None] * np.eye(N)
        if not derivatives:
            v = np.linalg.solve(sI - A, np.broadcast_to(Bv.astype(complex)[:, None], (n.size, N, 1)))[..., 0]
            return v @ Cv, None, None, v
        M = np.concatenate([sI - A, sI - A.T])
        rhs = np.concatenate([np.broadcast_to(Bv[:, None], (n.size, N, 1)),
                              np.broadcast_to(Cv[:, None], (n.size, N, 1))]).astype(complex)
        X = np.linalg.solve(M, rhs)[..., 0]
        v, w = X[: n.size], X[n.size:]
        G = v @ Cv
        dGds = -np.einsum("hi,hi->h", w, v)
        if self.parameter == SPEED:
            _, A1, A2 = m._speed_polynomial
            dGdp = np.einsum("hi,ij,hj->h", w, A1 + 2 * U * A2, v)
        else:
            # dA_ref/dp = dK_ref/dp B C: dG/dp = dK_ref/dp (w . B)(C . v) = dK_ref/dp G^2
            dGdp = self.pieces(p)[3][-1] * G * G
        return G, dGds, dGdp, v

    @cached_property
    def _BC(self):
        return np.outer(np.asarray(self.model.B), np.asarray(self.model.C))

    def _complex(self, x):
        """Complex harmonics X_0 = x_0, X_n = x_{2n-1} - i x_{2n} of a real coefficient
        vector (or of the rows of a matrix)."""
        _, ia, ib = self._harmonic_index
        return np.concatenate([x[:1] + 0j, x[ia] - 1j * x[ib]])

    def _numpy_residual_and_jacobian(self, q, w, p):
        nq = self.n_q
        n, ia, ib = self._harmonic_index
        bp, sl, of, dsl, dof = self.pieces(p)
        g, S, dg = self._moment_and_slope(q, bp, sl, of, dsl, dof)
        G, dGds, dGdp, v = self.resolvent(w, p)
        self._last.clear()
        self._last[(q.tobytes(), float(w), float(p))] = (g, v)
        Theta, gc, dgc = self._complex(q), self._complex(g), self._complex(dg)
        R = Theta - G * gc
        r = np.empty(nq)
        r[0], r[ia], r[ib] = R[0].real, R[1:].real, -R[1:].imag
        # d pack(G gc)/dg = blockdiag(G_0, [[Gr, Gi], [-Gi, Gr]] per n)
        Mop = np.zeros((nq, nq))
        Gr, Gi = G.real, G.imag
        Mop[0, 0] = Gr[0]
        Mop[ia, ia], Mop[ia, ib], Mop[ib, ia], Mop[ib, ib] = Gr[1:], Gi[1:], -Gi[1:], Gr[1:]
        Jq = np.eye(nq) - Mop @ S
        dRw = -(1j * n * dGds) * gc
        dRp = -(dGdp * gc + G * dgc)
        J = np.empty((nq, nq + 1))
        J[:, : nq - 1] = Jq[:, self._free]
        for col, Z in ((nq - 1, dRw), (nq, dRp)):
            J[0, col], J[ia, col], J[ib, col] = Z[0].real, Z[1:].real, -Z[1:].imag
        return r, J

    def residual_and_jacobian(self, u, p):
        """Scaled residual (2H + 1) and Jacobian (2H + 1, 2H + 2) at (u, p)."""
        u = np.asarray(u, float)
        q = self.coefficients(u)
        w = self.omega(u)
        val = self.parameter_value(p)
        # a diverging Newton iterate overflows to inf/NaN, which the continuation's
        # finiteness test reports as a failed correction: no floating-point warnings
        with np.errstate(over="ignore", invalid="ignore"):
            if self.backend == "numpy":
                r, J = self._numpy_residual_and_jacobian(q, w, p)
            else:
                r, J = self._casadi_residual_and_jacobian(q, w, val, p)
        ts = self.theta_scale
        scale = np.concatenate([np.full(self.n_q - 1, ts), [self.omega_scale, self.parameter_scale]])
        return r / ts, J * scale[None, :] / ts

    def continuation_problem(self) -> ContinuationProblem:
        return ContinuationProblem(lambda u, p: self.residual_and_jacobian(u, p)[0],
                                   lambda u, p: self.residual_and_jacobian(u, p)[1],
                                   self.n_unknowns, self.parameter, self.residual_and_jacobian,
                                   self.parameter_scale)

    # -- the orbit from the coefficients ----------------------------------------------------
    def moment_coefficients(self, u, p) -> np.ndarray:
        """Coefficients of g = f - K_ref theta (N m), exact from the switching phases."""
        q = self.coefficients(u)
        hinge = self.hinge_at(p)
        T, t, _ = fourier.region_tables(q, self.harmonics, hinge.breakpoints, hinge.n_regions)
        sig = np.asarray(hinge.slopes) - hinge.reference_stiffness
        return np.einsum("r,rkm,m->k", sig, T, q) + np.asarray(hinge.offsets) @ t

    def state_coefficients(self, u, p) -> np.ndarray:
        """Complex state harmonics X_n (H + 1, N): x(t) = Re sum_n X_n e^{i n omega t},
        X_n = (i n omega I - A_ref)^-1 B g_n (the linear part, exact harmonic by harmonic)."""
        q, w = self.coefficients(u), self.omega(u)
        hit = self._last.get((q.tobytes(), float(w), float(p))) if self.method == "exact" else None
        if hit is not None:
            g, v = hit
        else:
            g = self.moment_coefficients(u, p)
            _, _, _, v = self.resolvent(w, p, derivatives=False)
        return v * self._complex(g)[:, None]

    def states_at(self, u, p, tau) -> np.ndarray:
        """States (len(tau), N) of the harmonic-balance orbit at phases tau (rad)."""
        X = self.state_coefficients(u, p)
        n = self._harmonic_index[0]
        return np.real(np.exp(1j * np.outer(np.atleast_1d(tau), n)) @ X)

    def state0(self, u, p) -> np.ndarray:
        """Full state at phase zero (t = 0) of the harmonic-balance orbit."""
        return np.real(self.state_coefficients(u, p).sum(axis=0))

    def theta(self, u, tau) -> np.ndarray:
        """theta (rad) at phases tau."""
        return fourier.sample_matrix(self.harmonics, tau) @ self.coefficients(u)

    def theta_range(self, u, samples: int = 0):
        """(min, max) of theta over the period (rad): sampled, then refined by Newton on
        theta'(tau) = 0 at the extreme samples (the last few kept: the monitor, the
        exact orbit's checks and the tracer ask for the same point)."""
        u = np.asarray(u, float)
        key = (u.tobytes(), samples)
        hit = self._ranges.get(key)
        if hit is None:
            hit = fourier.extrema(self.coefficients(u), self.harmonics, samples)
            if len(self._ranges) >= 16:
                self._ranges.pop(next(iter(self._ranges)))
            self._ranges[key] = hit
        return hit

    def theta_peak(self, u) -> float:
        """max |theta| over the period (rad)."""
        lo, hi = self.theta_range(u)
        return max(abs(lo), abs(hi))

    def theta_peak_gradient(self, u) -> np.ndarray:
        """d theta_peak / d u (scaled unknowns; omega's entry 0): at the phase tau* of the
        peak theta'(tau*) = 0, so the derivative is the basis there (envelope theorem;
        theta_peak does not depend on omega at fixed coefficients)."""
        (lo, hi), (tlo, thi) = fourier.extrema_phases(self.coefficients(u), self.harmonics)
        sign, tau = (1.0, thi) if abs(hi) >= abs(lo) else (-1.0, tlo)
        e = fourier.sample_matrix(self.harmonics, [tau])[0]
        return np.append(sign * e[self._free] * self.theta_scale, 0.0)

    def theta1(self, u) -> float:
        """First-harmonic amplitude (rad)."""
        q = self.coefficients(u)
        return float(np.hypot(q[1], q[2]))
