"""Closed-form flows of the regions of a continuous piecewise-affine system
(model/piecewise.py), ``x' = A x + c`` on each region, and their derivatives in the
switching time and in a parameter of the system.

On a region with ``A = V diag(lam) V^-1`` (balanced eigendecomposition, model/modal.py)
the flow is ``x(t) = x_eq + V (e^{lam t} * V^-1 (x - x_eq))`` with the equilibrium
``x_eq = -A^-1 c``, so that ``theta(t) = C x_eq + Re(sum_j w_j e^{lam_j t})``. Its
derivative in the duration is the vector field at the end, ``A x(t) + c``; in a
parameter p of A and c it follows from the Frechet derivative of the exponential,

    d/dp e^{A t} = V (Gamma(t) o (V^-1 A' V)) V^-1,
    Gamma_ij(t) = (e^{lam_i t} - e^{lam_j t}) / (lam_i - lam_j)   (t e^{lam_i t} if equal)

(the Daleckii-Krein formula; Higham, Functions of Matrices, 2008, Thm. 3.11), and
``x_eq' = -A^-1 (A' x_eq + c')``.

The time integrator (simulate/exact.py) works in each region's coordinates (``coords``,
``state``, ``shift``), screens theta on a grid of samples (:class:`ThetaGrid`) and
locates crossings on the closed form (periodic/crossings.py, ``derivatives``). Where the
closed form is unreliable (defective or ill-conditioned eigenvectors, a singular A with
c along its null space) it uses the augmented matrix exponential

    [x; 1](t) = expm([[A, c], [0, 0]] t) [x0; 1]

(:class:`AugmentedFlow`; Van Loan 1978; Moler & Van Loan 2003, "Nineteen dubious
ways...", method 3; scipy.linalg.expm, Al-Mohy & Higham 2009), with the same coordinate
methods; :func:`region_flow` chooses, and :func:`coordinate_change` maps one region's
coordinates to the next region's without forming the state.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from ..model import modal

#: highest derivative order of theta that :meth:`RegionFlow.derivatives` returns, plus one
_ORDERS = 6


class RegionFlow:
    """Closed-form flow of ``x' = A x + c`` on one region (module docstring), with
    theta = C x. ``ok`` is False where the closed form is unreliable (eigenvector matrix
    condition above ``max_condition``, or A singular with c along its null space).
    ``modes`` (:class:`~lco_continuation.model.modal.Modes`) may be shared by regions with
    the same A. The coordinates of the time integrator are the modal ones,
    ``u = V^-1 (x - x_eq)``."""

    kind = "eigen"

    def __init__(self, A, c, C, modes=None, max_condition: float = 1e8):
        self.A, self.c, self.C = np.asarray(A, float), np.asarray(c, float), np.asarray(C, float)
        md = modes if modes is not None else modal.modes(self.A)
        self.lam, self.V, self.Vinv = md.lam, md.V, md.Vinv
        self.ok = md.usable(max_condition)
        lam = self.lam
        self._small = np.abs(lam) <= 1e-10 * max(float(np.abs(lam).max()), 1.0)
        self.x_eq = np.zeros(self.A.shape[0])
        if np.any(self.c):
            cm = self.Vinv @ self.c
            if np.any(self._small & (np.abs(cm) > 1e-12 * np.abs(cm).max())):
                self.ok = False          # a zero eigenvalue forced along it: no equilibrium
            else:
                self.x_eq = self._solve(-self.c)
        self.g = self.C @ self.V
        self.theta_eq = float(self.C @ self.x_eq)
        self.rate = float(np.abs(lam).max()) if lam.size else 0.0
        self._powers = {}                                # order -> real rows of lam^k
        self._complex_powers = {}                        # order -> lam^k

    @cached_property
    def _abs_powers(self) -> np.ndarray:
        """|lam|^k, k = 0.._ORDERS (rows), for the bound of :meth:`derivatives`."""
        return np.abs(self.lam)[None, :] ** np.arange(_ORDERS + 1)[:, None]

    @cached_property
    def _conjugate(self):
        """:func:`_conjugate_half` of the eigenvalues, for :meth:`sample`."""
        return _conjugate_half(self.lam)

    @cached_property
    def _gamma_kernel(self):
        """(close, dl) of the Frechet derivative's Gamma (module docstring): where two
        eigenvalues coincide (relative 1e-9), and lam_i - lam_j with 1 there."""
        lam = self.lam
        dl = lam[:, None] - lam[None, :]
        close = np.abs(dl) <= 1e-9 * np.maximum(np.abs(lam[:, None]), 1.0)
        return close, np.where(close, 1.0, dl)

    def _solve(self, b) -> np.ndarray:
        """A^-1 b through the modes (the components along zero eigenvalues left out)."""
        bm = self.Vinv @ b
        um = bm / np.where(self._small, 1.0, self.lam)
        um[self._small] = 0.0
        return (self.V @ um).real

    def transition(self, tau: float) -> np.ndarray:
        """expm(A tau), real (N, N)."""
        return ((self.V * np.exp(self.lam * tau)) @ self.Vinv).real

    def advance(self, x, tau: float) -> np.ndarray:
        """The state ``tau`` seconds after ``x``."""
        return self.x_eq + (self.V @ (np.exp(self.lam * tau) * (self.Vinv @ (x - self.x_eq)))).real

    def field(self, x) -> np.ndarray:
        """The vector field A x + c."""
        return self.A @ x + self.c

    def weights(self, x) -> np.ndarray:
        """w (N,) with theta(t) = theta_eq + Re(sum w e^{lam t}) from the state x at t = 0."""
        return self.g * (self.Vinv @ (x - self.x_eq))

    def theta(self, w, t, order: int = 2):
        """theta and its derivatives up to ``order`` at the times t (array)."""
        E = np.exp(np.asarray(t, float).reshape(-1, 1) * self.lam)
        if order == 0:
            return [self.theta_eq + (E @ w).real]
        Wk = w[:, None] * self._lam_powers(order)
        V = (E @ Wk).real
        V[:, 0] += self.theta_eq
        return [V[:, k] for k in range(order + 1)]

    def _lam_powers(self, order: int) -> np.ndarray:
        """lam^k (N, order + 1), k = 0..order (kept per order)."""
        P = self._complex_powers.get(order)
        if P is None:
            P = self._complex_powers[order] = self.lam[:, None] ** np.arange(order + 1)
        return P

    # -- the coordinates of the time integrator: u = V^-1 (x - x_eq) -------------------------
    def coords(self, x) -> np.ndarray:
        """The modal coordinates u of the state x."""
        return self.Vinv @ (x - self.x_eq)

    def state(self, u) -> np.ndarray:
        """The state of the modal coordinates u."""
        return self.x_eq + (self.V @ u).real

    def shift(self, u, tau: float) -> np.ndarray:
        """The coordinates ``tau`` seconds after u."""
        return u * np.exp(self.lam * tau)

    def coord_weights(self, u) -> np.ndarray:
        """The weights w of :meth:`theta` (and :meth:`derivatives`) from the coordinates u."""
        return self.g * u

    def theta_scale(self, w) -> float:
        """sum |w|: the size of theta's varying part (its rounding is relative to it)."""
        return float(np.abs(w).sum())

    def derivatives(self, w, tau: float, order: int = 3):
        """theta and its derivatives up to ``order`` (<= 5) at one time ``tau``, as a list
        of floats, and the bound ``sum_j |w_j lam_j^(order+1) e^{lam_j tau}|`` of
        |theta^(order+1)(tau)|."""
        rows = self._powers.get(order)
        if rows is None:
            # Re(sum_j we_j lam_j^k) = we.view(float) @ rows (interleaved Re, -Im of lam^k)
            rows = self._powers[order] = _real_rows(self.lam[:, None] ** np.arange(order + 1))
        we = w * np.exp(self.lam * tau)
        d = (we.view(np.float64) @ rows).tolist()
        d[0] += self.theta_eq
        return d, float(self._abs_powers[order + 1] @ np.abs(we))

    def sample(self, U, seg, dt, states: bool = True):
        """At many times, each after the coordinates of its segment: the state (``states``:
        X (m, N)) or theta and theta' ((m,), (m,)) dt_i after the coordinates ``U[seg_i]``
        (U (n, N), seg and dt (m,)). Of a conjugate pair of modes only the first is
        evaluated, twice its real part standing for the pair (the coordinates of a real
        state are conjugate in pairs)."""
        h, fold = self._conjugate
        lam = self.lam[h]
        Y = np.exp(np.asarray(dt, float)[:, None] * lam[None, :]) * (U[:, h] * fold)[seg]
        if states:
            return self.x_eq + (Y @ self.V[:, h].T).real
        g = self.g[h]
        return self.theta_eq + (Y @ g).real, (Y @ (g * lam)).real

    def theta_grid(self, step: float, block: int) -> "ThetaGrid":
        """theta and theta' at tau = 0, step, ..., block * step after the coordinates u."""
        E = np.exp(np.outer(np.arange(block + 1) * step, self.lam)) * self.g
        return ThetaGrid(step, block, np.ascontiguousarray(_real_rows(np.vstack([E, E * self.lam]).T).T),
                         self.theta_eq,
                         np.exp(self.lam * (block * step)), True)

    def state_map(self):
        """(S, s0) with state = Re(S u) + s0."""
        return self.V, self.x_eq

    def coords_map(self):
        """(P, p0) with u = P x + p0."""
        return self.Vinv, -(self.Vinv @ self.x_eq)

    # -- derivatives in a parameter of A and c ---------------------------------------------
    def modal_perturbation(self, dA) -> np.ndarray:
        """V^-1 A' V for a derivative ``dA`` of A (the Frechet derivative's kernel)."""
        return self.Vinv @ (np.asarray(dA, float) @ self.V)

    def equilibrium_derivative(self, dA, dc) -> np.ndarray:
        """d x_eq / dp = -A^-1 (A' x_eq + c')."""
        return self._solve(-(np.asarray(dA, float) @ self.x_eq + np.asarray(dc, float)))

    def transition_derivative_times(self, tau: float, dA_modal, y) -> np.ndarray:
        """(d expm(A tau) / dp) y from ``dA_modal`` = :meth:`modal_perturbation` (module
        docstring)."""
        close, dl = self._gamma_kernel
        e = np.exp(self.lam * tau)
        with np.errstate(divide="ignore", invalid="ignore"):
            G = np.where(close, tau * e[:, None], (e[:, None] - e[None, :]) / dl)
        return (self.V @ ((G * dA_modal) @ (self.Vinv @ y))).real


