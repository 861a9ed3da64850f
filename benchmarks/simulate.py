"""Benchmark: the exact piecewise-linear flow against scipy's RK45 (rtol 1e-8, restarted
at the switches) on the same 100 free-play simulations, in one run; prints the wall
times, the speed ratio and how far the two agree (response label, frequency,
theta_peak).

    python benchmarks/simulate.py                       # Conner's typical section
    python benchmarks/simulate.py --run DIR --case cases/bae2004_wing_freeplay.yaml
                                                        # a wing: DIR/model.npz
    python benchmarks/simulate.py --map --run DIR --case ... --workers 2 \
        [--speeds 10 250 8] [--theta0 0.5 1 1.5 2 2.5 3 3.5 4 5 6]
                                                        # a whole map, timed

Single-threaded BLAS (OPENBLAS_NUM_THREADS=1) as in the CLI.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from lco_continuation.cases import load_case  # noqa: E402
from lco_continuation.model import AeroelasticModel, piecewise_system  # noqa: E402
from lco_continuation.simulate import ExactFlow, classify, response_map, simulate  # noqa: E402
from lco_continuation.stages.map_rows import dask_map  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _model(case, run):
    if run is not None:
        return AeroelasticModel.from_npz(Path(run) / "model.npz")
    if case.model == "typical_section":
        from lco_continuation.api import typical_section_model
        return typical_section_model(case)
    raise SystemExit("a wing needs --run DIR with model.npz (lco run CASE --out DIR --only rfa)")


def _grid(case, n):
    """n (speed, theta0/delta) pairs: the case's map grid (speeds x initial amplitudes),
    thinned or repeated evenly to n."""
    m = case.map
    speeds = m.speeds.values() if m else case.flight.speeds.values()
    th0 = list(m.theta0_over_delta) if m else [1.0, 2.0, 4.0]
    pairs = [(float(s), float(a)) for s in speeds for a in th0]
    idx = np.linspace(0, len(pairs) - 1, n).round().astype(int)
    return [pairs[i] for i in idx]


def bench_pairs(model, hinge, pairs, duration):
    delta = hinge.breakpoints[-1]
    rows = []
    t_ex = t_rk = 0.0
    for U, a in pairs:
        x0 = model.flap_initial_state(a * delta)
        system = piecewise_system(model, U, hinge)
        t0 = time.perf_counter()
        ex = simulate(model, U, hinge, x0, duration, keep_states=False, flow=ExactFlow(system))
        t1 = time.perf_counter()
        rk = simulate(model, U, hinge, x0, duration, method="RK45", rtol=1e-8, keep_states=False)
        t2 = time.perf_counter()
        t_ex += t1 - t0
        t_rk += t2 - t1
        ce, cr = classify(ex, system), classify(rk, system)
        rows.append((U, a, ce, cr, t1 - t0, t2 - t1, ex.switch_times.size,
                     np.abs(ex.theta[:rk.theta.size] - rk.theta[:ex.theta.size]).max() / delta))
    return rows, t_ex, t_rk


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", default=str(ROOT / "cases" / "conner1997_typical_section.yaml"))
    p.add_argument("--run", help="run directory with model.npz (else the typical section is built)")
    p.add_argument("-n", type=int, default=100, help="number of simulations")
    p.add_argument("--duration", type=float, help="s per simulation (default: the case's map duration)")
    p.add_argument("--map", action="store_true", help="time the case's whole map instead")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--speeds", type=float, nargs=3, metavar=("START", "STOP", "STEP"),
                   help="map speeds (default: the case's map)")
    p.add_argument("--theta0", type=float, nargs="+", help="map theta0/delta (default: the case's)")
    a = p.parse_args()
    case = load_case(a.case)
    model = _model(case, a.run)
    hinge = case.hinge_law()
    duration = a.duration or (case.map.duration if case.map else 1.0)
    print(f"case {case.name}: {model.n_states} states, free-play {case.hinge.freeplay_deg} deg, "
          f"{duration:g} s per response")
    if a.map:
        m = case.map
        speeds = (np.arange(a.speeds[0], a.speeds[1] + 1e-9 * a.speeds[2], a.speeds[2])
                  if a.speeds else m.speeds.values())
        th0 = list(a.theta0) if a.theta0 else list(m.theta0_over_delta)
        t0 = time.perf_counter()
        mapper = dask_map(lambda s, row: None, workers=a.workers) if a.workers else map
        res = response_map(model, hinge, speeds, th0, duration, map=mapper)
        wall = time.perf_counter() - t0
        print(f"map {len(speeds)} speeds x {len(th0)} initial amplitudes = {len(speeds) * len(th0)} "
              f"responses, workers {a.workers or 1}: {wall:.1f} s wall (incl. cluster start)")
        print("  speed  " + " ".join(f"{v:9g}" for v in th0))
        for s, row in zip(speeds, res.response):
            print(f"  {s:7.1f}  " + " ".join(f"{v:9s}" for v in row))
        counts = {k: sum(r.count(k) for r in res.response) for k in
                  ("decay", "lco", "periodic", "aperiodic", "divergent")}
        print("  counts:", counts)
        return
    pairs = _grid(case, a.n)
    rows, t_ex, t_rk = bench_pairs(model, hinge, pairs, duration)
    same = sum(r[2].response == r[3].response for r in rows)
    df = [abs(r[2].frequency_hz / r[3].frequency_hz - 1) for r in rows
          if r[2].frequency_hz and r[3].frequency_hz and r[2].response == r[3].response == "lco"]
    dp = [abs(r[2].theta_peak / r[3].theta_peak - 1) for r in rows
          if r[2].response == r[3].response and r[2].response == "lco"]
    print(f"{len(rows)} simulations, {sum(r[6] for r in rows)} switches in all")
    print(f"  exact flow : {t_ex:8.2f} s  ({1e3 * t_ex / len(rows):.1f} ms each)")
    print(f"  RK45 1e-8  : {t_rk:8.2f} s  ({1e3 * t_rk / len(rows):.1f} ms each)")
    print(f"  speed ratio RK45 / exact = {t_rk / t_ex:.1f}x")
    print(f"  same response label: {same}/{len(rows)}; LCO frequency max rel. diff "
          f"{max(df, default=0):.1e}; LCO theta_peak max rel. diff {max(dp, default=0):.1e}")
    print(f"  max |theta_exact - theta_RK45| over the record: "
          f"{max(r[7] for r in rows):.2e} delta (median {np.median([r[7] for r in rows]):.2e})")
    diff = [r for r in rows if r[2].response != r[3].response]
    for r in diff:
        print(f"    differs at U = {r[0]:g}, theta0/delta = {r[1]:g}: exact {r[2].response}, "
              f"RK45 {r[3].response}; the records differ by up to {r[7]:.2g} delta")


if __name__ == "__main__":
    main()
