"""Whether an orbit lies on an exact branch traced before: a branch seeded beyond the
end of another one of its family often runs into it (the exact orbits of one balance
branch may lie on several sheets joined by sequence changes), and from there on it
would trace that branch again. A branch may also return to an orbit it traced itself, in
another piece (through a tangle of sequence changes) and with its switches counted from
another one, and go round again. :class:`KnownOrbits` answers for one switching
problem's scaled unknowns, against the chords between consecutive points of the known
branches that have the problem's switching sequence or, with ``rotations``, that
sequence started at another switch (the same orbits under another phase condition:
:func:`~.switching.rotation`). The branch's own pieces are matched with rotations; other
branches without: a later branch that meets an earlier one under another phase condition
traces it again, and where it covers the earlier one over its whole length, the earlier
one is left out (hb/exact_tracing.py), which keeps the later one's ends where the earlier
ended in trouble (a step-size crawl through a grazing tangle).
"""
from __future__ import annotations

from typing import Dict, Sequence

import numpy as np

from .switching import rotation


class KnownOrbits:
    """The points of ``branches`` (:class:`~.branch.ExactBranch`) indexed by switching
    sequence (more with :meth:`add`); :meth:`joins` tells whether a point of a problem
    of that family lies on one of their chords (``rotations``: also on those of its
    sequence started at another switch)."""

    def __init__(self, branches: Sequence = (), rtol: float = 0.05, rotations: bool = False):
        self._points: Dict[object, list] = {}
        self._chords: Dict[tuple, tuple] = {}
        self.rtol = float(rtol)
        self.rotations = bool(rotations)
        for b in branches:
            for i in range(len(b) - 1):
                if b.piece[i] == b.piece[i + 1]:
                    self._points.setdefault(b.orbits[i].sequence, []).append((b.orbits[i], b.orbits[i + 1]))

    def add(self, orbits: Sequence) -> None:
        """The chords between consecutive ``orbits`` (SwitchingOrbit, of one sequence)."""
        for a, b in zip(orbits[:-1], orbits[1:]):
            self._points.setdefault(a.sequence, []).append((a, b))
        self._chords.clear()

    def __bool__(self) -> bool:
        return bool(self._points)

    def _chords_of(self, problem):
        """The chords' ends (A, B) in ``problem``'s scaled unknowns (cached per
        sequence and scales)."""
        key = (problem.sequence, problem.x_scale.tobytes(), problem.t_scale, problem.p_scale)
        if key not in self._chords:
            A, B = [], []
            for seq, pairs in self._points.items():
                same = [0] if seq == problem.sequence else []
                for shift in _shifts(seq, problem.sequence) if self.rotations else same:
                    A += [_packed(problem, a, shift) for a, _ in pairs]
                    B += [_packed(problem, b, shift) for _, b in pairs]
            self._chords[key] = (np.array(A), np.array(B))
        return self._chords[key]

    def joins(self, problem, u, p, step: float) -> bool:
        """Does the point ``(u, p)`` of ``problem`` lie on a known chord: within ``rtol``
        of the chord's length (at least of ``step``, the continuation's step) from it?"""
        A, B = self._chords_of(problem)
        if not A.size:
            return False
        z = np.append(u, p)
        d = B - A
        L2 = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", z - A, d) / np.maximum(L2, 1e-300), 0.0, 1.0)
        dist = np.linalg.norm(A + t[:, None] * d - z, axis=1)
        return bool(np.any(dist <= self.rtol * np.maximum(np.sqrt(L2), step)))


def _shifts(sequence, target) -> list:
    """The shifts that start ``sequence`` at another switch and give ``target``."""
    if sequence.m != target.m:
        return []
    laps = 2 if sequence.mirror else 1
    return [k for k in range(laps * sequence.m) if sequence.rotated(k) == target]


def _packed(problem, orbit, shift: int) -> np.ndarray:
    """``orbit`` started ``shift`` switches later, in ``problem``'s scaled unknowns."""
    _, x0, tau = rotation(orbit, shift)
    return np.append(*problem.pack(x0, tau, orbit.value))