class AugmentedFlow:
    """Flow of ``x' = A x + c`` (theta = C x) by the augmented exponential (module
    docstring), in diagonally balanced coordinates ``z = D^-1 [x; 1]`` (the states'
    scales differ by orders of magnitude; balancing keeps expm's relative accuracy in
    every state). Long times are products of the exponential of one sampling step
    ``step`` (s; |A step| small: accurate to rounding, where a long-time expm of a stiff,
    non-normal matrix by scaling and squaring loses accuracy), ``block`` steps per block."""

    kind = "expm"
    ok = True

    def __init__(self, A, c, C, step: float, block: int = 64):
        self.A, self.c, self.C = np.asarray(A, float), np.asarray(c, float), np.asarray(C, float)
        N = self.A.shape[0]
        Aa = np.zeros((N + 1, N + 1))
        Aa[:N, :N], Aa[:N, N] = self.A, self.c
        sa = modal.balancing(Aa)
        self._Ab, self._sa = Aa * sa[None, :] / sa[:, None], sa
        self.step, self.block = float(step), int(block)
        self.rate = float(np.abs(np.linalg.eigvals(self.A)).max()) if N else 0.0
        self._Phi = self._powers(self.step, self.block)
        # theta^(k) = Ca Aa^k [x; 1] = (Ca Aa^k D) z
        rows = [np.append(self.C, 0.0)]
        for _ in range(_ORDERS):
            rows.append(rows[-1] @ Aa)
        self._rows = np.array(rows) * sa[None, :]

    def _powers(self, step: float, block: int) -> np.ndarray:
        """expm(Ab step)^j, j = 0..block."""
        n = self._Ab.shape[0]
        one = sla.expm(self._Ab * step)
        Phi = np.empty((block + 1, n, n))
        Phi[0] = np.eye(n)
        for j in range(block):
            Phi[j + 1] = one @ Phi[j]
        return Phi

    def _expm(self, tau: float) -> np.ndarray:
        """expm(Ab tau) as grid powers of the step times a short exponential."""
        tau = float(tau)
        n = int(tau // self.step)
        rest = tau - n * self.step
        E = sla.expm(self._Ab * rest) if rest > 0 else np.eye(self._Ab.shape[0])
        M = self.block
        while n > M:
            E = E @ self._Phi[M]
            n -= M
        return E @ self._Phi[n]

    def _many(self, z, tau) -> np.ndarray:
        """Augmented coordinates at the times ``tau`` (array) after z (vectorized: grid
        powers and a batch of short exponentials)."""
        tau = np.atleast_1d(np.asarray(tau, float))
        out = np.empty((tau.size, z.size))
        if tau.size == 0:
            return out
        n = np.floor(tau / self.step).astype(int)
        rest = tau - n * self.step
        M = self.block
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
                E = sla.expm(self._Ab[None] * rest[sel, None, None])
                out[sel] = np.einsum("tij,tj->ti", E, zn)
        return out

    # -- as RegionFlow ----------------------------------------------------------------------
    def transition(self, tau: float) -> np.ndarray:
        """expm(A tau), real (N, N)."""
        sa = self._sa[:-1]
        return self._expm(tau)[:-1, :-1] * sa[:, None] / sa[None, :]

    def advance(self, x, tau: float) -> np.ndarray:
        """The state ``tau`` seconds after ``x``."""
        return self.state(self.shift(self.coords(x), tau))

    def field(self, x) -> np.ndarray:
        """The vector field A x + c."""
        return self.A @ x + self.c

    # -- the coordinates of the time integrator: z = D^-1 [x; 1] ----------------------------
    def coords(self, x) -> np.ndarray:
        return np.append(x, 1.0) / self._sa

    def state(self, z) -> np.ndarray:
        return (z * self._sa)[:-1]

    def shift(self, z, tau: float) -> np.ndarray:
        return self._expm(tau) @ z

    def coord_weights(self, z) -> np.ndarray:
        """What :meth:`derivatives` takes: the coordinates themselves."""
        return z

    def theta_scale(self, z) -> float:
        """sum |C_i x_i| over the states: the size of theta (its rounding is relative to it)."""
        return float(np.abs(self._rows[0] * z).sum())

    def derivatives(self, z, tau: float, order: int = 3):
        """theta and its derivatives up to ``order`` (<= 5) at ``tau`` after z, as a list
        of floats, and ``sum_i |(C A^(order+1) D)_i z_i(tau)|``, a bound of
        |theta^(order+1)(tau)|."""
        zt = self._expm(tau) @ z
        return (self._rows[:order + 1] @ zt).tolist(), float(np.abs(self._rows[order + 1] * zt).sum())

    def sample(self, Z, seg, dt, states: bool = True):
        """As :meth:`RegionFlow.sample`: the state (or theta and theta') dt_i after the
        coordinates ``Z[seg_i]`` (``seg`` non-decreasing)."""
        seg, dt = np.asarray(seg, int), np.asarray(dt, float)
        out = np.empty((dt.size, self._sa.size))
        cut = np.flatnonzero(np.diff(seg)) + 1
        for i, j in zip(np.r_[0, cut], np.r_[cut, dt.size]):
            if j > i:
                out[i:j] = self._many(np.asarray(Z[seg[i]], float), dt[i:j])
        if states:
            return (out * self._sa)[:, :-1]
        return out @ self._rows[0], out @ self._rows[1]

    def theta_grid(self, step: float, block: int) -> ThetaGrid:
        """theta and theta' at tau = 0, step, ..., block * step after z."""
        same = step == self.step and block == self.block
        Phi = self._Phi if same else self._powers(step, block)
        rows = np.vstack([np.einsum("i,jik->jk", self._rows[0], Phi),
                          np.einsum("i,jik->jk", self._rows[1], Phi)])
        return ThetaGrid(float(step), int(block), rows, 0.0, Phi[-1])

    def state_map(self):
        """(S, s0) with state = S z + s0."""
        n = self._sa.size - 1
        S = np.zeros((n, n + 1))
        S[:, :n] = np.diag(self._sa[:-1])
        return S, np.zeros(n)

    def coords_map(self):
        """(P, p0) with z = P x + p0."""
        n = self._sa.size - 1
        P = np.zeros((n + 1, n))
        P[:n] = np.diag(1.0 / self._sa[:-1])
        p0 = np.zeros(n + 1)
        p0[n] = 1.0 / self._sa[n]
        return P, p0


def _conjugate_half(lam):
    """(indices, factors): the real eigenvalues (factor 1) and the first of each pair of
    complex conjugate ones (factor 2), as LAPACK returns them (the pair adjacent, the
    positive imaginary part first, exactly conjugate); all of them with factor 1 if
    any complex one has no such partner."""
    n = lam.size
    keep, fold, j = [], [], 0
    while j < n:
        if lam[j].imag == 0.0:
            keep.append(j), fold.append(1.0)
            j += 1
        elif j + 1 < n and lam[j].imag > 0 and lam[j + 1] == np.conj(lam[j]):
            keep.append(j), fold.append(2.0)
            j += 2
        else:
            return np.arange(n), np.ones(n)
    return np.array(keep, int), np.array(fold)


def _real_rows(Z) -> np.ndarray:
    """The real matrix R (2 n, m) with ``z.view(float) @ R = Re(z @ Z)`` for complex z
    (n,) and Z (n, m): rows 2j = Re Z_j, rows 2j+1 = -Im Z_j."""
    Z = np.asarray(Z, complex)
    R = np.empty((2 * Z.shape[0],) + Z.shape[1:])
    R[0::2], R[1::2] = Z.real, -Z.imag
    return R


@dataclass(frozen=True, eq=False)
class ThetaGrid:
    """theta and theta' of a region's flow sampled at ``taus`` = 0, h, ..., M h (``step``
    h, ``block`` M) after the coordinates u: ``[theta; theta'] = Re(rows u) + [theta_eq; 0]``;
    ``block_map`` takes u one block on (``u * block_map`` for a vector, ``block_map @ u``
    for a matrix)."""

    step: float
    block: int
    rows: np.ndarray
    theta_eq: float
    block_map: np.ndarray
    complex_coords: bool = False
    taus: np.ndarray = field(init=False, repr=False)
    tau_list: list = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "taus", np.arange(self.block + 1) * self.step)
        object.__setattr__(self, "tau_list", self.taus.tolist())

    def values(self, u):
        """(theta, theta') at the block's M + 1 sample times after u."""
        v = self.rows @ (u.view(np.float64) if self.complex_coords else u)
        m = self.block + 1
        return v[:m] + self.theta_eq, v[m:]

    def next_block(self, u) -> np.ndarray:
        """The coordinates M h after u."""
        return u * self.block_map if self.block_map.ndim == 1 else self.block_map @ u


