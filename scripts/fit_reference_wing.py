"""Fit the reference wing's planform to the study's linear results (Bae, Inman & Lee 2004).

The study's planform is not dimensioned (docs/references.md). Material and
thickness are the study's (aluminium, E 72 GPa, rho 2800 kg/m^3, nu 0.33, 6 mm) and are
not fitted, nor is the FE mesh (taken from the case file, ``--case``, or ``--mesh``).

Parameter families (``--family``):

- ``classic`` (default of ``--targets tables`` and ``table1``): root chord, taper ratio,
  semi-span, leading-edge sweep, the control surface's inboard edge, span and chord
  fraction, within :data:`CLASSIC_BOUNDS`;
- ``wide`` (default of ``--targets all``): the same within :data:`WIDE_BOUNDS` (sweep from
  0 deg, the control surface from 0.02 to 0.98 of the span, chord fraction 0.10 to 0.45)
  and the actuator fitting's width ``actuator_span`` (fraction of the control-surface span);
- ``mass``: ``wide`` and a point mass on the control surface at its mid-span
  (``cs_mass`` kg, at ``cs_mass_x`` of the control-surface chord behind the hinge line;
  structure.masses of the case file).

Targets (``--targets``):

- ``table1``: the DIRECT FE frequencies at K_theta = 400 N m/rad (Table 1), first four
  modes 15.61 (first bending), 52.79 (first torsion), 64.33 (torsion-flapping),
  86.38 Hz (second bending); residuals log(f_i / target_i), weight 1;
- ``tables`` (default): Table 1 and Table 2, the linear flutter at K_theta = 1000 N m/rad,
  M 0.7, air density 1.23 kg/m^3 (non-matched), 196.9 m/s at 79.6 Hz (root locus, FM), the
  first torsion - second bending coalescence; residuals log(U_F / 196.9) and
  log(f_F / 79.6), weight 1 each. The flutter is computed by the p-k method
  (lco_continuation.flutter.pk_flutter) on the tabulated GAF of the case's aerodynamics
  (its method, k table, Mach, symmetry, b_ref; the box grid of the case or ``--grid``)
  over the case's fictitious-mass basis, so the fit does not depend on the rational
  approximation. The target crossing is the lowest destabilizing p-k crossing whose
  frequency lies within 35 % of 79.6 Hz; every other destabilizing crossing (the
  bending-torsion coalescence near 30 Hz, hump modes) must lie above 1.05 x 196.9 m/s:
  residual max(0, log(1.05 x 196.9 / U)) for the lowest of them, weight 1;
- ``all``: ``tables``, the flap-mode switch stiffnesses (as ``--switch-targets``) and
  the study's Fig. 5: the minima of the flutter speed (the lowest destabilizing p-k
  crossing, speeds 10 to 200 m/s) over K_theta in [5, 60] (about 30 m/s, 20 Hz) and in
  [100, 800] N m/rad (about 125 m/s, 60 Hz), residuals ``MINIMUM_WEIGHT`` (0.3: the
  study's values are read as "about", tolerance 10 % against 3 % for the tables)
  x log(U / U_study) and x log(f / f_study); and the no-flutter bands 75-125 and
  175-185 m/s: for each band, the deepest flutter speed inside it over the K values the
  minima's search evaluated, residual ``BAND_WEIGHT_FLUTTER`` (1, ``--no-flutter-weight``)
  x min(log(U / lo), log(hi / U)) (0 outside the band). The fictitious-mass basis does
  not depend on K_theta, so the GAF is computed once per planform and every p-k reuses
  it. Each minimum is a sweep of :data:`MINIMUM_SWEEP` log-spaced K in its window and a bounded
  scalar minimization in log K between the lowest point's neighbours (as
  scripts/grid_study.py does). ``--no-fig5`` leaves the Fig. 5 residuals out (the
  report still prints them).

``--switch-targets`` adds, with any target set, the stiffnesses where the flap-dominated
mode changes index (from the fictitious-mass basis, structure.sweep), 0.3 log(K_s / K_s,study)
with the study's 20 and 300 N m/rad (Fig. 4). ``--table1-band LOGBAND`` adds a steep
penalty (weight 10) on Table-1 frequencies outside |log(f / target)| <= LOGBAND.
``--switch-weight W`` sets the switch residuals' weight (0: left out of the fit, also
with ``--targets all``; the report still prints them).

``--lco-targets`` adds, with any target set, the study's LCO frequencies at 160 m/s
(LCO 1 20.0 Hz, LCO 2 60.9 Hz; the study's Figs. 6-13) through linear proxies (the describing-function
link: an LCO sits where its equivalent stiffness K_eq(A) meets the neutral-stability
boundary): the zero-damping crossings in K_theta of the p-k roots at the fixed speed
160 m/s (:func:`fixed_speed_crossings`: pk_flutter over the single speed from each of the
four lowest in-vacuo modes, on 90 log-spaced K in [1, 800] N m/rad, each sign change
refined by Brent's method in log K). LCO 1 is the lowest restabilizing (K rising)
crossing below K = 30 with 12-30 Hz, LCO 2 the highest restabilizing crossing in K
30-600 with 35-75 Hz, the hump mode's end (:func:`select_lco`, :data:`LCO_WINDOWS`).
Residuals ``LCO_WEIGHT`` (0.6: tolerance 5 % against 3 %) x log(f / f_study); a missing
crossing counts as log 2 (finite). The report prints the proxies with any options.

Fine-grid correction (``--fine-grid NC NCS NS --rounds N``, or ``--fine-grid richardson``:
the case's grid with ``aero.richardson``, the GAF extrapolated from it and its nested
grid of four times the boxes): output space mapping. The
fine grid's residuals r_f are evaluated at the current design x_j, the fit minimizes
r_c(x) + (r_f(x_j) - r_c(x_j)) on the fit's (coarse) grid from x_j, giving x_{j+1}; the
rounds stop after N or when the fine residuals change by less than 1e-3 (max norm). The
one-sided residuals (max(0, .): the no-flutter bands, the other crossings' margin, the
Table-1 band) are not shifted: a clipped difference does not follow the design, so they
act on the fit's grid's values as they are, and a band edge met on the fit's grid can be
missed on the fine one (the fine evaluation reports it).

Division of mesh and grid (``--division``): the library shares the FE mesh's and the
aero grid's divisions between the segments (root to the control surface, the control
surface, on to the tip; ahead of and behind the hinge line) in proportion to their
lengths, so the counts jump as the parameters move, and the residuals with them (the
case's 16 strips: +1.2 % in the flutter speed for +0.1 % of control-surface span). With
``frozen`` (default of ``--targets all``) each least_squares run keeps the counts of its
start (:func:`frozen_division`); the fine-grid evaluations and the report use the
library's division, i.e. the case file as the pipeline runs it.

Residuals of every fit include a weak pull (1e-2 per parameter range) towards the fixed
start so that an under-determined problem has a unique, reproducible answer;
scipy.optimize.least_squares (trust-region reflective, bounds, fixed start: the
parameters in the case file, or ``--start-table1`` the classic start of the Table-1
fit). After the ``tables`` fit the root locus of the full pipeline (modes, aero, rfa,
flutter stages via lco_continuation.api.run) is run on the fitted case at
K_theta = 1000 N m/rad as confirmation (``--no-verify`` skips it). Usage::

    python scripts/fit_reference_wing.py [--targets tables|table1|all] [--switch-targets]
        [--family classic|wide|mass] [--case cases/bae2004_wing_freeplay.yaml]
        [--mesh CHORDWISE SPANWISE] [--grid NC NCS NS] [--fine-grid NC NCS NS --rounds N]
        [--division frozen|library] [--table1-band LOGBAND] [--no-fig5]
        [--no-flutter-weight W] [--switch-weight W] [--lco-targets] [--max-nfev N]
        [--write-case PATH] [--json PATH] [--no-verify]

prints the fitted parameters as case-file YAML, the frequencies, the flutter, (``all``)
the Fig. 5 minima and the LCO proxies; ``--write-case`` writes the case file with the fitted parameters.
"""
from __future__ import annotations

