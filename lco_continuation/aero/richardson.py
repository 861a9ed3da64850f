"""Richardson's extrapolation of tabulated generalized aerodynamic forces from two nested
box grids (Richardson 1911; Roache 1998, ch. 5).

With the case's grid of box size h and a nested one of size h / r whose errors behave
as C h^p, element by element and at every reduced frequency

    Q = Q_fine + (Q_fine - Q_case) / (r^p - 1),

the estimate of the converged table with the leading error term removed. On the
reference wing the doublet lattice converges at first order (p = 0.96-0.98 in the
flutter speed, docs/aero.md), so p = 1 and r = 2 remove most of a grid's error for the
cost of the two AIC tables (the fine one r^4 times the case's). Above the reduced
frequencies the case's grid resolves (aero.resolution) its error is not of that form,
and the fine grid's table is kept.
"""
from __future__ import annotations

import numpy as np


def extrapolated(Q_case: np.ndarray, Q_fine: np.ndarray, refinement: int, order: float,
                 resolved=None) -> np.ndarray:
    """Q_fine + (Q_fine - Q_case) / (refinement^order - 1), element by element, at the
    reduced frequencies marked ``resolved`` (nk,) bool (default all); the fine grid's
    table at the others, where the case's grid does not resolve the wavelength and its
    error is not of the asymptotic form."""
    if Q_case.shape != Q_fine.shape:
        raise ValueError(f"the two tables differ in shape: {Q_case.shape} and {Q_fine.shape}")
    if refinement <= 1 or order <= 0:
        raise ValueError("refinement must exceed 1 and order be positive")
    use = np.ones(Q_fine.shape[0], bool) if resolved is None else np.asarray(resolved, bool)
    Q = np.array(Q_fine, copy=True)
    Q[use] += (Q_fine[use] - Q_case[use]) / (float(refinement) ** order - 1.0)
    return Q


def change_summary(Q_case: np.ndarray, Q_fine: np.ndarray, Q: np.ndarray, resolved) -> dict:
    """How far the grids and the extrapolation move the table at the ``resolved``
    reduced frequencies: the largest change of an element from the case's grid to the
    fine one and from the fine one to the extrapolated table, relative to that
    element's largest magnitude there."""
    use = np.asarray(resolved, bool)
    scale = np.abs(Q[use]).max(axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return {"largest_change_case_to_fine": float((np.abs(Q_fine[use] - Q_case[use]) / scale).max()),
            "largest_change_fine_to_extrapolated": float((np.abs(Q[use] - Q_fine[use]) / scale).max())}


def extrapolated_for_case(case, structure, modes, k, b_ref: float, coarse_grid, Q_case, labels=None):
    """``aero.richardson`` on a wing case: the AIC table of the grid nested in the case's
    (:func:`~.panels.refined_grid_for_case`) at ``k`` with the case's aero settings, the
    GAF of the FE ``modes`` on it, and the table extrapolated from ``Q_case`` (the GAF on
    ``coarse_grid``) at the reduced frequencies ``coarse_grid`` resolves
    (:func:`~.resolution.resolved_k`). Returns (the fine grid, its motion, its AIC table,
    its GAF, the extrapolated Q, the resolved mask)."""
    from .aic import aic_table
    from .gaf import gaf, motion_from_structure
    from .panels import BoxGeometry, refined_grid_for_case
    from .resolution import resolved_k
    a, rich = case.aero, case.aero.richardson
    grid = refined_grid_for_case(case, rich.refinement)
    motion = motion_from_structure(structure, grid, modes)
    table = aic_table(grid.corners, float(case.flight.mach), k, b_ref, method=a.method,
                      integration=a.integration, symmetry=a.symmetry, near_field_strips=a.near_field_strips)
    fine = gaf(table, motion, grid.areas, labels=labels)
    resolved = np.asarray(k) <= resolved_k(BoxGeometry.from_corners(coarse_grid.corners).chord, b_ref)
    Q = extrapolated(Q_case, fine.Q, rich.refinement, rich.order, resolved)
    return grid, motion, table, fine, Q, resolved
