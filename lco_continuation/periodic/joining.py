"""Whether an orbit lies on an exact branch traced before: a branch seeded beyond the
end of another one of its family often runs into it (the exact orbits of one balance
branch may lie on several sheets joined by sequence changes), and from there on it
would trace that branch again. :class:`KnownOrbits` answers for one switching problem's
scaled unknowns, against the chords between consecutive points of the known branches
that have the same switching sequence."""
from __future__ import annotations

from typing import Dict, Sequence

import numpy as np


class KnownOrbits:
    """The points of ``branches`` (:class:`~.branch.ExactBranch`) indexed by switching
    sequence; :meth:`joins` tells whether a point of a problem of that family lies on
    one of their chords."""

    def __init__(self, branches: Sequence = (), rtol: float = 0.05):
        self._points: Dict[object, list] = {}
        self._chords: Dict[tuple, tuple] = {}
        self.rtol = float(rtol)
        for b in branches:
            for i in range(len(b) - 1):
                if b.piece[i] == b.piece[i + 1]:
                    self._points.setdefault(b.orbits[i].sequence, []).append((b.orbits[i], b.orbits[i + 1]))

    def __bool__(self) -> bool:
        return bool(self._points)

    def _chords_of(self, problem):
        """The chords' ends (A, B) in ``problem``'s scaled unknowns (cached per
        sequence and scales)."""
        key = (problem.sequence, problem.x_scale.tobytes(), problem.t_scale, problem.p_scale)
        if key not in self._chords:
            pairs = self._points.get(problem.sequence, [])

            def z(o):
                return np.append(*problem.pack(o.x0, o.durations, o.value))
            self._chords[key] = (np.array([z(a) for a, _ in pairs]), np.array([z(b) for _, b in pairs]))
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
