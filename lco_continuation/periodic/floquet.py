"""Floquet multipliers of an exact periodic orbit and the bifurcations they signal.

The monodromy matrix of a continuous piecewise-affine system is the product of the
segments' exponentials (the saltation matrices are the identity: Leine & Nijmeijer,
Dynamics and Bifurcations of Non-smooth Mechanical Systems, 2004, sec. 3.5); one
multiplier is the trivial +1 (the orbit's tangent). For a mirror-symmetric orbit solved
on its half period the eigenvalues nu of the half-period product P (x_m = -P x_0 maps,
the trivial one nu = -1) give the multipliers nu^2; a real nu through +1 breaks the
symmetry (pitchfork to a pair of asymmetric orbits), through -1 it is a fold of
symmetric orbits (Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., 7.3).
A stability change of the full period: a real multiplier through +1 (fold or branch
point), through -1 (period doubling), a complex pair through the unit circle
(Neimark-Sacker).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np


def ordered_multipliers(monodromy, multipliers=None) -> np.ndarray:
    """Eigenvalues of the monodromy (or ``multipliers`` if given), the trivial one
    (closest to 1) first."""
    mult = np.linalg.eigvals(monodromy) if multipliers is None else np.asarray(multipliers)
    i = int(np.argmin(np.abs(mult - 1.0)))
    return np.concatenate([[mult[i]], np.delete(mult, i)])


@dataclass(frozen=True, eq=False)
class Floquet:
    """``multipliers`` (N,) with the trivial one first, ``half`` the half-period
    eigenvalues nu of a symmetric orbit (None otherwise), ``max_modulus`` of the
    non-trivial multipliers and ``stable`` (max_modulus < 1)."""

    multipliers: np.ndarray
    half: Optional[np.ndarray] = None

    @property
    def max_modulus(self) -> float:
        m = self.multipliers[1:]
        return float(np.max(np.abs(m))) if m.size else 0.0

    @property
    def stable(self) -> bool:
        return self.max_modulus < 1.0

    def critical(self) -> complex:
        """The non-trivial multiplier nearest the unit circle."""
        m = self.multipliers[1:]
        return complex(m[int(np.argmin(np.abs(np.abs(m) - 1.0)))])

    def nontrivial_half(self) -> np.ndarray:
        """The half-period eigenvalues without the trivial one (nearest -1)."""
        return np.delete(self.half, int(np.argmin(np.abs(self.half + 1.0))))

    def half_outside(self):
        """(real positive, real negative) counts of the non-trivial half-period
        eigenvalues outside the unit circle (None without ``half``)."""
        if self.half is None:
            return None
        nu = self.nontrivial_half()
        out = (np.abs(nu) > 1) & (np.abs(nu.imag) <= 1e-6 * np.abs(nu))
        return int(np.sum(out & (nu.real > 0))), int(np.sum(out & (nu.real < 0)))


def floquet(product, mirror: bool) -> Floquet:
    """The multipliers from the segments' product: the monodromy, or with ``mirror``
    the half-period product (multipliers nu^2)."""
    if not np.all(np.isfinite(product)):
        n = product.shape[0]
        return Floquet(np.full(n, np.nan + 0j), np.full(n, np.nan + 0j) if mirror else None)
    if mirror:
        nu = np.linalg.eigvals(product)
        return Floquet(ordered_multipliers(None, nu * nu), nu)
    return Floquet(ordered_multipliers(product))


def _outside(f: Floquet):
    """(complex, real positive, real negative) counts of non-trivial multipliers outside
    the unit circle."""
    m = f.multipliers[1:]
    out = np.abs(m) > 1.0
    cplx = np.abs(m.imag) > 1e-9 * np.abs(m)
    return int(np.sum(out & cplx)), int(np.sum(out & ~cplx & (m.real > 0))), int(np.sum(out & ~cplx & (m.real < 0)))


def stability_change(before: Floquet, after: Floquet, fold: bool) -> Optional[str]:
    """The bifurcation between two orbits whose count of multipliers outside the unit
    circle differs: "neimark_sacker" (complex pair), "period_doubling" (through -1),
    "symmetry_breaking" (a symmetric orbit's half-period eigenvalue through +1) or
    "branch_point" (through +1); None for a fold (``fold``: the branch turned in the
    parameter between them, a special point of its own) or a fold of symmetric orbits."""
    if not (np.all(np.isfinite(before.multipliers)) and np.all(np.isfinite(after.multipliers))):
        return None
    ob, oa = _outside(before), _outside(after)
    if ob[0] != oa[0]:
        return "neimark_sacker"
    if ob[2] != oa[2]:
        return "period_doubling"
    if fold:
        return None
    hb, ha = before.half_outside(), after.half_outside()
    if hb is not None and ha is not None:
        if hb[0] != ha[0]:
            return "symmetry_breaking"
        if hb[1] != ha[1]:
            return None           # a fold of symmetric orbits
    return "branch_point" if ob[1] != oa[1] else None


def crossing_type(f: Floquet) -> Optional[str]:
    """The bifurcation at an orbit on the stability boundary, whose largest non-trivial
    multiplier lies on the unit circle (a located zero of ``max_modulus - 1``), from
    that multiplier itself: "neimark_sacker" (complex), "period_doubling" (-1),
    "symmetry_breaking" (+1 with a symmetric orbit's half-period eigenvalue at +1) or
    "branch_point" (+1); None for a fold of symmetric orbits (half-period eigenvalue at
    -1) or without finite multipliers. The two orbits of a step across the boundary
    can disagree with it: a complex pair that crosses the circle and meets the real
    axis within the same step leaves a real multiplier outside at the step's end."""
    m = f.multipliers[1:]
    if not m.size or not np.all(np.isfinite(m)):
        return None
    c = m[int(np.argmax(np.abs(m)))]
    if abs(c.imag) > 1e-6 * abs(c):
        return "neimark_sacker"
    if c.real < 0:
        return "period_doubling"
    if f.half is not None:
        nu = f.nontrivial_half()
        return "symmetry_breaking" if nu[int(np.argmax(np.abs(nu)))].real > 0 else None
    return "branch_point"
