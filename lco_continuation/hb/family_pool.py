"""The describing-function families of :func:`~.families.trace_branches` traced on an
executor's worker processes, with the branches the families give one after the other.

Each family is traced alone and records the seeding points at which it asked whether
it lies on a branch already traced (:func:`~.families.landed`); the results are then
decided in the families' order, and one whose points lie on a branch kept before it is
dropped, as the serial trace skips it. A family is started only once the earlier
families of its linear mode over overlapping speeds are decided (such families most
often join one branch: the later one is then dropped on its first seeding point without
being traced); the others run meanwhile, the lowest LCO frequency first. A family sent
to a worker carries the footprints of the branches decided by then, so that a seed of it
that lands on one ends it early, as the serial trace ends it. The branches do not depend
on the order in which the families run.
"""
from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, wait
from typing import Callable, Sequence

import numpy as np

_SKIPPED = (None, (), ())


def _job(trace, model, hinge, speeds, fam, options, decided=()):
    """One family on a worker: (branch or None, seeding points checked, log lines);
    ``decided``: the footprints of the branches decided when it was sent (a seed that
    lands on one ends the family early, as in the serial trace)."""
    logs, checks = [], []
    lco = trace(model, hinge, speeds, fam, options, list(decided), logs.append, checks)
    return lco, tuple(checks), tuple(logs)


def _cost_order(families) -> list:
    """The families' indices, the lowest LCO frequency first: the fewer LCO cycles per
    cycle of the structure's highest modes, the more harmonics the balance needs and the
    more ripple extrema (switching-sequence changes) its exact orbits have, so such a
    family is the longest to trace; started last it would run alone at the end."""
    return sorted(range(len(families)), key=lambda j: (float(np.median(families[j].frequency_hz)), j))


def _may_join(a, b) -> bool:
    """Might families ``a`` and ``b`` lie on one branch? Of one linear mode ("mode 2" of
    "mode 2 (1+3)") and with overlapping speeds."""
    def mode(fam):
        return " ".join(str(fam.mode).split()[:2])
    return mode(a) == mode(b) and a.speed.min() <= b.speed.max() and b.speed.min() <= a.speed.max()


def trace_families(trace: Callable, executor, model, hinge, speeds, families: Sequence, options,
                   decide: Callable, lands: Callable, footprints: Callable = tuple) -> None:
    """Trace ``families`` on ``executor`` (a :class:`concurrent.futures.Executor`) by
    ``trace`` (a module-level function with the arguments of
    :func:`~.families.family_branch`); ``decide(fam, branch, checks, logs)`` is called
    once per family, in their order; ``lands(fam)``, asked when a family is about to
    start, says that its first seeding point lies on a branch decided so far (the family
    is then decided as having no branch of its own, untraced); ``footprints()`` gives what
    a worker needs of the branches decided so far to tell that one of the family's
    seeds lands on one (:func:`~.families.footprint`)."""
    n = len(families)
    results, decided, started, running = {}, 0, set(), {}

    def ready(j) -> bool:
        return all(i < decided for i in range(j) if _may_join(families[i], families[j]))

    order = _cost_order(families)
    while decided < n:
        for j in order:
            if j in started or not ready(j):
                continue
            started.add(j)
            if lands(families[j]):
                results[j] = _SKIPPED
            else:
                running[executor.submit(_job, trace, model, hinge, speeds, families[j], options,
                                        tuple(footprints()))] = j
        while decided < n and decided in results:
            decide(families[decided], *results.pop(decided))
            decided += 1
        if decided < n and running and decided not in results:
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in done:
                results[running.pop(fut)] = fut.result()
