"""One LCO branch of the aeroelastic model: a describing-function seed -> harmonic
balance continued by pseudo-arclength -> exact periodic orbit and Floquet multipliers at
every point -> special points (fold, grazing, Neimark-Sacker, period doubling, branch
point); and branches in a hinge parameter seeded from those in speed. Which families
make the model's branches, and with how many harmonics: hb/families.py.

Continuation knows only the harmonic-balance residual (problem.py). Each family's
branch of exact periodic orbits is a continuation of its own (periodic/branch.py,
seeded and read by hb/exact.py): every balance point reads its exact orbit and Floquet
multipliers from it, and the stability changes, folds and grazing points of the exact
orbits are located there.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..continuation import ContinuationOptions, End, Event, continuation_both_ways
from ..continuation.algorithm import correct
from .exact import ExactFamily, exact_family, exact_options, exact_points, exact_specials, speeds_of
from . import fourier
from .problem import DEFAULT_HARMONICS, SPEED, HarmonicBalance


@dataclass(frozen=True)
class TraceOptions:
    """Settings of :func:`.families.trace_branches`: ``harmonics`` H (None: by convergence,
    per family), moment coefficients
    ``method`` ("exact" or "aft"), ``floquet`` (exact orbit and multipliers at every
    point), ``amplitude_max`` (theta_peak / delta at which a branch ends), ``max_points``
    per branch, the continuation step bounds (scaled units: amplitudes in delta, the
    parameter in tenths of its range),
    ``event_tol`` (special points located to this fraction of a step),
    ``invalid_speeds``: speed windows (m/s) where the model is not valid: its linear part
    is unstable where the tabulated aerodynamics is not (the flutter stage's validity
    check, ``flutter.validity.invalid_speeds``): a branch in speed ends on entering one,
    with that reason, and no seed is taken inside one."""

    harmonics: Optional[int] = DEFAULT_HARMONICS
    method: str = "exact"
    floquet: bool = True
    amplitude_max: float = 20.0
    max_points: int = 400
    ds: float = 0.02
    ds_min: float = 1e-7
    ds_max: float = 0.25
    seeds_per_family: int = 8
    event_tol: float = 3e-3
    invalid_speeds: Tuple[Tuple[float, float], ...] = ()

    def invalid_window(self, speed: float):
        """The window of ``invalid_speeds`` that holds ``speed`` (None if none)."""
        for lo, hi in self.invalid_speeds:
            if lo <= speed <= hi:
                return (float(lo), float(hi))
        return None


class LCOEnd(enum.Enum):
    """Why the harmonic-balance continuation ended a branch at one of its ends (its
    own stop rule; the generic ends are :class:`~lco_continuation.continuation.End`)."""

    AMPLITUDE_LIMIT = "amplitude_limit"
    GRAZING = "grazing"
    INVALID_SPEED_WINDOW = "invalid_speed_window"
    TABULATED_K_EXCEEDED = "tabulated_k_exceeded"
    CLOSED_LOOP = "closed_loop"             # an isola: the branch returned to its seed


@dataclass(frozen=True, eq=False)
class LCOBranch:
    """One LCO branch: arrays per point (``speed`` m/s, ``parameter`` value of the
    continuation parameter, ``frequency_hz``, ``period`` s, ``theta_peak`` rad (exact
    orbit where one was found, else harmonic balance), ``hb_theta_peak``
    (the balance's),
    ``theta1`` rad, ``stable`` (object array: True/False/None), ``max_floquet_modulus``
    (NaN where unknown), ``state0`` (npts, N), ``has_exact_orbit`` (bool per point)), the
    ``special_points`` (dicts), ``status``/``reason``, the seed's describing-function
    ``family`` label, the continuation :class:`~lco_continuation.continuation.Branch`
    and ``continuation_index``, the indices of its points kept here (an end point whose
    orbit no longer reaches a gap edge is left out), where H was found by convergence
    the ``harmonic_convergence`` record, and ``exact_reason`` (per point: why no exact
    orbit was found, "" where one was)."""

    id: int
    family: str
    method: str
    harmonics: Optional[int]
    parameter: str
    completed: bool
    reason: str
    speed: np.ndarray
    parameter_value: np.ndarray
    frequency_hz: np.ndarray
    period: np.ndarray
    theta_peak: np.ndarray
    hb_theta_peak: np.ndarray
    theta1: np.ndarray
    stable: np.ndarray
    max_floquet_modulus: np.ndarray
    state0: Optional[np.ndarray]
    has_exact_orbit: np.ndarray
    special_points: Tuple[dict, ...]
    freeplay: float
    continuation: object = field(default=None, repr=False)
    continuation_index: Optional[np.ndarray] = field(default=None, repr=False)
    harmonic_convergence: Tuple[dict, ...] = ()
    exact_reason: Optional[np.ndarray] = field(default=None, repr=False)
    exact: object = field(default=None, repr=False)
    stop_ends: Tuple["LCOEnd", ...] = ()

    def __len__(self):
        return self.speed.size

    @property
    def status(self) -> str:
        return "completed" if self.completed else f"stopped: {self.reason}"

    @property
    def ends(self) -> Tuple[LCOEnd, ...]:
        """The :class:`LCOEnd` of each end the balance's stop rule ended (method "exact":
        ``stop_ends``, the exact branch's)."""
        if self.continuation is None:
            return tuple(self.stop_ends)
        kinds = tuple(k for k in getattr(self.continuation, "stop_kinds", ()) if isinstance(k, LCOEnd))
        closed = getattr(self.continuation, "end", None) is End.CLOSED_LOOP
        return kinds + ((LCOEnd.CLOSED_LOOP,) if closed else ())

    @property
    def entered_invalid_window(self) -> bool:
        """An end of the branch is the edge of a speed window where the model is not valid."""
        return LCOEnd.INVALID_SPEED_WINDOW in self.ends

    def section(self, branch_id=None) -> dict:
        """The results.json entry of this branch (docs/contract.md)."""
        pts = []
        for i in range(len(self)):
            st = self.stable[i]
            mm = self.max_floquet_modulus[i]
            pt = {"speed": float(self.speed[i]), "frequency_hz": float(self.frequency_hz[i]),
                  "period": float(self.period[i]), "theta_peak": float(self.theta_peak[i]),
                  "theta1": float(self.theta1[i]),
                  "stable": None if st is None else bool(st),
                  "max_floquet_modulus": None if not np.isfinite(mm) else float(mm),
                  # the point's speed, period, theta_peak and state0 are an exact periodic
                  # orbit's (else the harmonic balance's, and stability is not determined)
                  "exact_orbit": bool(self.has_exact_orbit[i])}
            if self.exact_reason is not None and self.exact_reason[i]:
                key = "exact_orbit_note" if self.has_exact_orbit[i] else "exact_orbit_reason"
                pt[key] = str(self.exact_reason[i])
            if self.state0 is not None:
                pt["state0"] = [float(v) for v in self.state0[i]]
            if self.parameter != SPEED:
                pt[self.parameter] = float(self.parameter_value[i])
            pts.append(pt)
        out = {"id": self.id if branch_id is None else branch_id, "family": self.family,
               "method": self.method, "harmonics": self.harmonics,
               "parameter": self.parameter, "status": self.status,
               "ends": [e.value for e in self.ends], "points": pts,
               "special_points": [dict(sp) for sp in self.special_points]}
        out["exact_orbits"] = self.exact_orbit_counts()
        err = hb_error(self)
        if np.isfinite(err):
            out["hb_theta_peak_error"] = err
        if self.harmonic_convergence:
            out["harmonic_convergence"] = [dict(r) for r in self.harmonic_convergence]
        return out

    def exact_orbit_counts(self) -> dict:
        """The branch's points with an exact orbit and multipliers, those without, and
        each reason given for those without with its count."""
        found = np.asarray(self.has_exact_orbit, bool)
        reasons: dict = {}
        for ok, why in zip(found, self.exact_reason if self.exact_reason is not None else [""] * len(found)):
            if not ok:
                reasons[str(why) or "not computed"] = reasons.get(str(why) or "not computed", 0) + 1
        return {"points": int(found.size), "with_orbit": int(found.sum()),
                "without_orbit": int(found.size - found.sum()), "reasons": reasons}

    def plot(self, ax=None, **kw):
        from ..plotting.branches import plot_amplitude
        return plot_amplitude([self], ax=ax, **kw)


def _label(fam) -> str:
    f = fam.frequency_hz
    return f"DF {fam.id}: {fam.mode}, {f.min():.1f}-{f.max():.1f} Hz"


#: a branch whose step passes within this distance (scaled unknowns: amplitudes in
#: delta, the parameter in tenths of its range) of its seed is an isola, ended there
#: (continuation's ``closed_loop_tol``): on the wing's isola of LCO 3 each turn passes
#: its seed within 3e-3
CLOSED_LOOP_TOL = 0.01


class _Tracer:
    def __init__(self, model, hinge, opts: TraceOptions, speeds, parameter=SPEED, speed=None,
                 parameter_range=None):
        self.model, self.hinge, self.opts = model, hinge, opts
        self.speeds = np.asarray(speeds, float)
        self.parameter, self.fixed_speed = parameter, speed
        self.delta = float(np.max(np.abs(hinge.breakpoints)))
        self.parameter_range = parameter_range

    def parameter_scale(self) -> float:
        """The continuation parameter's scale: a tenth of its range."""
        if self.parameter == SPEED:
            span = float(self.speeds[-1] - self.speeds[0]) or float(self.speeds[-1])
            return span / 10.0
        lo, hi = self.parameter_range
        return (hi - lo) / 10.0

    def problem(self, omega_scale, harmonics=None):
        return HarmonicBalance(self.model, self.hinge, harmonics or self.opts.harmonics, self.parameter,
                               self.fixed_speed, self.opts.method, omega_scale=omega_scale,
                               parameter_scale=self.parameter_scale())

    def seed(self, amplitude, omega, value, hold_parameter: bool = False):
        """A harmonic-balance solution near the one-harmonic guess theta = ``amplitude``
        cos(omega t) at parameter ``value``: corrected with 1 harmonic (the
        describing-function equations, where the guess is nearly exact), then with more
        harmonics from the previous solution (a homotopy in H: near grazing the higher
        harmonics decide where the orbit crosses the gap edges, and Newton from the
        one-harmonic guess diverges). Each correction holds theta1, or the parameter
        with ``hold_parameter`` (where the family is steep in amplitude: near grazing
        the speed changes fast with a small change of amplitude). Returns
        ``(hb, u, p)`` or None."""
        H = self.opts.harmonics
        steps = sorted({1, min(3, H), min(5, H), min(9, H), min(15, H), H})
        q, w, val = None, omega, value
        for Hk in steps:
            hb = self.problem(omega_scale=omega, harmonics=Hk)
            if q is None:
                u0, p0 = hb.seed(amplitude, w, val)
            else:
                qk = np.zeros(hb.n_q)
                qk[: q.size] = q
                u0, p0 = hb.pack(qk, w, val)
            c = np.zeros(hb.n_unknowns + 1)
            c[-1 if hold_parameter else 1] = 1.0
            u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0,
                                     self.options(hb).with_(newton_max_iter=20), constraint=c)
            if not ok:
                return None
            q, w, val = hb.coefficients(u), hb.omega(u), hb.parameter_value(p)
        return hb, u, p

    def monitor(self, hb):
        """Monitor values per point: the balance's theta range, first harmonic, omega,
        speed and parameter value (the exact orbits come from the family's exact
        branch, :mod:`.exact`)."""
        def mon(u, p):
            lo, hi = hb.theta_range(u)
            return {"hb_theta_min": lo, "hb_theta_max": hi, "theta1": hb.theta1(u),
                    "omega": hb.omega(u), "speed": hb.speed_at(p), "value": hb.parameter_value(p)}
        return mon

    def events(self, hb):
        """Grazing of the balance's theta range at each breakpoint (its folds and branch
        points are the continuation's own events; stability changes are located on the
        exact branch)."""
        evs = []
        for b in self.hinge.breakpoints:
            evs.append(Event("grazing", lambda v, b=b: v.monitor["hb_theta_max"] - b))
            evs.append(Event("grazing", lambda v, b=b: v.monitor["hb_theta_min"] - b))
        return evs

    def stop(self, hb):
        amax = self.opts.amplitude_max * self.delta
        bp = np.asarray(self.hinge.breakpoints, float)

        def rule(v):
            lo, hi = v.monitor["hb_theta_min"], v.monitor["hb_theta_max"]
            peak = max(abs(lo), abs(hi))
            if peak > amax:
                return (f"amplitude limit: theta_peak / delta = {peak / self.delta:.3g} > "
                        f"{self.opts.amplitude_max:g} at speed {v.monitor['speed']:.6g} m/s", True,
                        LCOEnd.AMPLITUDE_LIMIT)
            if np.all((bp < lo) | (bp > hi)):
                return ("grazing: the orbit no longer reaches a gap edge (inside one linear "
                        f"region: the neutral orbit of the linear system) at speed "
                        f"{v.monitor['speed']:.6g} m/s", True, LCOEnd.GRAZING)
            if np.all(np.abs(np.abs(bp) - peak) <= 1e-4 * np.abs(bp)) and v.tangent is not None and \
                    abs(v.tangent[-1]) < 0.05:
                # at grazing the branch turns into the vertical of the neutral linear
                # orbit (the balance is not smooth there): end rather than creep on
                return ("grazing: theta_peak within 1e-4 of the gap edge, the branch turning "
                        f"vertical at speed {v.monitor['speed']:.6g} m/s", True, LCOEnd.GRAZING)
            win = self.opts.invalid_window(v.monitor["speed"]) if self.parameter == SPEED else None
            if win is not None:
                return (f"entered the speed window {win[0]:.6g}-{win[1]:.6g} m/s where the linear model "
                        "is unstable and the tabulated aerodynamics is not (flutter.validity; at speed "
                        f"{v.monitor['speed']:.6g} m/s): the model is not valid there", False,
                        LCOEnd.INVALID_SPEED_WINDOW)
            k = self.reduced_frequency(v.monitor["omega"], v.monitor["speed"])
            if self.k_max is not None and k > self.k_max * (1 + 1e-9):
                return (f"left the tabulated aerodynamics: reduced frequency k = {k:.3g} > "
                        f"k_max = {self.k_max:.3g} at speed {v.monitor['speed']:.6g} m/s "
                        "(the rational approximation is extrapolated beyond)", True,
                        LCOEnd.TABULATED_K_EXCEEDED)
            return None
        return rule

    @property
    def k_max(self):
        """Largest tabulated reduced frequency of the model's GAFs (None: not known)."""
        k = getattr(self.model, "k", None)
        return None if k is None else float(np.max(k))

    def reduced_frequency(self, omega, speed) -> float:
        """k = omega b_ref / U of the LCO's fundamental."""
        return float(omega) * self.model.b_ref / max(float(speed), 1e-300)

    def options(self, hb):
        if self.parameter == SPEED:
            pmin, pmax = self.speeds[0] / hb.parameter_scale, self.speeds[-1] / hb.parameter_scale
        else:
            pmin, pmax = (x / hb.parameter_scale for x in self.parameter_range)
        o = self.opts
        # p held in the corrector where the tangent's p component is at least 0.5 (away
        # from folds): the resolvent's eigendecomposition is then built once per step
        return ContinuationOptions(ds=o.ds, ds_min=o.ds_min, ds_max=o.ds_max, max_points=o.max_points,
                                   p_min=pmin, p_max=pmax, newton_tol=1e-9, step_tol=1e-11,
                                   newton_max_iter=10, newton_target=5, max_angle=0.3,
                                   event_tol=o.event_tol, solve_round_off=True,
                                   closed_loop_tol=CLOSED_LOOP_TOL, hold_parameter=0.5)

    def trace(self, hb, u0, p0, start_constraint=None):
        return continuation_both_ways(hb.continuation_problem(), u0, p0, self.options(hb),
                                      monitor=self.monitor(hb), events=self.events(hb),
                                      stop=self.stop(hb), start_constraint=start_constraint)


