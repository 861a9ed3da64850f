"""Real Fourier series of the hinge angle and the hinge moment's coefficients.

Convention (one period, phase tau = omega t in [0, 2 pi)):
``theta(tau) = a_0 + sum_{n=1..H} (a_n cos n tau + b_n sin n tau)``, stored as the real
vector ``q = [a_0, a_1, b_1, a_2, b_2, ..., a_H, b_H]`` (2H + 1). In complex form
``theta = Re sum Theta_n e^{i n omega t}`` with ``Theta_0 = a_0``, ``Theta_n = a_n - i b_n``.

The moment of a continuous piecewise-linear law, ``g = sigma_r theta + o_r`` on region r,
has coefficients that follow *exactly* from the switching phases where theta crosses the
breakpoints: with the Gram integrals ``W_r[k, m] = int_{arcs of r} phi_k phi_m dtau`` of
the basis ``phi = (1, cos tau, sin tau, ...)``, ``g_coef = sum_r P (sigma_r W_r q +
o_r W_r[:, 0])``, ``P = diag(1/2pi, 1/pi, ...)``. Because g is continuous, the integrand
is the same on both sides of a switching phase, so the derivative of these coefficients
with respect to the phases is zero: holding the phases fixed gives the exact Jacobian
(the Toeplitz "slope" matrix; cf. Kim, Noah 1996 and the exact harmonic balance of
piecewise-linear systems by switching times).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np


def n_coefficients(harmonics: int) -> int:
    return 2 * harmonics + 1


def basis_frequencies(harmonics: int):
    """(frequency, is_sine) of each entry of q."""
    n = np.concatenate([[0], np.repeat(np.arange(1, harmonics + 1), 2)])
    sine = np.zeros(n.size, bool)
    sine[2::2] = True
    return n, sine


@lru_cache(maxsize=None)
def free_index(harmonics: int) -> np.ndarray:
    """Indices of q that are the balance's unknowns: all but b_1 (read only, cached)."""
    idx = np.arange(n_coefficients(harmonics))
    free = idx[idx != 2]
    free.setflags(write=False)
    return free


def from_unknowns(u, harmonics: int, scale: float) -> np.ndarray:
    """q (2H + 1) from the balance's scaled unknowns ``u`` (q without b_1, which the
    phase condition sets to 0, divided by ``scale``; omega last)."""
    q = np.zeros(n_coefficients(harmonics))
    q[free_index(harmonics)] = np.asarray(u, float)[:-1] * scale
    return q


def sample_matrix(harmonics: int, tau) -> np.ndarray:
    """E (len(tau), 2H + 1): theta(tau) = E @ q."""
    tau = np.asarray(tau, float)
    n, sine = basis_frequencies(harmonics)
    arg = np.outer(tau, n)
    return np.where(sine[None, :], np.sin(arg), np.cos(arg))


def projection_weights(harmonics: int) -> np.ndarray:
    """P: 1/(2 pi) for the mean, 1/pi for the others."""
    w = np.full(n_coefficients(harmonics), 1.0 / np.pi)
    w[0] = 0.5 / np.pi
    return w


def aft_matrices(harmonics: int, samples: int):
    """Sampling at ``samples`` equally spaced phases and its projection (trapezoidal rule,
    exact for trigonometric polynomials of degree < samples - H): ``(E, Proj)`` with
    ``theta_j = E q`` and ``coef = Proj g_j``."""
    tau = 2 * np.pi * np.arange(samples) / samples
    E = sample_matrix(harmonics, tau)
    Proj = projection_weights(harmonics)[:, None] * E.T * (2 * np.pi / samples)
    return E, Proj


@lru_cache(maxsize=64)
def _grid(harmonics: int, samples: int):
    tau = 2 * np.pi * np.arange(samples + 1) / samples
    E = sample_matrix(harmonics, tau)
    E.setflags(write=False)
    return tau, E


@lru_cache(maxsize=64)
def _complex_index(harmonics: int):
    n = np.arange(harmonics + 1)
    n.setflags(write=False)
    return n


def complex_coefficients(q, harmonics: int) -> np.ndarray:
    """Theta_n (H + 1) with theta = Re sum_n Theta_n e^{i n tau}: Theta_0 = a_0,
    Theta_n = a_n - i b_n."""
    q = np.asarray(q, float)
    return np.concatenate([q[:1] + 0j, q[1::2] - 1j * q[2::2]])