import argparse
import contextlib
import copy
import math
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import brentq, least_squares, minimize_scalar  # noqa: E402

import lco_continuation.aero.panels as _panels  # noqa: E402
import lco_continuation.structure.mesh as _mesh  # noqa: E402
from lco_continuation.aero import aic_table, grid_for_case  # noqa: E402
from lco_continuation.aero.gaf import gaf, motion_from_structure  # noqa: E402
from lco_continuation.cases import parse_case  # noqa: E402
from lco_continuation.cases.yaml_reader import read_yaml  # noqa: E402
from lco_continuation.geometry import divide_segments  # noqa: E402
from lco_continuation.flutter.pk import pk_flutter  # noqa: E402
from lco_continuation.model import AeroelasticModel  # noqa: E402
from lco_continuation.stages.aero_wing import reference_semichord  # noqa: E402
from lco_continuation.structure import build_structure, direct_modes, fictitious_mass_modes  # noqa: E402
from lco_continuation.structure.character import mode_characters  # noqa: E402
from lco_continuation.structure.sweep import bisect_switch, flap_switches  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CASE = ROOT / "cases" / "bae2004_wing_freeplay.yaml"

TARGET_HZ = np.array([15.61, 52.79, 64.33, 86.38])
K_THETA = 400.0
#: Table 2: hinge stiffness N m/rad, flutter speed m/s, flutter frequency Hz (root locus, FM)
FLUTTER_K, FLUTTER_SPEED, FLUTTER_HZ = 1000.0, 196.9, 79.6
FLUTTER_WEIGHT = 1.0
#: the target crossing's frequency band (relative to FLUTTER_HZ) and the margin other
#: destabilizing crossings must keep above FLUTTER_SPEED
FLUTTER_BAND, OTHER_MARGIN = 0.35, 1.05
PK_SPEEDS = np.arange(10.0, 400.0 + 1e-9, 5.0)
#: (bracket low, bracket high, study's switch stiffness), N m/rad
SWITCH_TARGETS = ((3.0, 100.0, 20.0), (100.0, K_THETA, 300.0))
SWITCH_WEIGHT = 0.3
PULL = 1e-2
#: steep penalty on a Table-1 frequency outside the band |log(f / target)| <= band
#: (``--table1-band``): Table 1 then acts as a constraint, the flutter as the objective
BAND_WEIGHT = 10.0
#: Fig. 5 minima: (K window low, high in N m/rad, study's speed m/s, frequency Hz)
MINIMA = ((5.0, 60.0, 30.0, 20.0), (100.0, 800.0, 125.0, 60.0))
MINIMUM_WEIGHT = 0.3
#: the speeds of the Fig. 5 p-k (the lowest crossing only), its speed tolerance (m/s),
#: the log-spaced K of each window's sweep and the minimization's tolerance in log K
MINIMUM_SPEEDS = np.arange(10.0, 200.0 + 1e-9, 10.0)
MINIMUM_TOL, MINIMUM_SWEEP, MINIMUM_XATOL = 1e-2, 5, 0.01
#: Fig. 5's no-flutter bands (m/s) and the weight of a flutter speed inside one
NO_FLUTTER_BANDS = ((75.0, 125.0), (175.0, 185.0))
BAND_WEIGHT_FLUTTER = 1.0
#: the study's LCO frequencies at LCO_SPEED m/s (LCO 1, LCO 2; its Figs. 6-13) and their
#: weight: tolerance 5 % against 3 % for Table 1 (weight 1), as MINIMUM_WEIGHT is 3 / 10
LCO_SPEED, LCO_HZ = 160.0, (20.0, 60.9)
LCO_WEIGHT = 0.6
#: the describing-function proxies: zero-damping crossings in K_theta of the p-k roots at
#: LCO_SPEED continued from the lowest LCO_MODES in-vacuo modes, on the log-spaced
#: LCO_STIFFNESSES; the restabilizing (K rising) crossing of each window (K low, K high,
#: f low Hz, f high Hz): LCO 1 the lowest-K one (bending-flapping), LCO 2 the highest-K
#: one (the hump mode's end); a missing crossing counts as the log error LCO_MISSING
LCO_STIFFNESSES = np.geomspace(1.0, 800.0, 90)
LCO_MODES = 4
LCO_WINDOWS = ((0.0, 30.0, 12.0, 30.0), (30.0, 600.0, 35.0, 75.0))
LCO_MISSING = math.log(2.0)

