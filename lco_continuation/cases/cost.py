"""What a case will cost, estimated from the case alone before any work, and the check
against its ``limits`` (cases/limits.py). Each estimate names the case keys that set it,
so that a refusal tells the user what to change."""
from __future__ import annotations

from dataclasses import dataclass
from typing import List

from .errors import CaseError
from .limits import MAX_SAMPLE_RATE_HZ

GIB = 1024.0 ** 3
#: memory of the interpreter and the libraries before any array, bytes
BASE_MEMORY = 0.3 * GIB


@dataclass(frozen=True)
class Estimate:
    """One estimated quantity: ``limit`` names the field of ``limits``, ``keys`` the
    case keys that set it, ``what`` says what was counted."""

    limit: str
    value: float
    keys: str
    what: str


def _deck_size(case):
    """(g-set DOFs, aerodynamic boxes) of a ``model: nastran`` case's deck (read once,
    nastran.load_deck)."""
    from ..nastran import load_deck
    bulk = load_deck(case.nastran.deck)
    boxes = sum(c.corners.shape[0] for c in bulk.caeros)
    return 6.0 * bulk.grid_ids.size + bulk.spoints.size, float(boxes)


def _fe_dofs(case) -> float:
    """Free plate DOFs of the structured mesh (structure.mesh.mesh_dofs, counted without
    building it); a deck's g-set DOFs (six per GRID, one per SPOINT)."""
    if case.nastran is not None:
        return _deck_size(case)[0]
    if case.structure is None:
        return 3.0
    from ..geometry import WingGeometry
    from ..structure.mesh import mesh_dofs
    m = case.structure.mesh
    return float(mesh_dofs(WingGeometry.from_spec(case.structure), m.chordwise, m.spanwise))


def _aero_boxes(case) -> float:
    a = case.aero
    if case.nastran is not None:
        return _deck_size(case)[1]
    if case.structure is None or a.method == "theodorsen":
        return 0.0
    chordwise = a.chordwise_boxes
    if case.structure.control_surface is not None:
        chordwise += a.control_surface_chordwise_boxes
    r = a.richardson.refinement if a.richardson is not None else 1
    return float(chordwise) * a.spanwise_boxes * r ** 2


def _n_states(case) -> int:
    """States of the aeroelastic model: xi', xi and the aerodynamic lags."""
    n = case.structure.n_modes if case.structure is not None else \
        case.nastran.n_modes if case.nastran is not None else 3
    lags = case.rfa.n_lags * (n if case.rfa.method == "roger" else 1)
    return 2 * n + lags


def _samples(duration: float) -> float:
    return duration * MAX_SAMPLE_RATE_HZ + 1.0


def _responses(case) -> List[tuple]:
    """(key of the count, key of the samples, number of responses, samples of each) of
    the simulate and map stages and of the branches seeded by time responses."""
    out = [("simulate", f"simulate.{i}.duration", 1.0, _samples(s.duration))
           for i, s in enumerate(case.simulate)]
    out += [("branches.seeds", f"branches.seeds.{i}.duration", 1.0, _samples(s.duration))
            for i, s in enumerate(case.branches.seeds)]
    if case.map is not None:
        n = float(case.map.speeds.count()) * len(case.map.theta0_over_delta)
        out.append(("map.speeds, map.theta0_over_delta",
                    "map.speeds, map.theta0_over_delta, map.duration", n,
                    _samples(case.map.duration)))
    return out


def _memory(case) -> Estimate:
    """Peak memory of the largest stage: the FE factorization (fill of a banded
    matrix), the AIC table (with the GAF's copies) or one stored time response (states,
    hinge angle and rate, with the plot's copies)."""
    fe = 0.0
    if case.nastran is not None:
        n = _fe_dofs(case)
        fe = n * (24.0 * min(n, 3.0 * n ** 0.5) + 32.0 * case.nastran.n_modes)
    elif case.structure is not None:
        m = case.structure.mesh
        band = 3.0 * (min(m.chordwise, m.spanwise) + 2)
        fe = _fe_dofs(case) * (24.0 * band + 32.0 * case.structure.n_modes)
    aic = 3 * 16.0 * _aero_boxes(case) ** 2 * len(case.aero.reduced_frequencies)
    sim = max([24.0 * (_n_states(case) + 4) * _samples(s.duration) for s in (*case.simulate, *case.branches.seeds)],
              default=0.0)
    parts = [(fe, "nastran.deck" if case.nastran is not None else "structure.mesh",
              "the FE factorization"),
             (aic, "aero", "the AIC table"),
             (sim, "simulate", "a stored time response")]
    peak, keys, what = max(parts, key=lambda p: p[0])
    return Estimate("memory_gib", (BASE_MEMORY + peak) / GIB, keys,
                    f"expected peak memory (GiB, {what})")


def estimate(case) -> List[Estimate]:
    """Every estimate of ``case`` (a :class:`~lco_continuation.cases.CaseSpec`)."""
    n_speeds = float(case.flight.speeds.count())
    sweep = case.flutter.hinge_sweep.count if case.hinge is not None else 0
    responses = _responses(case) or [("simulate", "simulate", 0.0, 0.0)]
    most = max(responses, key=lambda r: r[2])[0]
    longest = max(responses, key=lambda r: r[2] * r[3])[1]
    boxes = _aero_boxes(case)
    return [
        Estimate("fe_dofs", _fe_dofs(case), "structure.mesh", "finite-element degrees of freedom"),
        Estimate("aero_boxes", boxes, "aero.chordwise_boxes, aero.control_surface_chordwise_"
                 "boxes, aero.spanwise_boxes, aero.richardson.refinement",
                 "aerodynamic boxes (of the finer grid with aero.richardson)"),
        Estimate("aic_entries", boxes ** 2 * len(case.aero.reduced_frequencies),
                 "aero (boxes and reduced_frequencies)", "AIC entries (boxes^2 x k)"),
        Estimate("speeds", n_speeds, "flight.speeds", "flight speeds"),
        Estimate("flutter_eigenproblems", (1.0 + sweep) * n_speeds,
                 "flutter.hinge_sweep.count, flight.speeds", "flutter eigenproblems"),
        Estimate("responses", sum(r[2] for r in responses), most, "time responses"),
        Estimate("time_samples", sum(r[2] * r[3] for r in responses), longest,
                 "time-response samples"),
        _memory(case),
    ]


def check_cost(case, source: str = "<case>") -> None:
    """Raise :class:`CaseError` naming every estimate of ``case`` above its limit."""
    limits = case.limits
    over = [e for e in estimate(case) if e.value > getattr(limits, e.limit)]
    if over:
        lines = [f"{e.keys}: {e.what}: about {e.value:.4g}, more than the limit "
                 f"{getattr(limits, e.limit):.4g} (limits.{e.limit}; raise it in the case "
                 f"file if this machine can take it)" for e in over]
        raise CaseError(f"{source}:\n" + "\n".join(lines))
