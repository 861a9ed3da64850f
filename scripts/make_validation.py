"""Regenerate docs/validation.md (and docs/validation.json): every published figure we
compare with, ours beside theirs, with the gap. One command:

    python scripts/make_validation.py [--runs DIR] [--quick]

It runs the case studies through the ordinary pipeline (``lco run`` stages, reused
from DIR when their inputs are unchanged) and a few library calls, then writes the
tables. Nothing in the document is typed by hand: every "ours" number is computed here.
``--quick`` skips the reference wing's nonlinear stages (branches, map).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from lco_continuation import api  # noqa: E402
from lco_continuation.cases import parse_case  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"


def _case(name, **edits):
    from lco_continuation.cases.yaml_reader import read_yaml
    path = CASES / f"{name}.yaml"
    data = read_yaml(path.read_text(), str(path))
    for path, value in edits.items():
        node = data
        *head, last = path.split("__")
        for p in head:
            node = node.setdefault(p, {})
        node[last] = value
    if edits:
        data["name"] = data["name"] + "_" + "_".join(f"{k.split('__')[-1]}{v}" for k, v in edits.items()
                                                      if not isinstance(v, (dict, list)))
    return parse_case(data, str(CASES / f"{name}.yaml"))


class Table:
    def __init__(self, title, source):
        self.title, self.source, self.rows = title, source, []

    def add(self, quantity, published, ours, unit="", note=""):
        gap = None
        if isinstance(published, (int, float)) and isinstance(ours, (int, float)) and published:
            gap = 100.0 * (ours - published) / abs(published)
        self.rows.append({"quantity": quantity, "published": published, "ours": ours,
                          "unit": unit, "gap_percent": gap, "note": note})

    def markdown(self):
        out = [f"### {self.title}", "", f"Source: {self.source}", "",
               "| quantity | published | ours | gap | note |", "|---|---|---|---|---|"]
        for r in self.rows:
            def f(v):
                if v is None:
                    return "none"
                if isinstance(v, float) and abs(v) < 1e-3:
                    return f"{v:.3g}"
                if isinstance(v, float):
                    return f"{v:.4g}"
                return str(v)
            # two significant digits: no more than the 4 of "ours" resolve
            gap = "" if r["gap_percent"] is None else f"{r['gap_percent']:+.2g} %"
            unit = f" {r['unit']}" if r["unit"] and r["ours"] is not None else ""
            out.append(f"| {r['quantity']} | {f(r['published'])}{unit} | {f(r['ours'])}{unit} | {gap} | {r['note']} |")
        return "\n".join(out) + "\n"


def run(case, runs: Path, only):
    return api.run(case, runs / case.name, only=only, quiet=True).results


# --------------------------------------------------------------------------- structure
def plates():
    from lco_continuation.cases.structure import WingStructure
    from lco_continuation.structure import build_structure, direct_modes
    t = Table("Square cantilever plate, nu = 0.3 (DKT, 16 x 16 cells)",
              "converged Ritz values (0.6 % below the upper bound on mode 1); Barton 1951 / Leissa 1969 upper bounds "
              "3.492, 8.525, 21.43, 27.33, 31.11 (benchmarks.md)")
    E, nu, rho, h, a = 70e9, 0.3, 2700.0, 0.01, 1.0
    D = E * h ** 3 / (12 * (1 - nu ** 2))
    spec = WingStructure.model_validate({
        "material": {"youngs_modulus": E, "density": rho, "poisson": nu}, "thickness": h,
        "planform": {"root_chord": a, "tip_chord": a, "semi_span": a},
        "mesh": {"chordwise": 16, "spanwise": 16}})
    f, _ = direct_modes(build_structure(spec), 0.0, 5)
    lam = 2 * np.pi * f * a ** 2 * math.sqrt(rho * h / D)
    for i, ref in enumerate((3.4710, 8.5064, 21.284, 27.199, 30.955)):
        t.add(f"lambda_{i + 1}", ref, float(lam[i]))
    t2 = Table("NAFEMS FV16 cantilevered thin square plate (16 x 16 cells)",
               "NAFEMS FV16 (benchmarks.md); references are beam-function upper bounds")
    spec = WingStructure.model_validate({
        "material": {"youngs_modulus": 200e9, "density": 8000.0, "poisson": 0.3},
        "thickness": 0.05, "planform": {"root_chord": 10.0, "tip_chord": 10.0, "semi_span": 10.0},
        "mesh": {"chordwise": 16, "spanwise": 16}})
    f, _ = direct_modes(build_structure(spec), 0.0, 6)
    for i, ref in enumerate((0.421, 1.029, 2.582, 3.306, 3.753, 6.555)):
        t2.add(f"f_{i + 1}", ref, float(f[i]), "Hz")
    return [t, t2]


def aero():
    from lco_continuation.aero import aic_table, wing_panels
    from lco_continuation.geometry import WingGeometry
    t = Table("Blair's 3 x 3 box benchmark (AR 2, M 0.5, k 1, uniform downwash)",
              "Blair 1992, WL-TR-92-3028 (benchmarks.md): original (non-incremental, parabolic, "
              "Laschka) doublet-lattice method")
    grid = wing_panels(WingGeometry(2.0, 2.0, 2.0), 3, 1, 3)
    for formulation, integration, label in (("original", "parabolic", "original, parabolic"),
                                            ("incremental", "quartic", "incremental, quartic (ours)")):
        tab = aic_table(grid.corners, 0.5, [1.0], 1.0, method="dlm", symmetry="symmetric",
                        integration=integration, formulation=formulation)
        CL = (tab.aic[0] @ (1j * np.ones(grid.n))) @ grid.areas / grid.areas.sum()
        t.add(f"|C_L|, {label}", 3.7901, float(abs(CL)),
              note="" if formulation == "original" else "differs by the steady part's discretization; docs/aero.md")
        t.add(f"phase, {label}", 131.347, float(np.angle(CL, deg=True)), "deg")
    return [t]


# --------------------------------------------------------------------------- NASTRAN decks
def nastran_decks(runs):
    """Three public NASTRAN decks (written out again, docs/nastran.md) against MSC
    Nastran's f06: normal modes and flutter (tests/verification/test_nastran_decks.py)."""
    from lco_continuation.cases.deck import imported_model
    from lco_continuation.structure import direct_modes
    out = []
    for name, title, source, modes, flutter in (
            ("nastran_swept_wing_15deg",
             "NASTRAN deck: 15-degree swept wing (MSC Nastran PT145, NASA TN D-1824 model D), M 0.45",
             "MSC Nastran 2020 run of test problem PT145 (pyNastran's models/aero/pt145.f06): "
             "real eigenvalues; KE-method flutter, zero damping interpolated linearly in g between "
             "k = 0.1429 and 0.1667 (6004 in/s); NASTRAN-95 run of the same model, demonstration "
             "problem D10-02-3A (nasa/NASTRAN-95, demoout/d10023a.out, page 25): PK flutter, zero "
             "damping interpolated linearly between 5980 and 6100 in/s; ours: p-k on the "
             "tabulated GAF, 3 modes",
             (39.96147, 236.4137, 250.4423, 701.4011, 703.4198, 1153.105),
             (0.0254 * 6004.2, 140.12)),
            ("nastran_two_mode_flutter",
             "NASTRAN deck: rigid wing on plunge and pitch springs (pyNastran 2_mode_flutter), M 0.5",
             "MSC Nastran 2005 r2 run of pyNastran's models/aero/2_mode_flutter (0012_flutter.f06): "
             "real eigenvalues; PKNL flutter, zero damping interpolated linearly between the "
             "matched points at 0.4042 and 0.4222 kg/m^3; ours: p-k at 0.4068 kg/m^3",
             (2.667090, 10.62820), (149.29, 6.22)),
            ("nastran_open_jet_plate",
             "NASTRAN deck: cantilevered flat plate in an open jet (ASML-OSU/plate_flutter), M 0.1",
             "MSC Nastran 2023.3 run of ASML-OSU/plate_flutter's Sol145e_pk_openjet_Nomodaldamp "
             "(Zhao, Prince & Kapania, AIAA 2025-0418; Sol145/sol145e_pk_openjet_nomodaldamp.f06): "
             "real eigenvalues (page 13); PK flutter of 10 modes, zero damping of point 2 "
             "interpolated linearly between 16.32 and 16.73 m/s (page 117); ours: p-k on the "
             "tabulated GAF, 10 modes",
             (4.345702, 17.07300, 27.12146, 56.37861, 76.38702, 100.1968, 111.0661, 138.7220,
              155.0437, 188.4396), (16.603, 11.324))):
        case = _case(name)
        _, structure, _ = imported_model(case)
        f, _ = direct_modes(structure, 0.0, len(modes))
        t = Table(title, source)
        for i, ref in enumerate(modes):
            t.add(f"f_{i + 1}", ref, float(f[i]), "Hz")
        r = run(case, runs, ["flutter"])["flutter"]
        pk = r["crosscheck"]
        note = {"nastran_two_mode_flutter":
                "a near-coalescence of two roots; the pitch mode's aerodynamic damping at low "
                "density is 27 % above NASTRAN's, not explained (docs/nastran.md)",
                "nastran_swept_wing_15deg":
                "KE interpolated between k = 0.143 and 0.167 (quadratic: 139.7 Hz)",
                "nastran_open_jet_plate":
                "at k = 0.32, beyond NASTRAN's MKAERO2 table (k <= 0.2) (docs/nastran.md)"}[name]
        t.add("flutter speed (p-k)", flutter[0], pk["speed"], "m/s")
        t.add("flutter frequency (p-k)", flutter[1], pk["frequency_hz"], "Hz", note)
        t.add("flutter speed (root locus, RFA)", flutter[0], r["speed"], "m/s")
        if name == "nastran_swept_wing_15deg":
            V95, f95 = 0.0254 * 6021.8, 139.70
            t.add("flutter speed (p-k) against NASTRAN-95's PK", V95, pk["speed"], "m/s")
            t.add("flutter frequency (p-k) against NASTRAN-95's PK", f95, pk["frequency_hz"], "Hz",
                  "PK velocities 120 in/s apart, k table 0.0001, 0.1, 0.2")
        if name == "nastran_open_jet_plate":
            div = [c for c in r["crossings"] if c["kind"] == "divergence"]
            t.add("divergence speed (root locus, RFA)", 21.942, div[0]["speed"], "m/s",
                  "NASTRAN: point 1's real root through zero between 21.65 and 22.06 m/s (page 115)")
        out.append(t)
    return out


