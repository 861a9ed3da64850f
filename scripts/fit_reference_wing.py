"""Fit the reference wing's planform to the study's Tables 1 and 2 (Bae, Inman & Lee 2004).

The study's planform is not dimensioned (docs/references.md). Material and
thickness are the study's (aluminium, E 72 GPa, rho 2800 kg/m^3, nu 0.33, 6 mm) and are
not fitted, nor are the mesh, the aerodynamic grid or the actuator fitting (taken from
the case file, ``--case``). Fitted: the planform DIMENSIONS only: root chord, taper
ratio, semi-span, leading-edge sweep, the control surface's inboard edge, span and chord
fraction.

Targets (default, ``--targets tables``):

- Table 1: the DIRECT FE frequencies at K_theta = 400 N m/rad, first four modes
  15.61 (first bending), 52.79 (first torsion), 64.33 (torsion-flapping),
  86.38 Hz (second bending); residuals log(f_i / target_i);
- Table 2: linear flutter at K_theta = 1000 N m/rad, M 0.7, air density 1.23 kg/m^3
  (non-matched), 196.9 m/s at 79.6 Hz (root locus, FM), the first torsion - second
  bending coalescence; residuals log(U_F / 196.9) and log(f_F / 79.6), weight 1 each.
  The flutter is computed by the p-k method (lco_continuation.flutter.pk_flutter) on the
  tabulated GAF of the case's aerodynamics (its method, grid, k table, Mach, symmetry,
  b_ref) over the case's fictitious-mass basis, so the fit does not depend on the
  rational approximation. The target crossing is the lowest destabilizing p-k crossing
  whose frequency lies within 35 % of 79.6 Hz; every other destabilizing crossing (the
  bending-torsion coalescence near 30 Hz, hump modes) must lie above 1.05 x 196.9 m/s:
  residual max(0, log(1.05 x 196.9 / U)) for the lowest of them, weight 1.

With ``--targets table1`` only Table 1 is fitted; with either target
``--switch-targets`` adds the stiffnesses where the flap-dominated mode changes
index (from the fictitious-mass basis, structure.sweep), 0.3 log(K_s / K_s,study) with
the study's 20 and 300 N m/rad (Fig. 4).

Residuals of both fits include a weak pull (1e-2 per parameter range) towards the fixed
start so that an under-determined problem has a unique, reproducible answer;
scipy.optimize.least_squares (trust-region reflective, bounds, fixed start: the
parameters in the case file, or ``--start-table1`` the classic start of the Table-1
fit). After the fit the root locus of the full pipeline (modes, aero, rfa, flutter
stages via lco_continuation.api.run) is run on the fitted case at K_theta = 1000 N m/rad
as confirmation (``--no-verify`` skips it). Usage::

    python scripts/fit_reference_wing.py [--targets tables|table1] [--switch-targets]
        [--case cases/bae2004_wing_freeplay.yaml] [--mesh CHORDWISE SPANWISE] [--no-verify]

prints the fitted planform as case-file YAML, the frequencies and the flutter.
"""
from __future__ import annotations

import argparse
import copy
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

from lco_continuation.aero import aic_table, grid_for_case  # noqa: E402
from lco_continuation.aero.gaf import gaf, motion_from_structure  # noqa: E402
from lco_continuation.cases import parse_case  # noqa: E402
from lco_continuation.cases.yaml_reader import read_yaml  # noqa: E402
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

NAMES = ("root_chord", "taper_ratio", "semi_span", "le_sweep_deg", "cs_start", "cs_span", "chord_fraction")
START_TABLE1 = np.array([0.70, 0.50, 0.60, 35.0, 0.30, 0.50, 0.25])
LOWER = np.array([0.30, 0.20, 0.30, 10.0, 0.05, 0.20, 0.15])
UPPER = np.array([1.20, 0.90, 1.20, 50.0, 0.40, 0.60, 0.40])


def load_case_data(path) -> dict:
    return read_yaml(Path(path).read_text(), str(path))


def parameters_of(data) -> np.ndarray:
    """The fitted parameters of a case mapping."""
    pf, cs = data["structure"]["planform"], data["structure"]["control_surface"]
    return np.array([pf["root_chord"], pf["tip_chord"] / pf["root_chord"], pf["semi_span"],
                     pf["le_sweep_deg"], cs["span_start"], cs["span_end"] - cs["span_start"],
                     cs["chord_fraction"]], float)


