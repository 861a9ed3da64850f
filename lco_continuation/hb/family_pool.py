"""The describing-function families of :func:`~.families.trace_branches` traced on an
executor's worker processes, with the branches the families give one after the other.

Each family is traced alone and records the seeding points at which it asked whether
it lies on a branch already traced (:func:`~.families.landed`); the results are then
decided in the families' order, and one whose points lie on a branch kept before it is
dropped, as the serial trace skips it. A family is started only once the earlier
families of its linear mode over overlapping speeds are decided (such families most
often join one branch: the later one is then dropped on its first seeding point without
being traced); the others run meanwhile, those with the most describing-function points
first. The branches do not depend on the order in which the families run.
"""
from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, wait
from typing import Callable, Sequence

_SKIPPED = (None, (), ())


def _job(trace, model, hinge, speeds, fam, options):
    """One family on a worker: (branch or None, seeding points checked, log lines)."""
    logs, checks = [], []
    lco = trace(model, hinge, speeds, fam, options, [], logs.append, checks)
    return lco, tuple(checks), tuple(logs)


def _may_join(a, b) -> bool:
    """Might families ``a`` and ``b`` lie on one branch? Of one linear mode ("mode 2" of
    "mode 2 (1+3)") and with overlapping speeds."""
    def mode(fam):
        return " ".join(str(fam.mode).split()[:2])
    return mode(a) == mode(b) and a.speed.min() <= b.speed.max() and b.speed.min() <= a.speed.max()


def trace_families(trace: Callable, executor, model, hinge, speeds, families: Sequence, options,
                   decide: Callable, lands: Callable) -> None:
    """Trace ``families`` on ``executor`` (a :class:`concurrent.futures.Executor`) by
    ``trace`` (a module-level function with the arguments of
    :func:`~.families.family_branch`); ``decide(fam, branch, checks, logs)`` is called
    once per family, in their order; ``lands(fam)``, asked when a family is about to
    start, says that its first seeding point lies on a branch decided so far (the family
    is then decided as having no branch of its own, untraced)."""
    n = len(families)
    results, decided, started, running = {}, 0, set(), {}

    def ready(j) -> bool:
        return all(i < decided for i in range(j) if _may_join(families[i], families[j]))

    while decided < n:
        # the longest first (a family's cost grows with its extent, which its number of
        # describing-function points follows): a long family started last would run
        # alone at the end
        for j in sorted(range(n), key=lambda j: (-len(families[j]), j)):
            if j in started or not ready(j):
                continue
            started.add(j)
            if lands(families[j]):
                results[j] = _SKIPPED
            else:
                running[executor.submit(_job, trace, model, hinge, speeds, families[j], options)] = j
        while decided < n and decided in results:
            decide(families[decided], *results.pop(decided))
            decided += 1
        if decided < n and running and decided not in results:
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in done:
                results[running.pop(fut)] = fut.result()