# --------------------------------------------------------------------------- linear wing
def _label(char):
    return char.get("label", "") if isinstance(char, dict) else str(char)


TABLE1_DIRECT = (15.61, 52.79, 64.33, 86.38)
TABLE1_FM8 = (15.61, 52.80, 64.33, 86.39, 164.5, 212.4, 268.6)


def wing_linear(runs):
    tables = []
    r400 = run(_case("bae2004_wing_freeplay", hinge__stiffness=400.0), runs, ["modes"])
    m = r400["modes"]
    t = Table("Reference wing: natural frequencies at K_theta = 400 N m/rad (Table 1)",
              "Bae, Inman & Lee 2004, Table 1 (planform fitted to the first four direct values)")
    chars = m.get("mode_characters") or [None] * 8
    for i, ref in enumerate(TABLE1_DIRECT):
        t.add(f"direct mode {i + 1}", ref, m["direct_frequencies_hz"][i], "Hz",
              "fitted" + (f"; {_label(chars[i])}" if chars[i] else ""))
    for i in range(4, 7):
        t.add(f"direct mode {i + 1}", (164.5, 212.3, 266.4)[i - 4], m["direct_frequencies_hz"][i], "Hz",
              "not fitted")
    for i, ref in enumerate(TABLE1_FM8):
        t.add(f"FM (8 modes) mode {i + 1}", ref, m["frequencies_hz"][i], "Hz")
    sw = m.get("flap_mode_switches") or []
    for j, ref in enumerate((20.0, 300.0)):
        ours = sw[j]["stiffness"] if j < len(sw) and isinstance(sw[j], dict) else (sw[j] if j < len(sw) else None)
        t.add(f"flap mode changes index ({j + 1}->{j + 2})", ref, ours, "N m/rad", "Fig. 4: 'near'")
    tables.append(t)

    r1000 = run(_case("bae2004_wing_freeplay", hinge__stiffness=1000.0), runs, ["flutter"])
    f = r1000["flutter"]
    t = Table("Reference wing: linear flutter at K_theta = 1000 N m/rad, M 0.7 (Table 2)",
              "Bae, Inman & Lee 2004, Table 2 (root locus, FM: 196.9 m/s, 79.6 Hz; NASTRAN 201.1 m/s, 80.6 Hz)")
    t.add("flutter speed, root locus (RFA state space)", 196.9, f.get("speed"), "m/s", f.get("mode") or f.get("reason", ""))
    t.add("flutter frequency, root locus", 79.6, f.get("frequency_hz"), "Hz")
    cc = f.get("crosscheck") or {}
    t.add("flutter speed, p-k (tabulated GAF)", 197.1, cc.get("speed"), "m/s", "study: V-g (FM)")
    t.add("flutter frequency, p-k", 79.6, cc.get("frequency_hz"), "Hz")
    tables.append(t)

    r = run(_case("bae2004_wing_freeplay"), runs, ["flutter"])
    sweep = r["flutter"].get("hinge_sweep") or []
    t = Table("Reference wing: flutter speed against hinge stiffness (Fig. 5)",
              "Bae, Inman & Lee 2004, Fig. 5 narrative (values read from text: 'about')")
    for (lo, hi), (Uref, fref) in (((5.0, 60.0), (30.0, 20.0)), ((100.0, 800.0), (125.0, 60.0))):
        pts = [p for p in sweep if lo <= p["stiffness"] <= hi and p.get("speed") is not None]
        if pts:
            p = min(pts, key=lambda p: p["speed"])
            t.add(f"minimum flutter speed, K in [{lo:g}, {hi:g}]", Uref, p["speed"], "m/s",
                  f"at K = {p['stiffness']:.3g} N m/rad, {p.get('mode', '')}")
            t.add("its frequency", fref, p["frequency_hz"], "Hz")
        else:
            t.add(f"minimum flutter speed, K in [{lo:g}, {hi:g}]", Uref, None, "m/s", "no flutter in range")
    tables.append(t)
    return tables, r