#: parameter -> (classic start of the Table-1 fit, classic bounds, wide bounds)
PARAMETERS = {
    "root_chord": (0.70, (0.30, 1.20), (0.30, 1.20)),
    "taper_ratio": (0.50, (0.20, 0.90), (0.20, 0.90)),
    "semi_span": (0.60, (0.30, 1.20), (0.30, 1.20)),
    "le_sweep_deg": (35.0, (10.0, 50.0), (0.0, 50.0)),
    "cs_start": (0.30, (0.05, 0.40), (0.02, 0.30)),
    "cs_span": (0.50, (0.20, 0.60), (0.20, 0.68)),
    "chord_fraction": (0.25, (0.15, 0.40), (0.10, 0.45)),
    "actuator_span": (0.20, (0.20, 0.20), (0.05, 1.00)),
    "cs_mass": (0.0, (0.0, 0.0), (0.0, 0.40)),
    "cs_mass_x": (0.5, (0.5, 0.5), (0.05, 0.95)),
}
FAMILIES = {"classic": tuple(PARAMETERS)[:7], "wide": tuple(PARAMETERS)[:8], "mass": tuple(PARAMETERS)}
CLASSIC_BOUNDS = {n: v[1] for n, v in PARAMETERS.items()}
WIDE_BOUNDS = {n: v[2] for n, v in PARAMETERS.items()}
#: the named box grids of scripts/grid_study.py used here: chordwise, on the CS, spanwise
#: and "richardson": the case's grid with aero.richardson (refinement 2: its nested grid of
#: 4 times the boxes, the GAF extrapolated from the two)
GRIDS = {"case": (8, 4, 16), "r1": (8, 4, 20), "r2": (16, 8, 40), "richardson": (8, 4, 16, 2)}


class Family:
    """The fitted parameters ``names``, their bounds and the classic start."""

    def __init__(self, name):
        self.name, self.names = name, FAMILIES[name]
        bounds = CLASSIC_BOUNDS if name == "classic" else WIDE_BOUNDS
        self.lower = np.array([bounds[n][0] for n in self.names])
        self.upper = np.array([bounds[n][1] for n in self.names])
        self.start_table1 = np.array([PARAMETERS[n][0] for n in self.names])

    def full(self, p) -> dict:
        """Every parameter by name: ``p`` for the fitted, the classic start for the rest."""
        d = {n: v[0] for n, v in PARAMETERS.items()}
        d.update(zip(self.names, (float(v) for v in p)))
        return d


def load_case_data(path) -> dict:
    return read_yaml(Path(path).read_text(), str(path))


def parameters_of(data, names=FAMILIES["classic"]) -> np.ndarray:
    """The parameters ``names`` of a case mapping (cs_mass: its first point mass, if any)."""
    pf, cs = data["structure"]["planform"], data["structure"]["control_surface"]
    masses = data["structure"].get("masses") or []
    v = {"root_chord": pf["root_chord"], "taper_ratio": pf["tip_chord"] / pf["root_chord"],
         "semi_span": pf["semi_span"], "le_sweep_deg": pf.get("le_sweep_deg", 0.0),
         "cs_start": cs["span_start"], "cs_span": cs["span_end"] - cs["span_start"],
         "chord_fraction": cs.get("chord_fraction", 0.25),
         "actuator_span": cs.get("actuator_span", 0.2),
         "cs_mass": masses[0]["mass"] if masses else 0.0, "cs_mass_x": 0.5}
    if masses:   # the chord position of the first mass behind the hinge line
        m, b, cr = masses[0], v["semi_span"], v["root_chord"]
        c = cr + (pf["tip_chord"] - cr) * m["y"] / b
        x_h = m["y"] * math.tan(math.radians(v["le_sweep_deg"])) + (1 - v["chord_fraction"]) * c
        v["cs_mass_x"] = (m["x"] - x_h) / (v["chord_fraction"] * c)
    return np.array([v[n] for n in names], float)


def mass_point(v) -> dict:
    """The point mass of the parameters ``v`` (by name): at the control surface's
    mid-span, ``cs_mass_x`` of its local chord behind the hinge line."""
    b, cr = v["semi_span"], v["root_chord"]
    y = b * (v["cs_start"] + 0.5 * v["cs_span"])
    c = cr + (cr * v["taper_ratio"] - cr) * y / b
    x = y * math.tan(math.radians(v["le_sweep_deg"])) + c * (1 - v["chord_fraction"] * (1 - v["cs_mass_x"]))
    return {"x": float(x), "y": float(y), "mass": float(v["cs_mass"])}


def case_data_with(data, family, p, mesh=None, grid=None, hinge_stiffness=None, name=None) -> dict:
    """The case mapping ``data`` with the parameters ``p`` of ``family``, the FE
    ``mesh`` (chordwise, spanwise) and the aero box ``grid`` (chordwise, on the control
    surface, spanwise) when given."""
    d = copy.deepcopy(data)
    v = family.full(p)
    cr, e1 = v["root_chord"], v["cs_start"]
    d["structure"]["planform"].update(root_chord=cr, tip_chord=cr * v["taper_ratio"],
                                      semi_span=v["semi_span"], le_sweep_deg=v["le_sweep_deg"])
    cs = d["structure"]["control_surface"]
    cs.update(span_start=e1, span_end=e1 + v["cs_span"], chord_fraction=v["chord_fraction"])
    if "actuator_span" in family.names:
        cs["actuator_span"] = v["actuator_span"]
    if "cs_mass" in family.names:
        d["structure"]["masses"] = [mass_point(v)] if v["cs_mass"] > 0 else []
    if mesh is not None:
        d["structure"]["mesh"] = {"chordwise": int(mesh[0]), "spanwise": int(mesh[1])}
    if grid is not None:
        a = d.setdefault("aero", {})
        a.update(chordwise_boxes=int(grid[0]), control_surface_chordwise_boxes=int(grid[1]),
                 spanwise_boxes=int(grid[2]))
        a.pop("richardson", None)
        if len(grid) > 3:
            a["richardson"] = {"refinement": int(grid[3]), "order": 1.0}
    if hinge_stiffness is not None:
        d["hinge"]["stiffness"] = float(hinge_stiffness)
    if name is not None:
        d["name"] = name
    return d


def case_with(data, family, p, mesh=None, grid=None, hinge_stiffness=None, name=None):
    """A CaseSpec: :func:`case_data_with` parsed."""
    return parse_case(case_data_with(data, family, p, mesh, grid, hinge_stiffness, name))


#: (segments, divisions) -> divisions per segment, while :func:`frozen_division` is active
FROZEN = {}


