"""Check the Floquet stability of every harmonic-balance branch of a run by direct time
integration.

    python scripts/verify_stability.py RUN_DIR [--case CASE.yaml] [--points 8]
                                       [--eps 1e-4] [--reference] [--out FILE]

For each branch point that has an orbit state (results.json ``branches``: ``state0``,
``period``, ``stable``, ``max_floquet_modulus``) the orbit is perturbed by a small,
fixed (not random) vector of relative size ``eps`` (each state scaled by its r.m.s.
over the orbit, at least 1 % of the largest in its group) and integrated with the exact flow for K periods. At every period the
deviation from the orbit state is taken onto the Poincare section through the orbit
state normal to the flow (removing the phase shift, the trivial multiplier 1), and the
growth per period of what is left,
rho = exp(slope of ln|deviation| over the second half of the periods), is the time
domain's estimate of the largest non-trivial Floquet modulus: rho < 1 stable, > 1
unstable. K is chosen so that the predicted growth or decay spans 10^3 (20 to 400
periods); integration stops early once the deviation leaves the linear range (hinge
angle off the orbit's by more than 1 % of its amplitude, or a period with another
number of switches than the orbit's: near grazing a small perturbation can add or
remove a crossing; if that happens within 24 periods the perturbation is made 100x and
1e4x smaller, down to 100x the closure error),
and the fit ends where the deviation reaches 100 x the orbit's closure error (a state
off the orbit by that much converges to the orbit, not to itself).
Points with |mu - 1| < 5e-3 are reported as marginal (such growth or decay, or an
eigenvector nearly along the flow near a fold, is not resolved in a few hundred
periods).
``--reference`` also integrates one period with scipy's DOP853 (rtol 1e-11, steps of
at most T/2000 so that grazing excursions are not stepped over) from the orbit state
and reports the closure error |x(T) - x0| (an independent check that the state is on
a periodic orbit).

The report (RUN_DIR/stability_check.json or --out) lists every point checked; the
exit status is 0 if time integration agrees with every decided Floquet verdict, else 1.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from lco_continuation.cases import load_case  # noqa: E402
from lco_continuation.model import AeroelasticModel, piecewise_system  # noqa: E402
from lco_continuation.nonlinear import FreeplayBilinear  # noqa: E402
from lco_continuation.simulate import ExactFlow, integrate_events  # noqa: E402
from lco_continuation.store import RunDirectory  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MARGINAL = 5e-3
LINEAR_LIMIT = 1e-2


def _hinge(case, point, parameter):
    h = case.hinge
    K, d, a = h.stiffness, case.freeplay_rad, h.stiffness_ratio
    if parameter == "stiffness":
        K = point["stiffness"]
    elif parameter == "stiffness_ratio":
        a = point["stiffness_ratio"]
    elif parameter == "freeplay":
        d = point["freeplay"]
    return FreeplayBilinear(K, d, a)


def _direction(n):
    """A fixed generic direction (unit norm), the same on every run."""
    v = np.cos(1.0 + np.arange(n) * 2.399963229728653)      # golden-angle steps
    return v / np.linalg.norm(v)


def _growth(flow, system, x0, T, K, sigma, tangent, theta_amp, closure, eps, n_switch):
    """(growth per period, periods used) of a perturbation of relative size eps."""
    xp = x0 + eps * sigma * _direction(x0.size)
    res = flow.propagate(xp, K * T, t_eval=T * np.arange(K + 1))
    # the linear range ends where a period has not the orbit's number of switches (a
    # crossing of a breakpoint gained or lost: near grazing, small perturbations do it)
    per = np.histogram(res.switch_times, bins=T * np.arange(K + 1))[0]
    bad = np.flatnonzero(per != n_switch)
    e = (res.x - x0) / sigma
    # onto the Poincare section through x0 normal to the flow (first order: along the
    # local flow direction), which removes the phase shift (trivial multiplier 1)
    fk = np.array([system.rhs(xk) for xk in res.x]) / sigma
    e += ((-(e @ tangent)) / (fk @ tangent))[:, None] * fk
    dev = np.linalg.norm(e, axis=1)
    dtheta = np.abs(res.x @ system.C - float(system.C @ x0))
    # linear range: the hinge angle (which sets the switching times) within 1 % of the
    # orbit's amplitude
    over = np.flatnonzero((dtheta > LINEAR_LIMIT * theta_amp) | (dev > 1.0))
    k_end = min(int(over[0]) if over.size else K, int(bad[0]) if bad.size else K)
    # a state off the orbit by the closure error leaves a floor: fit above it
    above = np.flatnonzero(dev[: k_end + 1] > 100 * closure)
    k_end = max(int(above[-1]) if above.size else k_end, 4)
    ks = np.arange(k_end // 2, k_end + 1)
    slope = np.polyfit(ks, np.log(np.maximum(dev[ks], 1e-300)), 1)[0]
    return float(np.exp(slope)), int(k_end)


def check_point(model, hinge, point, eps=1e-4, reference=False):
    """The time-domain verdict for one branch point (a results.json branch point with
    ``speed``, ``state0``, ``period``, ``stable``, ``max_floquet_modulus``); ``eps`` is
    the relative size of the perturbation (100x and 1e4x smaller when it leaves the linear
    range within 24 periods)."""
    U = point["speed"]
    x0 = np.asarray(point["state0"], float)
    T = float(point["period"])
    system = piecewise_system(model, U, hinge)
    flow = ExactFlow(system)
    orbit = flow.propagate(x0, T, t_eval=np.linspace(0.0, T, 257))
    sigma = np.sqrt(np.mean(orbit.x ** 2, axis=0))
    # scale of each state: its r.m.s. over the orbit, at least 1 % of the largest of its
    # group (modal velocities, modal displacements, lag states): a state that hardly
    # moves on the orbit must not dominate the norm
    n = model.n_modes
    for g in (slice(0, n), slice(n, 2 * n), slice(2 * n, x0.size)):
        if sigma[g].size:
            sigma[g] = np.maximum(sigma[g], 1e-2 * sigma[g].max())
    sigma = np.where(sigma > 0, sigma, 1.0)
    theta_amp = float(np.abs(orbit.theta).max())
    closure_exact = float(np.linalg.norm((orbit.x_end - x0) / sigma) / np.sqrt(x0.size))
    tangent = system.rhs(x0) / sigma
    tangent /= np.linalg.norm(tangent)
    mu = point.get("max_floquet_modulus")
    if mu:
        K = int(np.clip(math.ceil(3 * math.log(10) / max(abs(math.log(mu)), 1e-12)), 20, 400))
    else:
        K = 100
    # a perturbation of relative size eps; if it leaves the linear range within 24
    # periods (fast growth, or a large non-normal transient), again 100x smaller
    for trial in (eps, eps * 1e-2, eps * 1e-4):
        rho, k_end = _growth(flow, system, x0, T, K, sigma, tangent, theta_amp,
                             closure_exact, trial, orbit.switch_times.size)
        if k_end >= min(K, 24) or trial * 1e-2 < 100 * closure_exact:
            break
    out = {"speed": U, "period": T, "theta_peak": point.get("theta_peak"),
           "floquet_stable": point.get("stable"), "max_floquet_modulus": mu,
           "time_domain_modulus": rho, "periods": int(k_end),
           "closure_exact": closure_exact}
    if reference:
        # steps bounded to T/2000 so that grazing excursions are not stepped over
        ref = integrate_events(system, x0, T, method="DOP853", rtol=1e-11,
                               atol=1e-15 * np.abs(x0).max(), max_step=T / 2000)
        out["closure_dop853"] = float(np.linalg.norm((ref.x_end - x0) / sigma) / np.sqrt(x0.size))
    if mu is not None and abs(mu - 1) < MARGINAL:
        out["verdict"] = "marginal"
    elif point.get("stable") is None:
        out["verdict"] = "no Floquet result"
    else:
        out["verdict"] = "agree" if (rho < 1) == bool(point["stable"]) else "disagree"
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", help="run directory with results.json (branches) and model.npz")
    p.add_argument("--case", help="case file (default: cases/<case name>.yaml)")
    p.add_argument("--points", type=int, default=8, help="points per branch, evenly spaced")
    p.add_argument("--eps", type=float, default=1e-4,
                   help="relative size of the fixed perturbation of each orbit state (default 1e-4)")
    p.add_argument("--reference", action="store_true", help="also check closure with DOP853")
    p.add_argument("--out", help="report file (default RUN/stability_check.json)")
    a = p.parse_args(argv)
    run = RunDirectory(a.run)
    results = run.read_json("results.json", default={}) or {}
    branches = results.get("branches")
    if not isinstance(branches, list):
        print(f"{a.run}: no branches section in results.json (run the branches stage)")
        return 1
    case = load_case(a.case or ROOT / "cases" / f"{results.get('case')}.yaml")
    model = AeroelasticModel.from_npz(run / "model.npz")
    report = {"run": str(a.run), "case": case.name, "eps": a.eps, "branches": []}
    bad = 0
    for br in branches:
        pts = [q for q in br.get("points", []) if q.get("state0") and q.get("period")]
        entry = {"id": br.get("id"), "family": br.get("family"), "method": br.get("method"),
                 "points_with_orbit": len(pts), "checked": []}
        if not pts:
            entry["note"] = ("no orbit states (describing-function branch)"
                             if br.get("method") == "describing_function" else "no orbit states")
            report["branches"].append(entry)
            continue
        idx = np.unique(np.linspace(0, len(pts) - 1, min(a.points, len(pts))).round().astype(int))
        for i in idx:
            r = check_point(model, _hinge(case, pts[i], br.get("parameter", "speed")), pts[i],
                            eps=a.eps, reference=a.reference)
            r["index"] = int(i)
            entry["checked"].append(r)
            bad += r["verdict"] == "disagree"
        v = [r["verdict"] for r in entry["checked"]]
        entry["summary"] = {k: v.count(k) for k in ("agree", "disagree", "marginal", "no Floquet result")}
        report["branches"].append(entry)
        print(f"branch {br.get('id')} ({br.get('family')}): {len(v)} points: "
              + ", ".join(f"{k} {n}" for k, n in entry["summary"].items() if n))
        for r in entry["checked"]:
            flag = {"agree": " ", "disagree": "!", "marginal": "~"}.get(r["verdict"], "?")
            line = (f"  {flag} U = {r['speed']:8.3f} m/s  Floquet |mu| = "
                    f"{r['max_floquet_modulus'] if r['max_floquet_modulus'] is not None else float('nan'):.4f} "
                    f"({ {True: 'stable', False: 'unstable'}.get(r['floquet_stable'], 'unknown') })  time domain rho = "
                    f"{r['time_domain_modulus']:.4f} over {r['periods']} periods  closure "
                    f"{r['closure_exact']:.1e}")
            if "closure_dop853" in r:
                line += f" (DOP853 {r['closure_dop853']:.1e})"
            print(line)
    report["disagreements"] = bad
    out = Path(a.out) if a.out else run / "stability_check.json"
    RunDirectory(out.parent).write_json(out.name, report)
    print(f"{'all decided verdicts agree' if bad == 0 else f'{bad} disagreements'}; report: {out}")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
