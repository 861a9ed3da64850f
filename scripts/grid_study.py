"""Box-grid convergence study of the reference wing (cases/bae2004_wing_freeplay.yaml):
linear flutter at K_theta = 1000 and 3000 N m/rad (p-k on the tabulated GAF and the
root locus of the state-space model) and the two minima of the hinge-stiffness sweep
(the study's Fig. 5) on a set of aerodynamic box grids, the observed orders of
convergence and Richardson's estimate of the grid-converged values. One command:

    python scripts/grid_study.py [--runs DIR] [--grids NAME,...] [--write]

Each grid is an ordinary pipeline run (``lco run CASE --only flutter`` on a copy of the
case with ``aero.chordwise_boxes``, ``aero.control_surface_chordwise_boxes`` and
``aero.spanwise_boxes`` changed and ``hinge.stiffness`` = 1000), reused from DIR when
its inputs are unchanged; K = 3000 and the minima come from the same run's model. The
grids of a family are geometrically similar: the planform's three spanwise segments
(root to the control surface, the control surface, to the tip) are in the proportion
1 : 12 : 7 very nearly, so 20 r strips are uniform (width ratio within 0.2 %), and
(8 r, 4 r) chordwise boxes keep the proportions of the case's division. ``--write``
replaces the block between the grid-study markers of docs/aero.md with the tables.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import brentq, minimize_scalar  # noqa: E402

from lco_continuation import api  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "bae2004_wing_freeplay.yaml"
DOC = ROOT / "docs" / "aero.md"
BEGIN, END = "<!-- grid-study: begin (scripts/grid_study.py --write) -->", "<!-- grid-study: end -->"
NESTED_BEGIN = "<!-- nested-grid-study: begin (scripts/grid_study.py --grids case --nested --write) -->"
NESTED_END = "<!-- nested-grid-study: end -->"

#: name -> (chordwise boxes ahead of the hinge, behind it, spanwise strips)
GRIDS = {
    "case": (8, 4, 16),
    "r1": (8, 4, 20), "r2": (16, 8, 40), "r3": (24, 12, 60), "r4": (32, 16, 80),
    "c2": (16, 8, 20), "c3": (24, 12, 20), "c4": (32, 16, 20),
    "s2": (8, 4, 40), "s3": (8, 4, 60), "s4": (8, 4, 80),
}
#: refinement families: name -> [(refinement factor r, grid), ...] (h = 1 / r)
FAMILIES = {
    "both": [(1, "r1"), (2, "r2"), (3, "r3"), (4, "r4")],
    "nested": [(1, "case"), (2, "n2"), (3, "n3"), (4, "n4")],
    "chordwise": [(1, "r1"), (2, "c2"), (3, "c3"), (4, "c4")],
    "spanwise": [(1, "r1"), (2, "s2"), (3, "s3"), (4, "s4")],
}
#: the nested family: name -> refinement factor r of the case's own grid, every box divided
#: into r x r (aero.refined_grid_for_case, the grids aero.richardson extrapolates from)
NESTED = {"n2": 2, "n3": 3, "n4": 4}
#: Fig. 5's two minima: the hinge-stiffness windows they are sought in (N m/rad), as
#: scripts/make_validation.py reads them
MINIMA = ((5.0, 60.0), (100.0, 800.0))
#: p-k alone (the GAF of r1's modes on other grids, no RFA): (label, grid, k table or
#: None for the case's, spanwise integration)
DENSE_K = tuple(round(0.05 * i, 2) for i in range(29))
DIAGNOSTICS = (
    ("wing boxes ahead of the hinge refined", (16, 4, 20), None, "quartic"),
    ("wing boxes ahead of the hinge refined", (32, 4, 20), None, "quartic"),
    ("control-surface boxes refined", (8, 8, 20), None, "quartic"),
    ("control-surface boxes refined", (8, 16, 20), None, "quartic"),
    ("control-surface boxes refined", (8, 32, 20), None, "quartic"),
    ("strips not uniform (16, 24, 32, 48)", (8, 4, 16), None, "quartic"),
    ("strips not uniform (16, 24, 32, 48)", (8, 4, 24), None, "quartic"),
    ("strips not uniform (16, 24, 32, 48)", (8, 4, 32), None, "quartic"),
    ("strips not uniform (16, 24, 32, 48)", (8, 4, 48), None, "quartic"),
    ("the case's 8 + 4, 16 scaled (strips not similar)", (12, 6, 24), None, "quartic"),
    ("the case's 8 + 4, 16 scaled (strips not similar)", (16, 8, 32), None, "quartic"),
    ("k table in steps of 0.05 (29 values)", (8, 4, 20), DENSE_K, "quartic"),
    ("k table in steps of 0.05 (29 values)", (16, 8, 40), DENSE_K, "quartic"),
    ("parabolic integration (Laschka)", (8, 4, 20), None, "parabolic"),
    ("parabolic integration (Laschka)", (16, 8, 40), None, "parabolic"),
)
QUANTITIES = (("pk1000", "p-k, K = 1000"), ("rl1000", "root locus, K = 1000"),
              ("pk3000", "p-k, K = 3000"), ("rl3000", "root locus, K = 3000"),
              ("pkmin1", "Fig. 5 minimum 1, p-k"), ("min1", "Fig. 5 minimum 1, root locus"),
              ("pkmin2", "Fig. 5 minimum 2, p-k"), ("min2", "Fig. 5 minimum 2, root locus"))


# --------------------------------------------------------------------------- convergence
def observed_order(h, v) -> float:
    """Observed order p of three values ``v`` on grids of spacing ``h`` (decreasing):
    the root of (v1 - v2) / (v2 - v3) = (h1^p - h2^p) / (h2^p - h3^p) (any refinement
    ratios); nan when the differences change sign (not monotone) or no root in (0.05, 8)."""
    h1, h2, h3 = map(float, h)
    d12, d23 = float(v[0]) - float(v[1]), float(v[1]) - float(v[2])
    if d12 == 0.0 or d23 == 0.0 or (d12 > 0) != (d23 > 0):
        return math.nan
    ratio = d12 / d23

    def f(p):
        return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - ratio
    try:
        return brentq(f, 0.05, 8.0, xtol=1e-10)
    except ValueError:
        return math.nan


def richardson(h, v, p: float) -> float:
    """Richardson's estimate of the h -> 0 value from the two finest of ``v`` (grid
    spacings ``h``) with order ``p``: v2 + (v2 - v1) / ((h1 / h2)^p - 1)."""
    (h1, h2), (v1, v2) = h[-2:], v[-2:]
    return float(v2) + (float(v2) - float(v1)) / ((float(h1) / float(h2)) ** p - 1.0)


def triples(n: int):
    """All index triples i < j < l of n grids."""
    return [(i, j, m) for i in range(n) for j in range(i + 1, n) for m in range(j + 1, n)]


# --------------------------------------------------------------------------- runs
def _grid_case(base, nc, ncs, ns):
    changes = {"name": f"{base.name}_grid_{nc}_{ncs}_{ns}", "aero.chordwise_boxes": nc,
               "aero.control_surface_chordwise_boxes": ncs, "aero.spanwise_boxes": ns,
               "hinge.stiffness": 1000.0, "aero.richardson": None}
    entries = ((nc + ncs) * ns) ** 2 * len(base.aero.reduced_frequencies)
    if entries > base.limits.aic_entries:
        # the finest grids: AIC table of 12 x 3840^2 complex entries (2.8 GB) at most
        changes.update({"limits.aic_entries": int(entries * 1.01), "limits.memory_gib": 16.0})
    return api.changed(base, changes)


def _crossing(c):
    return (None, None) if c is None else (float(c.speed), float(c.frequency_hz))


def _minimum(flutter, sweep, window):
    """Fig. 5 minimum in ``window`` (N m/rad): the lowest root-locus flutter speed of
    the sweep's points there, refined by a bounded scalar minimization in log K between
    that point's neighbours of ``flutter(K)`` (a crossing or None). Returns (K, speed,
    frequency) or Nones."""
    pts = [(i, p) for i, p in enumerate(sweep) if p.get("speed") is not None]
    inside = [(i, p) for i, p in pts if window[0] <= p["stiffness"] <= window[1]]
    if not inside:
        return None, None, None
    i, p = min(inside, key=lambda ip: ip[1]["speed"])
    lo = sweep[max(i - 1, 0)]["stiffness"]
    hi = sweep[min(i + 1, len(sweep) - 1)]["stiffness"]
    memo = {}

    def speed(logK):
        if logK not in memo:
            f = flutter(math.exp(logK))
            memo[logK] = (math.inf, None) if f is None else (f.speed, f.frequency_hz)
        return memo[logK][0]
    minimize_scalar(speed, bounds=(math.log(lo), math.log(hi)), method="bounded", options={"xatol": 1e-4})
    for logK in (math.log(lo), math.log(p["stiffness"]), math.log(hi)):
        speed(logK)
    best = min(memo, key=lambda x: memo[x][0])
    if math.isinf(memo[best][0]):
        return None, None, None
    return math.exp(best), memo[best][0], memo[best][1]


def run_grid(base, name, runs: Path, log=print) -> dict:
    """One grid: the pipeline's flutter run at K = 1000 and, from its model, K = 3000
    and the Fig. 5 minima. Returns a row of the table."""
    from lco_continuation.flutter import pk_flutter, root_locus
    nc, ncs, ns = GRIDS[name]
    case = _grid_case(base, nc, ncs, ns)
    t0 = time.perf_counter()
    r = api.run(case, runs / case.name, only=["flutter"], quiet=True)
    wall = time.perf_counter() - t0
    res = r.results
    f = res["flutter"]
    cc = f.get("crosscheck") or {}
    model = r.model()
    speeds = case.flight.speeds.values()
    tol = case.flutter.speed_tolerance
    row = {"name": name, "grid": (nc, ncs, ns), "boxes": (nc + ncs) * ns,
           "rl1000": (f.get("speed"), f.get("frequency_hz")),
           "pk1000": (cc.get("speed"), cc.get("frequency_hz")),
           "rl3000": _crossing(root_locus(model, 3000.0, speeds, tol=tol).flutter),
           "pk3000": _crossing(pk_flutter(model, 3000.0, speeds, tol=tol).flutter),
           "rfa_error": res["rfa"].get("max_normalized_error"),
           "per_wavelength": res["aero"].get("boxes_per_wavelength"),
           "seconds": {s: e.get("seconds") for s, e in r.stages.items()},
           "actions": {s: e.get("action") for s, e in r.stages.items()}, "wall": wall}
    sweep = f.get("hinge_sweep") or []
    for j, window in enumerate(MINIMA):
        for q, fl in (("min", lambda K: root_locus(model, K, speeds, tol=tol).flutter),
                      ("pkmin", lambda K: pk_flutter(model, K, speeds, tol=tol).flutter)):
            K, U, fz = _minimum(fl, sweep, window)
            row[f"{q}{j + 1}"] = (U, fz)
            row[f"{q}{j + 1}_K"] = K
    log(f"{name} {row['grid']} {row['boxes']} boxes: " + ", ".join(
        f"{q} {row[q][0]:.3f}" if row[q][0] is not None else f"{q} none" for q, _ in QUANTITIES)
        + f"; aero {row['seconds'].get('aero')} s ({row['actions'].get('aero')})")
    return row


def _grid_run(base, name: str, runs: Path):
    """A grid's finished run (:func:`run_grid`): its case, model, FE structure and the
    modes of its structure.npz."""
    from lco_continuation.model import AeroelasticModel
    from lco_continuation.structure import build_structure
    case = _grid_case(base, *GRIDS[name])
    folder = runs / case.name
    with np.load(folder / "structure.npz") as z:
        modes = z["modes"]
    return case, AeroelasticModel.from_npz(folder / "model.npz"), build_structure(case.structure), modes


def _model_on_grid(model, case, grid, structure, modes, k, method, integration):
    """``model`` with the tabulated GAF of the FE ``modes`` on another box ``grid`` at
    ``k`` (the case's Mach number, reference semichord and symmetry), for p-k."""
    import dataclasses
    from lco_continuation.aero import aic_table
    from lco_continuation.aero.gaf import gaf, motion_from_structure
    from lco_continuation.stages.aero_wing import reference_semichord
    table = aic_table(grid.corners, case.flight.mach, k, reference_semichord(case), method=method,
                      integration=integration, symmetry=case.aero.symmetry)
    return dataclasses.replace(model, k=k, Q=gaf(table, motion_from_structure(structure, grid, modes), grid.areas).Q)


def diagnostics(base, runs: Path, log=print) -> list:
    """p-k at K = 1000 and 3000 on the tabulated GAF of the :data:`DIAGNOSTICS` grids:
    the modes and structural matrices of grid r1's run (run first), the AIC table and
    GAF of each grid, no RFA. Returns rows (label, grid, boxes, k table size, (U, f) at
    1000, (U, f) at 3000)."""
    from lco_continuation.aero import wing_panels
    from lco_continuation.flutter import pk_flutter
    from lco_continuation.geometry import WingGeometry
    case, model, structure, modes = _grid_run(base, "r1", runs)
    geometry = WingGeometry.from_spec(case.structure)
    speeds = case.flight.speeds.values()
    rows = []
    for label, (nc, ncs, ns), ks, integration in DIAGNOSTICS:
        k = np.asarray(ks if ks is not None else case.aero.reduced_frequencies, float)
        grid = wing_panels(geometry, nc, ncs, ns)
        m = _model_on_grid(model, case, grid, structure, modes, k, "dlm", integration)
        u = [_crossing(pk_flutter(m, K, speeds, tol=case.flutter.speed_tolerance).flutter)
             for K in (1000.0, 3000.0)]
        rows.append((label, (nc, ncs, ns), grid.n, k.size, u[0], u[1]))
        log(f"diagnostic {label} {(nc, ncs, ns)}: p-k {u[0][0]:.3f} / {u[1][0]:.3f} m/s")
    return rows


#: pairs of family grids whose GAF is extrapolated, (coarse, fine)
EXTRAPOLATED = (("r1", "r2"), ("r2", "r4"), ("r3", "r4"))


def extrapolated_gaf(base, runs: Path, order: float = 1.0, log=print) -> list:
    """p-k at K = 1000 and 3000 on the GAF extrapolated elementwise from two grids of the
    family (Richardson with ``order``): Q = Q_f + (Q_f - Q_c) / ((r_f / r_c)^p - 1), the
    structural matrices of the fine grid's run (the same modes on every grid). Returns
    rows (coarse, fine, (U, f) at 1000, (U, f) at 3000)."""
    import dataclasses
    from lco_continuation.flutter import pk_flutter
    from lco_continuation.model import AeroelasticModel
    factor = {g: r for r, g in FAMILIES["both"]}
    rows = []
    for coarse, fine in EXTRAPOLATED:
        mc, mf = (AeroelasticModel.from_npz(runs / _grid_case(base, *GRIDS[g]).name / "model.npz")
                  for g in (coarse, fine))
        Q = mf.Q + (mf.Q - mc.Q) / ((factor[fine] / factor[coarse]) ** order - 1.0)
        m = dataclasses.replace(mf, Q=Q)
        case = _grid_case(base, *GRIDS[fine])
        u = [_crossing(pk_flutter(m, K, case.flight.speeds.values(), tol=case.flutter.speed_tolerance).flutter)
             for K in (1000.0, 3000.0)]
        rows.append((coarse, fine, u[0], u[1]))
        log(f"extrapolated GAF {coarse}, {fine}: p-k {u[0][0]:.3f} / {u[1][0]:.3f} m/s")
    return rows


def extrapolated_table(rows) -> str:
    out = ["| GAF extrapolated from (p = 1) | boxes | p-k K = 1000 | p-k K = 3000 |", "|---|---|---|---|"]
    for coarse, fine, u1, u3 in rows:
        n = sum((GRIDS[g][0] + GRIDS[g][1]) * GRIDS[g][2] for g in (coarse, fine))

        def sf(u):
            return "none" if u[0] is None else f"{u[0]:.2f} m/s, {u[1]:.2f} Hz"
        out.append(f"| {coarse} and {fine} | {n} | {sf(u1)} | {sf(u3)} |")
    return "\n".join(out) + "\n"


def _pk_minimum(model, window, speeds, tol):
    """Fig. 5's minimum in ``window`` (N m/rad) by p-k on the tabulated GAF: the lowest
    flutter speed of 24 stiffnesses spaced evenly in log K over the window, refined as
    :func:`_minimum` does. Returns (K, speed, frequency) or Nones."""
    from lco_continuation.flutter import pk_flutter

    def flutter(K):
        return pk_flutter(model, K, speeds, tol=tol).flutter
    sweep = []
    for K in np.geomspace(window[0], window[1], 24):
        c = flutter(float(K))
        sweep.append({"stiffness": float(K), "speed": None if c is None else float(c.speed)})
    return _minimum(flutter, sweep, window)


def nested_family(base, runs: Path, log=print) -> list:
    """The nested family on the case's planform: p-k at K = 1000 and 3000 and Fig. 5's
    minima (p-k) on the grids of :data:`NESTED`, each the case's own grid with every box
    divided r x r. The modes and structural matrices are those of grid "case"'s run (run
    first); each grid's AIC table and GAF, no RFA. Returns rows of :func:`grid_table`
    (root-locus entries None)."""
    from lco_continuation.aero import refined_grid_for_case
    from lco_continuation.flutter import pk_flutter
    case, model, structure, modes = _grid_run(base, "case", runs)
    k = np.asarray(case.aero.reduced_frequencies, float)
    speeds, tol = case.flight.speeds.values(), case.flutter.speed_tolerance
    rows = []
    for name, r in NESTED.items():
        t0 = time.perf_counter()
        grid = refined_grid_for_case(case, r)
        m = _model_on_grid(model, case, grid, structure, modes, k, case.aero.method, case.aero.integration)
        seconds = time.perf_counter() - t0
        a = case.aero
        row = {"name": name, "grid": (r * a.chordwise_boxes, r * a.control_surface_chordwise_boxes,
                                      r * a.spanwise_boxes), "boxes": grid.n,
               "pk1000": _crossing(pk_flutter(m, 1000.0, speeds, tol=tol).flutter),
               "pk3000": _crossing(pk_flutter(m, 3000.0, speeds, tol=tol).flutter),
               "rl1000": (None, None), "rl3000": (None, None), "rfa_error": None, "per_wavelength": None,
               "seconds": {"aero": seconds}, "actions": {}, "wall": seconds}
        for j, window in enumerate(MINIMA):
            K, U, fz = _pk_minimum(m, window, speeds, tol)
            row[f"pkmin{j + 1}"], row[f"pkmin{j + 1}_K"] = (U, fz), K
            row[f"min{j + 1}"], row[f"min{j + 1}_K"] = (None, None), None
        log(f"{name} ({grid.n} boxes, {seconds:.0f} s): p-k {row['pk1000'][0]:.3f} / {row['pk3000'][0]:.3f} m/s, "
            f"minima {row['pkmin1'][0]} / {row['pkmin2'][0]}")
        rows.append(row)
    return rows


def case_run(base, runs: Path) -> dict:
    """The case as it is (its own grid and ``aero`` section, ``aero.richardson`` included)
    at K = 1000: the pipeline's flutter run. Returns {boxes, rl1000, pk1000, pk3000,
    rfa_error, aero seconds}."""
    from lco_continuation.flutter import pk_flutter
    case = api.changed(base, {"name": f"{base.name}_as_is_1000", "hinge.stiffness": 1000.0})
    r = api.run(case, runs / case.name, only=["flutter"], quiet=True)
    f = r.results["flutter"]
    cc = f.get("crosscheck") or {}
    rich = r.results["aero"].get("richardson") or {}
    pk3000 = pk_flutter(r.model(), 3000.0, case.flight.speeds.values(), tol=case.flutter.speed_tolerance).flutter
    return {"richardson": rich, "rl1000": (f.get("speed"), f.get("frequency_hz")),
            "pk1000": (cc.get("speed"), cc.get("frequency_hz")), "pk3000": _crossing(pk3000),
            "rfa_error": r.results["rfa"].get("max_normalized_error"), "aero": r.stages["aero"].get("seconds")}


def case_table(c: dict) -> str:
    def sf(u):
        return "none" if u[0] is None else f"{u[0]:.2f} m/s, {u[1]:.2f} Hz"
    rich = c["richardson"]
    grids = (f"{rich['case_grid_boxes']} + {rich['fine_grid_boxes']} boxes, r = {rich['refinement']}, "
             f"p = {rich['order']:g}") if rich else "the case's grid"
    out = ["| the case as it is | aero | p-k K = 1000 | root locus K = 1000 | p-k K = 3000 | RFA error | aero stage |",
           "|---|---|---|---|---|---|---|",
           f"| {'aero.richardson' if rich else 'plain grid'} | {grids} | {sf(c['pk1000'])} | {sf(c['rl1000'])} "
           f"| {sf(c['pk3000'])} | {_f(100 * c['rfa_error'], '{:.2f} %')} | {_f(c['aero'], '{:.1f} s')} |"]
    return "\n".join(out) + "\n"


def diagnostics_table(rows) -> str:
    out = ["| variation | chordwise + on the CS, spanwise | boxes | k values | p-k K = 1000 | p-k K = 3000 |",
           "|---|---|---|---|---|---|"]
    for label, (nc, ncs, ns), n, nk, u1, u3 in rows:
        def sf(u):
            return "none" if u[0] is None else f"{u[0]:.2f} m/s, {u[1]:.2f} Hz"
        out.append(f"| {label} | {nc} + {ncs}, {ns} | {n} | {nk} | {sf(u1)} | {sf(u3)} |")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------- tables
def _f(v, fmt="{:.2f}"):
    return "none" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def grid_table(rows, full_job=None) -> str:
    """The per-grid tables (Markdown): flutter at K = 1000 and 3000, then Fig. 5's minima
    and the cost. ``full_job`` {grid name: seconds} of measured whole README jobs (all
    stages; not estimated for the other grids: the nonlinear stages' cost depends on the
    LCO branches each grid's model has, not on the box count)."""
    one = ["| grid | chordwise + on the CS, spanwise | boxes | p-k K = 1000 | root locus K = 1000 "
           "| p-k K = 3000 | root locus K = 3000 | RFA error | boxes per wavelength at k_max |",
           "|---|---|---|---|---|---|---|---|---|"]
    two = ["| grid | boxes | Fig. 5 min. 1, p-k | root locus | Fig. 5 min. 2, p-k | root locus "
           "| aero stage | whole job |", "|---|---|---|---|---|---|---|---|"]
    full_job = full_job or {}
    for r in rows:
        nc, ncs, ns = r["grid"]

        def sf(q):
            U, fz = r[q]
            return "none" if U is None else f"{U:.2f} m/s, {fz:.2f} Hz"

        def mn(q):
            U, fz = r[q]
            return "none" if U is None else f"{U:.2f} m/s, {fz:.2f} Hz, K = {r[q + '_K']:.1f}"
        aero = r["seconds"].get("aero")
        whole = f"{full_job[r['name']] / 60:.1f} min" if r["name"] in full_job else ""
        err = None if r["rfa_error"] is None else 100 * r["rfa_error"]
        one.append(f"| {r['name']} | {nc} + {ncs}, {ns} | {r['boxes']} | {sf('pk1000')} | {sf('rl1000')} "
                   f"| {sf('pk3000')} | {sf('rl3000')} | {_f(err, '{:.2f} %')} | {_f(r['per_wavelength'], '{:.1f}')} |")
        two.append(f"| {r['name']} | {r['boxes']} | {mn('pkmin1')} | {mn('min1')} | {mn('pkmin2')} | {mn('min2')} "
                   f"| {_f(aero, '{:.1f} s')} | {whole} |")
    return "\n".join(one) + "\n\n" + "\n".join(two) + "\n"


def convergence(rows) -> dict:
    """Per family and quantity: the observed order of every triple of its grids and
    Richardson's estimate from each triple's two finest grids with that order."""
    by = {r["name"]: r for r in rows}
    out = {}
    for fam, members in FAMILIES.items():
        if not all(g in by for _, g in members):
            continue
        h = [1.0 / rr for rr, _ in members]
        for q, _ in QUANTITIES:
            v = [by[g][q][0] for _, g in members]
            if any(x is None for x in v):
                continue
            est = []
            for t in triples(len(members)):
                hh, vv = [h[i] for i in t], [v[i] for i in t]
                p = observed_order(hh, vv)
                est.append((t, p, richardson(hh, vv, p) if not math.isnan(p) else math.nan))
            out[(fam, q)] = {"values": v, "triples": est}
    return out


def convergence_table(conv) -> str:
    out = ["| family | quantity | r = 1, 2, 3, 4 (m/s) | observed order p, triples (1,2,3) (1,2,4) (1,3,4) (2,3,4) "
           "| Richardson estimate from the same triples (m/s) |", "|---|---|---|---|---|"]
    names = dict(QUANTITIES)
    for (fam, q), c in conv.items():
        vals = " / ".join(f"{x:.2f}" for x in c["values"])
        ps = " / ".join(_f(p) for _, p, _ in c["triples"])
        rs = " / ".join(_f(e) for _, _, e in c["triples"])
        out.append(f"| {fam} | {names[q]} | {vals} | {ps} | {rs} |")
    return "\n".join(out) + "\n"


def write_doc(text: str, doc: Path = DOC, markers=(BEGIN, END)) -> None:
    """Replace the block between ``markers`` (the grid-study block's by default) of
    ``doc`` with ``text``."""
    src = doc.read_text()
    a, b = src.index(markers[0]) + len(markers[0]), src.index(markers[1])
    doc.write_text(src[:a] + "\n" + text + src[b:])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=Path, default=ROOT / "runs" / "grid_study",
                    help="folder of the pipeline runs, one per grid (reused when unchanged)")
    ap.add_argument("--grids", default=",".join(GRIDS),
                    help=f"comma-separated grid names (default all: {', '.join(GRIDS)})")
    ap.add_argument("--full-job", nargs=2, metavar=("GRID", "SECONDS"), action="append",
                    help="a measured whole README job (all stages) of a grid, in seconds, for the "
                         "whole-job column (repeatable)")
    ap.add_argument("--diagnostics", action="store_true",
                    help="also the p-k-only variations of DIAGNOSTICS (part-wise refinement, strips "
                         "not uniform, a denser k table, parabolic integration; needs grid r1)")
    ap.add_argument("--nested", action="store_true",
                    help="also the nested family n2-n4 (the case's grid refined r x r; p-k only; needs grid "
                         "case) and the case's own run with its aero.richardson, and write to the "
                         "nested-grid-study block")
    ap.add_argument("--case", type=Path, default=CASE, help=f"the case whose planform is studied (default {CASE.name})")
    ap.add_argument("--write", action="store_true", help="replace the grid-study block of docs/aero.md")
    a = ap.parse_args(argv)
    names = [g.strip() for g in a.grids.split(",") if g.strip()]
    unknown = [g for g in names if g not in GRIDS]
    if unknown:
        ap.error(f"unknown grids {unknown}; known: {', '.join(GRIDS)}")
    base = api.load_case(a.case)
    rows = [run_grid(base, g, a.runs, log=lambda s: print(s, file=sys.stderr, flush=True)) for g in names]
    if a.nested:
        rows += nested_family(base, a.runs, log=lambda s: print(s, file=sys.stderr, flush=True))
    full = {g: float(t) for g, t in a.full_job or []}
    text = grid_table(rows, full) + "\n" + convergence_table(convergence(rows))
    if a.nested:
        text += "\n" + case_table(case_run(base, a.runs))
    names_set = set(names)
    if all(g in names_set for pair in EXTRAPOLATED for g in pair):
        text += "\n" + extrapolated_table(extrapolated_gaf(base, a.runs, log=lambda s: print(s, file=sys.stderr,
                                                                                            flush=True)))
    if a.diagnostics:
        text += "\n" + diagnostics_table(diagnostics(base, a.runs, log=lambda s: print(s, file=sys.stderr,
                                                                                    flush=True)))
    print(text)
    if a.write:
        write_doc(text, markers=(NESTED_BEGIN, NESTED_END) if a.nested else (BEGIN, END))
    return 0


if __name__ == "__main__":
    sys.exit(main())
