"""The aerodynamic model of a deck: CAERO1 boxes as a :class:`PanelGrid`, and the mode
shapes at the boxes through infinite-plate splines (SPLINE1, SPLINE4).

Infinite-plate spline (Harder & Desmarais 1972, J. Aircraft 9(2); MSC Nastran
Aeroelastic Analysis User's Guide, "Splining"): in the plane of the spline's CAERO1,
with in-plane coordinates (x streamwise, s normal to x), the normal displacement is::

    w(x, s) = a0 + a1 x + a2 s + sum_i F_i K(r_i),   K(r) = r^2 ln r^2 / (16 pi)

with ``sum F_i = sum x_i F_i = sum s_i F_i = 0`` and ``w(x_j, s_j) + DZ F_j = w_j`` at
the SET1 grids (DZ the card's smoothing). It is exact for a plane (rigid motion) and
reproduces the grids' values when DZ = 0. The grids' normal displacement is
``n . u`` (basic translations, n the CAERO1's unit normal), and the streamwise slope
``dw/dx`` is the spline's analytic derivative.
"""
from __future__ import annotations

import numpy as np

from ..aero.gaf import ModalMotion
from ..aero.panels import CONTROL_SURFACE, PanelGrid
from .deck import BulkData, DeckError


def panel_grid(bulk: BulkData) -> PanelGrid:
    """The CAERO1 boxes in deck order (each panel chordwise first, as NASTRAN numbers
    them); part 1 for the AESURF's boxes."""
    if not bulk.caeros:
        raise DeckError(f"{bulk.path}: the deck has no CAERO1")
    corners, part, strip, row = [], [], [], []
    s0 = 0
    cs = set(bulk.control_surface[1]) if bulk.control_surface else set()
    for c in bulk.caeros:
        nb = c.corners.shape[0]
        corners.append(c.corners)
        ib = np.arange(nb)
        part.append(np.array([CONTROL_SURFACE if c.eid + i in cs else 0 for i in ib]))
        strip.append(s0 + ib // c.n_chord)
        row.append(ib % c.n_chord)
        s0 += c.n_span
    corners = np.concatenate(corners)
    ys = np.unique(np.round(corners[:, :, 1], 12))
    nc = max(c.n_chord for c in bulk.caeros)
    return PanelGrid(corners=corners, part=np.concatenate(part), strip=np.concatenate(strip),
                     row=np.concatenate(row), stations=ys, chord_fractions=np.linspace(0, 1, nc + 1))


def box_ids(bulk: BulkData) -> np.ndarray:
    """The NASTRAN id of each box of :func:`panel_grid`."""
    return np.concatenate([c.eid + np.arange(c.corners.shape[0]) for c in bulk.caeros])


def _kernel(d2):
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(d2 > 0, d2 * np.log(d2), 0.0)
    return k / (16.0 * np.pi)


def _kernel_dx(dx, d2):
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(d2 > 0, 2.0 * dx * (np.log(d2) + 1.0), 0.0)
    return k / (16.0 * np.pi)


def ips(grid_xy, points_xy, dz: float = 0.0, what: str = "spline"):
    """(G, Gx) (npts, ngrid): w and dw/dx at ``points_xy`` (npts, 2) from the values at
    ``grid_xy`` (ngrid, 2) (module docstring)."""
    g = np.asarray(grid_xy, float)
    p = np.asarray(points_xy, float)
    n = g.shape[0]
    d = g[:, None, :] - g[None, :, :]
    A = _kernel(np.einsum("ijk,ijk->ij", d, d)) + dz * np.eye(n)
    P = np.column_stack([np.ones(n), g])
    C = np.block([[np.zeros((3, 3)), P.T], [P, A]])
    if np.linalg.matrix_rank(P) < 3:
        raise DeckError(f"{what}: its grids lie on a line; an infinite-plate spline needs "
                        "grids spread over the surface")
    rhs = np.vstack([np.zeros((3, n)), np.eye(n)])
    try:
        coef = np.linalg.solve(C, rhs)                           # (3 + n, n)
    except np.linalg.LinAlgError:
        raise DeckError(f"{what}: singular spline (coincident grids?)") from None
    if not np.all(np.isfinite(coef)) or np.linalg.cond(C) > 1e14:
        raise DeckError(f"{what}: singular spline (two grids at one place?)")
    e = p[:, None, :] - g[None, :, :]
    r2 = np.einsum("ijk,ijk->ij", e, e)
    E = np.hstack([np.ones((p.shape[0], 1)), p, _kernel(r2)])
    Ex = np.hstack([np.zeros((p.shape[0], 1)), np.ones((p.shape[0], 1)),
                    np.zeros((p.shape[0], 1)), _kernel_dx(e[:, :, 0], r2)])
    return E @ coef, Ex @ coef


def _plane(corners):
    """(origin, x axis, s axis, normal) of a CAERO1's boxes (corners (nb, 4, 3))."""
    c = corners
    n = np.cross(c[:, 1] - c[:, 0], c[:, 3] - c[:, 0]).sum(0)
    n = n / np.linalg.norm(n)
    x = np.array([1.0, 0.0, 0.0]) - n[0] * n
    x = x / np.linalg.norm(x)
    s = np.cross(n, x)
    return c[0, 0], x, s, n


def spline_motion(bulk: BulkData, structure, grid: PanelGrid, modes) -> ModalMotion:
    """:class:`ModalMotion` of ``modes`` (ndof, m) at the boxes through the deck's
    splines; every box must be on exactly one spline."""
    modes = np.asarray(modes, float)
    ids = box_ids(bulk)
    where = {int(b): i for i, b in enumerate(ids)}
    owner = np.full(ids.size, -1)
    caero_of = np.concatenate([np.full(c.corners.shape[0], k) for k, c in enumerate(bulk.caeros)])
    nm = modes.shape[1]
    hc, sc, hf = (np.zeros((ids.size, nm)) for _ in range(3))
    for s in bulk.splines:
        idx = np.array([where[b] for b in s.boxes])
        taken = idx[owner[idx] >= 0]
        if taken.size:
            raise DeckError(f"{s.card} {s.eid}: box {int(ids[taken[0]])} is already on spline "
                            f"{int(owner[taken[0]])}")
        owner[idx] = s.eid
        ks = np.unique(caero_of[idx])
        if ks.size != 1:
            raise DeckError(f"{s.card} {s.eid}: its boxes are on more than one CAERO1")
        o, ex, es, n = _plane(bulk.caeros[int(ks[0])].corners)
        U = structure.grid_translations(s.grids)                      # (ng, 3, ndof)
        w_modes = np.einsum("k,gkd,dm->gm", n, U, modes)              # normal displacement
        xyz = structure.xyz[[int(np.nonzero(structure.grid_ids == g)[0][0]) for g in s.grids]]
        gxy = np.column_stack([(xyz - o) @ ex, (xyz - o) @ es])

        def local(pts):
            return np.column_stack([(pts - o) @ ex, (pts - o) @ es])
        G, Gx = ips(gxy, local(grid.collocation_points[idx]), s.dz, f"{s.card} {s.eid}")
        Gf, _ = ips(gxy, local(grid.doublet_points[idx]), s.dz, f"{s.card} {s.eid}")
        # the box normal may point either way relative to the spline's plane normal
        sign = np.sign(grid.normals[idx] @ n)[:, None]
        hc[idx] = sign * (G @ w_modes)
        sc[idx] = sign * (Gx @ w_modes)
        hf[idx] = sign * (Gf @ w_modes)
    if np.any(owner < 0):
        b = int(ids[np.nonzero(owner < 0)[0][0]])
        raise DeckError(f"CAERO1 box {b} is on no spline (SPLINE1/SPLINE4)")
    return ModalMotion(hc, sc, hf)