def _on_branch(lco: "LCOBranch", speed, theta1, freq, tol=0.02, speed_scale=None) -> bool:
    """Is (speed, theta1, frequency) on the polyline of an existing branch? Distances in
    the continuation's metric (theta1 in units of delta, speed in ``speed_scale``,
    default a tenth of the branch's span), to the nearest segment of the polyline, at
    most ``tol``, and the frequency within 3 %."""
    us = speed_scale or max(0.1 * np.ptp(lco.speed), 1e-9)
    P = np.column_stack([lco.speed / us, lco.theta1 / lco.freeplay])
    x = np.array([speed / us, theta1 / lco.freeplay])
    if len(P) == 1:
        d = np.linalg.norm(P - x, axis=1)
        j = 0
    else:
        a, b = P[:-1], P[1:]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", x - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
        d = np.linalg.norm(a + t[:, None] * ab - x, axis=1)
        j = int(np.argmin(d))
    return bool(d[j] < tol and abs(lco.frequency_hz[j] - freq) < 0.03 * max(freq, 1e-9))


def _kept(tr: _Tracer, br) -> np.ndarray:
    """Indices of the balance points reported: an end point whose orbit no longer
    reaches a gap edge (the stop rule's point: the neutral orbit of a linear region, not
    an LCO), beyond the tabulated reduced frequencies, or inside a speed window where
    the model is not valid, is left out."""
    bp = np.asarray(tr.hinge.breakpoints, float)
    reach = ~np.all((bp[None, :] < br.monitor["hb_theta_min"][:, None]) |
                    (bp[None, :] > br.monitor["hb_theta_max"][:, None]), axis=1)
    if tr.k_max is not None:
        k = br.monitor["omega"] * tr.model.b_ref / np.maximum(br.monitor["speed"], 1e-300)
        reach &= k <= tr.k_max * (1 + 1e-9)
    if tr.parameter == SPEED and tr.opts.invalid_speeds:
        reach &= np.array([tr.opts.invalid_window(U) is None for U in br.monitor["speed"]])
    idx = np.flatnonzero(reach)
    return np.arange(idx[0], idx[-1] + 1) if idx.size else np.arange(len(br))




