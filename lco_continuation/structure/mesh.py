"""Structured triangle mesh of the trapezoidal planform (geometry.WingGeometry).

Nodes lie on spanwise stations y_j and on chordwise lines of constant chord fraction
xi (x = x_le(y) + xi c(y)); the hinge line xi_h = 1 - cf and the control-surface ends
y1, y2 are mesh lines. The control surface is its own plate: its elements use their own
nodes, so it is joined to the wing only through the tie of its hinge-line nodes
(structure.model); its side edges and trailing edge are free. Each quadrilateral cell
is split into two triangles with the diagonal alternating in a checkerboard (no
preferred direction).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import WingGeometry, divide_segments

WING, CONTROL_SURFACE = 0, 1


@dataclass(frozen=True, eq=False)
class PlateMesh:
    """Triangle mesh of the wing and its control surface.

    ``nodes`` (nn, 2) x, y in m; ``triangles`` (ne, 3) node indices, counter-clockwise;
    ``part`` (ne,) 0 = wing, 1 = control surface; ``node_part`` (nn,); ``clamped`` (nn,)
    bool, wing nodes on the root chord y = 0; ``hinge_pairs`` (nh, 2) (wing node,
    control-surface node) on the hinge line, ordered inboard to outboard (row 0: the
    control-surface root, where the actuator spring acts); ``stations`` (ns+1,) the
    spanwise stations y_j; ``chord_fractions`` (nc+1,) the chordwise lines xi_i.
    """

    nodes: np.ndarray
    triangles: np.ndarray
    part: np.ndarray
    node_part: np.ndarray
    clamped: np.ndarray
    hinge_pairs: np.ndarray
    stations: np.ndarray
    chord_fractions: np.ndarray

    def __post_init__(self):
        for name in ("nodes", "triangles", "part", "node_part", "clamped", "hinge_pairs",
                     "stations", "chord_fractions"):
            getattr(self, name).setflags(write=False)

    @property
    def n_nodes(self) -> int:
        return self.nodes.shape[0]

    @property
    def n_elements(self) -> int:
        return self.triangles.shape[0]

    def element_coordinates(self) -> np.ndarray:
        """Corner coordinates (ne, 3, 2), m."""
        return self.nodes[self.triangles]


def _stations(g: WingGeometry, chordwise: int, spanwise: int):
    """Chord fractions ``xi``, spanwise stations ``ys``, the hinge row ``i_h`` and the
    control surface's first and last station columns ``(j1, j2)`` (None without one)."""
    b = g.semi_span
    if not g.has_control_surface:
        return np.linspace(0.0, 1.0, chordwise + 1), divide_segments([0.0, b], spanwise), None, None
    y1, y2 = g.cs_span
    ybreaks = [0.0] + [v for v in (y1, y2) if 1e-9 * b < v < b * (1 - 1e-9)] + [b]
    xih = 1.0 - g.cs_chord_fraction
    xi = divide_segments([0.0, xih, 1.0], chordwise)
    ys = divide_segments(ybreaks, spanwise)
    columns = (int(np.argmin(np.abs(ys - y1))), int(np.argmin(np.abs(ys - y2))))
    return xi, ys, int(np.argmin(np.abs(xi - xih))), columns


def mesh_dofs(geometry: WingGeometry, chordwise: int, spanwise: int) -> int:
    """Free degrees of freedom of the structure on :func:`wing_mesh`'s mesh, counted from
    its stations without building it (cost estimates): 3 per free wing node off the
    clamped root, 3 per control-surface node behind its hinge row and 1 per hinge-row
    node (its rotation; w and the slopes follow the wing's, structure.model)."""
    xi, ys, i_h, columns = _stations(geometry, chordwise, spanwise)
    nc, ns = xi.size - 1, ys.size - 1
    off_root = (nc + 1) * ns
    if columns is None:
        return 3 * off_root
    j1, j2 = columns

    def under(j):        # cell column j lies under the control surface, or off the mesh
        return j < 0 or j >= ns or j1 <= j < j2
    # wing nodes behind the hinge row that no wing cell uses
    unused = (nc - i_h) * sum(1 for j in range(max(j1, 1), j2 + 1) if under(j - 1) and under(j))
    n_cs = j2 - j1 + 1
    return 3 * (off_root - unused) + n_cs + 3 * (nc - i_h) * n_cs


def wing_mesh(geometry: WingGeometry, chordwise: int, spanwise: int) -> PlateMesh:
    """Structured mesh of ``chordwise`` x ``spanwise`` cells (two triangles
    each); divisions are shared between the fixed part and the control surface in
    proportion to their chord and span."""
    g = geometry
    b = g.semi_span
    xi, ys, i_h, columns = _stations(g, chordwise, spanwise)
    nc, ns = xi.size - 1, ys.size - 1

    Y, XI = np.meshgrid(ys, xi, indexing="xy")          # (nc+1, ns+1), [i, j]
    X = g.x_le(Y) + XI * g.chord(Y)
    grid_id = np.arange((nc + 1) * (ns + 1)).reshape(nc + 1, ns + 1)
    coords = np.column_stack([X.ravel(), Y.ravel()])

    # cells on the control surface
    cs_cell = np.zeros((nc, ns), bool)
    if g.has_control_surface:
        j1, j2 = columns
        cs_cell[i_h:, j1:j2] = True
        cs_nodes_grid = grid_id[i_h:, j1:j2 + 1]
        dup = {int(k): (nc + 1) * (ns + 1) + n for n, k in enumerate(cs_nodes_grid.ravel())}
        coords = np.vstack([coords, coords[cs_nodes_grid.ravel()]])
    tris, parts = [], []
    for i in range(nc):
        for j in range(ns):
            n00, n10 = grid_id[i, j], grid_id[i + 1, j]
            n01, n11 = grid_id[i, j + 1], grid_id[i + 1, j + 1]
            if (i + j) % 2 == 0:
                cell = [(n00, n10, n11), (n00, n11, n01)]
            else:
                cell = [(n00, n10, n01), (n10, n11, n01)]
            if cs_cell[i, j]:
                cell = [tuple(dup[int(n)] for n in t) for t in cell]
            tris += cell
            parts += [CONTROL_SURFACE if cs_cell[i, j] else WING] * 2
    tris = np.array(tris, int)
    parts = np.array(parts, int)

    # drop grid nodes no element uses (the wing nodes under the control surface)
    used = np.unique(tris)
    new = -np.ones(coords.shape[0], int)
    new[used] = np.arange(used.size)
    tris = new[tris]
    nodes = coords[used]
    node_part = np.zeros(used.size, int)
    node_part[np.unique(tris[parts == CONTROL_SURFACE])] = CONTROL_SURFACE

    # orientation: counter-clockwise in (x, y)
    p = nodes[tris]
    det = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
           - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    tris[det < 0] = tris[det < 0][:, [0, 2, 1]]

    clamped = (np.abs(nodes[:, 1]) < 1e-12 * b) & (node_part == WING)
    if g.has_control_surface:
        pairs = [(new[grid_id[i_h, j]], new[dup[int(grid_id[i_h, j])]]) for j in range(j1, j2 + 1)]
        hinge_pairs = np.array(pairs, int)
    else:
        hinge_pairs = np.zeros((0, 2), int)
    return PlateMesh(nodes=nodes, triangles=tris, part=parts, node_part=node_part,
                     clamped=clamped, hinge_pairs=hinge_pairs, stations=ys,
                     chord_fractions=xi)
