"""Response maps over air speed and initial flap amplitude theta0/delta (Bae, Inman &
Lee 2004, Figs. 7 and 15: the rigid-flap mode displaced, the response type read from
the time history).

The map is a set of independent rows, one per speed (the exact flow of a speed is
built once and reused for all initial amplitudes). Rows run serially, on a local
dask.distributed cluster (``workers=N``: N single-threaded worker processes on
loopback) or on an existing one (``scheduler=ADDRESS``); every row is deterministic, so
all three give identical maps. Finished rows are cached atomically under ``cache_dir``
keyed by a hash of everything they depend on, so an interrupted map resumes where it
stopped and gives the same result.
"""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .. import __version__
from ..model.piecewise import piecewise_system
from ..store import atomic_path
from .classify import ClassifierOptions, classify, match_branch
from .exact import ExactFlow
from .simulation import simulate, theta_scale_of

#: label order of the map's colour scale
LABELS = ("decay", "lco", "periodic", "aperiodic", "divergent")


@dataclass(frozen=True, eq=False)
class ResponseMapResult:
    """Response map. ``response[i][j]``, ``theta_peak[i, j]`` (rad),
    ``frequency_hz[i, j]`` (Hz, NaN where the motion is at rest) and ``family[i][j]``
    (branch family of a matched LCO, or None) are for ``speeds[i]`` (m/s) and
    ``theta0_over_delta[j]``; ``delta`` rad is the hinge scale; ``reasons[i][j]`` the
    classification criterion; ``wall_time`` s."""

    speeds: np.ndarray
    theta0_over_delta: np.ndarray
    response: tuple
    theta_peak: np.ndarray
    frequency_hz: np.ndarray
    family: tuple
    reasons: tuple
    delta: float
    duration: float
    wall_time: float = 0.0

    def plot(self, families=None):
        """Labelled colour map of the response type (plotting.simulate.plot_map;
        ``families``: branch family text -> (id, label))."""
        from ..plotting.simulate import plot_map
        return plot_map(self, families)

    def to_section(self) -> dict:
        """The results.json ``map`` section (no NaN: null where undefined)."""
        def num(v):
            return None if not np.isfinite(v) else float(v)
        return {"speeds": [float(s) for s in self.speeds],
                "theta0_over_delta": [float(v) for v in self.theta0_over_delta],
                "response": [list(r) for r in self.response],
                "theta_peak": [[float(v) for v in row] for row in self.theta_peak],
                "theta_peak_over_delta": [[float(v / self.delta) for v in row]
                                          for row in self.theta_peak],
                "frequency_hz": [[num(v) for v in row] for row in self.frequency_hz],
                "family": [list(r) for r in self.family],
                "layout": "response[i][j] is for speeds[i] and theta0_over_delta[j]",
                "duration": float(self.duration),
                "method": "exact",
                "counts": {k: int(sum(r.count(k) for r in self.response)) for k in LABELS}}


def map_row(model, hinge, speed: float, theta0_over_delta: Sequence[float], duration: float,
            fs: Optional[float] = None, options: ClassifierOptions = ClassifierOptions(),
            theta_ref: Optional[float] = None) -> dict:
    """One row of the map (one speed, all initial amplitudes theta0 = theta0_over_delta
    x ``theta_ref``, default the hinge's delta): plain lists, so that a worker process
    returns it cheaply and the cache stores it as JSON."""
    system = piecewise_system(model, speed, hinge)
    flow = ExactFlow(system)
    delta = theta_ref or theta_scale_of(hinge)
    row = {"response": [], "theta_peak": [], "frequency_hz": [], "fundamental_hz": [],
           "reason": [], "n_switches": []}
    for r0 in theta0_over_delta:
        x0 = model.flap_initial_state(float(r0) * delta)
        sim = simulate(model, speed, hinge, x0, duration, fs=fs, keep_states=False, flow=flow)
        res = classify(sim, system, options)
        row["response"].append(res.response)
        row["theta_peak"].append(float(res.theta_peak))
        row["frequency_hz"].append(None if res.frequency_hz is None else float(res.frequency_hz))
        row["fundamental_hz"].append(None if res.fundamental_hz is None else float(res.fundamental_hz))
        row["reason"].append(res.reason)
        row["n_switches"].append(int(sim.switch_times.size))
    return row


