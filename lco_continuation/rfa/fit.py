"""Rational function approximation of tabulated generalized aerodynamic forces.

- :func:`minimum_state`: Karpel's minimum-state method (Karpel 1982, J. Aircraft 19;
  Tiffany & Karpel 1989): Q(p) ~ P1 p^2 + P2 p + P3 + D (pI - R)^-1 E p with m lag
  states, D and E found by alternating linear least squares (E and the columns of
  P1, P2 for fixed D, then D and the rows of P1, P2 for fixed E) until the weighted
  error stops falling.
- :func:`roger`: Roger's form (Roger 1977), one n x n matrix per lag root, a single
  linear least-squares problem; state count n x roots.

Both are exact at k = 0 (P3 = Q(0), the table must start at k = 0) and optionally exact
at one more reduced frequency ``exact_k`` (Tiffany & Adams 1988: the constraint
eliminates P1 and P2 element by element). The least-squares residual of element (r, s)
at k_j is weighted by w_j / s_rs(k_j), i.e. the error normalized by each element's
largest magnitude over the table or up to k_j (``normalization``,
:func:`~lco_continuation.rfa.model.error_scale`), times the user's weight of that
reduced frequency.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.linalg import lstsq, null_space

from .model import RFAModel, error_scale


def default_lag_roots(k, n_lags: int) -> np.ndarray:
    """Lag roots spread over the tabulated range (Tiffany & Adams 1988, NASA TP-2776):
    R_l = -1.7 k_max (l / (n_lags + 1))^2, l = 1..n_lags."""
    kmax = float(np.max(k))
    l = np.arange(1, n_lags + 1)
    return -1.7 * kmax * (l / (n_lags + 1.0)) ** 2


def _check(k, Q, weights, exact_k):
    k = np.asarray(k, float)
    Q = np.asarray(Q, complex)
    if Q.ndim != 3 or Q.shape[0] != k.size or Q.shape[1] != Q.shape[2]:
        raise ValueError(f"Q must be (nk, n, n) with nk = len(k) = {k.size}; got {Q.shape}")
    if k[0] != 0.0 or np.any(np.diff(k) <= 0):
        raise ValueError("k must increase from k = 0 (the fit is exact at k = 0)")
    if k.size < 3:
        raise ValueError("need at least three reduced frequencies")
    w = np.ones(k.size) if weights is None else np.asarray(weights, float)
    if w.shape != k.shape or np.any(w <= 0):
        raise ValueError(f"weights must be {k.size} positive numbers, one per reduced frequency")
    if exact_k is not None:
        exact_k = float(exact_k)
        if not 0.0 < exact_k <= k.max():
            raise ValueError(f"exact_k must lie in (0, {k.max()}]")
    return k, Q, w, exact_k


def _interp_Q(k, Q, kf):
    """Q at ``kf`` (cubic spline per element, exact if kf is tabulated)."""
    i = np.flatnonzero(np.isclose(k, kf, rtol=0, atol=1e-12))
    if i.size:
        return Q[i[0]]
    from scipy.interpolate import CubicSpline
    return CubicSpline(k, Q, axis=0)(kf)


def _lsq_eq(A, b, C=None, d=None):
    """min ||A x - b|| subject to C x = d (null-space method); A, C real."""
    if C is None:
        return lstsq(A, b, lapack_driver="gelsy")[0]
    xp = lstsq(C, d, lapack_driver="gelsy")[0]
    N = null_space(C)
    z = lstsq(A @ N, b - A @ xp, lapack_driver="gelsy")[0]
    return xp + N @ z


def _batched_lstsq(A, b):
    """Least squares for a stack: A (s, M, K) full column rank, b (s, M) -> (s, K)."""
    Qm, Rm = np.linalg.qr(A)
    return np.linalg.solve(Rm, np.einsum("smk,sm->sk", Qm, b)[..., None])[..., 0]


def _ri(a):
    """Stack real and imaginary parts along the first axis."""
    return np.concatenate([a.real, a.imag], axis=0)


class _Problem:
    """Tabulated data prepared for the fits: p_j = i k_j (k = 0 dropped: exact by P3),
    dQ_j = Q_j - Q(0), weights W_jrs = w_j / s_rs(k_j) (``normalization``)."""

    def __init__(self, k, Q, weights, exact_k, normalization="element"):
        self.k, self.Q, self.w, self.exact_k = _check(k, Q, weights, exact_k)
        self.normalization = normalization
        self.n = self.Q.shape[1]
        self.P3 = self.Q[0].real.copy()
        self.scale = error_scale(self.Q, normalization)
        self.p = 1j * self.k[1:]
        self.dQ = self.Q[1:] - self.P3[None]
        self.W = self.w[1:, None, None] / self.scale[1:]
        if self.exact_k is not None:
            self.pf = 1j * self.exact_k
            self.dQf = _interp_Q(self.k, self.Q, self.exact_k) - self.P3

    def lag_factors(self, R, p=None):
        p = self.p if p is None else np.atleast_1d(p)
        return p[:, None] / (p[:, None] - R[None, :])

    def cost(self, P1, P2, D, E, R) -> float:
        L = self.lag_factors(R)
        fit = (P1[None] * self.p[:, None, None] ** 2 + P2[None] * self.p[:, None, None]
               + (D[None] * L[:, None, :]) @ E[None])
        return float(np.sum(np.abs(self.W * (fit - self.dQ)) ** 2))


def _column_step(prob: _Problem, dQ, W, dQf, L, Lf, D, P2fix=None):
    """For fixed D (n, m): best P1, P2 (n, n) and E (m, n), column by column.

    Column s: unknowns x = (P1[:, s], P2[:, s], E[:, s]); model
    p_j^2 P1[r, s] + p_j P2[r, s] + sum_l D[r, l] L_jl E[l, s] ~ dQ_j[r, s].
    With ``P2fix`` the P2 term is given (moved to the data) and not solved for."""
    n, m = D.shape
    p = prob.p
    nk = p.size
    npoly = 1 if P2fix is not None else 2
    if P2fix is not None:
        dQ = dQ - p[:, None, None] * P2fix[None]
    A = np.zeros((nk, n, npoly * n + m), complex)
    idx = np.arange(n)
    A[:, idx, idx] = (p ** 2)[:, None]
    if npoly == 2:
        A[:, idx, n + idx] = p[:, None]
    A[:, :, npoly * n:] = D[None] * L[:, None, :]
    if dQf is not None:
        Cc = np.zeros((n, 2 * n + m), complex)
        Cc[idx, idx] = prob.pf ** 2
        Cc[idx, n + idx] = prob.pf
        Cc[:, 2 * n:] = D * Lf[None, :]
        C = _ri(Cc)
    # all columns at once: batched QR of the weighted real design (one per column)
    Aw = W.transpose(2, 0, 1)[..., None] * A[None]              # (n_s, nk, n, K)
    Aw = Aw.reshape(n, nk * n, -1)
    bw = (W * dQ).transpose(2, 0, 1).reshape(n, nk * n)
    Ar = np.concatenate([Aw.real, Aw.imag], axis=1)
    br = np.concatenate([bw.real, bw.imag], axis=1)
    if dQf is None:
        X = _batched_lstsq(Ar, br)
    else:
        # the constraint matrix is the same for every column: one null space
        N = null_space(C)
        Xp = lstsq(C, _ri(dQf), lapack_driver="gelsy")[0]        # (K, n_s)
        Z = _batched_lstsq(Ar @ N[None], br - np.einsum("sik,ks->si", Ar, Xp))
        X = Xp.T + Z @ N.T
    P1 = X[:, :n].T
    P2 = X[:, n:2 * n].T if npoly == 2 else P2fix
    E = X[:, npoly * n:].T
    return P1, P2, E


def _roger_matrices(prob: _Problem, R):
    """Roger's least squares for roots R: one linear problem per element,
    p^2 A2 + p A1 + sum_l p/(p - R_l) A_l ~ dQ with the element's weights W_jrs (with
    the "element" normalization a constant factor per element: the plain w_j fit)."""
    n, m = prob.n, R.size
    A = np.concatenate([(prob.p ** 2)[:, None], prob.p[:, None], prob.lag_factors(R)], axis=1)
    C = None
    if prob.exact_k is not None:
        C = _ri(np.concatenate([[prob.pf ** 2, prob.pf], prob.lag_factors(R, prob.pf)[0]])[None])
    X = np.zeros((2 + m, n, n))
    for r in range(n):
        for s in range(n):
            Wj = prob.W[:, r, s][:, None]
            d = None if C is None else _ri(prob.dQf[r, s:s + 1])
            X[:, r, s] = _lsq_eq(_ri(Wj * A), _ri(Wj[:, 0] * prob.dQ[:, r, s]), C, d)
    return X[0], X[1], X[2:]


def roger(k, Q, lag_roots: Optional[Sequence[float]] = None, n_roots: int = 2,
          exact_k: Optional[float] = None, weights=None,
          normalization: str = "element") -> RFAModel:
    """Roger's approximation Q(p) ~ A0 + A1 p + A2 p^2 + sum_l A_{l+2} p / (p - R_l)
    (Roger 1977, AGARD CP-228), written in the minimum-state form with
    D = [I, ..., I], E = [A_3; ...], R = each root repeated n times."""
    prob = _Problem(k, Q, weights, exact_k, normalization)
    R = np.asarray(default_lag_roots(prob.k, n_roots) if lag_roots is None else lag_roots, float)
    if np.any(R >= 0):
        raise ValueError("lag roots must be negative")
    P1, P2, A = _roger_matrices(prob, R)
    n = prob.n
    D = np.tile(np.eye(n), (1, R.size))
    E = A.reshape(R.size * n, n)
    Rm = np.repeat(R, n)
    return RFAModel("roger", P1, P2, prob.P3, D, E, Rm, prob.k, prob.Q, prob.w,
                    exact_k=prob.exact_k, iterations=1, converged=True,
                    message=f"Roger, {R.size} roots x {n} modes", normalization=normalization)


def _alternate(prob: _Problem, R, D, max_iter, tol, P2fix=None):
    """Karpel's alternating least squares from D (``P2fix``: P2 given); returns P1, P2,
    D, E, iterations, converged, cost history."""
    L = prob.lag_factors(R)
    Lf = prob.lag_factors(R, prob.pf)[0] if prob.exact_k is not None else None
    dQf = prob.dQf if prob.exact_k is not None else None
    dQT = np.swapaxes(prob.dQ, 1, 2)
    WT = np.swapaxes(prob.W, 1, 2)
    dQfT = None if dQf is None else dQf.T
    hist = []
    prev = np.inf
    converged = False
    it = 0
    for it in range(1, max_iter + 1):
        P1, P2, E = _column_step(prob, prob.dQ, prob.W, dQf, L, Lf, D, P2fix)
        # the row step is the column step of the transposed problem (D <-> E^T)
        P1T, P2T, DT = _column_step(prob, dQT, WT, dQfT, L, Lf, E.T,
                                    None if P2fix is None else P2fix.T)
        P1, P2, D = P1T.T, P2T.T, DT.T
        # gauge D S, S^-1 E: unit columns of D
        nrm = np.linalg.norm(D, axis=0)
        nrm = np.where(nrm > 0, nrm, 1.0)
        D = D / nrm
        E = E * nrm[:, None]
        J = prob.cost(P1, P2, D, E, R)
        hist.append(J)
        if prev - J <= tol * max(J, 1e-300):
            converged = True
            break
        prev = J
    return P1, P2, D, E, it, converged, hist


def _roger_start(prob: _Problem, R) -> np.ndarray:
    """Initial D: the leading left singular vector of each root's matrix in Roger's
    least-squares fit with the same roots."""
    _, _, A = _roger_matrices(prob, R)
    return np.column_stack([np.linalg.svd(A[l])[0][:, 0] for l in range(R.size)])


def minimum_state(k, Q, n_lags: int = 4, lag_roots: Optional[Sequence[float]] = None,
                  exact_k: Optional[float] = None, weights=None, optimize_lags: bool = False,
                  balance_rounds: int = 0, dissipative: bool = False,
                  optimize_iterations: int = 1500, max_iter: int = 1000,
                  tol: float = 1e-6, normalization: str = "element",
                  max_lag_root: float = 10.0, note=lambda text: None) -> RFAModel:
    """Karpel's minimum-state approximation with ``n_lags`` lag states (module
    docstring). Roots ``lag_roots`` (negative, dimensionless) or the default spread;
    ``optimize_lags`` then optimizes them jointly with D, E by IPOPT
    (:func:`lco_continuation.rfa.optimize.optimize_lag_roots`, at most
    ``optimize_iterations``), their magnitudes at most ``max_lag_root`` times the
    table's largest k. The start is Roger's fit with the same roots, each root's
    matrix reduced to its leading rank-one part (SVD).

    ``dissipative`` keeps the symmetric part of P2 negative semidefinite, so that far
    above the tabulated reduced frequencies *and the lag roots* (Q~ ~ -k^2 P1 + ik P2 +
    D E) the approximation's damping term is dissipative as the aerodynamics is; without
    it a fit can leave high modes slightly unstable at low speeds, where their k is far
    outside the table. It bounds neither the lag terms at k near the roots (roots may
    reach 10 k_max) nor a skew part of P1, so it is no proof of a dissipative fit at
    every k: check the flutter stage's unstable_windows_with_extrapolation (on the
    reference wing 12 dissipative lags remove the windows, a table extended to
    k = 3 does not). With IPOPT
    P2 is parameterized accordingly; without, the fitted P2 is projected
    (:func:`~lco_continuation.rfa.optimize.dissipative_projection`) and P1, D, E are
    refitted with it. Not combined with ``exact_k`` (which fixes P2).

    ``balance_rounds`` > 0 moves the least-squares fit towards the minimax one (the
    acceptance measure is the largest normalized error) by Lawson's reweighting: each
    round multiplies the weight of k_j by sqrt(e_j / mean e), e_j the largest normalized
    element error at k_j, and refits from Roger's start (roots and a dissipative P2
    kept); the round with the smallest largest error is returned (its weights are the
    model's ``weights``).

    ``normalization`` is the error scale of the least squares and of the reported
    errors (:func:`~lco_continuation.rfa.model.error_scale`).

    ``note(text)`` is told each phase as it starts (progress display)."""
    prob = _Problem(k, Q, weights, exact_k, normalization)
    R = _checked_roots(prob, n_lags, lag_roots)
    dissipative = bool(dissipative) and prob.exact_k is None
    note("alternating least squares")
    fit = _Fit(R, *_alternate(prob, R, _roger_start(prob, R), max_iter, tol))
    fit = replace(fit, message=(f"alternating least squares converged in {fit.iterations} iterations"
                                if fit.converged else
                                f"alternating least squares stopped after {fit.iterations} iterations "
                                f"(relative cost change still above {tol:g})"))
    if optimize_lags:
        note(f"IPOPT on the lag roots (at most {optimize_iterations} iterations)")
        fit = _with_optimized_roots(prob, fit, optimize_iterations, dissipative, max_iter, tol, note,
                                    max_lag_root)
    elif dissipative and np.linalg.eigvalsh(0.5 * (fit.P2 + fit.P2.T)).max() > 0:
        fit = _with_dissipative_P2(prob, fit, max_iter, tol)
    if dissipative:
        fit = replace(fit, message=fit.message + "; symmetric part of P2 negative semidefinite")
    return _lawson(prob, fit, balance_rounds, max_iter, tol, note)


def _checked_roots(prob: _Problem, n_lags: int, lag_roots) -> np.ndarray:
    """The lag roots given (checked: ``n_lags`` of them, negative) or the default spread."""
    R = np.asarray(default_lag_roots(prob.k, n_lags) if lag_roots is None else lag_roots, float)
    if R.size != n_lags:
        raise ValueError(f"lag_roots must have n_lags = {n_lags} entries")
    if np.any(R >= 0):
        raise ValueError("lag roots must be negative")
    return R


@dataclass(frozen=True)
class _Fit:
    """A minimum-state fit between phases: roots ``R``, the matrices, the alternating
    least squares' ``iterations``, ``converged`` and cost ``history``; the ``message``
    so far, ``P2fix`` (a P2 the refits keep), whether the roots were ``optimized`` and
    IPOPT's ``status``."""

    R: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    D: np.ndarray
    E: np.ndarray
    iterations: int
    converged: bool
    history: list
    message: str = ""
    P2fix: Optional[np.ndarray] = None
    optimized: bool = False
    status: str = ""

    def refit(self, prob: _Problem, R, D, max_iter, tol, P2fix, **changes) -> "_Fit":
        """The alternating least squares from roots R and D (``P2fix`` kept), its
        iterations and cost history added to this fit's."""
        P1, P2, D, E, it, conv, hist = _alternate(prob, R, D, max_iter, tol, P2fix)
        return replace(self, R=R, P1=P1, P2=P2, D=D, E=E, iterations=self.iterations + it,
                       converged=conv, history=self.history + list(hist), P2fix=P2fix, **changes)

    def model(self, prob: _Problem) -> RFAModel:
        """The model of this fit on ``prob`` (its table, weights and normalization)."""
        order = np.argsort(self.R)[::-1]
        return RFAModel("minimum_state", self.P1, self.P2, prob.P3, self.D[:, order], self.E[order],
                        self.R[order], prob.k, prob.Q, prob.w, exact_k=prob.exact_k,
                        lags_optimized=self.optimized, iterations=self.iterations,
                        converged=self.converged, message=self.message, history=tuple(self.history),
                        normalization=prob.normalization, optimizer_status=self.status)


def _with_optimized_roots(prob: _Problem, fit: _Fit, iterations: int, dissipative: bool,
                          max_iter: int, tol: float, note, max_root: float = 10.0) -> _Fit:
    """IPOPT on the roots jointly with D, E (:func:`~.optimize.optimize_lag_roots`), then
    the alternating least squares polishing at the optimized roots, kept if it lowers the
    error (always, with ``dissipative``: IPOPT's P2 is the dissipative one)."""
    from .optimize import optimize_lag_roots
    res = optimize_lag_roots(prob, fit.R, fit.P1, fit.P2, fit.D, fit.E, max_iter=iterations,
                             dissipative=dissipative, max_root=max_root)
    if not (dissipative or res.cost < fit.history[-1]):
        return replace(fit, status=res.status,
                       message=fit.message + f"; IPOPT ({res.status}) did not lower the error, roots kept")
    note("least squares with the optimized roots")
    return fit.refit(prob, res.R, res.D, max_iter, tol, res.P2 if dissipative else None, optimized=True,
                     status=res.status,
                     message=fit.message + f"; lag roots optimized by IPOPT ({res.status}), then polished")


def _with_dissipative_P2(prob: _Problem, fit: _Fit, max_iter: int, tol: float) -> _Fit:
    """P2 projected to a dissipative one (:func:`~.optimize.dissipative_projection`),
    P1, D, E refitted with it."""
    from .optimize import dissipative_projection
    return fit.refit(prob, fit.R, fit.D, max_iter, tol, dissipative_projection(fit.P2),
                     message=fit.message + "; P2 projected to a dissipative one, P1, D, E refitted")


def _lawson(prob: _Problem, fit: _Fit, rounds: int, max_iter: int, tol: float, note) -> RFAModel:
    """The fit's model after ``rounds`` of Lawson's reweighting (:func:`minimum_state`):
    the round with the smallest largest error, its weights the model's."""
    best = cur = fit.model(prob)
    w = prob.w.copy()
    for r in range(rounds):
        note(f"Lawson reweighting round {r + 1} of {rounds}")
        e = cur.normalized_errors.max(axis=(1, 2))[1:]
        w[1:] *= np.sqrt(np.maximum(e, 1e-12 * e.max()) / e.mean())
        w[1:] /= w[1:].mean()
        pr = _Problem(prob.k, prob.Q, w.copy(), prob.exact_k, prob.normalization)
        P1, P2, D, E, it, conv, hist = _alternate(pr, fit.R, _roger_start(pr, fit.R), max_iter, tol, fit.P2fix)
        fit = replace(fit, P1=P1, P2=P2, D=D, E=E, iterations=fit.iterations + it, converged=conv)
        cur = replace(fit, history=fit.history + list(hist),
                      message=fit.message + f"; {r + 1} Lawson reweighting rounds").model(pr)
        if cur.max_error < best.max_error:
            best = cur
    if rounds:
        best = replace(best, message=best.message + f" (best of {rounds})")
    return best


@dataclass(frozen=True)
class RFAOptions:
    """How :func:`fit_rfa` fits: ``method`` "minimum_state" (Karpel) or "roger";
    ``n_lags`` lag states (minimum-state) or lag roots (Roger); the other fields as
    :func:`minimum_state` names them. The defaults are the case file's ``rfa`` defaults."""
    method: str = "minimum_state"
    n_lags: int = 12
    lag_roots: Optional[Tuple[float, ...]] = None
    optimize_lags: bool = True
    optimize_iterations: int = 1500
    balance_rounds: int = 2
    dissipative: bool = True
    exact_k: Optional[float] = None
    weights: Optional[Tuple[float, ...]] = None
    normalization: str = "element"
    max_lag_root: float = 10.0

    def __post_init__(self):
        if self.method not in ("minimum_state", "roger"):
            raise ValueError(f"method: expected 'minimum_state' or 'roger', got {self.method!r}")


def fit_rfa(k, Q, options: RFAOptions = RFAOptions(), note=lambda text: None) -> RFAModel:
    """Fit the table ``Q(ik)`` (nk, n, n) at reduced frequencies ``k`` as ``options``
    say; ``note(text)`` is told each phase."""
    o = options
    if o.method == "roger":
        return roger(k, Q, lag_roots=o.lag_roots, n_roots=o.n_lags,
                     exact_k=o.exact_k, weights=o.weights, normalization=o.normalization)
    return minimum_state(k, Q, n_lags=o.n_lags, lag_roots=o.lag_roots,
                         exact_k=o.exact_k, weights=o.weights, optimize_lags=o.optimize_lags,
                         balance_rounds=o.balance_rounds, dissipative=o.dissipative,
                         optimize_iterations=o.optimize_iterations,
                         normalization=o.normalization, max_lag_root=o.max_lag_root, note=note)