def _frozen_divide(breaks, n_total):
    """divide_segments with the counts per segment of :data:`FROZEN` for this number of
    segments and divisions (recorded from the library's division on first use)."""
    breaks = np.asarray(breaks, float)
    key = (breaks.size - 1, int(n_total))
    if key not in FROZEN:
        ys = divide_segments(breaks, n_total)
        FROZEN[key] = [int(np.sum((ys > a + 1e-12 * abs(b - a)) & (ys <= b + 1e-12 * abs(b - a))))
                       for a, b in zip(breaks[:-1], breaks[1:])]
    out = [breaks[:1]] + [np.linspace(a, b, k + 1)[1:]
                          for a, b, k in zip(breaks[:-1], breaks[1:], FROZEN[key])]
    return np.concatenate(out)


@contextlib.contextmanager
def frozen_division(active=True):
    """While active, the FE mesh (structure.mesh) and the aero boxes (aero.panels) divide
    the segments between the control surface's ends (span) and the hinge line (chord)
    with the counts of the first design built (:data:`FROZEN`): the library shares the
    divisions in proportion to the segments' lengths, so its counts jump as the
    control surface's span or chord fraction moves, and the residuals with them (1 %
    in the flutter speed on the case's 16 strips). Inactive: the library's division."""
    if not active:
        yield
        return
    saved = _mesh.divide_segments, _panels.divide_segments
    _mesh.divide_segments = _panels.divide_segments = _frozen_divide
    try:
        yield
    finally:
        _mesh.divide_segments, _panels.divide_segments = saved


def tabulated_model(case, structure, basis) -> AeroelasticModel:
    """The GAF table of ``case``'s aerodynamics over ``basis`` as an AeroelasticModel
    without lags (P = 0: only GM, GC, GK0, hinge_row, k, Q are used by the p-k method)."""
    a = case.aero
    grid = grid_for_case(case)
    b_ref = reference_semichord(case)
    k = np.asarray(a.reduced_frequencies, float)
    table = aic_table(grid.corners, case.flight.mach, k, b_ref, method=a.method,
                      integration=a.integration, symmetry=a.symmetry,
                      near_field_strips=a.near_field_strips)
    Q = gaf(table, motion_from_structure(structure, grid, basis.Phi), grid.areas).Q
    if a.richardson is not None:
        from lco_continuation.aero.richardson import extrapolated_for_case
        Q = extrapolated_for_case(case, structure, basis.Phi, k, b_ref, grid, Q)[4]
    n = basis.GM.shape[0]
    z = np.zeros((n, n))
    return AeroelasticModel(GM=basis.GM, GC=z, GK0=basis.GK0, hinge_row=basis.hinge_row,
                            P1=z, P2=z, P3=z, D=np.zeros((n, 0)), E=np.zeros((0, n)),
                            R=np.zeros(0), b_ref=b_ref, density=case.flight.density,
                            mach=case.flight.mach, k=k, Q=Q)


def split_crossings(crossings):
    """(target, others): the lowest destabilizing crossing in the flutter band (or None)
    and the other destabilizing crossings."""
    d = [c for c in crossings if c.destabilizing and not getattr(c, "outside_table", False)]
    band = [c for c in d if abs(c.frequency_hz / FLUTTER_HZ - 1) <= FLUTTER_BAND]
    target = min(band, key=lambda c: c.speed) if band else None
    return target, [c for c in d if c is not target]


def lowest_flutter(model, K):
    """(speed, frequency) of the lowest destabilizing p-k crossing at K_theta = ``K`` over
    :data:`MINIMUM_SPEEDS`, or (inf, nan)."""
    c = pk_flutter(model, K, MINIMUM_SPEEDS, tol=MINIMUM_TOL).flutter
    return (math.inf, math.nan) if c is None else (c.speed, c.frequency_hz)


def flutter_minimum(model, lo, hi, memo):
    """Minimum of the flutter speed over K_theta in [lo, hi]: the lowest of
    :data:`MINIMUM_SWEEP` log-spaced K, refined by a bounded minimization in log K between
    its neighbours. ``memo`` {K: (U, f)} collects every evaluation. Returns (K, U, f)."""
    def at(logK):
        K = math.exp(logK)
        if K not in memo:
            memo[K] = lowest_flutter(model, K)
        return memo[K]
    logs = np.linspace(math.log(lo), math.log(hi), MINIMUM_SWEEP)
    us = [at(x)[0] for x in logs]
    i = int(np.argmin(us))
    a, b = logs[max(i - 1, 0)], logs[min(i + 1, logs.size - 1)]
    best = [(us[i], logs[i])]
    if math.isfinite(us[i]):
        r = minimize_scalar(lambda x: min(at(x)[0], 1e3), bounds=(a, b), method="bounded",
                            options={"xatol": MINIMUM_XATOL})
        best.append((at(r.x)[0], r.x))
    u, x = min(best)
    return math.exp(x), u, at(x)[1]


def band_depths(memo):
    """Per no-flutter band, the deepest log-ratio of a flutter speed of ``memo`` inside
    it: max over U in (lo, hi) of min(log(U / lo), log(hi / U)), 0 if none."""
    out = []
    for lo, hi in NO_FLUTTER_BANDS:
        d = [min(math.log(u / lo), math.log(hi / u)) for u, _ in memo.values() if lo < u < hi]
        out.append(max(d, default=0.0))
    return np.array(out)


def fixed_speed_roots(model, K, U=LCO_SPEED, n_modes=LCO_MODES):
    """(damping Re s 1/s, frequency Hz) of the p-k roots at speed ``U`` and K_theta = ``K``
    continued from the lowest ``n_modes`` in-vacuo modes (pk_flutter over the single
    speed ``U``: each root iterated from its in-vacuo mode); NaN where not converged."""
    pk = pk_flutter(model, K, [U])
    s, ok = pk.s[:n_modes, 0], pk.valid[:n_modes, 0]
    return np.where(ok, s.real, np.nan), np.where(ok, s.imag / (2 * np.pi), np.nan)


def _refined_crossing(model, m, x0, x1, g0, g1, U):
    """(K, f) of the zero damping of root ``m`` between log K ``x0`` and ``x1`` (damping
    ``g0``, ``g1`` there) by Brent's method in log K (linear interpolation if a p-k end
    value changes sign or fails to converge)."""
    def g(x):
        d = fixed_speed_roots(model, math.exp(x), U, m + 1)[0][m]
        return d if np.isfinite(d) else (g0 if abs(x - x0) < abs(x - x1) else g1)
    try:
        x = brentq(g, x0, x1, xtol=1e-4)
    except ValueError:
        x = x0 + (x1 - x0) * g0 / (g0 - g1)
    return math.exp(x), float(fixed_speed_roots(model, math.exp(x), U, m + 1)[1][m])


