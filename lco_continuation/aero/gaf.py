"""Generalized aerodynamic forces Q(ik) on a modal basis.

Mode shapes enter through their normal displacement h (z up for the flat wing) and its
streamwise slope dh/dx at the boxes' collocation points, and h at the boxes' force
points (the doublet points, 1/4 chord mid-span). For the motion h(x, y) e^{i omega t}
the flow must stay tangent to the surface, so the relative wind's normal component
(the AIC's downwash, aic.py) is::

    w / U = -(dh/dx + i (k / b_ref) h),        k = omega b_ref / U

(a nose-up pitch alpha about x0, h = -(x - x0) alpha, gives w/U = alpha + ...). The box
pressures DeltaCp = AIC(k) w/U act as forces q DeltaCp A along the normal at the force
points; by virtual work the generalized force of mode i is the sum of those forces times
the mode's displacement there (the transpose of the interpolation)::

    F = q Q(ik) xi,   Q(ik) = H_f^T diag(A) AIC(k) W(k),   q = rho U^2 / 2

(docs/contract.md conventions). Q has units of area (m^2) per unit of the modal
coordinate's displacement scale.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .aic import AICTable


@dataclass(frozen=True, eq=False)
class ModalMotion:
    """Mode shapes at the boxes: ``h_collocation`` and ``slope_collocation`` (n, m)
    normal displacement (m per unit modal coordinate) and its x-derivative at the
    collocation points; ``h_force`` (n, m) the normal displacement at the force
    (doublet) points."""

    h_collocation: np.ndarray
    slope_collocation: np.ndarray
    h_force: np.ndarray

    def __post_init__(self):
        shapes = {a.shape for a in (self.h_collocation, self.slope_collocation, self.h_force)}
        if len(shapes) != 1 or len(next(iter(shapes))) != 2:
            raise ValueError(f"mode arrays must all be (n_boxes, n_modes), got {shapes}")
        for a in (self.h_collocation, self.slope_collocation, self.h_force):
            a.setflags(write=False)

    @property
    def n_modes(self) -> int:
        return self.h_force.shape[1]

    def downwash(self, k: float, b_ref: float) -> np.ndarray:
        """w/U (n, m) complex at reduced frequency k (module docstring)."""
        return -(self.slope_collocation + 1j * (k / b_ref) * self.h_collocation)


def motion_from_functions(grid, functions: Sequence) -> ModalMotion:
    """:class:`ModalMotion` of analytic mode shapes: each function maps (x, y) arrays to
    (h, dh/dx) arrays."""
    xc, yc = grid.collocation_points[:, 0], grid.collocation_points[:, 1]
    xf, yf = grid.doublet_points[:, 0], grid.doublet_points[:, 1]
    hc, sc, hf = [], [], []
    for fn in functions:
        h, s = fn(xc, yc)
        hc.append(np.broadcast_to(h, xc.shape))
        sc.append(np.broadcast_to(s, xc.shape))
        hf.append(np.broadcast_to(fn(xf, yf)[0], xf.shape))
    return ModalMotion(np.stack(hc, 1).astype(float), np.stack(sc, 1).astype(float),
                       np.stack(hf, 1).astype(float))


def motion_from_structure(structure, grid, modes) -> ModalMotion:
    """:class:`ModalMotion` of finite-element modes ``modes`` (ndof, m): deflection and
    slope by the structure's interpolation (lco_continuation.structure.interpolation)
    inside elements of each box's own part (wing or control surface), so the hinge kink
    is kept."""
    from ..structure import interpolation
    modes = np.asarray(modes, float)
    Hw_c, Hx_c = interpolation(structure, grid.collocation_points[:, :2], grid.part)
    Hw_f, _ = interpolation(structure, grid.doublet_points[:, :2], grid.part)
    nz = grid.normals[:, 2][:, None]
    return ModalMotion(nz * (Hw_c @ modes), nz * (Hx_c @ modes), nz * (Hw_f @ modes))


@dataclass(frozen=True, eq=False)
class GAF:
    """Tabulated generalized aerodynamic forces: ``k`` (nk,), ``Q`` (nk, m, m) complex
    (F = q Q(ik) xi), ``b_ref`` m, ``mach``, ``method``; ``labels`` of the modes."""

    k: np.ndarray
    Q: np.ndarray
    b_ref: float
    mach: float
    method: str
    labels: Optional[tuple] = None

    def __post_init__(self):
        self.k.setflags(write=False)
        self.Q.setflags(write=False)

    @property
    def n_modes(self) -> int:
        return self.Q.shape[1]

    def plot(self, elements=None):
        """|Q_ij| and phase against k for a few elements (default: the diagonal of the
        first three modes and their first couplings)."""
        from ..plotting.aero import plot_gaf
        return plot_gaf(self, elements)


def gaf(table: AICTable, motion: ModalMotion, areas, force_motion: Optional[ModalMotion] = None,
        labels=None) -> GAF:
    """Q(ik) (nk, m, m) for every k of ``table`` (module docstring). ``areas`` (n,) box
    areas, m^2; ``force_motion`` the modes whose virtual work is taken (default: the
    same modes)."""
    areas = np.asarray(areas, float)
    fm = motion if force_motion is None else force_motion
    HA = (fm.h_force * areas[:, None]).T                        # (m_f, n)
    Q = np.empty((table.k.size, HA.shape[0], motion.n_modes), complex)
    for i, kv in enumerate(table.k):
        Q[i] = HA @ (table.aic[i] @ motion.downwash(kv, table.b_ref))
    return GAF(k=table.k.copy(), Q=Q, b_ref=table.b_ref, mach=table.mach,
               method=table.method, labels=None if labels is None else tuple(labels))