def sampling_step(lam, samples_per_period: int = 16) -> float:
    """Sampling step (s) of the crossing screen: the shortest time scale of a region,
    2 pi / max |lam|, over ``samples_per_period``."""
    lam = np.asarray(lam)
    rate = float(np.max(np.abs(lam))) if lam.size else 0.0
    return 2 * np.pi / rate / samples_per_period if rate > 0 else 1.0


def region_flow(A, c, C, modes=None, max_condition: float = 1e8, step=None, block: int = 64):
    """The closed form (:class:`RegionFlow`) where it is reliable, else the augmented
    exponential (:class:`AugmentedFlow`, ``step`` its sampling step, default
    :func:`sampling_step`, and ``block`` steps per block)."""
    flow = RegionFlow(A, c, C, modes, max_condition)
    if flow.ok:
        return flow
    return AugmentedFlow(A, c, C, sampling_step(flow.lam) if step is None else step, block)


def coordinate_change(src, dst):
    """(P, q, real) taking the coordinates u of flow ``src`` at a state to those of
    ``dst`` at the same state: ``v = P u_r + q`` with u_r the real vector of u (its real
    and imaginary parts interleaved, ``u.view(float)``; u itself for real coordinates),
    then its real part if ``real`` (``dst``'s coordinates are real). With the state
    ``x = S u_r + s0`` (for modal coordinates S u_r = Re(V u): the state is real at every
    switch, so the rounding of the imaginary part, which would grow like a perturbation
    of the motion over many switches, is dropped) and ``coords = Pd x + p0``, P = Pd S and
    q = Pd s0 + p0: one product per switch, the state not formed."""
    S, s0 = src.state_map()
    if np.iscomplexobj(S):
        S = np.ascontiguousarray(_real_rows(S.T).T)
    Pd, p0 = dst.coords_map()
    return Pd @ S, Pd @ s0 + p0, not np.iscomplexobj(Pd)


