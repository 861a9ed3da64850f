"""Oscillatory increment of the doublet-lattice (and doublet-hybrid) normalwash factors
for a whole table of reduced frequencies at once.

For receivers in chunks (so the pair arrays stay bounded, ``max_points`` kernel
points per chunk) everything independent of k is computed once: pair geometry in the
sending boxes' axes, the spanwise-integration weights (spanwise.py), and the kernel
terms at each doublet-line station (kernel.py). The k-dependent part is then, per
point, complex phases and the exponential series; the series of all points sharing a
signed lateral distance (on a structured grid: all chordwise box pairs of two strips at
one station) is a single real matrix product with a small table (3 n_series, n_k)
(kernel.py docstring). The result is the increment D1 (nk, n_r, n_s) of the
normalwash factors over the steady vortex lattice (Rodden, Taylor & McIntosh 1998, the
"incremental" DLM); D1 = 0 at k = 0.

The doublet-hybrid method (DHM: Ueda & Dowell 1982; Eversman & Pitt 1991) uses the
line integration only for sending boxes whose lateral distance from the receiver is
within ``near_field`` strips, r0 <= (2 near_field + 1) e_s (r0 = sqrt(ybar^2 +
zbar^2), e_s the sending box's semi-width: strips of equal width at most near_field
strips apart), and one doublet-point kernel evaluation elsewhere.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import lcm
from typing import Optional

import numpy as np
import scipy.sparse as sp

from . import spanwise
from .kernel import DESMARAIS, LASCHKA, Series, reflection_terms, terms, upwash_parameter
from .panels import BoxGeometry

#: lateral distance below which r1 counts as zero, relative to the box semi-width
_R1_ZERO = 1e-12
#: largest multiple used by the phase powers (else direct exponentials)
_MAX_MULTIPLE = 4096


@dataclass(frozen=True)
class IncrementStats:
    """Kernel evaluations (points x reduced frequencies) done and the count the full
    line integration would have needed; box pairs by treatment."""
    evaluations: int = 0
    line_integration_evaluations: int = 0
    near_pairs: int = 0
    far_pairs: int = 0

    def __add__(self, other: "IncrementStats") -> "IncrementStats":
        return IncrementStats(*(a + b for a, b in zip(
            (self.evaluations, self.line_integration_evaluations, self.near_pairs, self.far_pairs),
            (other.evaluations, other.line_integration_evaluations, other.near_pairs,
             other.far_pairs))))


def integer_multiples(k: np.ndarray):
    """(delta, n) with k = n delta, n integers <= _MAX_MULTIPLE, when the table is such
    (decimal tables are); else None."""
    if k.size == 0 or np.any(k <= 0.0):
        return None
    fr = [Fraction(float(v) / float(k[0])).limit_denominator(1000) for v in k]
    den = 1
    for f in fr:
        den = lcm(den, f.denominator)
    n = np.array([int(round(f * den)) for f in fr])
    delta = float(k[0]) / den
    if n.max() > _MAX_MULTIPLE or not np.allclose(n * delta, k, rtol=1e-13, atol=0.0):
        return None
    return delta, n


def phases(arg: np.ndarray, k: np.ndarray, multiples=None, out=None) -> np.ndarray:
    """exp(-i arg k) (P, nk). When k = n delta with integers n (``multiples``, n
    increasing), by products: z = exp(-i arg delta), Phi_j = Phi_{j-1} z^(n_j - n_{j-1})
    with the few distinct powers of z formed by squaring (one complex exponential per
    point instead of one per k; the phase error stays at the rounding level, about
    (nk + 2 log2(max n)) eps)."""
    if out is None:
        out = np.empty((arg.size, k.size), complex)
    if multiples is None:
        np.multiply.outer(arg, -k, out=out.imag)
        out.real = 0.0
        return np.exp(out, out=out)
    delta, n = multiples
    steps = np.diff(np.concatenate([[0], n]))
    z = np.exp(-1j * delta * arg)
    # z^(2^i) by squaring, then each distinct step's power as a product of those
    squares = [z]
    while (1 << len(squares)) <= int(steps.max()):
        squares.append(squares[-1] * squares[-1])
    step_power = {}
    for p in np.unique(steps):
        p = int(p)
        acc = None
        for i, zi in enumerate(squares):
            if p >> i & 1:
                acc = zi.copy() if acc is None else acc * zi
        step_power[p] = acc
    del squares
    scratch = np.empty((n.size, arg.size), complex)
    scratch[0] = step_power[int(steps[0])]
    for j in range(1, n.size):
        np.multiply(scratch[j - 1], step_power[int(steps[j])], out=scratch[j])
    out[...] = scratch.T
    return out


def _group_bounds(key_sorted: np.ndarray):
    """Start indices (G + 1,) of runs of equal values in a sorted array."""
    if key_sorted.size == 0:
        return np.zeros(1, int)
    cut = np.flatnonzero(key_sorted[1:] != key_sorted[:-1]) + 1
    return np.concatenate([[0], cut, [key_sorted.size]])


def _series_grouped(bounds, rho_g, pt, C, series: Series, k, out):
    """T (P, nk) = [d C | f w C | f C] @ Q(rho_g) group by group (points sorted by
    signed lateral distance, groups ``bounds``, one rho per group)."""
    N = series.a.size
    kap = np.multiply.outer(rho_g, k)                          # (G, nk) signed k1
    k1 = np.abs(kap)
    q = 1.0 / (series.p[None, None, :] + 1j * kap[..., None])  # (G, nk, N)
    Q = np.empty((rho_g.size, 3 * N, k.size), complex)
    Q[:, :N, :] = np.swapaxes(1j * k1[..., None] * q, 1, 2)
    Q[:, N:2 * N, :] = np.swapaxes((k1 * k1)[..., None] * q, 1, 2)
    Q[:, 2 * N:, :] = np.swapaxes((k1 * k1)[..., None] * q * q, 1, 2)
    Qr = Q.view(float)                                          # (G, 3N, 2 nk)
    A = np.empty((C.shape[0], 3 * N))
    np.multiply(pt.d[:, None], C, out=A[:, :N])
    np.multiply((pt.f * pt.w)[:, None], C, out=A[:, N:2 * N])
    np.multiply(pt.f[:, None], C, out=A[:, 2 * N:])
    T = out.view(float)                                         # (P, 2 nk)
    for g in range(rho_g.size):
        a, b = bounds[g], bounds[g + 1]
        np.matmul(A[a:b], Qr[g], out=T[a:b])
    return out


def _series_pointwise(pt, C, series: Series, k, out):
    """T (P, nk) evaluated point by point (grids without shared lateral distances)."""
    T = out
    for j, kj in enumerate(k):
        k1 = kj * pt.r1
        kap = pt.sgn * k1
        S1 = np.zeros(pt.r1.size, complex)
        S2 = np.zeros(pt.r1.size, complex)
        for n in range(series.a.size):
            q = 1.0 / (series.p[n] + 1j * kap)
            S1 += C[:, n] * q
            S2 += C[:, n] * q * q
        T[:, j] = 1j * k1 * pt.d * S1 + k1 * k1 * pt.f * (pt.w * S1 + S2)
    return T


def oscillatory_increment(recv: BoxGeometry, send: BoxGeometry, mach: float, k,
                          integration: str = "quartic", near_field: Optional[int] = None,
                          max_points: int = 1 << 16, grouping: Optional[bool] = None,
                          formulation: str = "incremental", out=None, sign: float = 1.0):
    """Add ``sign`` times the normalwash increments D1 (nk, n_r, n_s) to ``out`` (created
    when None); return (out, :class:`IncrementStats`).

    ``k`` (nk,) dimensional reduced frequencies omega / U, 1/m (zeros give D1 = 0);
    ``integration`` "quartic" (Desmarais series) or "parabolic" (Laschka series);
    ``near_field`` None for the DLM, else the DHM near-field width in strips;
    ``grouping`` forces (True) or forbids (False) the grouped series evaluation (default:
    when the points share lateral distances, mean group size >= 8); ``formulation``
    "incremental" (the increment over the vortex lattice) or "original" (the whole
    kernel, steady part included: Albano & Rodden 1969).
    """
    if integration not in ("quartic", "parabolic"):
        raise ValueError(f"integration must be 'quartic' or 'parabolic', got {integration!r}")
    if formulation not in ("incremental", "original"):
        raise ValueError(f"formulation must be 'incremental' or 'original', got {formulation!r}")
    k = np.atleast_1d(np.asarray(k, float))
    nk, nr, ns = k.size, recv.n, send.n
    if out is None:
        out = np.zeros((nk, nr, ns), complex)
    incremental = formulation == "incremental"
    kp = np.nonzero(k > 0.0)[0] if incremental else np.arange(nk)
    stats = IncrementStats()
    if kp.size == 0:
        return out, stats
    kk = k[kp]
    nst = spanwise.STATIONS[integration].size
    rows_per_chunk = max(1, max_points // (ns * nst))
    ws = _Workspace(min(nr, rows_per_chunk) * ns * nst, kk.size)
    for r0 in range(0, nr, rows_per_chunk):
        m = min(nr, r0 + rows_per_chunk) - r0
        pts = _chunk_points(recv, send, slice(r0, r0 + m), integration, near_field)
        stats = stats + IncrementStats(pts.sel.size * kk.size, m * ns * nst * kk.size,
                                       m * ns - pts.nfar, pts.nfar)
        Dp = _chunk_increment(pts, m * ns, mach, kk, integration, grouping, incremental, ws)
        if sign != 1.0:
            Dp *= sign
        out[kp, r0:r0 + m, :] += Dp.reshape(m, ns, kk.size).transpose(2, 0, 1)
        del Dp
    return out, stats


class _Workspace:
    """Work arrays of the k-dependent part (``cap`` points x ``nk``), reused by every
    chunk of receiving rows."""

    def __init__(self, cap: int, nk: int):
        self.G = np.empty((cap, nk), complex)
        self.P = np.empty((cap, nk), complex)
        self.R = np.empty((cap, nk))
        self.R2 = np.empty((cap, nk))


@dataclass(frozen=True)
class _ChunkPoints:
    """The integration points of one chunk of receiving rows against every sending
    box: ``sel`` the points used (pair-major flat indices into pairs x stations),
    ``pair`` their pair, their upstream distance ``x0``, lateral ``ylat`` and normal
    ``zl`` offsets and ``r1``, the pairs' dihedral factors ``T1`` (cos) and ``sgsr``
    (sin of the difference), the spanwise weights ``W1``, ``W2`` (pairs x stations)
    and the count ``nfar`` of far-field pairs (DHM)."""

    sel: np.ndarray
    pair: np.ndarray
    x0: np.ndarray
    ylat: np.ndarray
    zl: np.ndarray
    r1: np.ndarray
    e: np.ndarray
    T1: np.ndarray
    sgsr: np.ndarray
    W1: np.ndarray
    W2: np.ndarray
    nfar: int


def _chunk_points(recv: BoxGeometry, send: BoxGeometry, rows: slice,
                  integration: str, near_field: Optional[int]) -> _ChunkPoints:
    """The integration points of the receiving ``rows`` (:class:`_ChunkPoints`): the
    spanwise stations of every sending doublet line, or its centre alone beyond the
    DHM's ``near_field`` strips."""
    eta_s = spanwise.STATIONS[integration]
    nst = eta_s.size
    centre = nst // 2
    cg, sg = send.cos_dihedral, send.sin_dihedral
    d = recv.collocation[rows][:, None, :] - send.sending[None, :, :]     # (m, ns, 3)
    m, ns = d.shape[:2]
    yb = d[..., 1] * cg + d[..., 2] * sg
    zb = d[..., 2] * cg - d[..., 1] * sg
    cgr, sgr = recv.cos_dihedral[rows][:, None], recv.sin_dihedral[rows][:, None]
    T1 = (cg * cgr + sg * sgr).ravel()                # cos(gamma_s - gamma_r)
    sgsr = (sg * cgr - cg * sgr).ravel()              # sin(gamma_s - gamma_r)
    e = np.broadcast_to(send.e, (m, ns))
    chord = np.broadcast_to(send.chord, (m, ns))
    W1, W2 = spanwise.weights(yb, zb, e, chord, integration)              # (m, ns, nst)
    use = np.ones((m, ns, nst), bool)
    nfar = 0
    if near_field is not None:
        far = np.hypot(yb, zb) > (2 * near_field + 1) * e
        Wp1, Wp2 = spanwise.weights(yb[far], zb[far], e[far], chord[far], "point")
        W1[far] = 0.0
        W2[far] = 0.0
        W1[far, centre] = Wp1[:, 0]
        W2[far, centre] = Wp2[:, 0]
        use[far] = False
        use[far, centre] = True
        nfar = int(far.sum())
    sel = np.flatnonzero(use)                         # points, pair-major order
    pair = sel // nst
    e_p = e.ravel()[pair]
    eta = eta_s[sel % nst] * e_p
    x0 = d[..., 0].ravel()[pair] - eta * np.broadcast_to(send.tan_sweep, (m, ns)).ravel()[pair]
    ylat = yb.ravel()[pair] - eta
    zl = zb.ravel()[pair]
    r1 = np.sqrt(ylat * ylat + zl * zl)
    return _ChunkPoints(sel, pair, x0, ylat, zl, r1, e_p, T1, sgsr, W1, W2, nfar)