def crossing_phases(q, harmonics: int, levels, samples: int | None = None) -> np.ndarray:
    """All phases in [0, 2 pi) where theta(tau) crosses one of ``levels`` (sorted).
    theta is sampled at ``samples`` phases (default 32 (H + 1)); each sign change is
    refined by Newton iterations from the secant point, safeguarded by the shrinking
    bracket, until the step is at the resolution of tau."""
    q = np.asarray(q, float)
    M = samples or 32 * (harmonics + 1)
    tau, E = _grid(harmonics, M)
    th = E @ q
    levels = np.atleast_1d(np.asarray(levels, float))
    d = th[None, :] - levels[:, None]                     # (levels, M + 1)
    pos = d > 0
    li, idx = np.nonzero(pos[:, :-1] != pos[:, 1:])
    if idx.size == 0:
        return np.zeros(0)
    lo, hi = tau[idx], tau[idx + 1]
    lev = levels[li]
    dlo, dhi = d[li, idx], d[li, idx + 1]
    x = lo - dlo * (hi - lo) / (dhi - dlo)
    n = _complex_index(harmonics)
    qc = complex_coefficients(q, harmonics)
    dqc = 1j * n * qc
    up = dhi > dlo                                         # theta increasing through the level
    tol = 8 * np.finfo(float).eps * 2 * np.pi
    for _ in range(30):
        Z = np.exp(1j * x[:, None] * n)
        fx = (Z @ qc).real - lev
        dfx = (Z @ dqc).real
        # shrink the bracket: for an increasing crossing fx > 0 means x is above the root
        above = (fx > 0) == up
        hi = np.where(above, x, hi)
        lo = np.where(above, lo, x)
        nz = dfx != 0
        xn = np.where(nz, x - fx / np.where(nz, dfx, 1.0), np.inf)
        bad = ~np.isfinite(xn) | (xn < lo) | (xn > hi)
        xn = np.where(bad, 0.5 * (lo + hi), xn)
        step = np.abs(xn - x)
        x = np.where(fx == 0, x, xn)
        if np.all((step <= tol) | (fx == 0)):
            break
    return np.sort(np.mod(x, 2 * np.pi))


def arcs(q, harmonics: int, breakpoints, samples: int | None = None):
    """Arcs of one period between switching phases: ``(start, end, region)`` arrays
    (end may exceed 2 pi for the arc that wraps); one arc [0, 2 pi) if theta never
    crosses a breakpoint."""
    bp = np.asarray(breakpoints, float)
    ph = crossing_phases(q, harmonics, bp, samples)
    if ph.size == 0:
        th0 = float(np.asarray(q)[0] + np.sum(np.asarray(q)[1::2]))
        return np.array([0.0]), np.array([2 * np.pi]), np.array([np.searchsorted(bp, th0)])
    start = ph
    end = np.concatenate([ph[1:], [ph[0] + 2 * np.pi]])
    mid = 0.5 * (start + end)
    region = np.searchsorted(bp, sample_matrix(harmonics, mid) @ q)
    return start, end, region


@lru_cache(maxsize=64)
def _gram_index(harmonics: int):
    """Index tables of the Gram integrals: the chi(m - k), chi(m + k) columns and the
    complex weights alpha, beta with W = Re(alpha chi(m - k) + beta chi(m + k)) / 2
    (fourier.py module docstring: cos-cos Re cm + Re cp, sin-sin Re cm - Re cp,
    cos(k) sin(m) Im cp + Im cm, sin(k) cos(m) Im cp - Im cm), and the projection
    weights."""
    H = harmonics
    n, sine = basis_frequencies(H)
    k, m = n[:, None], n[None, :]
    im, ip = (m - k) + 2 * H, (m + k) + 2 * H
    sk, sm = sine[:, None], sine[None, :]
    cc, ss, cs, sc = ~sk & ~sm, sk & sm, ~sk & sm, sk & ~sm
    # Re(a z) = Re a Re z - Im a Im z: alpha = (Re-weight) - i (Im-weight)
    alpha = np.where(cc | ss, 1.0, 0.0) - 1j * np.where(cs, 1.0, np.where(sc, -1.0, 0.0))
    beta = np.where(cc, 1.0, np.where(ss, -1.0, 0.0)) - 1j * np.where(cs | sc, 1.0, 0.0)
    qs = np.arange(-2 * H, 2 * H + 1)
    with np.errstate(divide="ignore"):
        inv_iqs = np.where(qs == 0, 0.0, 1.0 / (1j * np.where(qs == 0, 1, qs)))
    P = projection_weights(H)
    for a in (im, ip, alpha, beta, qs, inv_iqs, P):
        a.setflags(write=False)
    return qs, inv_iqs, im, ip, 0.5 * alpha * P[:, None], 0.5 * beta * P[:, None], P