def case_with(data, p, mesh=None, hinge_stiffness=None, name=None):
    """A CaseSpec: the case mapping ``data`` with the planform parameters ``p``."""
    d = copy.deepcopy(data)
    cr, lam, b, sweep, e1, es, cf = (float(v) for v in p)
    d["structure"]["planform"].update(root_chord=cr, tip_chord=cr * lam, semi_span=b, le_sweep_deg=sweep)
    d["structure"]["control_surface"].update(span_start=e1, span_end=e1 + es, chord_fraction=cf)
    if mesh is not None:
        d["structure"]["mesh"] = {"chordwise": int(mesh[0]), "spanwise": int(mesh[1])}
    if hinge_stiffness is not None:
        d["hinge"]["stiffness"] = float(hinge_stiffness)
    if name is not None:
        d["name"] = name
    return parse_case(d)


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


class Evaluation:
    """Frequencies (Table 1) and p-k flutter (Table 2) of one planform."""

    def __init__(self, data, p, mesh=None, flutter=True, switches=False):
        case = case_with(data, p, mesh)
        s = build_structure(case.structure)
        self.structure = s
        self.frequencies_hz, self.shapes = direct_modes(s, K_THETA, 6)
        basis = fictitious_mass_modes(s, case.structure.n_modes, case.structure.fictitious_mass)
        self.basis = basis
        self.switches = ([bisect_switch(basis, lo, hi, rtol=1e-9) for lo, hi, _ in SWITCH_TARGETS]
                         if switches else None)
        self.pk = None
        if flutter:
            self.pk = pk_flutter(tabulated_model(case, s, basis), FLUTTER_K, PK_SPEEDS)
            self.target, self.others = split_crossings(self.pk.crossings)

    def residuals(self, p, start, flutter=True, switches=False, band=None):
        e = np.log(self.frequencies_hz[:4] / TARGET_HZ)
        r = [e]
        if band is not None:
            r.append(BAND_WEIGHT * np.maximum(0.0, np.abs(e) - band))
        if switches:
            ks = [k or hi * 3 for k, (lo, hi, _) in zip(self.switches, SWITCH_TARGETS)]
            r.append(SWITCH_WEIGHT * np.log(np.array(ks) / [t for _, _, t in SWITCH_TARGETS]))
        if flutter:
            t = self.target
            if t is None:   # no flutter of the type in range: count it at the range's end
                u, f = PK_SPEEDS[-1], FLUTTER_HZ
            else:
                u, f = t.speed, t.frequency_hz
            r.append(FLUTTER_WEIGHT * np.log([u / FLUTTER_SPEED, f / FLUTTER_HZ]))
            low = min([c.speed for c in self.others], default=np.inf)
            r.append([FLUTTER_WEIGHT * max(0.0, np.log(OTHER_MARGIN * FLUTTER_SPEED / low))])
        r.append(PULL * (p - start) / (UPPER - LOWER))
        return np.concatenate(r)


def confirm_root_locus(data, p, out):
    """Root locus of the full pipeline (modes, aero, rfa, flutter) at K_theta = 1000 N m/rad
    on the case's own settings; returns results.json's flutter and rfa sections."""
    from lco_continuation import api
    case = case_with(data, p, hinge_stiffness=FLUTTER_K, name="fit_reference_wing_k1000")
    run = api.run(case, out, only=["flutter"])
    return run.results["flutter"], run.results["rfa"]