def _balance_specials(tr: _Tracer, br) -> list:
    """The balance's own folds and grazing points (located on its equations)."""
    bp = np.asarray(tr.hinge.breakpoints, float)
    sps, seen = [], []
    for sp in br.special_points:
        m = sp.monitor
        if not m or sp.type not in ("fold", "grazing"):
            continue
        sp_peak = max(abs(m["hb_theta_min"]), abs(m["hb_theta_max"]))
        if sp.type == "fold" and np.all((bp < m["hb_theta_min"]) | (bp > m["hb_theta_max"]) |
                                        (np.abs(np.abs(bp) - sp_peak) <= 1e-3 * np.abs(bp))):
            continue        # at or inside grazing: the turning of the neutral linear orbit
        key = (sp.type, round(float(m["speed"]), 6))
        if sp.type == "grazing" and any(k[0] == "grazing" and abs(k[1] - key[1]) < 1e-3 * max(abs(key[1]), 1)
                                        for k in seen):
            continue
        seen.append(key)
        d = {"type": sp.type, "source": "harmonic_balance", "speed": float(m["speed"]),
             "frequency_hz": float(m["omega"] / (2 * np.pi)), "theta_peak": float(sp_peak),
             "located": bool(sp.located)}
        if tr.parameter != SPEED:
            d[tr.parameter] = float(m["value"])
        sps.append(d)
    return sps