def _code_hash() -> str:
    """Hash of the source of the modules a row's result depends on, so that cached rows
    are not reused after the integrator or the classifier changed."""
    h = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for name in ("exact.py", "simulation.py", "classify.py", "maps.py", "reference.py"):
        h.update((here / name).read_bytes())
    h.update((here.parent / "model" / "piecewise.py").read_bytes())
    return h.hexdigest()[:16]


def row_key(model, hinge, speed, theta0_over_delta, duration, fs, options, theta_ref=None) -> str:
    """Hash of everything a map row depends on (model arrays, hinge law, speed, initial
    amplitudes, duration, sampling, classifier settings, package version and the
    source of the time-domain modules)."""
    h = hashlib.sha256()
    for k, v in sorted(model.to_arrays().items()):
        a = np.ascontiguousarray(np.asarray(v))
        h.update(k.encode())
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    meta = {"hinge": [list(map(float, hinge.breakpoints)), list(map(float, hinge.slopes)),
                      list(map(float, hinge.offsets))],
            "speed": float(speed), "theta0": [float(v) for v in theta0_over_delta],
            "duration": float(duration), "fs": None if fs is None else float(fs),
            "theta_ref": None if theta_ref is None else float(theta_ref),
            "options": asdict(options), "version": __version__, "code": _code_hash()}
    h.update(json.dumps(meta, sort_keys=True).encode())
    return h.hexdigest()[:24]


def _read_cache(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _write_cache(path: Path, row: dict):
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(row))


def response_map(model, hinge, speeds, theta0_over_delta, duration: float, *,
                 fs: Optional[float] = None, options: ClassifierOptions = ClassifierOptions(),
                 workers: Optional[int] = None, scheduler: Optional[str] = None,
                 cache_dir=None, progress: Optional[Callable] = None,
                 branches: Optional[list] = None, theta_ref: Optional[float] = None,
                 log: Callable[[str], None] = lambda m: None) -> ResponseMapResult:
    """The response map of ``model`` with ``hinge`` over ``speeds`` (m/s) and
    ``theta0_over_delta``, each response ``duration`` s long.

    ``workers``/``scheduler``: run rows on dask.distributed (see module docstring);
    ``cache_dir``: resumable row cache; ``progress(iterable, total=, desc=)``: a
    progress-bar wrapper; ``branches``: results.json ``branches`` to label LCOs;
    ``theta_ref`` rad: the angle theta0_over_delta multiplies (default: delta)."""
    t_start = time.perf_counter()
    speeds = np.asarray(speeds, float)
    th0 = [float(v) for v in theta0_over_delta]
    keys = [row_key(model, hinge, s, th0, duration, fs, options, theta_ref) for s in speeds]
    cache = Path(cache_dir) if cache_dir is not None else None
    rows: dict = {}
    if cache is not None:
        cache.mkdir(parents=True, exist_ok=True)
        for stale in cache.glob(".*.tmp*"):         # a row being written when a run was killed
            stale.unlink(missing_ok=True)
        for i, k in enumerate(keys):
            got = _read_cache(cache / f"{k}.json")
            if got is not None and len(got.get("response", [])) == len(th0):
                rows[i] = got
        if rows:
            log(f"[map] {len(rows)} of {len(speeds)} rows reused from {cache}")
    todo = [i for i in range(speeds.size) if i not in rows]
    wrap = progress or (lambda it, total=None, desc="": it)

    def done(i, row):
        rows[i] = row
        if cache is not None:
            _write_cache(cache / f"{keys[i]}.json", row)

    if todo and (workers or scheduler):
        try:
            _run_distributed(model, hinge, speeds, th0, duration, fs, options, theta_ref, todo,
                             workers, scheduler, wrap, done)
        except WorkersLost as e:
            kept = len(rows)
            raise WorkersLost(f"{e.why}: {kept} of {speeds.size} map rows are done"
                              + (f" and kept in {cache}, rerun with a worker to complete"
                                 if cache is not None else ""), kept, speeds.size) from None
    else:
        for i in wrap(todo, total=len(todo), desc="map"):
            done(i, map_row(model, hinge, speeds[i], th0, duration, fs, options, theta_ref))

    delta = theta_ref or theta_scale_of(hinge)
    resp = tuple(tuple(rows[i]["response"]) for i in range(speeds.size))
    peak = np.array([rows[i]["theta_peak"] for i in range(speeds.size)], float).reshape(speeds.size, len(th0))
    freq = np.array([[np.nan if v is None else v for v in rows[i]["frequency_hz"]]
                     for i in range(speeds.size)], float).reshape(speeds.size, len(th0))
    fam = []
    for i in range(speeds.size):
        fr = []
        for j in range(len(th0)):
            fam_ij = None
            if branches and resp[i][j] in ("lco", "periodic"):
                from .classify import Response
                r = Response(response=resp[i][j], frequency_hz=rows[i]["frequency_hz"][j],
                             frequencies_hz=(), period=None,
                             fundamental_hz=rows[i]["fundamental_hz"][j], period_multiple=None,
                             theta_peak=rows[i]["theta_peak"][j], amplitude_trend=0.0,
                             window=(0.0, duration), reason="")
                m = match_branch(r, float(speeds[i]), branches)
                fam_ij = m["family"] if m else None
            fr.append(fam_ij)
        fam.append(tuple(fr))
    reasons = tuple(tuple(rows[i]["reason"]) for i in range(speeds.size))
    return ResponseMapResult(speeds=speeds, theta0_over_delta=np.asarray(th0), response=resp,
                             theta_peak=peak, frequency_hz=freq, family=tuple(fam),
                             reasons=reasons, delta=delta, duration=float(duration),
                             wall_time=time.perf_counter() - t_start)