# --------------------------------------------------------------------------- typical section
def section(runs):
    r = run(_case("conner1997_typical_section"), runs, ["branches"])
    t = Table("Typical section with flap free-play: linear (Conner et al. 1997)",
              "Conner, Tang, Dowell & Virgin 1997, J. Fluids Struct. 11 (benchmarks.md)")
    for name, ref, ours in zip(("plunge", "pitch", "flap"), (4.455, 9.218, 19.442),
                               r["modes"]["frequencies_hz"]):
        t.add(f"coupled in-vacuo frequency, {name}", ref, ours, "Hz",
              "benchmarks.md computes 4.444 / 9.209 / 19.430 from the same data")
    fl = r["flutter"]
    t.add("linear flutter speed", 23.9, fl["speed"], "m/s", "theory (experiment 20.6)")
    t.add("linear flutter frequency", 6.112, fl["frequency_hz"], "Hz", "theory (experiment 5.47)")
    Uf = fl["speed"]
    t2 = Table("Typical section: LCO regimes as fractions of the linear flutter speed",
               "Conner et al. 1997, theory (experiment in notes)")
    br = r["branches"] if isinstance(r["branches"], list) else []
    folds = [s["speed"] for b in br if b["method"] == "harmonic_balance" for s in b["special_points"] if s["type"] == "fold"]
    t2.add("LCO onset (lowest fold)", 0.18, min(folds) / Uf if folds else None, "", "experiment 0.23")
    # the low-frequency LCO's stable upper sheet ends at its fastest Neimark-Sacker point
    # (the exact orbits also show where it becomes stable, just above its fold); the
    # high-frequency LCO becomes stable at its slowest one
    hb = [b for b in br if b["method"] == "harmonic_balance"]

    def ns_of(b):
        return sorted(s["speed"] for s in b["special_points"] if s["type"] == "neimark_sacker")

    def median_hz(b):
        return float(np.median([p["frequency_hz"] for p in b["points"]]))
    with_ns = sorted((b for b in hb if ns_of(b)), key=median_hz)
    if with_ns:
        t2.add("end of the period-1 low-frequency LCO (first Neimark-Sacker)", 0.35, ns_of(with_ns[0])[-1] / Uf,
               "", "experiment 0.37")
    if len(with_ns) > 1:
        t2.add("high-frequency LCO becomes stable (second Neimark-Sacker)", 0.50, ns_of(with_ns[-1])[0] / Uf, "",
               "Conner: jump to the high-frequency LCO; experiment 0.55")
    return [t, t2]