def fixed_speed_crossings(model, U=LCO_SPEED, stiffnesses=LCO_STIFFNESSES, n_modes=LCO_MODES):
    """Zero-damping crossings in K_theta of the p-k roots at speed ``U`` (the
    describing-function link: an LCO of amplitude A sits where the equivalent stiffness
    K_eq(A) crosses the neutral boundary): [(K, f Hz, restabilizing as K rises, root)],
    sorted by K; a crossing seen from two in-vacuo starts (a veering) is kept once."""
    x = np.log(np.asarray(stiffnesses, float))
    g, f = np.array([fixed_speed_roots(model, math.exp(v), U, n_modes) for v in x]).transpose(1, 2, 0)
    out = []
    for m in range(g.shape[0]):
        for j in np.flatnonzero(g[m, :-1] * g[m, 1:] < 0):   # NaN compares False
            K, fz = _refined_crossing(model, m, x[j], x[j + 1], g[m, j], g[m, j + 1], U)
            out.append((K, fz, bool(g[m, j] > 0), m))
    out.sort()
    kept = []
    for c in out:
        if not (kept and abs(math.log(c[0] / kept[-1][0])) < 0.02 and abs(c[1] - kept[-1][1]) < 0.5):
            kept.append(c)
    return kept


def select_lco(crossings):
    """(LCO 1, LCO 2) proxies of ``crossings`` (:func:`fixed_speed_crossings`): per
    :data:`LCO_WINDOWS`, the restabilizing crossing inside the window, the lowest-K one
    for LCO 1, the highest-K one for LCO 2; each (K, f) or None."""
    out = []
    for j, (klo, khi, flo, fhi) in enumerate(LCO_WINDOWS):
        c = [(K, f) for K, f, restab, _ in crossings if restab and klo <= K < khi and flo < f < fhi]
        out.append((c[0] if j == 0 else c[-1]) if c else None)
    return tuple(out)


def lco_residuals(lco):
    """LCO_WEIGHT x log(f / f_study) of both proxies ``lco`` ((K, f) or None; a missing
    one counts as the log error LCO_MISSING, finite, so least_squares keeps going)."""
    return LCO_WEIGHT * np.array([LCO_MISSING if c is None else math.log(c[1] / f0)
                                  for c, f0 in zip(lco, LCO_HZ)])


class Evaluation:
    """Frequencies (Table 1), p-k flutter (Table 2), switch stiffnesses (Fig. 4) and
    Fig. 5's minima of one design ``p`` of ``family`` on the aero ``grid``; with ``lco``
    the LCO proxies at LCO_SPEED (:func:`fixed_speed_crossings`, :func:`select_lco`)."""

    def __init__(self, data, family, p, mesh=None, grid=None, flutter=True, switches=False,
                 minima=False, lco=False):
        case = case_with(data, family, p, mesh, grid)
        s = build_structure(case.structure)
        self.structure = s
        self.frequencies_hz, self.shapes = direct_modes(s, K_THETA, 6)
        basis = fictitious_mass_modes(s, case.structure.n_modes, case.structure.fictitious_mass)
        self.basis = basis
        self.switches = ([bisect_switch(basis, lo, hi, rtol=1e-9) for lo, hi, _ in SWITCH_TARGETS]
                         if switches else None)
        self.pk = self.minima = self.lco = None
        self.memo, self.lco_crossings = {}, []
        if flutter or minima or lco:
            self.model = tabulated_model(case, s, basis)
        if flutter:
            self.pk = pk_flutter(self.model, FLUTTER_K, PK_SPEEDS)
            self.target, self.others = split_crossings(self.pk.crossings)
        if minima:
            self.minima = [flutter_minimum(self.model, lo, hi, self.memo) for lo, hi, _, _ in MINIMA]
            self.bands = band_depths(self.memo)
        if lco:
            self.lco_crossings = fixed_speed_crossings(self.model)
            self.lco = select_lco(self.lco_crossings)

    def minimum_residuals(self):
        """MINIMUM_WEIGHT x log(U / U_study), log(f / f_study) of both minima (no flutter
        in a window: counted at the speed range's end and the study's frequency)."""
        r = []
        for (K, u, f), (_, _, u0, f0) in zip(self.minima, MINIMA):
            if not math.isfinite(u):
                u, f = MINIMUM_SPEEDS[-1], f0
            r += [math.log(u / u0), math.log(f / f0)]
        return MINIMUM_WEIGHT * np.array(r)

    def residuals(self, p, start, family, flutter=True, switches=False, band=None, fig5=False,
                  no_flutter_weight=BAND_WEIGHT_FLUTTER, lco=False, switch_weight=SWITCH_WEIGHT):
        """The residual vector; ``self.clipped`` marks its one-sided (max(0, .)) entries."""
        e = np.log(self.frequencies_hz[:4] / TARGET_HZ)
        r = [(e, False)]
        if band is not None:
            r.append((BAND_WEIGHT * np.maximum(0.0, np.abs(e) - band), True))
        if switches:
            ks = [k or hi * 3 for k, (lo, hi, _) in zip(self.switches, SWITCH_TARGETS)]
            r.append((switch_weight * np.log(np.array(ks) / [t for _, _, t in SWITCH_TARGETS]), False))
        if flutter:
            t = self.target
            if t is None:   # no flutter of the type in range: count it at the range's end
                u, f = PK_SPEEDS[-1], FLUTTER_HZ
            else:
                u, f = t.speed, t.frequency_hz
            r.append((FLUTTER_WEIGHT * np.log([u / FLUTTER_SPEED, f / FLUTTER_HZ]), False))
            low = min([c.speed for c in self.others], default=np.inf)
            r.append(([FLUTTER_WEIGHT * max(0.0, np.log(OTHER_MARGIN * FLUTTER_SPEED / low))], True))
        if fig5:
            r.append((self.minimum_residuals(), False))
            r.append((no_flutter_weight * self.bands, True))
        if lco:
            r.append((lco_residuals(self.lco), False))
        r.append((PULL * (p - start) / (family.upper - family.lower), False))
        self.clipped = np.concatenate([np.full(np.size(v), c) for v, c in r])
        return np.concatenate([np.ravel(v) for v, _ in r])