def _chunk_increment(pts: _ChunkPoints, n_pairs: int, mach: float, kk, integration: str,
                     grouping: Optional[bool], incremental: bool, ws: _Workspace) -> np.ndarray:
    """The normalwash increments of one chunk's pairs (n_pairs, nk): the kernel's
    series at the points off the doublet lines' lateral positions (grouped by signed
    lateral distance, with the reflection terms of the upstream groups), the points on
    them, summed per pair; the steady part added back for the incremental form."""
    series = DESMARAIS if integration == "quartic" else LASCHKA
    mult = integer_multiples(kk)
    x0, r1, zl, ylat, pair, sel = pts.x0, pts.r1, pts.zl, pts.ylat, pts.pair, pts.sel
    zero = r1 <= _R1_ZERO * pts.e
    # signed lateral distance: groups of equal series
    u1 = upwash_parameter(x0, np.where(zero, 1.0, r1), mach)
    key = np.where(zero, np.inf, np.where(u1 >= 0.0, r1, -r1))
    order = np.argsort(key, kind="stable")
    nreg = int(np.count_nonzero(~zero))
    reg, zr = order[:nreg], order[nreg:]
    key_s = key[reg]
    bounds = _group_bounds(key_s)
    ngroups = bounds.size - 1
    T2 = zl[reg] * (zl[reg] * pts.T1[pair[reg]] + ylat[reg] * pts.sgsr[pair[reg]])
    w1 = pts.W1.ravel()[sel] * pts.T1[pair]
    pt = terms(x0[reg], r1[reg], w1[reg], pts.W2.ravel()[sel[reg]] * T2, mach, u1[reg])
    C = series.coefficients(pt.w)
    use_groups = grouping if grouping is not None else (ngroups * 8 <= max(nreg, 1))
    P = sel.size
    G = ws.G[:P]
    Gr = G[:nreg]
    if use_groups:
        _series_grouped(bounds, key_s[bounds[:-1]], pt, C, series, kk, Gr)
    else:
        _series_pointwise(pt, C, series, kk, Gr)
    del C
    Gr.real += pt.c0[:, None]
    R = ws.R[:nreg]
    np.multiply.outer(pt.r1 * pt.c1, kk, out=R)
    Gr.imag += R
    if mach > 0.0:
        Gr *= phases(pt.psi, kk, mult, out=ws.P[:nreg])
    _add_reflections(series, key_s, bounds, pt, kk, mult, ws, G)
    steady = np.empty(P)
    steady[:nreg] = pt.steady
    # points on the doublet line's own lateral position: K1 -> -2 downstream, 0
    # upstream (RGK 1971; K10 likewise; the non-planar part vanishes, T2 = 0)
    if zr.size:
        down = np.where(x0[zr] >= 0.0, -2.0, 0.0) * w1[zr]
        Gz = phases(x0[zr], kk, mult, out=G[nreg:])
        Gz *= down[:, None]
        steady[nreg:] = down
    S = sp.csr_matrix((np.ones(P), (pair[order], np.arange(P))), shape=(n_pairs, P))
    Dp = -(S @ G)
    if incremental:
        Dp += (S @ steady)[:, None]
    return Dp


def _add_reflections(series: Series, key_s, bounds, pt, kk, mult, ws: _Workspace, G):
    """Add the reflection terms of the upstream groups (negative signed lateral
    distance, the first of the sorted points) to their rows of ``G``."""
    nneg = int(np.searchsorted(key_s, 0.0))
    if not nneg:
        return
    ng = int(np.searchsorted(bounds, nneg))
    gb = bounds[:ng + 1]
    rho1, rho2 = reflection_terms(series, np.multiply.outer(-key_s[gb[:-1]], kk))
    gid = np.repeat(np.arange(ng), np.diff(gb))
    R = ws.R[:nneg]
    R2 = ws.R2[:nneg]
    np.take(rho1, gid, axis=0, out=R2)
    np.multiply(R2, (-2.0 * pt.w1[:nneg])[:, None], out=R)
    np.take(rho2, gid, axis=0, out=R2)
    R2 *= (2.0 * pt.w2[:nneg])[:, None]
    R += R2
    E = phases(pt.x0[:nneg], kk, mult, out=ws.P[:nneg])
    E *= R
    G[:nneg] += E
