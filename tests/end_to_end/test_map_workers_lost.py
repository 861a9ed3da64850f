"""A distributed map whose only worker is killed midway (loopback cluster, 127.0.0.1):
the run ends with a message saying the workers went away, the finished rows are kept,
and the rerun with a new worker completes with a map identical to a serial run's.
Typical-section case with a cheap linear chain and a map long enough to be killed in."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from lco_continuation.stages.map_rows import NO_WORKER_TIMEOUT

#: the slow tier (`-m "not slow"` leaves it out): kills a Dask worker in the middle of a map (about 20 s)
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1", OMP_NUM_THREADS="1")
N_ROWS = 19


def _case(tmp_path) -> Path:
    from lco_continuation.cases.yaml_reader import read_yaml
    path = ROOT / "cases" / "conner1997_typical_section.yaml"
    data = read_yaml(path.read_text(), str(path))
    data.update(name="workers_lost", simulate=[],
                rfa={"method": "minimum_state", "n_lags": 4, "optimize_lags": False},
                flutter={"hinge_sweep": {"start": 0.1, "stop": 10.0, "count": 3}},
                branches={"method": "describing_function", "floquet": False},
                map={"speeds": {"start": 4.0, "stop": 22.0, "step": 1.0},
                     "theta0_over_delta": [1.0, 3.0], "duration": 40.0})
    p = tmp_path / "case.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def _lco(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "lco_continuation", *args], env=ENV,
                            text=True, **kw)


def _worker(address):
    """One worker process without a nanny (nothing restarts it when killed)."""
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                             "--nthreads", "1", "--no-nanny", "--no-dashboard",
                             "--host", "127.0.0.1"], env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _rows(cache: Path) -> int:
    """Finished rows of the row cache (a row being written is a hidden .tmp file)."""
    return len([f for f in cache.glob("*.json") if not f.name.startswith(".")]) \
        if cache.is_dir() else 0


def _kill(p):
    if p.poll() is None:
        p.kill()
    p.wait(timeout=30)


def test_only_worker_killed_mid_map_then_rerun_equals_serial(tmp_path):
    from distributed import Client, LocalCluster
    case = _case(tmp_path)
    ref = tmp_path / "ref"
    p = _lco(["run", str(case), "--out", str(ref), "--quiet"], stderr=subprocess.PIPE)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    expected = json.loads((ref / "results.json").read_text())["map"]

    run = tmp_path / "run"
    cache = run / ".cache" / "map"
    with LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        address = cluster.scheduler_address
        worker = _worker(address)
        try:
            client.wait_for_workers(1, timeout=60)
            with open(tmp_path / "first.err", "w") as err_file:
                first = _lco(["run", str(case), "--out", str(run), "--scheduler", address,
                              "--quiet"], stderr=err_file)
                deadline = time.time() + 300
                while time.time() < deadline and first.poll() is None and _rows(cache) < 1:
                    time.sleep(0.05)
                assert first.poll() is None, "the run ended before its worker could be killed"
                os.kill(worker.pid, signal.SIGKILL)
                worker.wait(timeout=30)
                killed = time.time()
                first.wait(timeout=NO_WORKER_TIMEOUT + 60)
            ended_after = time.time() - killed
            err = (tmp_path / "first.err").read_text()
            assert first.returncode == 1, err
            assert "Traceback" not in err
            assert err.startswith("lco: map: "), err
            assert "no worker" in err or "workers that held its inputs went away" in err, err
            kept = _rows(cache)
            assert 1 <= kept < N_ROWS
            assert f"{kept} of {N_ROWS} map rows are done and kept in {cache}" in err, err
            assert ended_after < NO_WORKER_TIMEOUT + 30
            assert "map" not in json.loads((run / "results.json").read_text())

            worker = _worker(address)
            client.wait_for_workers(1, timeout=60)
            again = _lco(["run", str(case), "--out", str(run), "--scheduler", address],
                         stderr=subprocess.PIPE)
            _, err = again.communicate(timeout=300)
            assert again.returncode == 0, err
            assert f"[map] {kept} of {N_ROWS} rows reused" in err, err
        finally:
            _kill(worker)
    got = json.loads((run / "results.json").read_text())["map"]
    assert got == expected
