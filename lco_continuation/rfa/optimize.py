"""Lag-root optimization of the minimum-state approximation by IPOPT (CasADi nlpsol).

The nonlinear least-squares problem in the roots and D, E at once (Karpel 1990;
Tiffany & Karpel 1989 optimize the roots by a gradient method in an outer loop; here the
roots, D and E are optimized jointly from the alternating-least-squares solution):

    min  sum_{j, r, s} (w_j / max|Q_rs|)^2 |Q~_rs(ik_j) - Q_rs(ik_j)|^2
    over R = -exp(rho) (roots kept negative, ordered, a factor ``min_ratio`` apart), D, E;

P3 = Q(0) is fixed and P1, P2 are eliminated in closed form (variable projection): on
the imaginary axis Re Q~ = -k^2 P1 + Re(D L E) + P3 and Im Q~ = k P2 + Im(D L E), with
L = diag(p/(p - R)) = diag((k^2 - i k R)/(k^2 + R^2)), so P1 enters only the real and
P2 only the imaginary residual and, element by element with the weights
W_jrs = w_j / s_rs(k_j),

    P1 = -sum_j W_j^2 k_j^2 Re(dQ_j - D L_j E) / sum_j W_j^2 k_j^4,
    P2 =  sum_j W_j^2 k_j Im(dQ_j - D L_j E) / sum_j W_j^2 k_j^2   (elementwise);

with an exact second reduced frequency k_f they are fixed by the constraint instead:
P1 = (Re(D L_f E) - Re dQ_f) / k_f^2, P2 = (Im dQ_f - Im(D L_f E)) / k_f.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LagOptimization:
    R: np.ndarray
    D: np.ndarray
    E: np.ndarray
    cost: float
    status: str
    P2: np.ndarray = None


def dissipative_projection(P2: np.ndarray) -> np.ndarray:
    """P2 with the positive eigenvalues of its symmetric part removed (the nearest P2,
    in the Frobenius norm, whose symmetric part is negative semidefinite; the skew part
    is kept)."""
    S = 0.5 * (P2 + P2.T)
    lam, V = np.linalg.eigh(S)
    return 0.5 * (P2 - P2.T) + (V * np.minimum(lam, 0.0)) @ V.T


def optimize_lag_roots(prob, R0, P1, P2, D, E, max_iter: int = 1500, min_ratio: float = 1.1,
                       regularization: float = 1e-9, dissipative: bool = False,
                       max_root: float = 10.0) -> LagOptimization:
    """IPOPT on the reduced problem (module docstring) from roots ``R0`` and the fitted
    P1, P2, D, E; ``prob`` is a :class:`lco_continuation.rfa.fit._Problem`. A penalty
    ``regularization`` x (cost at the start) x (|D|^2 + |E|^2) / (|D0|^2 + |E0|^2)
    balances the scaling freedom D S, S^-1 E without changing the fit.

    ``max_root`` bounds the roots' magnitudes, as a multiple of the table's largest k
    (the default 10 leaves the roots free where a lag still differs from a constant or
    a p term; a bound near the table's end keeps every lag's transition inside or just
    beyond the fitted k, so that the fit's behaviour above them is its polynomial
    part's).

    ``dissipative`` (not with an exact second k): P2 is not eliminated but
    parameterized as P2 = (T - T^T) - L L^T (T strictly lower, L lower triangular), so
    its symmetric part is negative semidefinite: at reduced frequencies far above the
    table, where Q~(ik) ~ -k^2 P1 + i k P2, the approximation then removes energy from
    every motion, as the aerodynamics does (low speeds, high modes)."""
    import casadi as ca

    n, m = D.shape
    rho = ca.SX.sym("rho", m)
    vD = ca.SX.sym("D", n, m)
    vE = ca.SX.sym("E", m, n)
    lag = _lag_term(vD, vE, -ca.exp(rho))
    lags = [lag(k) for k in prob.k[1:]]
    vP1, vP2, extra, x_extra0 = _polynomial_terms(prob, lag, lags, P2, dissipative)
    J = _weighted_cost(prob, lags, vP1, vP2)
    J0 = prob.cost(P1, P2, D, E, np.asarray(R0, float))
    J += regularization * J0 / max(np.sum(D ** 2) + np.sum(E ** 2), 1e-300) * (
        ca.sumsqr(vD) + ca.sumsqr(vE))
    x = ca.vertcat(rho, ca.vec(vD), ca.vec(vE), *extra)
    nlp = {"x": x, "f": J}
    if m > 1:
        # ordered roots a factor min_ratio apart (coalescing roots make nearly
        # dependent lag states with large cancelling coefficients)
        nlp["g"] = rho[1:] - rho[:-1]
    solver = ca.nlpsol("rfa_lags", "ipopt", nlp,
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                        "ipopt.max_iter": max_iter, "ipopt.tol": 1e-10})
    args = _start_and_bounds(R0, D, E, x_extra0, float(prob.k.max()), max_root)
    if m > 1:
        args.update(lbg=np.log(min_ratio), ubg=np.inf)
    sol = solver(**args)
    status = str(solver.stats().get("return_status", "unknown"))
    xs = np.asarray(sol["x"]).ravel()
    Ro = -np.exp(xs[:m])
    Do = xs[m:m + n * m].reshape((n, m), order="F")
    Eo = xs[m + n * m:m + 2 * n * m].reshape((m, n), order="F")
    P1o, P2o = (np.asarray(a) for a in ca.Function("p12", [x], [vP1, vP2])(xs))
    cost = prob.cost(P1o, P2o, Do, Eo, Ro)
    return LagOptimization(R=Ro, D=Do, E=Eo, cost=float(cost), status=status, P2=P2o)


def _lag_term(vD, vE, R):
    """k -> (Re, Im) of D L(ik) E with L = diag((k^2 - i k R) / (k^2 + R^2)) (CasADi)."""
    import casadi as ca

    def lag(k):
        den = k ** 2 + R ** 2
        return (ca.mtimes(vD, ca.mtimes(ca.diag(k ** 2 / den), vE)),
                ca.mtimes(vD, ca.mtimes(ca.diag(-k * R / den), vE)))
    return lag


def _polynomial_terms(prob, lag, lags, P2, dissipative: bool):
    """P1 and P2 as expressions of the lag terms (module docstring): eliminated by the
    weighted least squares, P2 parameterized as dissipative (``dissipative``), or fixed
    by the exact second reduced frequency. Returns (P1, P2, the added unknowns, their
    start values)."""
    import casadi as ca

    kk = prob.k[1:]
    if prob.exact_k is not None:
        kf = prob.exact_k
        ref, imf = lag(kf)
        return (ref - prob.dQf.real) / kf ** 2, (prob.dQf.imag - imf) / kf, [], []
    W2 = prob.W ** 2
    c = -W2 * kk[:, None, None] ** 2 / np.sum(W2 * kk[:, None, None] ** 4, axis=0)
    vP1 = sum(ca.DM(c[j]) * (prob.dQ[j].real - lags[j][0]) for j in range(kk.size))
    if dissipative:
        vP2, extra, x_extra0 = _dissipative_P2(P2)
        return vP1, vP2, extra, x_extra0
    d = W2 * kk[:, None, None] / np.sum(W2 * kk[:, None, None] ** 2, axis=0)
    vP2 = sum(ca.DM(d[j]) * (prob.dQ[j].imag - lags[j][1]) for j in range(kk.size))
    return vP1, vP2, [], []


def _dissipative_P2(P2):
    """P2 = (T - T^T) - L L^T over unknowns L (lower triangular) and T (strictly lower),
    started from the dissipative projection of ``P2``. Returns (P2, [L, T], their
    start values)."""
    import casadi as ca

    n = P2.shape[0]
    tri, stri = np.tril_indices(n), np.tril_indices(n, -1)
    vL = ca.SX.sym("L", tri[0].size)
    vT = ca.SX.sym("T", stri[0].size)
    Lm = ca.SX.zeros(n, n)
    Tm = ca.SX.zeros(n, n)
    for i, (a, b) in enumerate(zip(*tri)):
        Lm[a, b] = vL[i]
    for i, (a, b) in enumerate(zip(*stri)):
        Tm[a, b] = vT[i]
    P2d = dissipative_projection(P2)
    S = -0.5 * (P2d + P2d.T)
    S += 1e-10 * max(np.abs(S).max(), 1e-300) * np.eye(n)
    L0 = np.linalg.cholesky(S)
    T0 = np.tril(0.5 * (P2d - P2d.T), -1)
    return Tm - Tm.T - ca.mtimes(Lm, Lm.T), [vL, vT], [L0[tri], T0[stri]]


def _weighted_cost(prob, lags, vP1, vP2):
    """The weighted least-squares cost of the module docstring (CasADi expression)."""
    import casadi as ca

    J = 0
    for j, k in enumerate(prob.k[1:]):
        Wj = ca.DM(prob.W[j])
        J += ca.sumsqr(Wj * (-k ** 2 * vP1 + lags[j][0] - prob.dQ[j].real))
        J += ca.sumsqr(Wj * (k * vP2 + lags[j][1] - prob.dQ[j].imag))
    return J


def _start_and_bounds(R0, D, E, x_extra0, kmax: float, max_root: float = 10.0) -> dict:
    """IPOPT's start (roots ordered by increasing |R|, D and E with them; the added
    unknowns' start values) and bounds: |roots| between 1e-3 k_max and ``max_root``
    k_max (beyond 10 k_max a lag is a constant or a p term), the rest free."""
    m = D.shape[1]
    order = np.argsort(-np.asarray(R0, float))           # increasing |R|
    R0 = np.asarray(R0, float)[order]
    D, E = D[:, order], E[order]
    x0 = np.concatenate([np.log(-R0), D.ravel(order="F"), E.ravel(order="F"), *x_extra0])
    lbx = np.full(x0.size, -np.inf)
    ubx = np.full(x0.size, np.inf)
    lbx[:m] = np.log(1e-3 * kmax)
    ubx[:m] = np.log(max_root * kmax)
    x0[:m] = np.clip(x0[:m], lbx[:m], ubx[:m])
    return {"x0": x0, "lbx": lbx, "ubx": ubx}
