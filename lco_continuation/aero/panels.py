"""Aerodynamic panels (boxes): the grid of the wing and its control surface, and the
derived geometry every AIC method uses.

Conventions (docs/contract.md): x streamwise (downstream positive), y spanwise
(outboard positive), z up. Corners of a box in the order inboard leading edge (1),
inboard trailing edge (2), outboard trailing edge (3), outboard leading edge (4)::

          4 o---------o 3          y
            |  l  k j |            |
    U -->   |  .  . . |            z.--- x
            |         |
          1 o---------o 2

Doublet (bound-vortex) line at the box's 1/4 chord from P1 (on side 1-2) to P3 (on side
4-3); sending point l at its middle; collocation (downwash) point j at 3/4 chord,
mid-span (Albano & Rodden 1969; Rodden, Taylor & McIntosh 1998). The chordwise sides of
a box are streamwise (as in NASTRAN's CAERO1 boxes): the method's kernel integration
assumes it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..geometry import WingGeometry, divide_segments

WING, CONTROL_SURFACE = 0, 1


@dataclass(frozen=True, eq=False)
class BoxGeometry:
    """Geometry of n boxes derived from their corners (all arrays read-only), metres.

    ``P1, P3`` (n, 3) ends of the doublet line; ``sending`` (n, 3) its midpoint;
    ``collocation`` (n, 3) the 3/4-chord mid-span point; ``chord`` (n,) mean streamwise
    box chord; ``area`` (n,); ``normal`` (n, 3) unit normal of the box (cross product of
    the inboard side and the leading edge, as NASTRAN's CAERO1); ``e`` (n,) semi-width of
    the doublet line in the y-z plane; ``sin_dihedral, cos_dihedral`` (n,) of the
    doublet line's angle gamma = atan(dz/dy); ``tan_sweep`` (n,) dx/ds of the doublet
    line (s its length in the y-z plane).
    """

    P1: np.ndarray
    P3: np.ndarray
    sending: np.ndarray
    collocation: np.ndarray
    chord: np.ndarray
    area: np.ndarray
    normal: np.ndarray
    e: np.ndarray
    sin_dihedral: np.ndarray
    cos_dihedral: np.ndarray
    tan_sweep: np.ndarray

    @property
    def n(self) -> int:
        return self.P1.shape[0]

    @classmethod
    def from_corners(cls, corners) -> "BoxGeometry":
        c = np.asarray(corners, float)
        if c.ndim != 3 or c.shape[1:] != (4, 3):
            raise ValueError(f"panel_corners must have shape (n, 4, 3), got {c.shape}")
        c1, c2, c3, c4 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        l1, l2 = c2 - c1, c3 - c4            # inboard and outboard chords
        b1, b2 = c4 - c1, c3 - c2            # leading and trailing edges
        lm, bm = 0.5 * (l1 + l2), 0.5 * (b1 + b2)
        P1 = c1 + 0.25 * l1
        P3 = c4 + 0.25 * l2
        sending = c1 + 0.25 * lm + 0.5 * b1
        colloc = c1 + 0.75 * lm + 0.5 * b1
        area = np.linalg.norm(np.cross(lm, bm), axis=1)
        d = P3 - P1
        width = np.hypot(d[:, 1], d[:, 2])
        nrm = np.cross(l1, b1)
        nn = np.linalg.norm(nrm, axis=1)
        bad = (width <= 0.0) | (lm[:, 0] <= 0.0) | (nn <= 0.0) | ~np.isfinite(area)
        if np.any(bad):
            raise ValueError(f"panel {int(np.nonzero(bad)[0][0])}: degenerate box (zero "
                             "span or non-positive streamwise chord); corners must be "
                             "ordered inboard LE, inboard TE, outboard TE, outboard LE")
        nrm /= nn[:, None]
        out = cls(P1=P1, P3=P3, sending=sending, collocation=colloc, chord=lm[:, 0].copy(),
                  area=area, normal=nrm, e=0.5 * width, sin_dihedral=d[:, 2] / width,
                  cos_dihedral=d[:, 1] / width, tan_sweep=d[:, 0] / width)
        for v in out.__dict__.values():
            v.setflags(write=False)
        return out


def mirror_corners(corners) -> np.ndarray:
    """Corners of the mirror images about y = 0, in the box order (the image's corner 1
    is the mirror of corner 4, and so on), so the images' normals are the mirror images
    of the originals' and their doublet lines run in +y."""
    c = np.array(corners, float)[:, [3, 2, 1, 0], :]
    c[..., 1] *= -1.0
    return c


@dataclass(frozen=True, eq=False)
class PanelGrid:
    """Aerodynamic boxes of a wing with its control surface (immutable).

    ``corners`` (n, 4, 3) m, CONTRACT order; ``part`` (n,) 0 wing / 1 control surface;
    ``strip`` (n,) spanwise strip index (0 at the root); ``row`` (n,) chordwise index
    (0 at the leading edge); ``stations`` (ns+1,) spanwise box edges y, m;
    ``chord_fractions`` (nc+1,) chordwise box edges as fractions of the local chord.
    Boxes are ordered strip by strip, leading edge to trailing edge. Derived geometry
    (doublet and collocation points, areas, normals) in :attr:`boxes`.
    """

    corners: np.ndarray
    part: np.ndarray
    strip: np.ndarray
    row: np.ndarray
    stations: np.ndarray
    chord_fractions: np.ndarray

    def __post_init__(self):
        for name in ("corners", "part", "strip", "row", "stations", "chord_fractions"):
            getattr(self, name).setflags(write=False)
        object.__setattr__(self, "_boxes", BoxGeometry.from_corners(self.corners))

    @property
    def boxes(self) -> BoxGeometry:
        return self._boxes

    @property
    def n(self) -> int:
        return self.corners.shape[0]

    @property
    def n_strips(self) -> int:
        return self.stations.size - 1

    @property
    def n_rows(self) -> int:
        return self.chord_fractions.size - 1

    @property
    def doublet_points(self) -> np.ndarray:
        """(n, 3) the 1/4-chord mid-span points, where the boxes' forces act."""
        return self.boxes.sending

    @property
    def collocation_points(self) -> np.ndarray:
        """(n, 3) the 3/4-chord mid-span points, where the downwash is imposed."""
        return self.boxes.collocation

    @property
    def areas(self) -> np.ndarray:
        """(n,) box areas, m^2."""
        return self.boxes.area

    @property
    def normals(self) -> np.ndarray:
        """(n, 3) unit normals of the boxes."""
        return self.boxes.normal

    def plot(self, values=None, ax=None, label: str = "", cmap: str = "RdBu_r"):
        """The boxes in plan view, coloured by ``values`` (n,) when given."""
        from ..plotting.aero import plot_panel_grid
        return plot_panel_grid(self, values=values, ax=ax, label=label, cmap=cmap)


def wing_panels(geometry: WingGeometry, chordwise: int, control_surface_chordwise: int,
                spanwise: int, stations: Optional[Sequence[float]] = None) -> PanelGrid:
    """Boxes of a trapezoidal wing with its trailing-edge control surface.

    Every strip has the same chordwise division: ``chordwise`` uniform boxes ahead of the
    hinge line (chord fraction 1 - cf) and ``control_surface_chordwise`` behind it, so
    the hinge line is on box edges; behind the hinge outside the control surface's span
    the boxes belong to the wing. ``spanwise`` strips with edges at the control-surface
    ends (uniform within the segments root-y1, y1-y2, y2-tip, shared in proportion to
    their lengths), or the given ``stations`` (increasing y from 0 to the semi-span,
    m; they must contain y1 and y2). A clean wing has ``chordwise`` boxes over the whole
    chord. Flat plate: z = 0.
    """
    g = geometry
    if stations is None:
        breaks = [0.0, g.semi_span]
        if g.has_control_surface:
            y1, y2 = g.cs_span
            breaks = sorted({0.0, float(y1), float(y2), float(g.semi_span)})
        ys = divide_segments(breaks, spanwise)
    else:
        ys = np.asarray(stations, float)
        if ys[0] != 0.0 or not np.isclose(ys[-1], g.semi_span) or np.any(np.diff(ys) <= 0):
            raise ValueError("stations must increase from 0 to the semi-span")
        if g.has_control_surface:
            for yc in g.cs_span:
                if not np.any(np.isclose(ys, yc, rtol=0, atol=1e-12 * g.semi_span)):
                    raise ValueError(f"stations must contain the control-surface end y = {yc}")
    if g.has_control_surface:
        xh = 1.0 - g.cs_chord_fraction
        xi = np.concatenate([np.linspace(0.0, xh, chordwise + 1),
                             np.linspace(xh, 1.0, control_surface_chordwise + 1)[1:]])
    else:
        xi = np.linspace(0.0, 1.0, chordwise + 1)
    ns, nc = ys.size - 1, xi.size - 1
    xle, ch = g.x_le(ys), g.chord(ys)
    X = xle[None, :] + xi[:, None] * ch[None, :]          # (nc+1, ns+1)
    Y = np.broadcast_to(ys[None, :], X.shape)
    jj, ii = np.meshgrid(np.arange(ns), np.arange(nc), indexing="ij")
    jj, ii = jj.ravel(), ii.ravel()                        # strip-major
    corners = np.zeros((jj.size, 4, 3))
    for k, (di, dj) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
        corners[:, k, 0] = X[ii + di, jj + dj]
        corners[:, k, 1] = Y[ii + di, jj + dj]
    part = np.zeros(jj.size, int)
    if g.has_control_surface:
        y1, y2 = g.cs_span
        ymid = 0.5 * (ys[jj] + ys[jj + 1])
        part[(ymid > y1) & (ymid < y2) & (xi[ii] >= xh - 1e-12)] = CONTROL_SURFACE
    return PanelGrid(corners=corners, part=part, strip=jj, row=ii, stations=ys,
                     chord_fractions=xi)


def grid_for_case(case) -> PanelGrid:
    """The panel grid of a wing case (``structure.planform``, ``structure.control_surface``
    and the box counts of ``aero``)."""
    a = case.aero
    return wing_panels(WingGeometry.from_spec(case.structure), a.chordwise_boxes,
                       a.control_surface_chordwise_boxes, a.spanwise_boxes)


def refined_grid_for_case(case, refinement: int) -> PanelGrid:
    """The case's grid (:func:`grid_for_case`) with every box divided into
    ``refinement`` x ``refinement`` equal boxes: each strip into ``refinement`` strips,
    ``refinement`` times the chordwise counts. Nested in the case's grid, as Richardson's
    extrapolation needs (the proportional division of :func:`wing_panels` would not
    nest)."""
    a = case.aero
    coarse = grid_for_case(case)
    ys = coarse.stations
    stations = np.concatenate([np.linspace(y0, y1, refinement + 1)[:-1]
                               for y0, y1 in zip(ys[:-1], ys[1:])] + [ys[-1:]])
    return wing_panels(WingGeometry.from_spec(case.structure), refinement * a.chordwise_boxes,
                       refinement * a.control_surface_chordwise_boxes, stations.size - 1,
                       stations=stations)
