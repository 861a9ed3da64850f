"""Automatic mode character: bending, torsion, control-surface flapping.

For a mode shape q (free DOFs) with kinetic-energy norm ``q^T M q``:

- ``cs_energy_share`` = q^T M_cs q / q^T M q, the control surface's share of the
  kinetic energy (M_cs: its elements and masses);
- ``flap_energy_share`` = I_h theta^2 / q^T M q, the kinetic energy of a rigid flap
  rotation by the mode's hinge angle theta about the hinge line (I_h the control
  surface's moment of inertia about it) over the mode's; large only when the control
  surface moves relative to the wing (the flapping modes), not when it is carried
  along by wing bending or torsion. The flap-dominated mode of a set is the one with
  the largest ``flap_energy_share``.
- wing bending vs torsion: at every spanwise station the deflection of the wing's
  (fixed part's) nodes is fitted by heave + pitch, ``w = a + b (x - x_c)`` (x_c the
  station's mid-chord); the section's kinetic energy splits into heave ``c a^2`` and
  pitch ``c^3 b^2 / 12`` (c the station's chord of fixed part); summed over the span
  (trapezoidal weights) they give ``bending_share`` and ``torsion_share``. The order
  (1st, 2nd, ...) is 1 + the number of sign changes of a (or b) along the span among
  stations where it exceeds 10 % of its largest value.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List

import numpy as np

from .mesh import WING
from .model import StructuralModel

_ORD = {1: "first", 2: "second", 3: "third", 4: "fourth", 5: "fifth"}


@dataclass(frozen=True)
class ModeCharacter:
    """Character of one mode (see module docstring)."""
    cs_energy_share: float
    flap_energy_share: float
    bending_share: float
    torsion_share: float
    bending_order: int
    torsion_order: int
    flap_dominated: bool = False

    @property
    def kind(self) -> str:
        """'bending' or 'torsion' (the larger wing share)."""
        return "bending" if self.bending_share >= self.torsion_share else "torsion"

    @property
    def order(self) -> int:
        return self.bending_order if self.kind == "bending" else self.torsion_order

    @property
    def label(self) -> str:
        """e.g. 'first bending', 'first torsion', 'torsion-flapping'."""
        if self.flap_dominated:
            return f"{self.kind}-flapping"
        return f"{_ORD.get(self.order, f'{self.order}th')} {self.kind}"

    def as_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind, "order": self.order,
                "flap_dominated": self.flap_dominated,
                "cs_energy_share": self.cs_energy_share,
                "flap_energy_share": self.flap_energy_share,
                "bending_share": self.bending_share, "torsion_share": self.torsion_share}


def _sign_changes(v, frac=0.1) -> int:
    big = np.abs(v) > frac * np.max(np.abs(v), initial=0.0)
    s = np.sign(v[big])
    return int(np.count_nonzero(s[1:] != s[:-1])) if s.size else 0


def _station_operator(structure: StructuralModel):
    """Per station: (rows of the transform giving w at the station's wing nodes, x - x_c,
    chord)."""
    mesh = structure.mesh
    nodes = mesh.nodes
    out = []
    for y in mesh.stations:
        sel = np.nonzero((mesh.node_part == WING) & (np.abs(nodes[:, 1] - y) < 1e-9 * (1 + abs(y))))[0]
        x = nodes[sel, 0]
        c = float(x.max() - x.min())
        out.append((3 * sel, x - 0.5 * (x.max() + x.min()), c))
    return out


def mode_characters(structure: StructuralModel, shapes, mark_flap: bool = True) -> List[ModeCharacter]:
    """Character of each column of ``shapes`` (ndof, m); with ``mark_flap`` the one with
    the largest flap_energy_share is marked flap-dominated (when there is a hinge)."""
    Q = np.asarray(shapes, float)
    if Q.ndim == 1:
        Q = Q[:, None]
    norm = np.einsum("im,im->m", Q, structure.M @ Q)
    cs = np.einsum("im,im->m", Q, structure.M_control_surface @ Q) / norm
    theta = structure.hinge_vector @ Q
    flap = structure.hinge_inertia * theta ** 2 / norm
    U = structure.transform @ Q                                   # (3 nn, m)
    stations = _station_operator(structure)
    ys = structure.mesh.stations
    wts = np.zeros(ys.size)
    wts[1:] += 0.5 * np.diff(ys)
    wts[:-1] += 0.5 * np.diff(ys)
    heave = np.zeros((ys.size, Q.shape[1]))
    pitch = np.zeros_like(heave)
    eh = np.zeros(Q.shape[1])
    ep = np.zeros(Q.shape[1])
    for j, (rows, dx, c) in enumerate(stations):
        w = U[rows]
        A = np.column_stack([np.ones_like(dx), dx])
        coef, *_ = np.linalg.lstsq(A, w, rcond=None)
        heave[j], pitch[j] = coef
        eh += wts[j] * c * coef[0] ** 2
        ep += wts[j] * c ** 3 / 12.0 * coef[1] ** 2
    tot = eh + ep
    tot[tot == 0] = 1.0
    iflap = int(np.argmax(flap)) if (mark_flap and structure.has_hinge) else -1
    return [ModeCharacter(cs_energy_share=float(cs[m]), flap_energy_share=float(flap[m]),
                          bending_share=float(eh[m] / tot[m]), torsion_share=float(ep[m] / tot[m]),
                          bending_order=1 + _sign_changes(heave[:, m]),
                          torsion_order=1 + _sign_changes(pitch[:, m]),
                          flap_dominated=(m == iflap))
            for m in range(Q.shape[1])]
