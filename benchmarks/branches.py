"""Benchmark: one LCO branch of the reference wing traced by harmonic-balance
continuation with the exact periodic orbit and its Floquet multipliers at every point,
timed, against the same amplitude curve obtained by time-integration sweeps
(lco_continuation.simulate: each speed integrated until the LCO settles), in one run;
prints both times and their ratio, and how the two amplitude curves agree.

    python benchmarks/branches.py [--case cases/bae2004_wing_freeplay.yaml] [--run DIR]
        [--frequency 81] [--speed-max 300] [--points 200] [--sweep-speeds 25] [--harmonics H]

The model is DIR/model.npz (made by ``lco run CASE --out DIR --only rfa`` if missing).
The branch is the one seeded from the describing-function family whose frequency is
nearest ``--frequency`` Hz (81 Hz: the study's LCO 3), over the case's speeds extended
to ``--speed-max``; its step bound is reduced (in proportion to the points missing)
until it has at least ``--points`` points. H is the one at which this branch's balance is
within 1 % of the exact orbits in theta_peak (found first, untimed, as the branches stage
finds it: hb.families._converged_family), unless ``--harmonics`` is given. The timed
work is the last trace: continuation, exact orbit and multipliers at every point,
special points; the one-time import of the simulate package (scipy.signal) is done
before the timing.
The sweep integrates the exact piecewise-linear flow (lco_continuation.simulate, method "exact") at
``--sweep-speeds`` speeds spread over the branch's stable part, each from the previous
speed's final state (the first from the branch's orbit scaled by 1.2), in chunks of 20
periods until theta_peak over a chunk changes by less than 1e-4 (at most 2000
periods). ``--synthetic`` replaces the wing by a 24-state model of the typical section
with five added modes and four added lags (no other input needed).
Figures measured here: docs/performance/branches.md. Single-threaded BLAS.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def synthetic_model(section, coupling: float = 0.01, seed: int = 0):
    """The typical section with five added structural modes (25-200 Hz) and four added
    lag states, weakly coupled (random aerodynamic coupling of relative size
    ``coupling``): 8 modes + 8 lags = 24 states, the size of the reference wing."""
    from lco_continuation.model import AeroelasticModel
    rng = np.random.default_rng(seed)
    n0, m0 = section.n_modes, section.n_lags
    f = np.array([25.0, 40.0, 60.0, 100.0, 200.0])
    ne = f.size
    n, m = n0 + ne, m0 + 4
    mm = np.full(ne, 0.05)

    def emb(A, diag):
        out = np.zeros((n, n))
        out[:n0, :n0] = A
        out[n0:, n0:] = np.diag(diag)
        return out

    def aero(P, s):
        c = coupling * np.abs(P).max() * rng.standard_normal((n, n))
        c[:n0, :n0] = 0
        return emb(P, np.full(ne, s)) + c
    D = np.zeros((n, m))
    D[:n0, :m0] = section.D
    D[:, m0:] = coupling * rng.standard_normal((n, 4))
    E = np.zeros((m, n))
    E[:m0, :n0] = section.E
    E[m0:, :] = coupling * rng.standard_normal((4, n))
    h = np.zeros(n)
    h[:n0] = section.hinge_row
    h[n0:] = 0.05 * rng.standard_normal(ne)
    return AeroelasticModel(emb(section.GM, mm), emb(section.GC, 0.02 * mm * 2 * np.pi * f),
                            emb(section.GK0, mm * (2 * np.pi * f) ** 2), h,
                            aero(section.P1, -0.01), aero(section.P2, -0.05), aero(section.P3, -0.02),
                            D, E, np.concatenate([section.R, [-0.02, -0.1, -0.3, -1.0]]),
                            section.b_ref, section.density, section.mach, section.k, None,
                            name="synthetic_wing_size")


def load(args):
    from lco_continuation.cases import load_case
    from lco_continuation.model import AeroelasticModel
    if args.synthetic:
        from lco_continuation.api import typical_section_model
        case = load_case(ROOT / "cases" / "conner1997_typical_section.yaml")
        model = synthetic_model(typical_section_model(case))
        return case, model, np.arange(2.0, 26.01, 0.25)
    case = load_case(args.case)
    run = Path(args.run)
    if not (run / "model.npz").exists():
        from lco_continuation.api import run as run_case
        print(f"making {run / 'model.npz'} (lco run {args.case} --only rfa) ...")
        run_case(case, run, only=["rfa"])
    model = AeroelasticModel.from_npz(run / "model.npz")
    sp = case.flight.speeds
    stop = max(sp.stop, args.speed_max or sp.stop)
    return case, model, np.arange(sp.start, stop + 1e-9, sp.step)


def trace_one(model, hinge, speeds, fam, points, harmonics):
    """The branch seeded from ``fam``, its step bound reduced (in proportion to the
    points missing) until it has >= ``points`` points; returns (LCOBranch, wall s,
    cpu s, ds_max) of that last trace."""
    from lco_continuation.hb.tracing import TraceOptions, _to_lco, _Tracer
    ds_max = 0.25
    n = len(fam)
    for _ in range(16):
        opts = TraceOptions(harmonics=harmonics, ds_max=ds_max, ds=min(0.02, ds_max), max_points=20 * points)
        tr = _Tracer(model, hinge, opts, speeds)
        seed = None
        for j in np.argsort(np.abs(np.arange(n) - 0.5 * (n - 1))):
            seed = tr.seed(fam.amplitude[j], fam.omega[j], fam.speed[j]) or \
                tr.seed(fam.amplitude[j], fam.omega[j], fam.speed[j], hold_parameter=True)
            if seed is not None:
                break
        if seed is None:
            raise SystemExit("no harmonic-balance seed on the family")
        hb, u, p = seed
        t0, c0 = time.perf_counter(), time.process_time()
        br = tr.trace(hb, u, p)
        lco = _to_lco(tr, hb, br, 1, fam.mode)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if len(lco) >= points:
            return lco, wall, cpu, ds_max
        ds_max *= min(0.9, 0.97 * len(lco) / points)
    return lco, wall, cpu, ds_max


def sweep(model, hinge, lco, n_speeds):
    """Time-integration sweep over the stable part of the branch: (speeds, theta_peak,
    frequency, wall s, cpu s, periods integrated)."""
    from lco_continuation.model.piecewise import piecewise_system
    from lco_continuation.simulate import ExactFlow, classify, simulate
    st = np.array([s is True for s in lco.stable])
    if not st.any():
        return None
    idx = np.flatnonzero(st)
    # the longest run of consecutive stable points
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    run = max(runs, key=len)
    U = np.linspace(lco.speed[run].min(), lco.speed[run].max(), n_speeds)
    order = np.argsort(np.abs(lco.speed[run] - U[0]))
    x = lco.state0[run[order[0]]] * 1.2
    T = float(lco.period[run[order[0]]])
    peaks, freqs, periods = [], [], 0
    t0, c0 = time.perf_counter(), time.process_time()
    for u in U:
        flow = ExactFlow(piecewise_system(model, u, hinge))
        prev, res = None, None
        for _chunk in range(100):
            sim = simulate(model, u, hinge, x, 20 * T, keep_states=False, flow=flow,
                           fs=64.0 / T)
            periods += 20
            x = flow.propagate(x, 20 * T, states=False).x_end
            th = sim.theta[sim.t >= 15 * T]
            pk = float(np.max(np.abs(th)))
            if prev is not None and abs(pk - prev) <= 1e-4 * pk:
                res = classify(sim)
                break
            prev = pk
        peaks.append(pk)
        freqs.append(res.frequency_hz if res is not None and res.frequency_hz else np.nan)
        if res is not None and res.frequency_hz:
            T = 1.0 / res.frequency_hz
    return U, np.array(peaks), np.array(freqs), time.perf_counter() - t0, time.process_time() - c0, periods


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "bae2004_wing_freeplay.yaml"))
    ap.add_argument("--run", default="/tmp/lco_bench_wing")
    ap.add_argument("--frequency", type=float, default=81.0)
    ap.add_argument("--speed-max", type=float, default=300.0)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--sweep-speeds", type=int, default=25)
    ap.add_argument("--harmonics", type=int, default=None,
                    help="H (default: by convergence for the branch, as the branches stage)")
    ap.add_argument("--synthetic", action="store_true")
    a = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    from lco_continuation.nonlinear.describing import describing_function_branches
    import lco_continuation.simulate  # noqa: F401  (imported before the timing: a one-time cost of ~0.8 s, scipy.signal)
    case, model, speeds = load(a)
    hinge = case.hinge_law()
    d = hinge.freeplay
    print(f"model {model.name}: {model.n_modes} modes + {model.n_lags} lags = {model.n_states} states; "
          f"speeds {speeds[0]:g}-{speeds[-1]:g} m/s")
    t0 = time.perf_counter()
    df = describing_function_branches(model, hinge, speeds, amplitude_max=20.0)
    print(f"describing-function families: {len(df.families)} in {time.perf_counter() - t0:.2f} s (seeds; not timed below)")
    if a.synthetic:
        fam = max(df.families, key=len)
    else:
        fam = min(df.families, key=lambda f: abs(np.median(f.frequency_hz) - a.frequency))
    print(f"family {fam.id} ({fam.mode}), {fam.frequency_hz.min():.1f}-{fam.frequency_hz.max():.1f} Hz")
    if a.harmonics is None:
        # the H at which this branch's balance is within 1 % of the exact orbits (as the
        # branches stage chooses it; not timed)
        from lco_continuation.hb.tracing import TraceOptions
        from lco_continuation.hb.families import _converged_family
        t0 = time.perf_counter()
        conv = _converged_family(model, hinge, speeds, fam, [], TraceOptions(harmonics=None), lambda m: None)
        a.harmonics = conv.harmonics
        rec = "; ".join(", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items())
                        for r in conv.harmonic_convergence)
        print(f"harmonics by convergence: H = {a.harmonics} ({rec}; {time.perf_counter() - t0:.1f} s, not timed)")
    lco, wall, cpu, ds_max = trace_one(model, hinge, speeds, fam, a.points, a.harmonics)
    n = len(lco)
    n_exact = int(lco.has_exact_orbit.sum())
    nst = int(sum(s is True for s in lco.stable))
    nun = int(sum(s is False for s in lco.stable))
    print(f"\ncontinuation (H = {a.harmonics}, ds_max = {ds_max:g}): {n} points, speeds "
          f"{lco.speed.min():.2f}-{lco.speed.max():.2f} m/s, theta_peak/delta "
          f"{np.nanmin(lco.theta_peak) / d:.3f}-{np.nanmax(lco.theta_peak) / d:.3f}")
    print(f"  exact orbit + Floquet multipliers at {n_exact} of {n} points ({nst} stable, {nun} unstable); "
          f"{len(lco.special_points)} special points located; {lco.status[:100]}")
    print(f"  time: {wall:.3f} s wall, {cpu:.3f} s CPU = {1e3 * cpu / n:.2f} ms CPU per point")
    ok = lco.has_exact_orbit
    if ok.any():
        rel = np.abs(lco.hb_theta_peak[ok] - lco.theta_peak[ok]) / lco.theta_peak[ok]
        print(f"  harmonic balance (H = {a.harmonics}) theta_peak vs the exact orbit's: max {rel.max():.2%}, "
              f"median {np.median(rel):.2%}, {int((rel > 0.01).sum())} points beyond 1 %")
    sps = ", ".join(f"{sp['type']} {sp['speed']:.2f}" for sp in lco.special_points)
    print(f"  special points: {sps}")
    res = sweep(model, hinge, lco, a.sweep_speeds)
    if res is None:
        print("\nno stable part: no time-integration sweep to compare")
        return
    U, pk, fr, twall, tcpu, periods = res
    # the branch's amplitude at the sweep's speeds (stable points only)
    st = np.array([s is True for s in lco.stable])
    o = np.argsort(lco.speed[st])
    ref = np.interp(U, lco.speed[st][o], lco.theta_peak[st][o])
    err = np.abs(pk - ref) / ref
    print(f"\ntime-integration sweep: {U.size} speeds {U[0]:.2f}-{U[-1]:.2f} m/s, {periods} periods "
          f"integrated, {twall:.3f} s wall, {tcpu:.3f} s CPU = {1e3 * tcpu / U.size:.1f} ms CPU per speed")
    print(f"  theta_peak vs the branch: max relative difference {np.nanmax(err):.2e} "
          f"(median {np.nanmedian(err):.2e})")
    print(f"\nratio, time integration / continuation: {tcpu / cpu:.2f} for the runs above "
          f"({U.size} speeds vs {n} points); per point {tcpu / U.size / (cpu / n):.1f}")


if __name__ == "__main__":
    main()