# --------------------------------------------------------------------------- wing LCO
def families(branches):
    rows = []
    for b in branches if isinstance(branches, list) else []:
        if b["method"] != "harmonic_balance" or not b["points"]:
            continue
        pts = b["points"]
        f = np.array([p["frequency_hz"] for p in pts])
        U = np.array([p["speed"] for p in pts])
        stable = np.array([bool(p.get("stable")) for p in pts])
        st = U[stable]
        rows.append({"family": b["family"], "f": f, "U": U, "stable": stable, "f_lo": f.min(), "f_hi": f.max(),
                     "U_lo": U.min(), "U_hi": U.max(),
                     "stable_speeds": [float(st.min()), float(st.max())] if st.size else None,
                     "status": b["status"]})
    return rows


def at_speed(family, speed):
    """The orbits of a branch (:func:`families`) at ``speed``: every place where the
    branch, in its own order, passes through that speed (a folded branch passes more
    than once), as (frequency interpolated between the two points, stable) with
    "stable" that of the point nearer the speed."""
    U, f, st = family["U"], family["f"], family["stable"]
    out = []
    for i in range(U.size - 1):
        lo, hi = sorted((U[i], U[i + 1]))
        if lo <= speed <= hi and U[i] != U[i + 1] and not (i and U[i] == speed):
            w = (speed - U[i]) / (U[i + 1] - U[i])
            out.append((float(f[i] + w * (f[i + 1] - f[i])), bool(st[i] if w < 0.5 else st[i + 1])))
    return out