def report(data, p, mesh, sol, t0, args):
    ev = Evaluation(data, p, mesh, flutter=True)
    f = ev.frequencies_hz
    chars = mode_characters(ev.structure, ev.shapes[:, :4])
    print(f"least_squares: {sol.message} ({sol.nfev} evaluations, {time.perf_counter() - t0:.1f} s)")
    print("fitted parameters:")
    for n, v in zip(NAMES, p):
        print(f"  {n:15s} {v:.5f}")
    print("planform (case file):")
    print(f"  root_chord: {p[0]:.4f}\n  tip_chord: {p[0] * p[1]:.4f}\n"
          f"  semi_span: {p[2]:.4f}\n  le_sweep_deg: {p[3]:.3f}")
    print("control_surface (case file):")
    print(f"  span_start: {p[4]:.4f}\n  span_end: {p[4] + p[5]:.4f}\n  chord_fraction: {p[6]:.4f}")
    print(f"hinge inertia of the control surface: {ev.structure.hinge_inertia:.6f} kg m^2")
    print(f"direct frequencies at K_theta = {K_THETA:g} N m/rad (mesh {mesh or 'of the case'}):")
    for i in range(4):
        print(f"  mode {i + 1}: {f[i]:8.3f} Hz  target {TARGET_HZ[i]:7.2f}  "
              f"error {100 * (f[i] / TARGET_HZ[i] - 1):+6.2f} %  {chars[i].label}")
    print(f"  modes 5, 6: {f[4]:.2f}, {f[5]:.2f} Hz (Table 1: 164.5, 212.3)")
    sw, _ = flap_switches(ev.basis)
    print("flap-mode index changes at K_theta =", ", ".join(f"{k:.1f}" for k in sw),
          "N m/rad (study: near 20 and 300)")
    print(f"p-k flutter at K_theta = {FLUTTER_K:g} N m/rad (tabulated GAF), destabilizing crossings:")
    for c in ev.pk.crossings:
        if c.destabilizing:
            tag = "  <- Table 2 type" if c is ev.target else ""
            print(f"  {c.speed:8.2f} m/s  {c.frequency_hz:7.2f} Hz  k {c.reduced_frequency:.3f}  {c.mode}{tag}")
    if ev.target is not None:
        print(f"  Table 2: {FLUTTER_SPEED} m/s, {FLUTTER_HZ} Hz; errors "
              f"{100 * (ev.target.speed / FLUTTER_SPEED - 1):+.2f} %, "
              f"{100 * (ev.target.frequency_hz / FLUTTER_HZ - 1):+.2f} %")
    if args.verify and args.targets == "tables":
        with tempfile.TemporaryDirectory() as tmp:
            fl, rfa = confirm_root_locus(data, p, tmp)
        print(f"root locus after the RFA ({rfa['method']}, {rfa['n_lags']} lags, max normalized "
              f"error {100 * rfa['max_error']:.2f} %), case settings, K_theta = {FLUTTER_K:g}:")
        print(f"  flutter {fl['speed']} m/s, {fl['frequency_hz']} Hz, {fl.get('mode')}; "
              f"p-k {fl['crosscheck']['speed']} m/s, {fl['crosscheck']['frequency_hz']} Hz")
        for c in fl["crossings"]:
            print(f"  crossing {c['speed']:.2f} m/s {c['frequency_hz']:.2f} Hz {c['direction']} {c['mode']}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", choices=("tables", "table1"), default="tables",
                    help="tables: Table 1 frequencies and Table 2 flutter (default); "
                         "table1: Table 1 only")
    ap.add_argument("--case", default=str(DEFAULT_CASE), help="case file giving everything not fitted")
    ap.add_argument("--mesh", nargs=2, type=int, default=None, metavar=("CHORDWISE", "SPANWISE"),
                    help="FE mesh of the fit (default: the case's)")
    ap.add_argument("--switch-targets", action="store_true",
                    help="also fit the flap-mode switch stiffnesses to 20 and 300 N m/rad")
    ap.add_argument("--start-table1", action="store_true",
                    help="start from the classic fixed start of the Table-1 fit instead of the case")
    ap.add_argument("--table1-band", type=float, default=None, metavar="LOGBAND",
                    help="add a steep penalty (weight 10) on Table-1 frequencies outside "
                         "|log(f / target)| <= LOGBAND (e.g. 0.025: Table 1 as a constraint)")
    ap.add_argument("--verbose", action="store_true", help="print every evaluation")
    ap.add_argument("--no-verify", dest="verify", action="store_false",
                    help="skip the root-locus confirmation through the pipeline")
    args = ap.parse_args(argv)
    data = load_case_data(args.case)
    mesh = tuple(args.mesh) if args.mesh else None
    start = START_TABLE1 if (args.start_table1 or args.targets == "table1") else parameters_of(data)
    start = np.clip(start, LOWER, UPPER)
    flutter = args.targets == "tables"

    def fun(p):
        ev = Evaluation(data, p, mesh, flutter=flutter, switches=args.switch_targets)
        r = ev.residuals(p, start, flutter=flutter, switches=args.switch_targets,
                         band=args.table1_band)
        if args.verbose:
            t = getattr(ev, "target", None)
            fl = f" U_F {t.speed:.1f} m/s {t.frequency_hz:.2f} Hz" if t is not None else ""
            print(f"  [{time.perf_counter() - t0:7.1f} s] p = {np.array2string(p, precision=4)} "
                  f"f = {np.array2string(ev.frequencies_hz[:4], precision=2)}{fl} "
                  f"|r|^2 = {r @ r:.5f}", flush=True)
        return r

    t0 = time.perf_counter()
    sol = least_squares(fun, start, bounds=(LOWER, UPPER), x_scale=UPPER - LOWER,
                        diff_step=1e-3, xtol=1e-8, ftol=1e-8)
    report(data, sol.x, mesh, sol, t0, args)


if __name__ == "__main__":
    main()