class Problem:
    """The fit's settings: case mapping, family, start, mesh, targets; ``evaluate``
    gives an :class:`Evaluation` and ``residuals`` its residual vector."""

    def __init__(self, data, family, start, mesh, args):
        self.data, self.family, self.start, self.mesh = data, family, start, mesh
        self.flutter = args.targets in ("tables", "all")
        self.switches = args.switch_targets or args.targets == "all"
        self.fig5 = args.targets == "all" and not args.no_fig5
        self.report_fig5 = args.targets == "all" or args.report_fig5
        self.band = args.table1_band
        self.no_flutter_weight = args.no_flutter_weight
        self.lco, self.switch_weight = args.lco_targets, args.switch_weight
        self.frozen = (args.division or ("frozen" if args.targets == "all" else "library")) == "frozen"

    def evaluate(self, p, grid=None, minima=None, flutter=None, lco=None) -> Evaluation:
        """The Evaluation of ``p`` on ``grid``; the Fig. 5 minima when ``minima``, the
        Table-2 flutter when ``flutter`` and the LCO proxies when ``lco`` (defaults: when
        they are fitted)."""
        return Evaluation(self.data, self.family, p, self.mesh, grid,
                          flutter=self.flutter if flutter is None else flutter,
                          switches=self.switches, minima=self.fig5 if minima is None else minima,
                          lco=self.lco if lco is None else lco)

    def residuals(self, ev, p) -> np.ndarray:
        return ev.residuals(p, self.start, self.family, flutter=self.flutter,
                            switches=self.switches, band=self.band, fig5=self.fig5,
                            no_flutter_weight=self.no_flutter_weight, lco=self.lco,
                            switch_weight=self.switch_weight)


def fit(problem, x0, grid, shift, args, t0):
    """least_squares of problem's residuals on ``grid`` plus ``shift`` from ``x0`` (the
    division of mesh and grid frozen at ``x0`` when ``problem.frozen``)."""
    fam = problem.family
    x0 = np.clip(x0, fam.lower, fam.upper)
    FROZEN.clear()

    def fun(p):
        with frozen_division(problem.frozen):
            ev = problem.evaluate(p, grid)
        r = problem.residuals(ev, p) + shift
        if args.verbose:
            t = getattr(ev, "target", None)
            fl = f" U_F {t.speed:.1f} m/s {t.frequency_hz:.2f} Hz" if t is not None else ""
            mn = "".join(f" min {u:.1f} m/s {f:.1f} Hz" for _, u, f in ev.minima or [])
            mn += "".join(f" lco{j + 1} " + ("-" if c is None else f"{c[1]:.2f} Hz")
                          for j, c in enumerate(ev.lco or []))
            print(f"  [{time.perf_counter() - t0:7.1f} s] p = {np.array2string(p, precision=4)} "
                  f"f = {np.array2string(ev.frequencies_hz[:4], precision=2)}{fl}{mn} "
                  f"|r|^2 = {r @ r:.5f}", flush=True)
        return r
    return least_squares(fun, x0, bounds=(fam.lower, fam.upper),
                         x_scale=fam.upper - fam.lower,
                         diff_step=args.diff_step or (1e-2 if problem.fig5 else 1e-3), xtol=1e-8,
                         ftol=1e-8, max_nfev=args.max_nfev)


def space_mapping(problem, x, grid, fine, rounds, args, t0):
    """Output space mapping (module docstring) from ``x``: returns (x, fine Evaluation at
    x, history [(round, x, fine residuals, seconds)], the last coarse fit's result)."""
    history, r_prev, sol = [], None, None
    for j in range(rounds + 1):
        ts = time.perf_counter()
        ev_f = problem.evaluate(x, fine)
        r_f = problem.residuals(ev_f, x)
        history.append((j, x.copy(), r_f, time.perf_counter() - ts))
        print(f"space mapping round {j}: fine |r|^2 = {r_f @ r_f:.5f} "
              f"({time.perf_counter() - ts:.1f} s) x = {np.array2string(x, precision=4)}", flush=True)
        if j == rounds or (r_prev is not None and np.max(np.abs(r_f - r_prev)) < 1e-3):
            return x, ev_f, history, sol
        r_prev = r_f
        FROZEN.clear()
        with frozen_division(problem.frozen):
            ev_c = problem.evaluate(x, grid)
            r_c = problem.residuals(ev_c, x)
            shift = np.where(ev_c.clipped, 0.0, r_f - r_c)
        sol = fit(problem, x, grid, shift, args, t0)
        print(f"  coarse fit: {sol.message} ({sol.nfev} evaluations, "
              f"{time.perf_counter() - t0:.1f} s)", flush=True)
        x = sol.x
    return x, ev_f, history, sol


def confirm_root_locus(data, family, p, out, grid=None):
    """Root locus of the full pipeline (modes, aero, rfa, flutter) at K_theta = 1000 N m/rad
    on the case's own settings (the aero ``grid`` when given); returns results.json's
    flutter and rfa sections."""
    from lco_continuation import api
    case = case_with(data, family, p, grid=grid, hinge_stiffness=FLUTTER_K, name="fit_reference_wing_k1000")
    run = api.run(case, out, only=["flutter"])
    return run.results["flutter"], run.results["rfa"]


def pct(value, target) -> float:
    return 100.0 * (value / target - 1.0)


def summary(ev) -> dict:
    """Every target's value and error (%) of an evaluation, by name."""
    out = {f"table1_mode{i + 1}_hz": (float(f), pct(f, t))
           for i, (f, t) in enumerate(zip(ev.frequencies_hz[:4], TARGET_HZ))}
    if ev.pk is not None and ev.target is not None:
        out["table2_speed"] = (ev.target.speed, pct(ev.target.speed, FLUTTER_SPEED))
        out["table2_hz"] = (ev.target.frequency_hz, pct(ev.target.frequency_hz, FLUTTER_HZ))
        out["table2_other_lowest"] = (min([c.speed for c in ev.others], default=math.inf), None)
    for j, k in enumerate(ev.switches or []):
        t = SWITCH_TARGETS[j][2]
        out[f"switch{j + 1}"] = (k, None if k is None else pct(k, t))
    for j, (K, u, f) in enumerate(ev.minima or []):
        _, _, u0, f0 = MINIMA[j]
        out[f"min{j + 1}_K"] = (K, None)
        out[f"min{j + 1}_speed"] = (u, pct(u, u0))
        out[f"min{j + 1}_hz"] = (f, pct(f, f0))
    if ev.minima is not None:
        for (lo, hi), d in zip(NO_FLUTTER_BANDS, ev.bands):
            inside = sorted((K, u) for K, (u, _) in ev.memo.items() if lo < u < hi)
            out[f"band_{lo:g}_{hi:g}"] = (float(d), [(round(K, 2), round(u, 2)) for K, u in inside])
    for j, (c, f0) in enumerate(zip(ev.lco or [], LCO_HZ)):
        out[f"lco{j + 1}_K"] = (None if c is None else c[0], None)
        out[f"lco{j + 1}_hz"] = (None, None) if c is None else (c[1], pct(c[1], f0))
    return out