#: the study's LCO types: frequency band used to recognise ours, and its quoted point
STUDY_LCO = (("LCO 1 (bending-flapping)", 10.0, 25.0, 160.0, 20.0),
             ("LCO 2 (torsion-flapping hump mode)", 40.0, 70.0, 160.0, 60.9),
             ("LCO 3 (first torsion-second bending)", 70.0, 95.0, 210.0, 80.9))
PRESENT = {0.0: (True, True, True), 0.1: (False, True, True), 0.2: (False, False, True)}


def _describe(x):
    st = x["stable_speeds"]
    return (f"{x['f_lo']:.1f}-{x['f_hi']:.1f} Hz over {x['U_lo']:.0f}-{x['U_hi']:.0f} m/s; stable "
            + (f"{st[0]:.0f}-{st[1]:.0f} m/s" if st else "nowhere"))


def wing_lco(runs, quick):
    out = []
    if quick:
        return out
    for name, a in (("bae2004_wing_freeplay", 0.0), ("bae2004_wing_bilinear", 0.1),
                    ("bae2004_wing_bilinear_a02", 0.2)):
        r = run(_case(name), runs, ["branches"])
        t = Table(f"Reference wing LCO families, a = {a:g} (harmonic balance, H = branches default)",
                  "Bae, Inman & Lee 2004, Figs. 6-19 (seed-paper.md): free-play: LCO 1 ~20 Hz "
                  "(20.0 Hz at 160 m/s), LCO 2 ~60-61 Hz (60.9 Hz at 160 m/s), LCO 3 ~81 Hz "
                  "(80.9 Hz at 210 m/s); a = 0.1: LCO 1 absent; a = 0.2: LCO 1 and LCO 2 absent")
        fams = families(r.get("branches"))
        used = set()
        for (label, lo, hi, Uq, fq), present in zip(STUDY_LCO, PRESENT[a]):
            match = [x for x in fams if x["f_hi"] >= lo and x["f_lo"] <= hi]
            expect = "present" if present else "absent"
            if not match:
                t.add(f"{label}: {expect} in the study", expect, "not found", "",
                      "no harmonic-balance branch in this frequency band")
                continue
            for x in match:
                used.add(x["family"])
                at = at_speed(x, Uq)
                if at:
                    # the study's LCOs are the observed (stable) ones: a stable orbit there
                    # if the branch has one, the nearest the study's frequency among them
                    ours, _ = min([o for o in at if o[1]] or at, key=lambda fs: abs(fs[0] - fq))
                    where = f"at {Uq:g} m/s"
                    orbits = "; its orbits there: " + ", ".join(
                        f"{fz:.1f} Hz {'stable' if ok else 'unstable'}" for fz, ok in at)
                else:
                    ours, where, orbits = float(np.median(x["f"])), "median (quoted speed outside the branch)", ""
                t.add(f"{label}: {expect} in the study; frequency {where}", fq if present else expect,
                      ours, "Hz", f"branch '{x['family']}': {_describe(x)}{orbits}")
        for x in fams:
            if x["family"] not in used:
                t.add("other family (no counterpart named in the study)", None, float(np.median(x["f"])),
                      "Hz", f"branch '{x['family']}': {_describe(x)}")
        out.append(t)
    return out


