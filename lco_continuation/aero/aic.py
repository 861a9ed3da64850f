"""Aerodynamic influence coefficients: the public entry points.

``AIC(k)`` maps the downwash w_j / U at the boxes' collocation points to the lifting
pressure coefficient DeltaCp_j of the boxes (docs/contract.md), for one reduced
frequency k = omega b_ref / U, time dependence e^{i omega t}. Sign convention of
NASTRAN and PanelAero: w_j / U is the component of the relative wind along the box
normal, positive when it comes from below (a box at angle of attack alpha has
w/U = alpha), and DeltaCp > 0 is lift along the normal. For a surface displaced by
z(x, y) e^{i omega t} (z up) w/U = -(dz/dx + i (k / b_ref) z) (gaf.py).

AIC = -D(k)^-1 with the normalwash-factor matrix D = D0 + D1(k):

- "vlm": D = D0, the steady horseshoe vortex lattice (vlm.py); k is ignored;
- "dlm": the incremental doublet-lattice method, D1 the oscillatory increment of
  Landahl's kernel (dlm.py, kernel.py, spanwise.py), quartic spanwise integration with
  Desmarais's series (Rodden, Taylor & McIntosh 1998) or, ``integration="parabolic"``,
  parabolic with Laschka's series (Rodden, Giesing & Kalman 1971);
- "dhm": the doublet-hybrid method of the study, the DLM's line integration within
  ``near_field_strips`` strips and one doublet-point kernel value beyond.

``symmetry`` adds the mirror images of the boxes about y = 0 (a reflection plane at the
root): "symmetric" (images with equal pressures) or "antisymmetric" (opposite); "none"
by default (the boxes alone, as given).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import scipy.linalg

from .dlm import IncrementStats, oscillatory_increment
from .panels import BoxGeometry, mirror_corners
from .vlm import steady_downwash

METHODS = ("vlm", "dlm", "dhm")
SYMMETRIES = ("none", "symmetric", "antisymmetric")

#: default DHM near-field width, strips (docs/aero.md: chosen on the reference wing)
DEFAULT_NEAR_FIELD = 4


@dataclass(frozen=True, eq=False)
class AICTable:
    """AIC matrices at a table of reduced frequencies (immutable).

    ``k`` (nk,) reduced frequencies omega b_ref / U; ``aic`` (nk, n, n) complex;
    ``mach``; ``b_ref`` m; ``method``; ``integration``; ``symmetry``;
    ``near_field_strips`` (dhm) or None; ``kernel_evaluations`` kernel points x
    reduced frequencies evaluated; ``line_integration_evaluations`` what the full line
    integration (dlm) would have needed; ``near_pairs``, ``far_pairs`` box pairs treated
    by line integration / doublet point (over real and image boxes); ``formulation``.
    """

    k: np.ndarray
    aic: np.ndarray
    mach: float
    b_ref: float
    method: str
    integration: str = "quartic"
    symmetry: str = "none"
    near_field_strips: Optional[int] = None
    kernel_evaluations: int = 0
    line_integration_evaluations: int = 0
    near_pairs: int = 0
    far_pairs: int = 0
    formulation: str = "incremental"

    def __post_init__(self):
        self.k.setflags(write=False)
        self.aic.setflags(write=False)

    @property
    def n(self) -> int:
        return self.aic.shape[1]

    def summary(self) -> dict:
        out = {"method": self.method, "integration": self.integration,
               "symmetry": self.symmetry, "n_panels": int(self.n),
               "k": [float(v) for v in self.k], "b_ref": float(self.b_ref),
               "mach": float(self.mach), "kernel_evaluations": int(self.kernel_evaluations)}
        if self.method == "dhm":
            saved = self.line_integration_evaluations - self.kernel_evaluations
            out.update(near_field_strips=int(self.near_field_strips),
                       line_integration_evaluations=int(self.line_integration_evaluations),
                       kernel_evaluations_saved=int(saved),
                       kernel_evaluations_saved_fraction=float(
                           saved / max(1, self.line_integration_evaluations)),
                       near_pairs=int(self.near_pairs), far_pairs=int(self.far_pairs))
        return out


def _check(method, symmetry, mach, b_ref, integration="quartic", formulation="incremental"):
    if integration not in ("quartic", "parabolic"):
        raise ValueError(f"integration must be 'quartic' or 'parabolic', got {integration!r}")
    if formulation not in ("incremental", "original"):
        raise ValueError(f"formulation must be 'incremental' or 'original', got {formulation!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if symmetry not in SYMMETRIES:
        raise ValueError(f"symmetry must be one of {SYMMETRIES}, got {symmetry!r}")
    if not 0.0 <= mach < 1.0:
        raise ValueError(f"mach must be in [0, 1) (subsonic), got {mach}")
    if not b_ref > 0.0:
        raise ValueError(f"b_ref must be positive, got {b_ref}")


def downwash_factors(panel_corners, mach: float, k, b_ref: float, method: str = "dlm",
                     integration: str = "quartic", symmetry: str = "none",
                     near_field_strips: int = DEFAULT_NEAR_FIELD, max_points: int = 1 << 16,
                     grouping: Optional[bool] = None, formulation: str = "incremental"):
    """Normalwash-factor matrices D(k) (nk, n, n) complex (AIC = -D^-1) and the kernel
    statistics; arguments as :func:`aic_table`."""
    _check(method, symmetry, mach, b_ref, integration, formulation)
    k = np.atleast_1d(np.asarray(k, float))
    if np.any(k < 0.0):
        raise ValueError("reduced frequencies must be non-negative")
    corners = np.asarray(panel_corners, float)
    recv = BoxGeometry.from_corners(corners)
    sends = [recv]
    signs = [1.0]
    if symmetry != "none":
        sends.append(BoxGeometry.from_corners(mirror_corners(corners)))
        signs.append(1.0 if symmetry == "symmetric" else -1.0)
    n = recv.n
    D = np.zeros((k.size, n, n), complex)
    stats = IncrementStats()
    for send, sign in zip(sends, signs):
        if formulation == "incremental":
            step = max(1, max_points // (4 * send.n))
            for r0 in range(0, n, step):
                rows = slice(r0, min(n, r0 + step))
                D[:, rows, :] += sign * steady_downwash(recv, send, mach, rows)[None]
        if method != "vlm":
            _, st = oscillatory_increment(
                recv, send, mach, k / b_ref, integration=integration,
                near_field=near_field_strips if method == "dhm" else None,
                max_points=max_points, grouping=grouping, formulation=formulation,
                out=D, sign=sign)
            stats = stats + st
    return D, stats


def aic_table(panel_corners, mach: float, k, b_ref: float, method: str = "dlm", *,
              integration: str = "quartic", symmetry: str = "none",
              near_field_strips: int = DEFAULT_NEAR_FIELD, max_points: int = 1 << 16,
              grouping: Optional[bool] = None, formulation: str = "incremental") -> AICTable:
    """AIC matrices for all reduced frequencies ``k`` (k = omega b_ref / U) at once.

    ``panel_corners`` (n, 4, 3) m (CONTRACT order); ``mach`` in [0, 1); ``b_ref`` m;
    ``method`` "vlm", "dlm" or "dhm"; ``integration`` "quartic" (Desmarais) or
    "parabolic" (Laschka); ``symmetry`` "none", "symmetric", "antisymmetric" about
    y = 0; ``near_field_strips`` the DHM near-field width; ``max_points`` kernel points
    per chunk (bounds the memory of the pair arrays); ``formulation`` "incremental"
    (VLM steady part plus the oscillatory increment: the DLM of NASTRAN and PanelAero)
    or "original" (the whole kernel integrated along the doublet lines, steady part
    included, Albano & Rodden 1969; the formulation of Blair's benchmark).
    """
    k = np.atleast_1d(np.asarray(k, float))
    D, stats = downwash_factors(panel_corners, mach, k, b_ref, method, integration,
                                symmetry, near_field_strips, max_points, grouping, formulation)
    for i in range(k.size):
        # in place: the inverse of the Fortran-ordered transpose is the transpose of
        # the inverse
        inv = scipy.linalg.inv(D[i].T, overwrite_a=True, check_finite=False)
        if np.shares_memory(inv, D[i]):
            D[i] *= -1.0
        else:
            D[i] = -inv.T
    if not np.all(np.isfinite(D)):
        raise FloatingPointError("AIC has non-finite entries: degenerate panel grid")
    return AICTable(k=k, aic=D, mach=float(mach), b_ref=float(b_ref), method=method,
                    integration=integration, symmetry=symmetry,
                    near_field_strips=near_field_strips if method == "dhm" else None,
                    kernel_evaluations=stats.evaluations,
                    line_integration_evaluations=stats.line_integration_evaluations,
                    near_pairs=stats.near_pairs, far_pairs=stats.far_pairs,
                    formulation=formulation)


def aic(panel_corners, mach: float, k: float, b_ref: float, method: str = "dlm", **options) -> np.ndarray:
    """The complex (n, n) AIC matrix at one reduced frequency k = omega b_ref / U
    (docs/contract.md); options as :func:`aic_table`."""
    return aic_table(panel_corners, mach, [float(k)], b_ref, method, **options).aic[0].copy()