def yaml_text(family, p) -> str:
    """The fitted parameters as the case file's structure keys."""
    v = family.full(p)
    cr = v["root_chord"]
    s = ("planform:\n"
         f"  root_chord: {cr:.4f}\n  tip_chord: {cr * v['taper_ratio']:.4f}\n"
         f"  semi_span: {v['semi_span']:.4f}\n  le_sweep_deg: {v['le_sweep_deg']:.3f}\n"
         "control_surface:\n"
         f"  span_start: {v['cs_start']:.4f}\n  span_end: {v['cs_start'] + v['cs_span']:.4f}\n"
         f"  chord_fraction: {v['chord_fraction']:.4f}\n")
    if "actuator_span" in family.names:
        s += f"  actuator_span: {v['actuator_span']:.4f}\n"
    if "cs_mass" in family.names and v["cs_mass"] > 0:
        m = mass_point(v)
        s += f"masses:\n  - {{x: {m['x']:.4f}, y: {m['y']:.4f}, mass: {m['mass']:.4f}}}\n"
    return s


def print_evaluation(ev, mesh, grid):
    """The frequencies, switches, flutter and Fig. 5 minima of ``ev``."""
    f = ev.frequencies_hz
    chars = mode_characters(ev.structure, ev.shapes[:, :4])
    print(f"hinge inertia of the control surface: {ev.structure.hinge_inertia:.6f} kg m^2")
    print(f"direct frequencies at K_theta = {K_THETA:g} N m/rad (mesh {mesh or 'of the case'}):")
    for i in range(4):
        print(f"  mode {i + 1}: {f[i]:8.3f} Hz  target {TARGET_HZ[i]:7.2f}  "
              f"error {100 * (f[i] / TARGET_HZ[i] - 1):+6.2f} %  {chars[i].label}")
    print(f"  modes 5, 6: {f[4]:.2f}, {f[5]:.2f} Hz (Table 1: 164.5, 212.3)")
    sw, _ = flap_switches(ev.basis)
    print("flap-mode index changes at K_theta =", ", ".join(f"{k:.1f}" for k in sw),
          "N m/rad (study: near 20 and 300)")
    if ev.pk is None:
        return
    print(f"p-k flutter at K_theta = {FLUTTER_K:g} N m/rad (tabulated GAF, aero grid "
          f"{grid or 'of the case'}), destabilizing crossings:")
    for c in ev.pk.crossings:
        if c.destabilizing:
            tag = "  <- Table 2 type" if c is ev.target else ""
            print(f"  {c.speed:8.2f} m/s  {c.frequency_hz:7.2f} Hz  k {c.reduced_frequency:.3f}  {c.mode}{tag}")
    if ev.target is not None:
        print(f"  Table 2: {FLUTTER_SPEED} m/s, {FLUTTER_HZ} Hz; errors "
              f"{100 * (ev.target.speed / FLUTTER_SPEED - 1):+.2f} %, "
              f"{100 * (ev.target.frequency_hz / FLUTTER_HZ - 1):+.2f} %")
    for (K, u, fz), (lo, hi, u0, f0) in zip(ev.minima or [], MINIMA):
        print(f"Fig. 5 minimum, K in [{lo:g}, {hi:g}]: {u:.2f} m/s, {fz:.2f} Hz at K = {K:.1f} "
              f"(study {u0:g} m/s, {f0:g} Hz; errors {pct(u, u0):+.1f} %, {pct(fz, f0):+.1f} %)")
    if ev.minima is not None:
        for (lo, hi), d in zip(NO_FLUTTER_BANDS, ev.bands):
            print(f"no-flutter band {lo:g}-{hi:g} m/s: depth {d:.4f}")
        print("flutter speed vs K (evaluated):", ", ".join(
            f"{K:.1f}: {u:.1f}" for K, (u, _) in sorted(ev.memo.items())))
    print_lco(ev)


def print_lco(ev):
    """The LCO proxies of ``ev`` against the study and the crossings they come from."""
    if ev.lco is None:
        return
    print(f"p-k zero-damping crossings in K_theta at {LCO_SPEED:g} m/s (LCO proxies):",
          ", ".join(f"K {K:.1f} {f:.2f} Hz {'restab' if r else 'destab'}"
                    for K, f, r, _ in ev.lco_crossings))
    for j, (c, f0) in enumerate(zip(ev.lco, LCO_HZ)):
        txt = "no crossing" if c is None else f"{c[1]:.2f} Hz at K = {c[0]:.1f} (error {pct(c[1], f0):+.1f} %)"
        print(f"LCO {j + 1} proxy: {txt} (study {f0:g} Hz)")


def report(problem, p, grid, sol, t0, args):
    """Print the fit's result; returns the Evaluation at ``p`` on ``grid``."""
    ev = problem.evaluate(p, grid, minima=problem.report_fig5, flutter=True, lco=True)
    if sol is not None:
        print(f"least_squares: {sol.message} ({sol.nfev} evaluations, {time.perf_counter() - t0:.1f} s)")
    print(f"fitted parameters ({problem.family.name} family):")
    for n, v in zip(problem.family.names, p):
        print(f"  {n:15s} {v:.5f}")
    print("case file (structure):")
    print("  " + yaml_text(problem.family, p).replace("\n", "\n  ").rstrip())
    print_evaluation(ev, problem.mesh, grid)
    if args.verify and args.targets == "tables":
        with tempfile.TemporaryDirectory() as tmp:
            fl, rfa = confirm_root_locus(problem.data, problem.family, p, tmp, grid)
        print(f"root locus after the RFA ({rfa['method']}, {rfa['n_lags']} lags, max normalized "
              f"error {100 * rfa['max_normalized_error']:.2f} %), case settings, K_theta = {FLUTTER_K:g}:")
        print(f"  flutter {fl['speed']} m/s, {fl['frequency_hz']} Hz, {fl.get('mode')}; "
              f"p-k {fl['crosscheck']['speed']} m/s, {fl['crosscheck']['frequency_hz']} Hz")
        for c in fl["crossings"]:
            print(f"  crossing {c['speed']:.2f} m/s {c['frequency_hz']:.2f} Hz {c['direction']} {c['mode']}")
    return ev