def region_flows(system, max_condition: float = 1e8, known=None, scale=None):
    """One :class:`RegionFlow` per region of ``system``; regions with the same matrix
    share its eigendecomposition, ``known`` (A.tobytes() -> modal.Modes) supplies
    decompositions already computed, ``scale`` a balancing scale (modal.modes)."""
    out, cache = [], dict(known or {})
    C = np.asarray(system.C, float)
    for A, c in zip(system.A, system.c):
        A = np.asarray(A, float)
        key = A.tobytes()
        if key not in cache:
            cache[key] = modal.modes(A, scale)
        out.append(RegionFlow(A, np.asarray(c, float), C, cache[key], max_condition))
    return out


def sampled_flows(system, max_condition: float = 1e6, samples_per_period: int = 16, block: int = 64):
    """The flows of the time integrator, one per region of ``system``
    (:func:`region_flow`: the closed form where reliable, else the augmented
    exponential), and their :class:`ThetaGrid` of ``block`` samples at the step
    :func:`sampling_step`; regions with the same matrix share its eigendecomposition
    and, in closed form, the grid's rows (they differ only in theta_eq)."""
    flows, grids, cache, rows = [], [], {}, {}
    C = np.asarray(system.C, float)
    for A, c in zip(system.A, system.c):
        A = np.asarray(A, float)
        key = A.tobytes()
        if key not in cache:
            cache[key] = modal.modes(A)
        h = sampling_step(cache[key].lam, samples_per_period)
        flow = region_flow(A, np.asarray(c, float), C, cache[key], max_condition, h, block)
        flows.append(flow)
        if flow.kind == "eigen" and key in rows:
            grids.append(replace(rows[key], theta_eq=flow.theta_eq))
        else:
            grids.append(flow.theta_grid(h, block))
            if flow.kind == "eigen":
                rows[key] = grids[-1]
    return tuple(flows), tuple(grids)


def mirror_symmetric(system, rtol: float = 1e-12) -> bool:
    """Is the piecewise-affine ``system`` symmetric under x -> -x (region r mapped on
    region R-1-r: breakpoints b_i = -b_{R-2-i}, A_r = A_{R-1-r}, c_r = -c_{R-1-r}), as
    with a symmetric free-play or bilinear hinge?"""
    bp = np.asarray(system.breakpoints, float)
    scale = float(np.abs(bp).max()) if bp.size else 1.0
    if bp.size == 0 or np.max(np.abs(bp + bp[::-1])) > rtol * scale:
        return False
    R = len(system.A)
    for r in range(R):
        A, Am = np.asarray(system.A[r]), np.asarray(system.A[R - 1 - r])
        c, cm = np.asarray(system.c[r]), np.asarray(system.c[R - 1 - r])
        if np.max(np.abs(A - Am)) > rtol * np.abs(A).max() or \
                np.max(np.abs(c + cm)) > rtol * max(float(np.abs(c).max()), 1e-300):
            return False
    return True
