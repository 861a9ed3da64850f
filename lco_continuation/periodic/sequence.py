"""The switching sequence of a periodic orbit of a piecewise-affine system: which
region each segment between two switches lies in, and which breakpoint it starts on.

A mirror-symmetric orbit (an odd hinge law, theta(t + T/2) = -theta(t)) is described by
its first half: the second half visits region R-1-r for region r and starts on
breakpoint R-2-i for breakpoint i. Sequences change along a branch where an excursion
beyond a breakpoint appears or vanishes (grazing): :meth:`SwitchingSequence.split` and
:meth:`SwitchingSequence.merged`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np


@dataclass(frozen=True)
class SwitchingSequence:
    """``regions[k]``: the region of segment k; ``levels[k]``: the breakpoint index
    theta is on at the segment's start (the segment ends on ``levels[k + 1]``, cyclic);
    ``n_regions``; ``mirror``: the sequence is the first half of a mirror-symmetric
    orbit (its end joins the mirror image of its start)."""

    regions: Tuple[int, ...]
    levels: Tuple[int, ...]
    n_regions: int
    mirror: bool = False

    def __post_init__(self):
        object.__setattr__(self, "regions", tuple(int(r) for r in self.regions))
        object.__setattr__(self, "levels", tuple(int(v) for v in self.levels))
        if len(self.regions) != len(self.levels) or not self.regions:
            raise ValueError("a switching sequence needs as many levels as regions, at least one")

    @property
    def m(self) -> int:
        """Number of segments (of the half period with ``mirror``)."""
        return len(self.regions)

    def segment(self, k: int) -> Tuple[int, int]:
        """(region, start level) of segment k, any integer k (cyclic; beyond the half
        period the mirror image with ``mirror``)."""
        j, lap = k % self.m, k // self.m
        r, v = self.regions[j], self.levels[j]
        if self.mirror and lap % 2:
            return self.n_regions - 1 - r, self.n_regions - 2 - v
        return r, v

    def end_level(self, k: int) -> int:
        """The breakpoint index segment k ends on."""
        return self.segment(k + 1)[1]

    def full(self) -> "SwitchingSequence":
        """The sequence of the whole period."""
        if not self.mirror:
            return self
        seg = [self.segment(k) for k in range(2 * self.m)]
        return SwitchingSequence(tuple(s[0] for s in seg), tuple(s[1] for s in seg), self.n_regions)

    def rotated(self, shift: int) -> "SwitchingSequence":
        """The same orbit started ``shift`` segments later."""
        seg = [self.segment(k) for k in range(shift, shift + self.m)]
        return SwitchingSequence(tuple(s[0] for s in seg), tuple(s[1] for s in seg),
                                 self.n_regions, self.mirror)

    def merged(self, k: int) -> Optional["SwitchingSequence"]:
        """Segment k (0 < k < m - 1) removed and its neighbours joined: the excursion
        that segment k made beyond its start level has vanished. None if the neighbours
        are not one region (no excursion) or fewer than one segment would be left."""
        if not 0 < k < self.m - 1 or self.segment(k - 1)[0] != self.segment(k + 1)[0] or \
                self.end_level(k) != self.segment(k)[1]:
            return None
        keep = [j for j in range(self.m) if j not in (k, k + 1)]
        return SwitchingSequence(tuple(self.regions[j] for j in keep),
                                 tuple(self.levels[j] for j in keep), self.n_regions, self.mirror)

    def split(self, k: int, side: int) -> "SwitchingSequence":
        """Segment k with an excursion into the neighbouring region ``side`` (+1 above,
        -1 below) inserted in its middle: three segments (r, start level), (r + side,
        crossed level), (r, crossed level)."""
        r, v = self.segment(k)
        crossed = r if side > 0 else r - 1
        regs = list(self.regions[:k]) + [r, r + side, r] + list(self.regions[k + 1:])
        levs = list(self.levels[:k]) + [v, crossed, crossed] + list(self.levels[k + 1:])
        return SwitchingSequence(tuple(regs), tuple(levs), self.n_regions, self.mirror)

    def region_bounds(self, k: int, breakpoints) -> Tuple[Optional[float], Optional[float]]:
        """(lower, upper) breakpoint of segment k's region (None: unbounded)."""
        r = self.segment(k)[0]
        bp = np.asarray(breakpoints, float)
        return (float(bp[r - 1]) if r > 0 else None, float(bp[r]) if r < bp.size else None)


def merged_durations(tau, k: int) -> np.ndarray:
    """Durations after :meth:`SwitchingSequence.merged` (k): segments k-1, k, k+1 become one."""
    tau = np.asarray(tau, float)
    return np.concatenate([tau[:k - 1], [tau[k - 1] + tau[k] + tau[k + 1]], tau[k + 2:]])


def split_durations(tau, k: int, t_out: float, t_back: float) -> np.ndarray:
    """Durations after :meth:`SwitchingSequence.split` (k) with the excursion from
    ``t_out`` to ``t_back`` after the segment's start."""
    tau = np.asarray(tau, float)
    return np.concatenate([tau[:k], [t_out, t_back - t_out, tau[k] - t_back], tau[k + 1:]])


def half_of(sequence: SwitchingSequence, durations, rtol: float = 1e-6):
    """The first half (sequence with ``mirror``, durations) of a full-period sequence of a
    mirror-symmetric orbit, or None if it is not one."""
    m = sequence.m
    tau = np.asarray(durations, float)
    if m < 2 or m % 2 or sequence.mirror:
        return None
    h = m // 2
    half = SwitchingSequence(sequence.regions[:h], sequence.levels[:h], sequence.n_regions, True)
    if half.full() != sequence or np.max(np.abs(tau[h:] - tau[:h])) > rtol * float(tau.sum()):
        return None
    return half, tau[:h].copy()