def _to_lco(tr: _Tracer, hb, br, bid: int, family: str, exact_cache=None) -> LCOBranch:
    """The LCOBranch of a balance branch whose exact orbits are read from its family's exact
    branches (:mod:`.exact`); ``exact_cache`` (family label ->
    ExactFamily) carries them from one H to the next."""
    keep = _kept(tr, br)
    mon = {k: np.asarray(v)[keep] for k, v in br.monitor.items()}
    hb_peak = np.maximum(np.abs(mon["hb_theta_min"]), np.abs(mon["hb_theta_max"]))
    sps = _balance_specials(tr, br)
    exact = ExactFamily((), "exact orbits not computed (floquet off)")
    if tr.opts.floquet:
        known = exact_cache.get(family, ExactFamily(())) if exact_cache is not None else ExactFamily(())
        exact = exact_family(hb, [(br.u[i], float(br.p[i])) for i in keep], exact_options(tr, mon["value"]),
                             known=known)
        if exact_cache is not None:
            exact_cache[family] = exact
        lo, hi = float(np.min(mon["value"])), float(np.max(mon["value"]))
        # the span widened by 0.1 %: the exact fold that bounds the balance's end fold
        # lies off it by the balance's error, often just beyond the balance's span
        pad = 1e-3 * max(abs(lo), abs(hi))
        sps += exact_specials(tr, exact, lo - pad, hi + pad)
    pts = exact_points(tr, hb, br, keep, exact)
    mm = np.where(pts.found, pts.max_modulus, np.nan)
    stable = np.array([bool(m < 1.0) if s else None for s, m in zip(pts.found, mm)], dtype=object)
    peak = np.where(pts.found, pts.theta_peak, hb_peak)
    sps.sort(key=lambda d: d["speed"] if tr.parameter == SPEED else d[tr.parameter])
    lco = LCOBranch(bid, family, "harmonic_balance", tr.opts.harmonics, tr.parameter,
                    br.completed, br.reason, speeds_of(tr, pts.value), pts.value,
                    1.0 / pts.period, pts.period, peak, hb_peak, np.asarray(mon["theta1"]), stable, mm,
                    pts.state0, pts.found, tuple(sps), tr.delta, br, keep, exact_reason=pts.reason,
                    exact=exact)
    return lco


