"""Planform geometry shared by the structure and the aerodynamics.

Axes: x streamwise (downstream positive) from the root leading edge, y spanwise
(outboard positive) from the root, z up. The wing is clamped along the root chord
(y = 0). A trailing-edge control surface spans ``y1 <= y <= y2`` behind the straight
hinge line ``x = x_le(y) + (1 - cf) c(y)`` (straight because the planform is
trapezoidal and cf constant). The hinge angle theta is the control surface's rotation
relative to the wing about the hinge axis (unit vector along the hinge line, pointing
outboard), positive trailing edge down (right-hand rule about that axis).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np


@dataclass(frozen=True)
class WingGeometry:
    """Trapezoidal planform with an optional trailing-edge control surface, metres."""

    root_chord: float
    tip_chord: float
    semi_span: float
    le_sweep_deg: float = 0.0
    cs_span: Optional[Tuple[float, float]] = None   # (y1, y2), m
    cs_chord_fraction: float = 0.25

    @classmethod
    def from_spec(cls, structure) -> "WingGeometry":
        """From a case's ``structure`` section (cases.structure.WingStructure)."""
        pf = structure.planform
        cs = structure.control_surface
        span = None if cs is None else (cs.span_start * pf.semi_span, cs.span_end * pf.semi_span)
        return cls(pf.root_chord, pf.tip_chord, pf.semi_span, pf.le_sweep_deg, span,
                   cs.chord_fraction if cs is not None else 0.25)

    @property
    def has_control_surface(self) -> bool:
        return self.cs_span is not None

    def x_le(self, y):
        return np.asarray(y, float) * np.tan(np.radians(self.le_sweep_deg))

    def chord(self, y):
        eta = np.asarray(y, float) / self.semi_span
        return self.root_chord + (self.tip_chord - self.root_chord) * eta

    def x_te(self, y):
        return self.x_le(y) + self.chord(y)

    def x_hinge(self, y):
        """x of the hinge line at span station y (defined for every y)."""
        return self.x_le(y) + (1.0 - self.cs_chord_fraction) * self.chord(y)

    @property
    def area(self) -> float:
        return 0.5 * (self.root_chord + self.tip_chord) * self.semi_span

    @property
    def mean_chord(self) -> float:
        return 0.5 * (self.root_chord + self.tip_chord)

    @property
    def hinge_axis(self) -> np.ndarray:
        """Unit vector along the hinge line, pointing outboard (z = 0)."""
        dy = self.semi_span
        dx = self.x_hinge(dy) - self.x_hinge(0.0)
        v = np.array([dx, dy, 0.0])
        return v / np.linalg.norm(v)

    def on_control_surface(self, x, y):
        """True where (x, y) lies on the control surface (behind the hinge, inside its span)."""
        if not self.has_control_surface:
            return np.zeros(np.broadcast(x, y).shape, bool)
        y1, y2 = self.cs_span
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        return (y >= y1) & (y <= y2) & (x >= self.x_hinge(y)) & (x <= self.x_te(y))


def divide_segments(breaks: Sequence[float], n_total: int) -> np.ndarray:
    """Stations dividing the consecutive segments [breaks[k], breaks[k+1]] uniformly,
    ``n_total`` divisions in all, shared in proportion to the segments' lengths (largest
    remainder, at least one division per segment): the FE mesh and the aerodynamic boxes
    put their edges at the control surface's ends this way."""
    breaks = np.asarray(breaks, float)
    lengths = np.diff(breaks)
    m = lengths.size
    if n_total < m:
        raise ValueError(f"need at least {m} divisions to put edges at the "
                         f"control-surface ends (got {n_total})")
    share = n_total * lengths / lengths.sum()
    counts = np.maximum(1, np.floor(share).astype(int))
    while counts.sum() < n_total:
        counts[np.argmax(share - counts)] += 1
    while counts.sum() > n_total:
        j = np.argmax(np.where(counts > 1, counts - share, -np.inf))
        counts[j] -= 1
    out = [breaks[:1]]
    for a, b, k in zip(breaks[:-1], breaks[1:], counts):
        out.append(np.linspace(a, b, k + 1)[1:])
    return np.concatenate(out)
