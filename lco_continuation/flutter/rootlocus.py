"""Root locus of the state-space aeroelastic model (Bae, Inman & Lee 2004, Sec. 4; seed
paper item 8): eigenvalues of A(U, K) = A0(U) + K B C against speed U, branches followed
by eigenvector continuity, every crossing of the imaginary axis located by bracketing
and Brent's method on the tracked branch's real part.

Tracking: between successive speeds the eigenpairs are matched by the assignment
(Hungarian) that minimizes ``(1 - MAC(v_i, w_j)) + |lambda_i - mu_j| / (|lambda_i| +
|mu_j| + s0)`` (MAC of the full state eigenvectors; the eigenvalue term separates
complex-conjugate partners, whose eigenvectors can have MAC near 1). Where a match of
an oscillatory branch is poor the step is halved (up to 2^-6 of the grid step). The
eigenvalues are computed for all speeds at once (one stacked LAPACK call) from the speed
polynomial A0 + U A1 + U^2 A2 built once.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import brentq, linear_sum_assignment

_THRESHOLD = 0.5     # matching cost above which an oscillatory step is subdivided
_MAX_DEPTH = 6


@dataclass(frozen=True)
class FlutterCrossing:
    """A crossing of the imaginary axis by a root-locus (or p-k) branch.

    ``speed`` m/s, ``frequency_hz`` (0 for divergence), ``eigenvalue`` (1/s) at the
    crossing, ``branch`` id, ``origin`` (the in-vacuo mode the branch starts from at the
    lowest speed, e.g. "mode 2"), ``mode`` (label with the in-vacuo modes taking part,
    e.g. "mode 2 (2+1)"), ``participation`` (share of each in-vacuo mode 1..n in the
    flutter eigenvector's displacements, largest = 1), ``direction`` "destabilizing"
    (real part turns positive with rising speed) or "restabilizing", ``kind`` "flutter"
    or "divergence", ``stiffness`` (hinge, N m/rad), ``method``, the
    ``reduced_frequency`` k = omega b_ref / U at the crossing and ``outside_table``
    (True where k exceeds the tabulated range of the GAFs: the rational aerodynamics is
    extrapolated there, so the crossing is not a flutter result)."""

    speed: float
    frequency_hz: float
    eigenvalue: complex
    branch: int
    origin: str
    mode: str
    participation: Tuple[float, ...]
    direction: str
    kind: str
    stiffness: float
    method: str = "root locus"
    reduced_frequency: float = 0.0
    outside_table: bool = False

    @property
    def destabilizing(self) -> bool:
        return self.direction == "destabilizing"

    def as_dict(self) -> dict:
        return {"speed": self.speed, "frequency_hz": self.frequency_hz,
                "damping_slope_sign": 1 if self.destabilizing else -1,
                "direction": self.direction, "kind": self.kind, "branch": self.branch,
                "origin": self.origin, "mode": self.mode,
                "participation": list(self.participation), "method": self.method,
                "reduced_frequency": self.reduced_frequency,
                "outside_table": self.outside_table}


def in_vacuo_modes(model, stiffness: float):
    """Natural frequencies (rad/s) and GM-normalized mode shapes (columns) of
    GM, GK0 + K h^T h."""
    w2, phi = eigh(model.generalized_stiffness(stiffness), model.GM)
    return np.sqrt(np.clip(w2, 0.0, None)), phi


def state_matrices(model, speeds, stiffness: float) -> np.ndarray:
    """A(U, K) for all ``speeds`` at once, (nU, N, N)."""
    A0, A1, A2 = model._speed_polynomial
    U = np.asarray(speeds, float)[:, None, None]
    return A0[None] + U * A1[None] + U ** 2 * A2[None] + stiffness * np.outer(model.B, model.C)[None]


def _costs(l0, V0, l1, V1):
    mac = np.abs(V0.conj().T @ V1) ** 2
    mac /= np.outer(np.sum(np.abs(V0) ** 2, 0), np.sum(np.abs(V1) ** 2, 0))
    s0 = 1e-2 * np.median(np.abs(l0)) + 1e-12
    dist = np.abs(l0[:, None] - l1[None, :]) / (np.abs(l0)[:, None] + np.abs(l1)[None, :] + s0)
    return (1.0 - mac) + dist


def _match(l0, V0, l1, V1):
    c = _costs(l0, V0, l1, V1)
    rows, cols = linear_sum_assignment(c)
    perm = np.empty_like(cols)
    perm[rows] = cols
    return perm, c[np.arange(l0.size), perm]


class _Tracker:
    """Eigenpairs of A(U) = A(U, K) with branch matching (module docstring)."""

    def __init__(self, model, stiffness):
        self.model = model
        self.K = float(stiffness)
        self.evaluations = 0
        self.scale = 1e-12   # eigenvalue scale floor of the distance term (set by track)

    def eig(self, speeds):
        self.evaluations += len(np.atleast_1d(speeds))
        return np.linalg.eig(state_matrices(self.model, np.atleast_1d(speeds), self.K))

    def step(self, U0, l0, V0, U1, l1, V1, depth=0):
        """Permutation of (l1, V1) into the branch order of (l0, V0)."""
        perm, cost = _match(l0, V0, l1, V1)
        osc = np.abs(l0.imag) > 1e-9 * (np.abs(l0) + 1.0)
        if depth < _MAX_DEPTH and np.any(cost[osc] > _THRESHOLD):
            Um = 0.5 * (U0 + U1)
            lm, Vm = self.eig(Um)
            lm, Vm = lm[0], Vm[0]
            p1 = self.step(U0, l0, V0, Um, lm, Vm, depth + 1)
            lm, Vm = lm[p1], Vm[:, p1]
            return self.step(Um, lm, Vm, U1, l1, V1, depth + 1)
        return perm

    def track(self, speeds):
        """Eigenvalues (nU, N) and eigenvectors (nU, N, N) in branch order."""
        lam, V = self.eig(speeds)
        self.scale = 1e-2 * float(np.median(np.abs(lam))) + 1e-12
        for i in range(1, len(speeds)):
            p = self.step(speeds[i - 1], lam[i - 1], V[i - 1], speeds[i], lam[i], V[i])
            lam[i] = lam[i, p]
            V[i] = V[i][:, p]
        return lam, V

    def det_root_function(self, U):
        """sign(det A(U)) |det A(U)|^(1/N): continuous in U, zero where a real
        eigenvalue passes through zero."""
        sign, logdet = np.linalg.slogdet(state_matrices(self.model, [U], self.K)[0])
        self.evaluations += 1
        return float(sign.real) * np.exp(logdet / self.model.n_states)

    def det_sign(self, U):
        return np.sign(self.det_root_function(U))

    def follow(self, U, v_ref, l_pred):
        """The eigenpair at U continuing a branch: eigenvector near ``v_ref``,
        eigenvalue near the prediction ``l_pred``."""
        lam, V = self.eig(U)
        lam, V = lam[0], V[0]
        mac = np.abs(v_ref.conj() @ V) ** 2 / (np.sum(np.abs(v_ref) ** 2) * np.sum(np.abs(V) ** 2, 0))
        dist = np.abs(lam - l_pred) / (np.abs(lam) + abs(l_pred) + self.scale)
        j = int(np.argmin((1 - mac) + dist))
        return lam[j], V[:, j]


def _labels(model, stiffness, lam0, V0):
    """Origin label of each branch at the first speed: 'mode i' (in-vacuo modes by
    frequency, matched by GM-weighted MAC of the displacement part on the upper half
    plane), 'mode i*' for its conjugate, 'lag j' for the rest."""
    n = model.n_modes
    N = lam0.size
    _, phi = in_vacuo_modes(model, stiffness)
    labels = [""] * N
    upper = np.flatnonzero(lam0.imag > 1e-9 * (np.abs(lam0) + 1))
    if upper.size:
        u = V0[n:2 * n, upper]
        proj = np.abs(phi.T @ model.GM @ u) ** 2
        norm = np.real(np.sum(u.conj() * (model.GM @ u), 0))
        mac = proj / np.where(norm > 0, norm, 1.0)[None]
        rows, cols = linear_sum_assignment(-mac)
        for r, c in zip(rows, cols):
            labels[upper[c]] = f"mode {r + 1}"
    # conjugates get the partner's label with '*'
    for j in np.flatnonzero(lam0.imag < -1e-9 * (np.abs(lam0) + 1)):
        partner = int(np.argmin(np.abs(lam0 - lam0[j].conj())))
        if labels[partner]:
            labels[j] = labels[partner] + "*"
    lag = 1
    for j in np.argsort(-lam0.real):
        if not labels[j]:
            labels[j] = f"lag {lag}" if lam0[j].imag == 0 else f"root {lag}"
            lag += 1
    return tuple(labels)


def participation(model, stiffness, vector) -> np.ndarray:
    """Share of each in-vacuo mode (at ``stiffness``) in the displacement part of a
    state eigenvector: |eta_i| / max|eta|, eta = Phi^T GM u."""
    n = model.n_modes
    _, phi = in_vacuo_modes(model, stiffness)
    eta = np.abs(phi.T @ model.GM @ vector[n:2 * n])
    return eta / eta.max() if eta.max() > 0 else eta


def mode_label(origin: str, share: np.ndarray) -> str:
    """'mode 3 (3+4)': origin, then the in-vacuo modes with at least a quarter of the
    largest share, largest first (at most three)."""
    order = [int(i) for i in np.argsort(-share) if share[i] >= 0.25][:3]
    return f"{origin} ({'+'.join(str(i + 1) for i in order)})"


@dataclass(frozen=True, eq=False)
class RootLocus:
    """Tracked eigenvalues of the state-space model at hinge ``stiffness`` (N m/rad).

    ``speeds`` (nU,) m/s, ``eigenvalues`` (nU, N) 1/s with column j one branch,
    ``labels`` (N,) origin of each branch, ``in_vacuo_hz`` (n,), ``crossings`` (all,
    sorted by speed), ``evaluations`` (eigenproblems solved)."""

    speeds: np.ndarray
    eigenvalues: np.ndarray
    labels: Tuple[str, ...]
    stiffness: float
    in_vacuo_hz: np.ndarray
    crossings: Tuple[FlutterCrossing, ...]
    evaluations: int = 0
    name: str = field(default="")
    b_ref: float = 1.0
    k_max: Optional[float] = None

    @property
    def reduced_frequency(self) -> np.ndarray:
        """k = |Im lambda| b_ref / U of every branch at every speed, (nU, N)."""
        return np.abs(self.eigenvalues.imag) * self.b_ref / self.speeds[:, None]

    @property
    def in_table(self) -> np.ndarray:
        """(nU, N) True where the branch's k lies inside the tabulated range (all True
        without a table)."""
        if self.k_max is None:
            return np.ones(self.eigenvalues.shape, bool)
        return self.reduced_frequency <= self.k_max * (1 + 1e-9)

    @property
    def structural(self) -> np.ndarray:
        """Branches that start from an in-vacuo mode on the upper half plane."""
        return np.array([lb.startswith("mode") and not lb.endswith("*") for lb in self.labels])

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @property
    def damping(self) -> np.ndarray:
        """g = 2 Re(lambda) / |Im(lambda)| (V-g convention; 0 where Im = 0)."""
        im = np.abs(self.eigenvalues.imag)
        return np.where(im > 0, 2 * self.eigenvalues.real / np.where(im > 0, im, 1), 0.0)

    @property
    def flutter(self) -> Optional[FlutterCrossing]:
        """The lowest destabilizing crossing (flutter or divergence) inside the
        tabulated reduced-frequency range, if any."""
        d = [c for c in self.crossings if c.destabilizing and not c.outside_table]
        return d[0] if d else None

    def unstable_at_start(self, b_ref: float, k_max: Optional[float] = None) -> list:
        """Branches (upper half plane or real) already unstable at the lowest speed:
        {branch, origin, frequency_hz, reduced_frequency, outside_table}."""
        out = []
        lam = self.eigenvalues[0]
        for j in np.flatnonzero((lam.real > 0) & (lam.imag >= 0)):
            kk = abs(lam[j].imag) * b_ref / self.speeds[0]
            out.append({"branch": int(j), "origin": self.labels[j].rstrip("*"),
                        "frequency_hz": float(abs(lam[j].imag) / (2 * np.pi)),
                        "reduced_frequency": float(kk),
                        "outside_table": bool(k_max is not None and kk > k_max)})
        return out

    def plot(self):
        from ..plotting.flutter import plot_root_locus
        return plot_root_locus(self)


def root_locus(model, stiffness: float, speeds: Sequence[float], tol: float = 1e-3,
               name: str = "") -> RootLocus:
    """Root locus of ``model`` (:class:`~lco_continuation.model.AeroelasticModel`) at
    hinge ``stiffness`` over ``speeds`` (m/s, increasing) with every crossing of the
    imaginary axis located to ``tol`` m/s (module docstring)."""
    U = np.asarray(speeds, float)
    if U.ndim != 1 or U.size < 2 or np.any(np.diff(U) <= 0):
        raise ValueError("speeds must be an increasing sequence of at least two values")
    tr = _Tracker(model, stiffness)
    lam, V = tr.track(U)
    labels = _labels(model, stiffness, lam[0], V[0])
    crossings = _crossings(model, tr, U, lam, V, labels, tol)
    w, _ = in_vacuo_modes(model, stiffness)
    return RootLocus(speeds=U, eigenvalues=lam, labels=labels, stiffness=float(stiffness),
                     in_vacuo_hz=w / (2 * np.pi), crossings=tuple(crossings),
                     evaluations=tr.evaluations, name=name, b_ref=model.b_ref,
                     k_max=None if model.k is None else float(np.max(model.k)))


def _refine_on_subgrid(tr, U0, U1, l0, v0, tol, n_sub: int = 32):
    """Follow one branch from (l0, v0) at U0 over n_sub steps to U1 by tracked
    eigenpairs, then Brent on the sub-interval where its real part changes sign."""
    Us = np.linspace(U0, U1, n_sub + 1)
    lam, V = tr.eig(Us)
    ls, vs = [l0], [v0]
    for i in range(1, Us.size):
        p = tr.step(Us[i - 1], np.array([ls[-1]]), vs[-1][:, None], Us[i], lam[i], V[i])
        # the single branch's match: best cost of the one-row assignment
        j = int(p[0])
        ls.append(lam[i, j])
        vs.append(V[i][:, j])
    re = np.array([x.real for x in ls])
    change = np.flatnonzero(np.sign(re[:-1]) * np.sign(re[1:]) < 0)
    if change.size == 0:
        return None
    i = int(change[0])

    def f(u):
        t = (u - Us[i]) / (Us[i + 1] - Us[i])
        return tr.follow(u, vs[i] if t < 0.5 else vs[i + 1], (1 - t) * ls[i] + t * ls[i + 1])[0].real
    Uc = brentq(f, Us[i], Us[i + 1], xtol=tol, rtol=1e-12)
    t = (Uc - Us[i]) / (Us[i + 1] - Us[i])
    lc, vc = tr.follow(Uc, vs[i] if t < 0.5 else vs[i + 1], (1 - t) * ls[i] + t * ls[i + 1])
    return Uc, lc, vc


def _crossings(model, tr, U, lam, V, labels, tol) -> List[FlutterCrossing]:
    out = []
    re = lam.real
    for j in range(lam.shape[1]):
        idx = np.flatnonzero(np.sign(re[:-1, j]) * np.sign(re[1:, j]) < 0)
        for i in idx:
            l0, l1 = lam[i, j], lam[i + 1, j]
            if l0.imag < -1e-9 * abs(l0) and l1.imag < -1e-9 * abs(l1):
                continue  # lower half plane: the conjugate of an upper branch
            # (a conjugate-labelled branch that has become real is kept: divergence)
            U0, U1 = U[i], U[i + 1]
            v0, v1 = V[i][:, j], V[i + 1][:, j]

            pos = l1 if l1.real > 0 else l0
            real_end = abs(pos.imag) <= 1e-9 * (abs(pos) + 1.0)
            if real_end and tr.det_sign(U0) != tr.det_sign(U1):
                # divergence: a real eigenvalue through zero, where det A(U) changes sign
                # (the branch itself may have just split from a complex pair)
                Uc = brentq(tr.det_root_function, U0, U1, xtol=tol, rtol=1e-12)
                lam_c, V_c = tr.eig(Uc)
                jc = int(np.argmin(np.abs(lam_c[0])))
                lc, vc = lam_c[0, jc], V_c[0][:, jc]
                osc = False
            else:
                def f(u, _l0=l0, _l1=l1, _U0=U0, _U1=U1, _v0=v0, _v1=v1):
                    t = (u - _U0) / (_U1 - _U0)
                    lp = (1 - t) * _l0 + t * _l1
                    return tr.follow(u, _v0 if t < 0.5 else _v1, lp)[0].real
                Uc = brentq(f, U0, U1, xtol=tol, rtol=1e-12)
                t = (Uc - U0) / (U1 - U0)
                lc, vc = tr.follow(Uc, v0 if t < 0.5 else v1, (1 - t) * l0 + t * l1)
                slope = abs(l1.real - l0.real) / (U1 - U0)
                if abs(lc.real) > 10 * slope * tol + 1e-9 * abs(lc):
                    # the branch was not followed continuously inside the bracket (a
                    # close pair): track it on a fine sub-grid and bracket again
                    fine = _refine_on_subgrid(tr, U0, U1, l0, v0, tol)
                    if fine is not None:
                        Uc, lc, vc = fine
                osc = abs(lc.imag) > 1e-6 * max(abs(lc), 1.0)
                if osc and lc.imag < 0:
                    continue
            share = participation(model, tr.K, vc)
            origin = labels[j].rstrip("*")
            kc = abs(lc.imag) * model.b_ref / Uc if osc else 0.0
            k_max = None if model.k is None else float(np.max(model.k))
            out.append(FlutterCrossing(
                speed=float(Uc), frequency_hz=float(abs(lc.imag) / (2 * np.pi)) if osc else 0.0,
                eigenvalue=complex(lc), branch=int(j), origin=origin,
                mode=mode_label(origin, share), participation=tuple(float(s) for s in share),
                direction="destabilizing" if re[i + 1, j] > re[i, j] else "restabilizing",
                kind="flutter" if osc else "divergence", stiffness=tr.K,
                reduced_frequency=float(kc),
                outside_table=bool(k_max is not None and kc > k_max * (1 + 1e-9))))
    out.sort(key=lambda c: (c.speed, c.branch))
    return out


def cached_crossings():
    """:func:`flutter_crossings` with a cache by (stiffness, speeds, tol), for work that
    asks for the same stiffnesses more than once (the describing function and Tang's
    rule); the model is taken to be the same on every call."""
    cache = {}

    def crossings(model, K, speeds, tol):
        key = (float(K), np.asarray(speeds, float).tobytes(), float(tol))
        if key not in cache:
            cache[key] = flutter_crossings(model, K, speeds, tol)
        return cache[key]
    return crossings


def flutter_crossings(model, stiffness: float, speeds: Sequence[float],
                      tol: float = 1e-3) -> List[FlutterCrossing]:
    """Every crossing of the imaginary axis of the root locus of ``model`` at hinge
    ``stiffness`` (N m/rad) within ``speeds`` (m/s grid, increasing), each located to
    ``tol`` m/s, sorted by speed: destabilizing (flutter onset, including hump modes)
    and restabilizing ones, flutter (oscillatory) or divergence (real eigenvalue).
    See :class:`FlutterCrossing` for the fields."""
    return list(root_locus(model, stiffness, speeds, tol=tol).crossings)
