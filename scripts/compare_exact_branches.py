"""Compare the exact branches alone (a run with ``branches: {method: exact}``) with the
exact orbits a harmonic-balance run reads at its points (the same case otherwise).

    python scripts/compare_exact_branches.py BALANCE_RUN EXACT_RUN [--tol 1e-3]

For every point of every balance branch that has an exact orbit (results.json
``branches``: ``speed``, ``theta_peak``, ``frequency_hz``, ``exact_orbit``), the distance
to the nearest exact-only branch in the plane (speed / U, theta_peak / theta) of that
point, over the polylines through each exact-only branch's points whose frequency lies
within 10 % of the point's. The curve's distance, not theta_peak's difference at the
same speed: beside a fold theta_peak at a given speed is ill-conditioned (a point
between the exact fold and the exact-only branch's nearest point has no segment that
brackets its speed). A balance point above every exact-only orbit's theta_peak at its
frequency (both trace to the case's amplitude limit, and the balance's last point lies
one step beyond it) is counted apart. Prints per balance branch the points within
``--tol``, the largest and median distance and the balance's own stated error
(``hb_theta_peak_error``: the acceptance is the exact-only curve within the balance's
error), and each exact-only branch's speeds and how it ended. Exit status 1 if a point lies farther than the
balance's error from every exact-only branch.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from lco_continuation.hb.exact_tracing import curve_distance


def _branches(run: Path, method: str) -> list:
    """The branches of ``run``'s results.json traced by ``method``."""
    try:
        branches = json.loads((run / "results.json").read_text())["branches"]
    except (OSError, KeyError, ValueError) as exc:
        raise SystemExit(f"{run}: no results.json with branches ({exc})") from None
    out = [b for b in branches if b.get("method") == method]
    if not out:
        raise SystemExit(f"{run}: no branch traced by {method!r}")
    return out


def _polyline(branch) -> np.ndarray:
    """(n, 3) speed, theta_peak, frequency of an exact-only branch's points."""
    return np.array([[p["speed"], p["theta_peak"], p["frequency_hz"]] for p in branch["points"]])


def _highest(lines, point) -> float:
    """The largest theta_peak of the exact-only points within 10 % of ``point``'s
    frequency (the exact-only branches end at the case's amplitude limit, the balance's
    last point one step beyond it)."""
    tops = [L[np.abs(L[:, 2] - point[2]) <= 0.1 * point[2], 1] for L in lines]
    return max((float(t.max()) for t in tops if t.size), default=np.inf)


def compare(balance: list, exact: list, tol: float) -> bool:
    """Print the comparison; True if every point lies within its branch's balance error."""
    lines = [_polyline(b) for b in exact]
    ok = True
    for b in balance:
        pts = np.array([[p["speed"], p["theta_peak"], p["frequency_hz"]] for p in b["points"]
                        if p.get("exact_orbit")])
        if not len(pts):
            continue
        top = np.array([_highest(lines, q) for q in pts])
        above = pts[:, 1] > top * (1 + tol)
        e = np.array([min(curve_distance(L, q, frequency_tol=0.1) for L in lines) for q in pts[~above]])
        err = b.get("hb_theta_peak_error")
        far = e > (err if err is not None else tol)
        ok &= not far.any()
        print(f"{b['family']} (H = {b.get('harmonics')}): {len(pts)} exact orbits, {int((e <= tol).sum())} within "
              f"{tol:g} of an exact-only branch; largest {e.max():.3g}, median {np.median(e):.2g}; "
              f"balance error {err if err is None else f'{err:.3g}'}"
              + (f"; farther than it at {', '.join(f'{s:.3f}' for s in pts[~above][far, 0])} m/s" if far.any() else "")
              + (f"; not compared: {int(above.sum())} above every exact-only orbit of its frequency (at "
                 + ", ".join(f"{q[0]:.3f} m/s, {q[1] / t - 1:.2%} above" for q, t in zip(pts[above], top[above]))
                 + ")" if above.any() else ""))
    for b, L in zip(exact, lines):
        print(f"exact only, {b['family']}: {len(L)} points, {L[:, 0].min():.3f}-{L[:, 0].max():.3f} m/s, "
              f"{b.get('status', '')}")
    return bool(ok)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n")[2],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("balance_run", type=Path, help="output directory of `lco run` on the case (harmonic balance)")
    ap.add_argument("exact_run", type=Path,
                    help="output directory of `lco run` on the case with branches: {method: exact}")
    ap.add_argument("--tol", type=float, default=1e-3,
                    help="distance counted as agreement in the summary (default 1e-3)")
    a = ap.parse_args(argv)
    return 0 if compare(_branches(a.balance_run, "harmonic_balance"), _branches(a.exact_run, "exact"), a.tol) else 1


if __name__ == "__main__":
    sys.exit(main())