#: the study's quoted time responses (Bae, Inman & Lee 2004; seed-paper.md, Figs. 6-19):
#: case, a, speed m/s, theta0/delta, the study's outcome, its frequency in Hz (None: none quoted)
STORY = (("bae2004_wing_freeplay", 0.0, 160.0, 1.0, "LCO 1 at 20.0 Hz", 20.0),
         ("bae2004_wing_freeplay", 0.0, 160.0, 3.2, "LCO 2 at 60.9 Hz", 60.9),
         ("bae2004_wing_freeplay", 0.0, 180.0, 1.5, "several-harmonic motion, components near 9, 20 "
          "and 60 Hz", None),
         ("bae2004_wing_freeplay", 0.0, 180.0, 2.0, "LCO 2 (theta0/delta >= 2.0)", None),
         ("bae2004_wing_freeplay", 0.0, 210.0, 1.6, "the unstable LCO decaying into LCO 3", None),
         ("bae2004_wing_freeplay", 0.0, 210.0, 2.4, "LCO 3 at 80.9 Hz", 80.9),
         ("bae2004_wing_bilinear", 0.1, 150.0, 1.0, "LCO 2, about 60 Hz (125-175 m/s, every "
          "initial amplitude)", 60.0),
         ("bae2004_wing_bilinear", 0.1, 150.0, 3.0, "LCO 2, about 60 Hz (125-175 m/s, every "
          "initial amplitude)", 60.0),
         ("bae2004_wing_bilinear", 0.1, 180.0, 2.0, "no LCO (175-185 m/s): a lightly damped decay", None),
         ("bae2004_wing_bilinear", 0.1, 200.0, 1.1, "below the LCO 3 threshold theta0/delta = 1.21", None),
         ("bae2004_wing_bilinear", 0.1, 200.0, 1.3, "above the threshold 1.21: LCO 3", None),
         ("bae2004_wing_bilinear", 0.1, 230.0, 0.5, "LCO 3 (every initial amplitude)", None),
         ("bae2004_wing_bilinear", 0.1, 230.0, 3.0, "LCO 3 (every initial amplitude)", None),
         ("bae2004_wing_bilinear_a02", 0.2, 160.0, 1.0, "LCO 1 and LCO 2 absent", None),
         ("bae2004_wing_bilinear_a02", 0.2, 160.0, 3.2, "LCO 1 and LCO 2 absent", None),
         ("bae2004_wing_bilinear_a02", 0.2, 210.0, 1.6, "the unstable LCO absent", None),
         ("bae2004_wing_bilinear_a02", 0.2, 210.0, 2.4, "LCO 3", None))


def _study_type(f_hz):
    """The study's LCO type whose frequency band holds ``f_hz`` (STUDY_LCO), or ''."""
    for label, lo, hi, _, _ in STUDY_LCO:
        if f_hz is not None and lo <= f_hz <= hi:
            return label.split(" (")[0]
    return ""


def _response_text(sim):
    """A time response as read from results.json: its class, frequencies and amplitude."""
    fs = [f for f in sim.get("frequencies_hz") or [] if f is not None]
    parts = [sim["response"]]
    if fs:
        parts.append("at " + ", ".join(f"{f:.1f}" for f in fs) + " Hz")
        kind = _study_type(fs[0])
        if kind and sim["response"] in ("lco", "periodic"):
            parts.append(f"({kind} band)")
    if sim.get("theta_peak_over_delta") is not None:
        parts.append(f"theta_peak {sim['theta_peak_over_delta']:.2f} delta")
    return " ".join(parts)


