"""Branches of exact periodic orbits: the switching-time problem (switching.py)
continued in one parameter by the generic pseudo-arclength algorithm, the switching
sequence changed where an excursion beyond a breakpoint appears or vanishes.

Along a branch every point is certified (certificate.py) and carries its Floquet
multipliers (floquet.py). Two test functions watch the sequence: the interior margin
(the distance of the segments' interior extrema from their regions' breakpoints) and
the shortest excursion (a segment that starts and ends on one breakpoint). Where one
changes sign the grazing point is located by the continuation's bisection and the
branch goes on with the new sequence: an excursion inserted where the margin went
negative (:meth:`SwitchingSequence.split`), removed where its duration went through
zero (:meth:`SwitchingSequence.merged`). For a continuous vector field with a
discontinuous Jacobian the orbit's state varies continuously through grazing (the
discontinuity map's correction is of order 3/2 in the penetration: di Bernardo et al.,
Piecewise-smooth Dynamical Systems, 2008, sec. 7.4), so the branch continues along the
same tangent in the state and the parameter. Folds, branch points, period doubling,
Neimark-Sacker and symmetry-breaking points come from the exact multipliers and are
located the same way.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

import numpy as np

from ..continuation import ContinuationOptions, End, Event, Stop, continuation, correct
from .certificate import certify_orbit, excursion_times, interior_margin, theta_range
from .floquet import Floquet, crossing_type, floquet, stability_change
from .joining import KnownOrbits
from .leaving import leaving_orbit
from .sequence import merged_durations, split_durations
from .switching import SwitchingOrbit, SwitchingProblem, rotation, state_scales


class BranchEnd(enum.Enum):
    """Why one end of an exact branch ends."""

    PARAMETER_RANGE = "left the parameter range"
    AMPLITUDE_LIMIT = "amplitude limit"
    GRAZING = "grazing: the orbit no longer crosses a breakpoint"
    MAX_POINTS = "maximum number of points"
    STEP_COLLAPSE = "step-size collapse"
    NOT_CERTIFIED = "switching sequence not certified"
    SEQUENCE_CHANGES = "too many switching-sequence changes"
    CLOSED_LOOP = "closed loop"
    START_FAILED = "the start did not converge"
    JOINED = "joined a branch traced before"


@dataclass(frozen=True)
class ExactOptions:
    """Settings of :func:`trace_orbits`: the continuation's steps (scaled units: states
    by their size on the seed orbit, durations by its period, the parameter by
    ``p_scale``), ``max_points`` per piece (a piece that reaches it with its orbits grown
    beyond the states' scales goes on with the scales of its last orbit), the parameter range (physical units),
    ``theta_max`` (rad: the branch ends beyond), ``newton_tol`` (scaled residual),
    ``event_tol`` (fraction of a step to which special points are located) and
    ``max_changes`` of the switching sequence per direction."""

    ds: float = 0.02
    ds_min: float = 1e-8
    ds_max: float = 0.2
    max_points: int = 600
    p_min: float = -np.inf
    p_max: float = np.inf
    theta_max: float = np.inf
    newton_tol: float = 1e-9
    event_tol: float = 1e-9
    max_changes: int = 120


@dataclass(frozen=True)
class ExactSpecialPoint:
    """A located special point of an exact branch: ``type`` (grazing, fold,
    branch_point, period_doubling, neimark_sacker, symmetry_breaking), the parameter
    ``value``, the ``orbit`` there, its ``floquet`` record, ``located`` (bisection
    converged) and, for grazing, ``detail`` ("excursion appears" / "excursion
    vanishes") and the grazing extremum's ``theta`` (rad)."""

    type: str
    value: float
    orbit: SwitchingOrbit
    floquet: Floquet
    located: bool
    detail: str = ""
    theta: float = float("nan")
    theta_range: Tuple[float, float] = (float("nan"), float("nan"))


@dataclass(frozen=True, eq=False)
class ExactBranch:
    """Exact orbits along a parameter: per point the parameter ``value``, the
    ``orbits`` (:class:`SwitchingOrbit`), their ``floquet`` records, theta's range
    ``theta_min``/``theta_max`` (rad) and the ``piece`` (one per switching sequence,
    each with its :class:`SwitchingProblem` in ``problems``); the ``special_points``
    in branch order and how each end ended (``ends``: (BranchEnd, message) for the
    low-index end and the high-index end)."""

    value: np.ndarray
    orbits: Tuple[SwitchingOrbit, ...]
    floquet: Tuple[Floquet, ...]
    theta_min: np.ndarray
    theta_max: np.ndarray
    piece: np.ndarray
    problems: Tuple[SwitchingProblem, ...]
    special_points: Tuple[ExactSpecialPoint, ...]
    ends: Tuple[Tuple[BranchEnd, str], Tuple[BranchEnd, str]]

    def __len__(self):
        return self.value.size

    @property
    def theta_peak(self) -> np.ndarray:
        return np.maximum(np.abs(self.theta_min), np.abs(self.theta_max))

    @property
    def closed_loop(self) -> bool:
        """Both ends returned to orbits the branch traced itself: a closed loop (an
        isola) traced round, its ends on its own chords."""
        return all(end is BranchEnd.CLOSED_LOOP for end, _ in self.ends)

    @property
    def max_modulus(self) -> np.ndarray:
        return np.array([f.max_modulus for f in self.floquet])


@dataclass
class _Watch:
    """What the stop rule saw at the last point: the sequence change it asks for."""

    change: Optional[tuple] = None


def _monitor(problem: SwitchingProblem):
    def mon(u, p):
        orb = problem.orbit(u, p)
        seq, rs = orb.sequence, orb.regions
        bp = rs.breakpoints
        T = float(np.sum(orb.durations))
        good, rng, kbad = certify_orbit(orb)
        if not good:
            rng = theta_range(orb)
        margin = interior_margin(rs.flows, orb.X, orb.durations, seq, bp)
        exc = [k for k in range(seq.m) if seq.end_level(k) == seq.segment(k)[1]]
        k_short = min(exc, key=lambda k: orb.durations[k]) if exc else None
        shortest = float(orb.durations[k_short]) / T if exc else np.inf
        fq = floquet(orb.product, seq.mirror)
        return {"orbit": orb, "floquet": fq, "certified": float(good), "theta_min": rng[0],
                "theta_max": rng[1], "margin": margin[0] / float(np.abs(bp).max()),
                "margin_at": margin[1:], "shortest": shortest, "k_short": k_short,
                "max_modulus": fq.max_modulus, "uncertified_segment": kbad}
    return mon


def _events():
    def classify(before, after):
        return stability_change(before.monitor["floquet"], after.monitor["floquet"],
                                bool(np.sign(before.tangent[-1]) != np.sign(after.tangent[-1])))
    # located until the grazing extremum is within 1e-11 of the breakpoints' size of
    # its breakpoint, or the vanishing excursion shorter than 1e-5 of the period: its
    # depth beyond the breakpoint, of order (2 pi tau / T)^2 theta / 8, is then below
    # 1e-9 of theta (the duration of a short excursion is ill-conditioned, of the order
    # of the square root of the corrector's tolerance: its values scatter there)
    return [Event("grazing_appears", lambda v: v.monitor["margin"], value_tol=1e-11),
            Event("grazing_vanishes", lambda v: v.monitor["shortest"], value_tol=VANISHED),
            Event("stability", lambda v: v.monitor["max_modulus"] - 1.0, classify, tol=1e-6,
                  classify_located=lambda v: crossing_type(v.monitor["floquet"]))]


def _stop(watch: _Watch, opts: ExactOptions, problem: SwitchingProblem, known: Optional[KnownOrbits],
          own: Optional[KnownOrbits] = None):
    """The stop rule of one piece. A point beyond a grazing point is not an orbit of the
    piece's sequence: in the step to it only the grazing event is located (the others
    there are the switching problem's singular turn at grazing, or artefacts of that
    point). A point on a ``known`` branch ends the branch (it goes on as that one); a
    point on an ``own`` piece (one this branch traced before, in either direction)
    closes the branch's loop."""
    vanishes = Stop("an excursion vanishes", locate=("grazing_vanishes",))

    def rule(v):
        m = v.monitor
        if m["shortest"] < 0:
            watch.change = ("merge", m["k_short"])
            return vanishes
        if m["margin"] < 0 and _at_vanished_excursion(m):
            watch.change = ("merge", m["k_short"])      # its end crossing, not a new excursion
            return vanishes
        if m["margin"] < 0:
            k, t, side = m["margin_at"]
            watch.change = ("split", k, t, side)
            return Stop("an excursion appears", locate=("grazing_appears",))
        if m["certified"] < 0.5 and _at_vanishing(m):
            watch.change = ("merge", m["k_short"])      # the vanishing excursion, at zero length
            return vanishes
        if m["certified"] < 0.5:
            watch.change = ("uncertified",)
            return Stop("switching sequence not certified", locate=())
        if max(abs(m["theta_min"]), abs(m["theta_max"])) > opts.theta_max:
            watch.change = ("amplitude",)
            return Stop("amplitude limit", True)
        if known and known.joins(problem, v.u, v.p, opts.ds):
            watch.change = ("joined",)
            return Stop("joined a branch traced before", True)
        if own and own.joins(problem, v.u, v.p, opts.ds):
            watch.change = ("closed",)
            return Stop("closed loop: returned to an orbit traced before on this branch", True)
        return None
    return rule


#: an excursion shorter than this fraction of the period has vanished (the grazing
#: event's location tolerance, :func:`_events`)
VANISHED = 1e-5


def _at_vanished_excursion(m, near: float = 1e-4) -> bool:
    """Whether the margin's extremum beyond a breakpoint lies within ``near`` of the
    period from the shortest excursion's ends, in the segment beside it, while that
    excursion is shorter than :data:`VANISHED`: at zero length the excursion's return
    crossing is ill-conditioned (its rate, of the order of the depth's square root,
    can have either sign), so the segment after it may start on the wrong side of the
    breakpoint. That is the excursion vanishing, not a new one appearing."""
    ks, (k, t, _) = m["k_short"], m["margin_at"]
    if ks is None or k is None or not m["shortest"] < VANISHED:
        return False
    dur = m["orbit"].durations
    n, T = dur.size, float(np.sum(dur))
    return bool((k == (ks + 1) % n and t < near * T) or (k == (ks - 1) % n and dur[k] - t < near * T))


def _at_vanishing(m, near: float = 1e-3) -> bool:
    """Is the segment the certificate could not prove the shortest excursion, or, where
    that is shorter than ``near`` of the period, one of its two neighbours? As an
    excursion shrinks to zero its end crossings, which are its neighbours' ends too,
    turn tangential, and the certificate cannot prove a tangential crossing."""
    k, ks = m["uncertified_segment"], m["k_short"]
    if k is None or ks is None:
        return False
    n = m["orbit"].sequence.m
    return k == ks or (m["shortest"] < near and k in ((ks - 1) % n, (ks + 1) % n))


def _continuation_options(opts: ExactOptions, problem: SwitchingProblem) -> ContinuationOptions:
    # folds to 1e-6 of the step: near a fold the tangent's parameter component (the
    # test) carries the corrector's error, about 1e-6 of the tangent, so it cannot be
    # located closer; branch points to 1e-4 (their det test spans 1e-140 and less)
    return ContinuationOptions(ds=opts.ds, ds_min=opts.ds_min, ds_max=opts.ds_max,
                               max_points=opts.max_points, p_min=opts.p_min / problem.p_scale,
                               p_max=opts.p_max / problem.p_scale, newton_tol=opts.newton_tol,
                               step_tol=1e-12, newton_max_iter=12, newton_target=4, max_angle=0.3,
                               detect_branch_points=True, event_tol=opts.event_tol, branch_point_tol=1e-4,
                               fold_tol=1e-6, noise_floor=True,
                               event_max_iter=60)


_ENDS = {End.PARAMETER_RANGE: BranchEnd.PARAMETER_RANGE, End.MAX_POINTS: BranchEnd.MAX_POINTS,
         End.STEP_COLLAPSE: BranchEnd.STEP_COLLAPSE, End.START_FAILED: BranchEnd.START_FAILED,
         End.CLOSED_LOOP: BranchEnd.CLOSED_LOOP}


class _Pieces(list):
    """The pieces of one direction, each added to ``own`` (KnownOrbits) as it is kept."""

    def __init__(self, own: KnownOrbits):
        super().__init__()
        self.own = own

    def keep(self, piece) -> None:
        self.append(piece)
        self.own.add([m["orbit"] for m in piece.points])


@dataclass
class _Piece:
    problem: SwitchingProblem
    points: list                 # monitor dicts, in tracing order
    special: list = field(default_factory=list)


def _special(sp) -> Optional[ExactSpecialPoint]:
    m = sp.monitor
    if not m or "orbit" not in m:
        return None
    typ, detail = sp.type, ""
    if typ.startswith("grazing_"):
        typ, detail = "grazing", ("excursion appears" if sp.type == "grazing_appears" else "excursion vanishes")
    orb = m["orbit"]
    theta = float("nan")
    if typ == "grazing":
        theta = _grazing_theta(m, detail)
    rng = (float(m["theta_min"]), float(m["theta_max"]))
    if not np.all(np.isfinite(rng)):
        rng = theta_range(orb)
    return ExactSpecialPoint(typ, orb.value, orb, m["floquet"], bool(sp.located), detail, theta, rng)


def _grazing_theta(m, detail) -> float:
    """theta at the grazing extremum of a located grazing point (rad)."""
    orb = m["orbit"]
    seq, rs = orb.sequence, orb.regions
    if detail == "excursion appears":
        k, t, _ = m["margin_at"]
        if k is None:
            return float("nan")
        fl = rs.flows[seq.regions[k]]
        return float(fl.theta(fl.weights(orb.X[k]), [t], order=0)[0][0])
    k = m["k_short"]
    return float(rs.breakpoints[seq.segment(k)[1]]) if k is not None else float("nan")


def _split_start(problem, before, after, change, fractions=(1.0, 0.5, 0.25, 0.1, 0.03, 0.01)):
    """The first orbit after an excursion appeared in segment k, between the grazing
    point ``before`` and the point ``after`` beyond it (an orbit of the old sequence that
    crosses the breakpoint inside segment k): the new sequence seeded by the crossing
    times of the level on an old-sequence orbit a fraction of the way from ``before`` to
    ``after`` (all the way first, then closer to the grazing point, until the new orbit
    is certified with no other extremum beyond its region), solved at its parameter.
    Where no such orbit exists beyond the grazing point, the branch turns back there (a
    grazing-induced fold): the new sequence is then solved at the parameters mirrored to
    the grazing point's near side, seeded by ``after``'s crossing times.
    Returns ``(problem, orbit, the grazing point in the new unknowns (a zero-length
    excursion), the direction to go on)`` or None. The direction is the one in which the
    new excursion lengthens (:func:`_lengthening`): the secant from the grazing point to
    the start can point the other way along the branch, where the states at the switches
    move by more than the durations and the parameter (their dependence on the excursion's
    length is not linear that close to grazing)."""
    _, k, t_e, side = change
    new = problem.with_sequence(after["orbit"].sequence.split(k, side))
    za = np.append(*problem.pack(after["orbit"].x0, after["orbit"].durations, after["orbit"].value))
    zb = np.append(*problem.pack(before["orbit"].x0, before["orbit"].durations, before["orbit"].value))
    start = next(_split_candidates(problem, new, before, after, zb, za, k, side, fractions), None)
    if start is None:
        return None
    g = before["orbit"]
    _, tg, _ = before["margin_at"] if before.get("margin_at", (None,))[0] == k else (k, t_e, side)
    zg = np.append(*new.pack(g.x0, split_durations(g.durations, k, tg, tg), g.value))
    return new, start, zg, _lengthening(new, k + 1)


def _lengthening(problem: SwitchingProblem, k: int) -> np.ndarray:
    """The guess of a tangent (unknowns and parameter, scaled) along which the duration
    of segment k of ``problem`` grows."""
    guess = np.zeros(problem.x_scale.size + problem.sequence.m + 1)
    guess[problem.x_scale.size + k] = 1.0
    return guess


def _split_candidates(problem, new, before, after, zb, za, k: int, side: int, fractions):
    """The certified orbits of the split sequence ``new`` (no other extremum beyond its
    region, every duration positive) that :func:`_split_start` tries in turn: beyond
    the grazing point first, then on its near side."""
    check = _monitor(new)

    def certified(start):
        if start is None:
            return False
        m = check(*new.pack(start.x0, start.durations, start.value))
        return m["certified"] > 0.5 and m["margin"] >= 0 and m["shortest"] > 0
    for f in fractions:
        old = after["orbit"] if f == 1.0 else _between(problem, zb, za, f)
        start = _split_solve(new, old, k, side) if old is not None else None
        if certified(start):
            yield start
    a, b = after["orbit"], before["orbit"]
    for f in fractions:
        start = _split_solve(new, a, k, side, value=b.value - f * (a.value - b.value))
        if certified(start):
            yield start


def _between(problem, zb, za, f):
    """The old sequence's orbit a fraction ``f`` of the way from ``zb`` to ``za`` (Newton on
    the hyperplane normal to the secant)."""
    if not np.any(za != zb):
        return None
    z = zb + f * (za - zb)
    u, p, ok, res, _ = correct(problem.continuation_problem(), z[:-1], z[-1],
                               ContinuationOptions(newton_tol=1e-9, step_tol=1e-12, newton_max_iter=16),
                               constraint=za - zb)
    return problem.orbit(u, p, res) if ok else None


def _split_solve(new, old: SwitchingOrbit, k: int, side: int, value=None):
    """The new sequence's orbit at ``old``'s parameter (or ``value``), seeded by the times
    where ``old`` crosses the level inside segment k around its extremum there."""
    seq, rs = old.sequence, old.regions
    margin, kk, t_e, sd = interior_margin(rs.flows, old.X, old.durations, seq, rs.breakpoints)
    if kk != k or sd != side or not margin < 0:
        return None
    fl = rs.flows[seq.regions[k]]
    lo, hi = seq.region_bounds(k, rs.breakpoints)
    times = excursion_times(fl, fl.weights(old.X[k]), float(old.durations[k]), hi if side > 0 else lo, side, t_e)
    if times is None:
        return None
    return new.solve(old.x0, split_durations(old.durations, k, *times), old.value if value is None else value)


#: what :func:`_merge_start` returns where the orbit no longer crosses a breakpoint
LEAVES_SWITCHING = "leaves switching"


def _merge_start(problem, before, behind, k, ahead: float = 0.05):
    """The first orbit after the excursion of segment k vanished at the located grazing
    point ``before`` (``behind``: the last orbit before it): the sequence rotated so
    that k is inside and segments k-1, k, k+1 joined; the new branch is entered a
    fraction ``ahead`` of the last step beyond the grazing point (on the hyperplane
    normal to the step: at the grazing point itself the interior extremum touches the
    breakpoint). Returns ``(problem, orbit, the grazing point in the new unknowns, the
    direction to go on)``; :data:`LEAVES_SWITCHING` where the joined sequence stays in
    one region (no excursion left: the branch ends); None where the joined sequence has
    no orbit there."""
    seq = before["orbit"].sequence
    if seq.m < 3:
        return LEAVES_SWITCHING
    shift = (k - 1) % seq.m
    rseq = seq.rotated(shift)
    mseq = rseq.merged(1)
    if mseq is None:
        return None
    if len(set(mseq.full().regions)) < 2:
        return LEAVES_SWITCHING
    new = problem.with_sequence(mseq)

    def mapped(m):
        _, x0, tau = rotation(m["orbit"], shift)
        return np.append(*new.pack(x0, merged_durations(tau, 1), m["orbit"].value))
    zg, zb = mapped(before), mapped(behind)
    step = zg - zb
    if not np.linalg.norm(step) > 0:
        return None
    z = zg + ahead * step
    u, p, ok, res, _ = correct(new.continuation_problem(), z[:-1], z[-1],
                               ContinuationOptions(newton_tol=1e-9, step_tol=1e-12, newton_max_iter=16),
                               constraint=step)
    if not ok:
        return None
    start = new.orbit(u, p, res)
    if not np.all(start.durations > 0):
        return None
    return new, start, zg, step


def _trace_direction(problem: SwitchingProblem, orbit: SwitchingOrbit, direction: int, opts: ExactOptions,
                     known: Optional[KnownOrbits] = None, own: Optional[KnownOrbits] = None):
    """The pieces of the branch from ``orbit`` in one direction and how it ended. Each
    piece after a sequence change starts with the grazing orbit in its own unknowns,
    and the piece before it ends with that orbit, so that every parameter value
    between two pieces is bracketed by one; a piece that stops at the point limit with
    its orbits grown beyond the states' scales (:func:`_outgrown`) is followed by one
    that starts from its last orbit in that orbit's scales. Each piece's orbits are added to ``own``
    (the branch's pieces so far) as it ends, for the pieces after it and the other
    direction."""
    own = own if own is not None else KnownOrbits(rotations=True)
    u0, p0 = problem.pack(orbit.x0, orbit.durations, orbit.value)
    tangent0, head = None, []
    pieces = _Pieces(own)
    for _ in range(opts.max_changes + 1):
        watch = _Watch()
        br = continuation(problem.continuation_problem(), u0, p0, _continuation_options(opts, problem),
                          direction=direction, tangent0=tangent0, monitor=_monitor(problem),
                          events=_events(), stop=_stop(watch, opts, problem, known, own))
        if br.end is End.START_FAILED:
            return pieces, (BranchEnd.START_FAILED, br.reason)
        pts = head + [{k: br.monitor[k][i] for k in br.monitor} for i in range(len(br))]
        change = watch.change
        if change is None and br.end is End.MAX_POINTS and _outgrown(problem, pts[-1]["orbit"]):
            # the orbits have outgrown the states' scales (the steps' bound, in scaled
            # units, shrinks in proportion): go on from the last orbit with its own scales
            pieces.keep(_Piece(problem, pts, _specials(br)))
            last = pts[-1]["orbit"]
            new = problem.rescaled(state_scales(last.X))
            tangent0 = new.scaled_direction(br.tangent[-1], problem)
            problem, head = new, []
            u0, p0 = problem.pack(last.x0, last.durations, last.value)
            continue
        if change is None or change[0] in ("amplitude", "joined", "closed"):
            pieces.keep(_Piece(problem, pts, _specials(br)))
            if change is None:
                return pieces, (_ENDS.get(br.end, BranchEnd.STEP_COLLAPSE), br.reason)
            if change[0] == "amplitude":
                return pieces, (BranchEnd.AMPLITUDE_LIMIT, br.reason)
            end = BranchEnd.JOINED if change[0] == "joined" else BranchEnd.CLOSED_LOOP
            return pieces, (end, f"{br.reason} at {problem.family.parameter} = {pts[-1]['orbit'].value:.6g}")
        after = pts.pop()                           # beyond the grazing point: not an orbit of this sequence
        kind = {"split": "grazing_appears", "merge": "grazing_vanishes"}.get(change[0])
        before = _located_monitor(br, kind)
        if before is None and change[0] == "merge" and len(pts) >= 2:
            # the excursion reached zero length at the last point (its certificate, not
            # the duration's sign, ended the piece): that point is the grazing point
            before = pts.pop()
        elif before is None and change[0] == "split" and pts:
            # the interior extremum was born beyond the breakpoint between the last two
            # points (no sign change of the margin to locate): the new sequence starts
            # from the point beyond, the last point stands for the grazing point
            before = dict(pts[-1], margin_at=(change[1], change[2], change[3]))
        sps = _specials(br)
        if change[0] == "uncertified" or before is None:
            pieces.keep(_Piece(problem, pts, sps))
            return pieces, (BranchEnd.NOT_CERTIFIED, f"{br.reason} at {problem.family.parameter} = "
                            f"{after['orbit'].value:.6g} (segment {after['uncertified_segment']} of "
                            f"{after['orbit'].sequence})")
        pieces.keep(_Piece(problem, pts + [before], sps))
        if change[0] == "split":
            nxt = _split_start(problem, before, after, change)
        else:
            last = pts[-1]
            nxt = _merge_start(problem, before, last, _k_short(before, change[1]))
        if nxt is LEAVES_SWITCHING:
            _locate_leaving(pieces[-1], problem, pts, _k_short(before, change[1]))
            return pieces, (BranchEnd.GRAZING, f"grazing at {problem.family.parameter} = "
                            f"{pieces[-1].points[-1]['orbit'].value:.6g}: no excursion left beyond a breakpoint")
        if nxt is None:
            return pieces, (BranchEnd.NOT_CERTIFIED, f"no orbit with the new switching sequence after "
                            f"grazing at {problem.family.parameter} = {before['orbit'].value:.6g} "
                            f"({'the excursion vanishing' if change[0] == 'merge' else 'an excursion appearing'})")
        problem, start, zg, tangent0 = nxt
        head = [dict(before, orbit=problem.orbit(zg[:-1], zg[-1]))]
        u0, p0 = problem.pack(start.x0, start.durations, start.value)
    return pieces, (BranchEnd.SEQUENCE_CHANGES, f"more than {opts.max_changes} switching-sequence changes")


def _locate_leaving(piece: "_Piece", problem: SwitchingProblem, pts: list, k: int) -> None:
    """Where the event location of the grazing point at which the orbit's last excursion
    (segment k) vanishes did not converge (the switching problem is singular there), the
    piece's last point and that special point become the orbit built at the region's
    flutter point (:func:`.leaving.leaving_orbit`), located."""
    sp = next((x for x in reversed(piece.special) if x.type == "grazing" and x.detail == "excursion vanishes"), None)
    if sp is None or sp.located or len(pts) < 2:
        return
    orb = leaving_orbit(problem, pts[-1]["orbit"], pts[-2]["orbit"], k)
    if orb is None:
        return
    m = _monitor(problem)(*problem.pack(orb.x0, orb.durations, orb.value))
    piece.points[-1] = m
    piece.special[piece.special.index(sp)] = ExactSpecialPoint(
        "grazing", orb.value, m["orbit"], m["floquet"], True, sp.detail, sp.theta,
        (float(m["theta_min"]), float(m["theta_max"])))


#: a piece stopped at its point limit goes on rescaled where its last orbit's states
#: exceed their scales by more than this (in the largest ratio)
OUTGROWN = 4.0


def _outgrown(problem: SwitchingProblem, orbit: SwitchingOrbit) -> bool:
    """Do the orbit's states at its switches exceed ``problem``'s scales by more than
    :data:`OUTGROWN`?"""
    return bool(np.max(np.abs(orbit.X) / problem.x_scale) > OUTGROWN)


def _specials(br) -> list:
    """The branch's located special points as :class:`ExactSpecialPoint`."""
    return [x for x in (_special(sp) for sp in br.special_points) if x is not None]


def _k_short(monitor, k) -> int:
    """The vanishing segment at the located grazing point (else the stop rule's)."""
    ks = monitor.get("k_short")
    return int(ks) if ks is not None else int(k)


def _located_monitor(br, kind):
    """The monitor values at the last located special point of type ``kind``."""
    for sp in reversed(br.special_points):
        if sp.type == kind and sp.monitor and "orbit" in sp.monitor:
            return dict(sp.monitor)
    return None


def trace_orbits(problem: SwitchingProblem, orbit: SwitchingOrbit, options: ExactOptions = ExactOptions(),
                 known: Sequence = ()) -> ExactBranch:
    """The branch of exact orbits through ``orbit`` (a certified solution of
    ``problem``), continued both ways until each end's :class:`BranchEnd`; an end that
    reaches an orbit of one of the ``known`` branches (ExactBranch, traced before)
    stops there (:attr:`BranchEnd.JOINED`), one that returns to an orbit the branch
    traced itself, in another piece or the other direction, closes its loop there
    (:attr:`BranchEnd.CLOSED_LOOP`)."""
    index, own = KnownOrbits(known), KnownOrbits(rotations=True)
    down, end_down = _trace_direction(problem, orbit, -1, options, index, own)
    up, end_up = _trace_direction(problem, orbit, +1, options, index, own)
    rows, problems, sps = [], [], []
    for i, pc in enumerate(reversed(down)):
        problems.append(pc.problem)
        rows += [(len(problems) - 1, m) for m in reversed(pc.points)]
        sps += list(reversed(pc.special))
    for j, pc in enumerate(up):
        problems.append(pc.problem)
        pts = pc.points[1:] if j == 0 and rows else pc.points       # the seed, once
        rows += [(len(problems) - 1, m) for m in pts]
        sps += list(pc.special)
    return ExactBranch(np.array([m["orbit"].value for _, m in rows]), tuple(m["orbit"] for _, m in rows),
                       tuple(m["floquet"] for _, m in rows), np.array([m["theta_min"] for _, m in rows]),
                       np.array([m["theta_max"] for _, m in rows]), np.array([i for i, _ in rows]),
                       tuple(problems), tuple(sps), (end_down, end_up))