def hb_error(lco: LCOBranch) -> float:
    """Largest relative difference of the balance's theta_peak from the exact orbit's
    over the points of ``lco`` that have an exact orbit at the balance's own parameter
    (next to a fold the exact orbit may have been found with the parameter freed, at
    another speed: there the difference is not the balance's truncation error); NaN if
    there is none."""
    ok = np.asarray(lco.has_exact_orbit, bool).copy()
    cb, idx = lco.continuation, lco.continuation_index
    if cb is not None and idx is not None and "value" in cb.monitor:
        own = np.asarray(cb.monitor["value"], float)[idx]
        ok &= np.abs(own - lco.parameter_value) <= 1e-9 * np.maximum(np.abs(own), 1e-300)
    if not np.any(ok):
        return float("nan")
    return float(np.max(np.abs(lco.hb_theta_peak[ok] - lco.theta_peak[ok]) / lco.theta_peak[ok]))


def trace_in_parameter(model, hinge, speed_branches: Sequence[LCOBranch], parameter: str,
                       speed: float, parameter_range, options: TraceOptions = TraceOptions(),
                       log=lambda m: None) -> List[LCOBranch]:
    """LCO branches in a hinge parameter (stiffness, stiffness_ratio, freeplay) at fixed
    ``speed``, seeded where the speed branches cross that speed (with each speed
    branch's H where ``options.harmonics`` is None)."""
    out: List[LCOBranch] = []
    val0 = float(hinge.parameters[parameter])
    for sb in speed_branches:
        opts = options if options.harmonics is not None else replace(options, harmonics=sb.harmonics)
        tr = _Tracer(model, hinge, opts, [speed], parameter, speed, parameter_range)
        cb = sb.continuation
        s = sb.speed - speed
        idx = np.nonzero(np.sign(s[:-1]) * np.sign(s[1:]) <= 0)[0]
        for i in idx:
            ci = int(sb.continuation_index[i]) if sb.continuation_index is not None else int(i)
            w = 2 * np.pi * sb.frequency_hz[i]
            hb = tr.problem(omega_scale=w)
            q = _coeffs(cb, ci, hinge, opts)
            u0, p0 = hb.pack(q, _omega(cb, ci), val0)
            u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0, tr.options(hb))
            if not ok or any(_on_branch(b, speed, hb.theta1(u), hb.omega(u) / 2 / np.pi) for b in out):
                continue
            br = tr.trace(hb, u, p)
            lco = _to_lco(tr, hb, br, len(out) + 1, sb.family)
            log(f"branch {lco.id} in {parameter} ({lco.family}): {len(lco)} points, {lco.status}")
            out.append(lco)
    return out


def _coeffs(cb, i, hinge, options):
    """theta's coefficients q at point i of a speed branch (the continuation stores
    them scaled by delta)."""
    return fourier.from_unknowns(cb.u[i], options.harmonics, float(np.max(np.abs(hinge.breakpoints))))


def _omega(cb, i):
    """HB omega at point i of a speed branch (rad/s)."""
    return float(cb.monitor["omega"][i])
