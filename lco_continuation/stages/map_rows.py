"""How the map stage runs the response map's rows: serially or on dask.distributed (a
local cluster of ``workers`` single-threaded processes on loopback, or an existing one at
``scheduler``), each finished row cached atomically under the run folder keyed by a hash
of everything it depends on, so that an interrupted map resumes where it stopped and
gives the same result. :func:`lco_continuation.simulate.maps.response_map` receives the
cached rows and a map-like callable from here."""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .. import __version__
from ..store import atomic_path
from .processes import WORKER_ENV

#: seconds a distributed map waits with no worker in the cluster before it gives up
NO_WORKER_TIMEOUT = 15.0
#: seconds between two looks at the cluster while no row finishes
POLL_INTERVAL = 0.5


def _code_hash() -> str:
    """Hash of the source of the modules a row's result depends on, so that cached rows
    are not reused after the integrator or the classifier changed."""
    h = hashlib.sha256()
    package = Path(__file__).resolve().parent.parent
    for name in ("exact.py", "simulation.py", "classify.py", "maps.py", "reference.py"):
        h.update((package / "simulate" / name).read_bytes())
    for name in ("periodic/flows.py", "periodic/crossings.py", "model/modal.py", "model/piecewise.py"):
        h.update((package / name).read_bytes())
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


class RowCache:
    """Map rows as JSON files ``<key(speed)>.json`` in ``folder``."""

    def __init__(self, folder, key: Callable[[float], str]):
        self.folder, self.key = Path(folder), key
        self.folder.mkdir(parents=True, exist_ok=True)
        for stale in self.folder.glob(".*.tmp*"):    # a row being written when a run was killed
            stale.unlink(missing_ok=True)

    def rows(self, speeds, n_columns: int) -> dict:
        """Index into ``speeds`` -> cached row, for the rows whose file is whole."""
        out = {}
        for i, speed in enumerate(speeds):
            try:
                got = json.loads((self.folder / f"{self.key(speed)}.json").read_text())
            except (OSError, ValueError):
                continue
            if len(got.get("response", [])) == n_columns:
                out[i] = got
        return out

    def store(self, speed: float, row: dict) -> None:
        with atomic_path(self.folder / f"{self.key(speed)}.json") as tmp:
            tmp.write_text(json.dumps(row))


class WorkersLost(RuntimeError):
    """The distributed cluster lost every worker (or the scheduler) before the map was
    done. ``finished`` rows were done (and stored) out of ``total``."""

    def __init__(self, why: str, finished: int, total: int):
        super().__init__(why)
        self.why, self.finished, self.total = why, finished, total


def serial_map(on_result: Callable[[object, object], None], progress=None) -> Callable:
    """A map-like callable that computes in this process, telling ``on_result(item,
    value)`` of each item as it finishes; ``progress(iterable, total=, desc=)`` wraps the
    items."""
    wrap = progress or (lambda it, total=None, desc="": it)

    def run(function, items):
        items = list(items)
        out = []
        for x in wrap(items, total=len(items), desc="map"):
            out.append(function(x))
            on_result(x, out[-1])
        return out
    return run


def _workers(client) -> int:
    """Workers the scheduler knows at this moment (0 when the scheduler cannot be asked)."""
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


def _apply(function, x):
    return function(x)


def _result(future, finished: int, total: int):
    """A finished row's value; :class:`WorkersLost` where it went away with the worker
    that held it before it was gathered (the scheduler then cancels the future)."""
    from concurrent.futures import CancelledError
    try:
        return future.result()
    except CancelledError:
        raise WorkersLost("a finished map row was lost with the worker that held it (the workers "
                          "that held its inputs went away)", finished, total) from None


def dask_map(on_result: Callable[[object, object], None], workers: Optional[int] = None,
             scheduler: Optional[str] = None, progress=None,
             no_worker_timeout: float = NO_WORKER_TIMEOUT) -> Callable:
    """A map-like callable on dask.distributed (module docstring): the function is sent
    to every worker once, ``on_result(item, value)`` is told of each item as it finishes
    (in any order), the values are returned in the items' order."""
    wrap = progress or (lambda it, total=None, desc="": it)

    def run(function, items):
        from distributed import Client, LocalCluster
        items, cluster = list(items), None
        if scheduler:
            client = Client(scheduler, timeout=10)
        else:
            cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1,
                                   processes=True, host="127.0.0.1", dashboard_address=None,
                                   env=WORKER_ENV)
            client = Client(cluster)
        try:
            [fn] = client.scatter([function], broadcast=True)
            futures = {client.submit(_apply, fn, x, pure=False): i for i, x in enumerate(items)}
            out, done = [None] * len(items), 0
            for fut in wrap(_finished(client, futures, no_worker_timeout),
                            total=len(futures), desc="map"):
                i = futures[fut]
                out[i] = _result(fut, done, len(futures))
                on_result(items[i], out[i])
                done += 1
            return out
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return run