#: environment of local worker processes: single-threaded BLAS (deterministic, and
#: faster for these mid-size problems)
WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


#: seconds a distributed map waits with no worker in the cluster before it gives up
NO_WORKER_TIMEOUT = 15.0
#: seconds between two looks at the cluster while no row finishes
POLL_INTERVAL = 0.5


class WorkersLost(RuntimeError):
    """The distributed cluster lost every worker (or the scheduler) before the map was
    done. ``finished`` rows were done (and cached) out of ``total``."""

    def __init__(self, why: str, finished: int, total: int):
        super().__init__(why)
        self.why, self.finished, self.total = why, finished, total


def _workers(client) -> int:
    """Workers the scheduler knows now (0 when the scheduler cannot be asked)."""
    try:
        return len(client.nthreads())
    except (OSError, TimeoutError):
        return 0


def _cancelled_error():
    """The exception ``distributed.wait`` raises when a future was cancelled."""
    try:
        from distributed.client import FuturesCancelledError
        return FuturesCancelledError
    except ImportError:          # older distributed: cancelled futures end the wait quietly
        from asyncio import CancelledError
        return CancelledError


def _finished(client, futures, no_worker_timeout: float):
    """Yield the futures as they finish; raise :class:`WorkersLost` when the cluster has
    had no worker for ``no_worker_timeout`` s, or a row was cancelled (its inputs lost
    with the workers that held them)."""
    from distributed import wait
    cancelled_error = _cancelled_error()
    pending, count, alone_since = set(futures), 0, None
    while pending:
        try:
            wait(list(pending), timeout=POLL_INTERVAL, return_when="FIRST_COMPLETED")
        except (TimeoutError, cancelled_error):
            pass                # a poll: finished, cancelled and lost rows are told apart below
        ready = sorted((f for f in pending if f.status != "pending"), key=futures.get)
        pending.difference_update(ready)
        for fut in ready:
            if fut.status != "cancelled":
                count += 1
                yield fut
        if any(f.status == "cancelled" for f in ready):
            raise WorkersLost("a map row was cancelled by the scheduler (the workers that "
                              "held its inputs went away)", count, len(futures))
        if ready or _workers(client) > 0:
            alone_since = None
        elif alone_since is None:
            alone_since = time.monotonic()
        elif time.monotonic() - alone_since > no_worker_timeout:
            raise WorkersLost(f"the cluster has had no worker for {no_worker_timeout:g} s",
                              count, len(futures))


def _run_distributed(model, hinge, speeds, th0, duration, fs, options, theta_ref, todo,
                     workers, scheduler, wrap, done, no_worker_timeout=NO_WORKER_TIMEOUT):
    from distributed import Client, LocalCluster
    cluster = None
    if scheduler:
        client = Client(scheduler, timeout=10)
    else:
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None, env=WORKER_ENV)
        client = Client(cluster)
    try:
        [m_f] = client.scatter([model], broadcast=True)
        futures = {client.submit(map_row, m_f, hinge, float(speeds[i]), th0, duration, fs,
                                 options, theta_ref, pure=False): i for i in todo}
        for fut in wrap(_finished(client, futures, no_worker_timeout), total=len(futures),
                        desc="map"):
            done(futures[fut], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
