"""Custom LCO branch studies: a case file plus options -> branches (results JSON) and
bifurcation diagrams.

    python scripts/trace_branches.py CASE.yaml --out DIR [--harmonics H] [--method exact|aft]
        [--no-floquet] [--amplitude-max X] [--max-points N]
        [--parameter speed|stiffness|stiffness_ratio|freeplay --speed U --range LO HI]
        [--speeds START STOP STEP] [--stiffness K] [--freeplay DEG] [--stiffness-ratio A]

The model comes from DIR/model.npz when present (``lco run CASE --out DIR --only rfa``),
else from the typical-section chain for ``model: typical_section`` cases.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _parser() -> argparse.ArgumentParser:
    """The command line."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", help="case file (YAML)")
    ap.add_argument("--out", required=True,
                    help="run directory: model.npz is read from it when present; the branches "
                         "(JSON) and the bifurcation diagrams are written into it")
    ap.add_argument("--harmonics", type=int, default=None,
                    help="harmonic-balance harmonics H (default: the branches stage's default)")
    ap.add_argument("--method", choices=["exact", "aft"], default="exact",
                    help="nonlinear term of the balance: exact (piecewise-linear, default) or aft "
                         "(alternating frequency-time)")
    ap.add_argument("--no-floquet", action="store_true",
                    help="skip the exact periodic orbits and their Floquet multipliers (faster; "
                         "no stability)")
    ap.add_argument("--amplitude-max", type=float, default=None,
                    help="stop a branch at theta_peak / delta above this (default: the case's "
                         "branches.amplitude_max)")
    ap.add_argument("--max-points", type=int, default=None,
                    help="points at most in each direction of continuation (default: the case's "
                         "branches.max_points)")
    ap.add_argument("--parameter", default="speed", choices=["speed", "stiffness", "stiffness_ratio", "freeplay"],
                    help="continuation parameter (default speed; the others at fixed --speed)")
    ap.add_argument("--speed", type=float, default=None, help="fixed speed of a hinge-parameter continuation, m/s")
    ap.add_argument("--range", type=float, nargs=2, default=None,
                    help="parameter range (freeplay in degrees)")
    ap.add_argument("--speeds", type=float, nargs=3, default=None, metavar=("START", "STOP", "STEP"),
                    help="speed grid, m/s (default: the case's flight.speeds)")
    ap.add_argument("--stiffness", type=float, default=None, help="hinge stiffness K_theta, N m/rad")
    ap.add_argument("--freeplay", type=float, default=None, help="free-play delta, degrees")
    ap.add_argument("--stiffness-ratio", type=float, default=None, help="in-gap stiffness / K_theta")
    return ap


def _model(case, out, a):
    """DIR/model.npz, else the typical section's model; exits where a wing has none."""
    from lco_continuation.model import AeroelasticModel
    if (out / "model.npz").exists():
        return AeroelasticModel.from_npz(out / "model.npz")
    if case.model == "typical_section":
        from lco_continuation.api import typical_section_model
        return typical_section_model(case)
    sys.exit(f"{out / 'model.npz'} not found: run `lco run {a.case} --out {a.out} --only rfa` first")


def _invalid_speeds(out) -> tuple:
    """As the branches stage: branches end at the speed windows where the linear model is
    unstable and the tabulated aerodynamics is not (DIR/results.json's flutter validity,
    at the case's hinge stiffness)."""
    if not (out / "results.json").exists():
        return ()
    fl = json.loads((out / "results.json").read_text()).get("flutter") or {}
    invalid = tuple(tuple(w) for w in (fl.get("validity") or {}).get("invalid_speeds") or ())
    if invalid:
        print(f"branches end at the windows where the model is not valid {list(invalid)} m/s "
              "(flutter stage)")
    return invalid


def main(argv=None):
    a = _parser().parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from lco_continuation.cases import load_case
    from lco_continuation.hb.tracing import TraceOptions, trace_in_parameter
    from lco_continuation.hb.families import trace_branches
    from lco_continuation.plotting.branches import plot_amplitude
    from lco_continuation.hb import DEFAULT_HARMONICS
    from lco_continuation.store import RunDirectory

    case = load_case(a.case)
    out = RunDirectory(a.out)
    out.path.mkdir(parents=True, exist_ok=True)
    model = _model(case, out, a)
    hinge = case.hinge_law()
    changes = {k: v for k, v in (("stiffness", a.stiffness),
                                  ("freeplay", None if a.freeplay is None else math.radians(a.freeplay)),
                                  ("stiffness_ratio", a.stiffness_ratio)) if v is not None}
    if changes:
        hinge = hinge.with_parameters(**changes)
    speeds = case.flight.speeds.values() if a.speeds is None else \
        np.arange(a.speeds[0], a.speeds[1] + 1e-9 * abs(a.speeds[2]), a.speeds[2])
    invalid = _invalid_speeds(out)
    opts = TraceOptions(harmonics=a.harmonics or DEFAULT_HARMONICS, method=a.method,
                        floquet=not a.no_floquet,
                        amplitude_max=a.amplitude_max or case.branches.amplitude_max,
                        max_points=a.max_points or case.branches.max_points, invalid_speeds=invalid)
    brs, df = trace_branches(model, hinge, speeds, opts, log=print)
    if a.parameter != "speed":
        rng = a.range or {"freeplay": (0.1 * case.hinge.freeplay_deg, 2 * case.hinge.freeplay_deg),
                          "stiffness": (0.1 * case.hinge.stiffness, 2 * case.hinge.stiffness),
                          "stiffness_ratio": (0.0, 1.0)}[a.parameter]
        if a.parameter == "freeplay":
            rng = tuple(math.radians(x) for x in rng)
        U = a.speed or 0.5 * (speeds[0] + speeds[-1])
        brs = trace_in_parameter(model, hinge, brs, a.parameter, U, tuple(rng), opts, log=print)
        df = None
    out.write_json("trace_branches.json", {"case": case.name, "hinge": dict(hinge.parameters),
                                           "speeds": [float(speeds[0]), float(speeds[-1])],
                                           "branches": [b.section(i + 1) for i, b in enumerate(brs)]})
    for name, q in (("trace_amplitude.png", "amplitude"), ("trace_frequency.png", "frequency")):
        fig, ax = plt.subplots(figsize=(12.5, 6))
        plot_amplitude(brs, df, ax=ax, quantity=q, title=f"{case.name}: {hinge!r}")
        fig.tight_layout()
        out.savefig(name, fig)
    print(f"{len(brs)} branches -> {Path(a.out) / 'trace_branches.json'}")


if __name__ == "__main__":
    main()