def wing_story(runs, quick):
    """The study's LCO story: the case files' time responses at its quoted points."""
    if quick:
        return []
    t = Table("Reference wing LCO story: time responses at the study's quoted points (exact flow)",
              "Bae, Inman & Lee 2004, Figs. 6-19 narrative (seed-paper.md); ours: the `simulate` "
              "entries of the three wing case files (2 s each, frequencies of the last half)")
    sims = {}
    for name in dict.fromkeys(x[0] for x in STORY):
        for sim in run(_case(name), runs, ["simulate"]).get("simulations") or []:
            sims[(name, sim["speed"], sim["theta0_over_delta"])] = sim
    for name, a, U, th0, text, f_study in STORY:
        sim = sims.get((name, U, th0))
        if sim is None:
            raise SystemExit(f"{name}: no simulate entry at {U:g} m/s, theta0/delta = {th0:g}")
        fs = sim.get("frequencies_hz") or []
        # a frequency beside the study's only for a sustained response of the same type
        same = f_study is not None and fs and fs[0] is not None and sim["response"] in ("lco", "periodic") \
            and _study_type(fs[0]) == _study_type(f_study)
        ours = float(fs[0]) if same else _response_text(sim)
        note = f"study: {text}" + (f"; ours: {_response_text(sim)}" if same else "")
        t.add(f"a = {a:g}, {U:g} m/s, theta0/delta = {th0:g}",
              f_study if same else text, ours, "Hz" if same else "", note)
    return [t]


def wing_map(runs, quick):
    if quick:
        return []
    r = run(_case("bae2004_wing_freeplay"), runs, ["map"])
    m = r["map"]
    speeds = np.asarray(m["speeds"])
    t = Table("Reference wing free-play response map (time integration, exact flow)",
              "Bae, Inman & Lee 2004, Fig. 7 narrative (seed-paper.md); ours: the case's map "
              f"({len(speeds)} speeds x {len(m['theta0_over_delta'])} initial flap angles, "
              f"{m.get('duration', '?')} s each); labels per speed band, families by frequency")
    bands = ((0.0, 125.0, "low speeds: LCO 1 regardless of initial condition, nearly constant amplitude"),
             (125.0, 175.0, "125-175 m/s: LCO type depends on the initial condition (LCO 1 or LCO 2)"),
             (175.0, 200.0, "175-200 m/s: multi-harmonic periodic motion; LCO 2 from theta0/delta >= 2"),
             (200.0, 250.1, "200-250 m/s: LCO 3 (and an unstable LCO)"))
    fam = m.get("family")
    for lo, hi, text in bands:
        cells = []
        for i, U in enumerate(speeds):
            if lo <= U < hi:
                for j, lab in enumerate(m["response"][i]):
                    f = m["frequency_hz"][i][j] if m.get("frequency_hz") else None
                    cells.append((lab, f, fam[i][j] if fam else None))
        counts = {}
        for lab, f, fa in cells:
            key = lab if lab != "lco" or f is None else f"lco {'~%.0f Hz' % (round(f / 5) * 5)}"
            counts[key] = counts.get(key, 0) + 1
        summary = ", ".join(f"{k}: {v}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]))
        inside = speeds[(speeds >= lo) & (speeds < hi)]
        span = f"{inside.min():g}-{inside.max():g} m/s" if inside.size else f"{lo:g}-{hi:g} m/s"
        t.add(f"{span} (map speeds)", text, summary or "no map points", "", "")
    return [t]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", default=str(ROOT / "runs" / "validation"),
                   help="run directories of the case studies, reused where their inputs are "
                        "unchanged (default: runs/validation)")
    p.add_argument("--quick", action="store_true",
                   help="skip the reference wing's nonlinear stages (branches, map)")
    p.add_argument("--docs", default=str(ROOT / "docs"), help="where validation.md/.json go")
    args = p.parse_args(argv)
    runs = Path(args.runs)
    tables = plates() + aero() + nastran_decks(runs)
    lin, _ = wing_linear(runs)
    tables += lin + section(runs) + wing_lco(runs, args.quick)
    tables += wing_story(runs, args.quick) + wing_map(runs, args.quick)
    head = ["# Validation: ours beside the published figures", "",
            "Generated by `python scripts/make_validation.py` from the code as it is; do not edit "
            "by hand. Gap = (ours - published) / published. Where the published figure is a "
            "description rather than a number, the note says so. Disagreements are discussed in "
            "docs/structure.md, docs/aero.md, docs/linear.md, docs/nonlinear.md and "
            "docs/time_domain.md.", ""]
    text = "\n".join(head) + "\n".join(t.markdown() for t in tables)
    docs = Path(args.docs)
    docs.mkdir(parents=True, exist_ok=True)
    (docs / "validation.md").write_text(text)
    (docs / "validation.json").write_text(json.dumps(
        [{"title": t.title, "source": t.source, "rows": t.rows} for t in tables], indent=1) + "\n")
    print(f"wrote {docs / 'validation.md'} ({sum(len(t.rows) for t in tables)} comparisons)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