def grid_arg(values):
    """A grid given as three counts (four: with aero.richardson's refinement) or one
    name of :data:`GRIDS`."""
    if values is None:
        return None
    if len(values) == 1:
        return GRIDS[values[0]]
    return tuple(int(v) for v in values)


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", choices=("tables", "table1", "all"), default="tables",
                    help="tables: Table 1 frequencies and Table 2 flutter (default); "
                         "table1: Table 1 only; all: tables, switches and Fig. 5")
    ap.add_argument("--family", choices=tuple(FAMILIES), default=None,
                    help="fitted parameters (default: classic, with --targets all wide)")
    ap.add_argument("--case", default=str(DEFAULT_CASE), help="case file giving everything not fitted")
    ap.add_argument("--mesh", nargs=2, type=int, default=None, metavar=("CHORDWISE", "SPANWISE"),
                    help="FE mesh of the fit (default: the case's)")
    ap.add_argument("--grid", nargs="+", default=None, metavar="N",
                    help="aero box grid of the fit: NC NCS NS [REFINEMENT] or a name (case, r1, r2, "
                         "richardson); default the case's")
    ap.add_argument("--fine-grid", nargs="+", default=None, metavar="N",
                    help="fine aero grid of the space-mapping correction (NC NCS NS [REFINEMENT] or a "
                         "name; richardson: the case's grid with aero.richardson)")
    ap.add_argument("--rounds", type=int, default=3, help="space-mapping rounds at most (with --fine-grid)")
    ap.add_argument("--switch-targets", action="store_true",
                    help="also fit the flap-mode switch stiffnesses to 20 and 300 N m/rad")
    ap.add_argument("--switch-weight", type=float, default=SWITCH_WEIGHT, metavar="W",
                    help=f"weight of the switch residuals (default {SWITCH_WEIGHT:g}; 0 leaves them "
                         "out of the fit, e.g. with --targets all)")
    ap.add_argument("--lco-targets", action="store_true",
                    help=f"also fit the LCO proxies (p-k zero-damping crossings in K_theta at "
                         f"{LCO_SPEED:g} m/s) to the study's LCO 1 and LCO 2, "
                         f"{LCO_HZ[0]:g} and {LCO_HZ[1]:g} Hz")
    ap.add_argument("--no-fig5", action="store_true",
                    help="with --targets all: leave the Fig. 5 residuals out (still reported)")
    ap.add_argument("--no-flutter-weight", type=float, default=BAND_WEIGHT_FLUTTER, metavar="W",
                    help="weight of a flutter speed inside Fig. 5's no-flutter bands "
                         f"(default {BAND_WEIGHT_FLUTTER:g})")
    ap.add_argument("--report-fig5", action="store_true",
                    help="report the Fig. 5 minima also when they are not fitted")
    ap.add_argument("--start-table1", action="store_true",
                    help="start from the classic fixed start of the Table-1 fit instead of the case")
    ap.add_argument("--table1-band", type=float, default=None, metavar="LOGBAND",
                    help="add a steep penalty (weight 10) on Table-1 frequencies outside "
                         "|log(f / target)| <= LOGBAND (e.g. 0.025: Table 1 as a constraint)")
    ap.add_argument("--division", choices=("frozen", "library"), default=None,
                    help="the fit's FE mesh and aero grid: divisions per segment frozen at the "
                         "fit's start (default with --targets all) or the library's (default "
                         "otherwise); fine-grid evaluations and the report use the library's")
    ap.add_argument("--max-nfev", type=int, default=None, help="least_squares evaluations at most")
    ap.add_argument("--diff-step", type=float, default=None,
                    help="least_squares relative step (default 1e-3; 1e-2 with the Fig. 5 minima, "
                         "whose minimization in log K is resolved to MINIMUM_XATOL only)")
    ap.add_argument("--write-case", default=None, metavar="PATH",
                    help="write the case file with the fitted parameters and the reported aero grid "
                         "(the fine grid with --fine-grid)")
    ap.add_argument("--json", default=None, metavar="PATH",
                    help="write the parameters, the targets' values and errors and the "
                         "space-mapping history as JSON")
    ap.add_argument("--verbose", action="store_true", help="print every evaluation")
    ap.add_argument("--no-verify", dest="verify", action="store_false",
                    help="skip the root-locus confirmation through the pipeline")
    return ap.parse_args(argv)


def write_json(path, problem, p, ev, history, grid, seconds):
    """The fit's parameters, every target's value and error and the space-mapping
    history as JSON."""
    import json
    out = {"family": problem.family.name, "names": problem.family.names, "x": list(map(float, p)),
           "grid": grid, "seconds": seconds, "yaml": yaml_text(problem.family, p),
           "targets": summary(ev), "space_mapping": [
               {"round": j, "x": list(map(float, xj)), "fine_r2": float(r @ r), "seconds": s}
               for j, xj, r, s in history]}
    Path(path).write_text(json.dumps(out, indent=1, default=str))


def write_case(path, problem, p, grid):
    """The case file with the fitted parameters and the FE mesh and aero grid used."""
    import yaml
    d = case_data_with(problem.data, problem.family, p, problem.mesh, grid)
    Path(path).write_text(yaml.safe_dump(d, sort_keys=False))


def main(argv=None):
    args = parse_args(argv)
    data = load_case_data(args.case)
    family = Family(args.family or ("wide" if args.targets == "all" else "classic"))
    mesh = tuple(args.mesh) if args.mesh else None
    grid, fine = grid_arg(args.grid), grid_arg(args.fine_grid)
    start = (family.start_table1 if (args.start_table1 or args.targets == "table1")
             else parameters_of(data, family.names))
    start = np.clip(start, family.lower, family.upper)
    problem = Problem(data, family, start, mesh, args)
    t0 = time.perf_counter()
    history = []
    if fine is None:
        sol = fit(problem, start, grid, 0.0, args, t0)
        x, out_grid = sol.x, grid
    else:
        x, _, history, sol = space_mapping(problem, start, grid, fine, args.rounds, args, t0)
        out_grid = fine
    ev = report(problem, x, out_grid, sol, t0, args)
    if args.write_case:
        write_case(args.write_case, problem, x, out_grid)
    if args.json:
        write_json(args.json, problem, x, ev, history, out_grid, time.perf_counter() - t0)


if __name__ == "__main__":
    main()