def region_integrals(q, harmonics: int, breakpoints, n_regions: int, samples: int | None = None):
    """``(chi, n_switch)``: chi (n_regions, 4H + 1), chi_r(s) = integral over the arcs
    of region r of e^{i s tau} d tau, s = -2H..2H, and the number of switching
    phases."""
    start, end, region = arcs(q, harmonics, breakpoints, samples)
    qs, inv_iqs = _gram_index(harmonics)[:2]
    H = harmonics
    seg = (np.exp(1j * np.outer(end, qs)) - np.exp(1j * np.outer(start, qs))) * inv_iqs
    seg[:, 2 * H] = end - start
    onehot = (region[None, :] == np.arange(n_regions)[:, None]).astype(float)
    nsw = start.size if not (start.size == 1 and end[0] - start[0] == 2 * np.pi) else 0
    return onehot @ seg, nsw


def gram(chi, harmonics: int) -> np.ndarray:
    """The table T (2H+1, 2H+1) of one combination ``chi = sum_r w_r chi_r`` of the
    region integrals: the coefficients of ``sum_r w_r theta 1_r`` are ``T @ q`` (and
    of ``sum_r w_r 1_r`` the column ``T[:, 0]``)."""
    _, _, im, ip, alpha, beta, _ = _gram_index(harmonics)
    return (alpha * chi[im] + beta * chi[ip]).real


def region_tables(q, harmonics: int, breakpoints, n_regions: int, samples: int | None = None):
    """``(T, t)``: T (n_regions, 2H+1, 2H+1) and t (n_regions, 2H+1) such that the
    coefficients of ``g = sigma_r theta + o_r`` (on region r) are
    ``sum_r sigma_r T[r] @ q + o_r t[r]`` exactly; also returns the number of switching
    phases. (Where only combinations over the regions are needed, :func:`gram` of the
    combined :func:`region_integrals` costs one table instead of n_regions.)"""
    chi, nsw = region_integrals(q, harmonics, breakpoints, n_regions, samples)
    T = np.stack([gram(c, harmonics) for c in chi])
    t = T[:, :, 0].copy()
    return T, t, nsw


def extrema(q, harmonics: int, samples: int | None = None):
    """(min, max) of theta(tau) over a period: the extreme samples refined by Newton
    iterations on theta'(tau) = 0 (both at once; a refinement is kept only where it
    stays within a sample step and improves the sampled value)."""
    (lo, hi), _ = extrema_phases(q, harmonics, samples)
    return lo, hi


def extrema_phases(q, harmonics: int, samples: int | None = None):
    """``((min, max), (tau_min, tau_max))``: :func:`extrema` and the phases where theta
    takes them."""
    q = np.asarray(q, float)
    M = samples or 32 * (harmonics + 1)
    tau, E = _grid(harmonics, M)
    th = E[:-1] @ q
    j = np.array([int(np.argmin(th)), int(np.argmax(th))])
    x0 = tau[j]
    best = th[j].copy()
    x = x0.copy()
    n = _complex_index(harmonics)
    qc = complex_coefficients(q, harmonics)
    dq1, dq2 = 1j * n * qc, -(n * n) * qc
    for _ in range(8):
        Z = np.exp(1j * np.outer(x, n))
        d1, d2 = (Z @ dq1).real, (Z @ dq2).real
        nz = d2 != 0
        step = np.where(nz, d1 / np.where(nz, d2, 1.0), 0.0)
        x = x - step
        if np.all(np.abs(step) <= 8 * np.finfo(float).eps * 2 * np.pi):
            break
    ok = np.abs(x - x0) <= 2 * np.pi / M
    val = (np.exp(1j * np.outer(x, n)) @ qc).real
    use = ok & np.array([val[0] < best[0], val[1] > best[1]])
    ext = np.where(use, val, best)
    ph = np.where(use, x, x0)
    return (float(ext[0]), float(ext[1])), (float(ph[0]), float(ph[1]))


def coefficients_of_samples(theta, harmonics: int) -> np.ndarray:
    """q (2H + 1) of the first ``harmonics`` harmonics of one period of theta sampled at
    equally spaced phases (``theta[j]`` at tau = 2 pi j / len(theta), the end point left
    out), the time origin moved so that b_1 = 0 and a_1 >= 0 (the balance's phase
    condition). Needs more than 2H samples."""
    theta = np.asarray(theta, float)
    m = theta.size
    if m <= 2 * harmonics:
        raise ValueError(f"{m} samples cannot resolve {harmonics} harmonics (more than {2 * harmonics} needed)")
    c = np.fft.rfft(theta)[: harmonics + 1] / m
    n = np.arange(c.size)
    c = c * np.exp(-1j * n * np.angle(c[1]))       # Theta_1 real and positive
    q = np.empty(n_coefficients(harmonics))
    q[0] = c[0].real
    q[1::2], q[2::2] = 2.0 * c[1:].real, -2.0 * c[1:].imag
    q[2] = 0.0
    return q
