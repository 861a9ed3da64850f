"""Interrupted and repeated runs: a run killed during the map and
rerun completes, reuses the finished stages and map rows, and gives results.json
identical to an uninterrupted run; two runs of one case give identical results.json.
Typical-section case (fast); the map is made long enough to be killed inside it."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml
import pytest

#: the slow tier (`-m "not slow"` leaves it out): runs, kills and reruns the lco command (about 20 s)
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def _case(tmp_path) -> Path:
    from lco_continuation.cases.yaml_reader import read_yaml
    path = ROOT / "cases" / "conner1997_typical_section.yaml"
    data = read_yaml(path.read_text(), str(path))
    data["name"] = "interrupt_rerun"
    data["simulate"] = data["simulate"][:1]
    data["map"] = {"speeds": {"start": 4.0, "stop": 22.0, "step": 1.0},
                   "theta0_over_delta": [1.0, 3.0], "duration": 10.0}
    p = tmp_path / "case.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def _lco(args, **kw):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, "-m", "lco_continuation", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _results(d: Path) -> dict:
    return json.loads((d / "results.json").read_text())


def test_killed_during_map_then_rerun_equals_uninterrupted(tmp_path):
    case = _case(tmp_path)
    ref = tmp_path / "ref"
    p = _lco(["run", str(case), "--out", str(ref), "--quiet"])
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err

    run = tmp_path / "run"
    p = _lco(["run", str(case), "--out", str(run), "--quiet"], start_new_session=True)
    cache = run / ".cache" / "map"
    deadline = time.time() + 300
    def finished_rows():
        # complete row files only (a row being written is a hidden .<name>.<random>.tmp)
        return [f for f in cache.glob("*.json") if not f.name.startswith(".")]
    while time.time() < deadline and p.poll() is None:
        if cache.is_dir() and len(finished_rows()) >= 2:
            break
        time.sleep(0.05)
    assert p.poll() is None, "the run ended before it could be killed inside the map"
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done_rows = len(finished_rows())
    assert 1 <= done_rows < 19
    partial = _results(run)
    assert "map" not in partial and "branches" in partial   # finished stages intact
    assert not list(run.glob(".*.tmp*")) and not [f for f in run.iterdir() if f.name.startswith(".results")]

    p = _lco(["run", str(case), "--out", str(run)])
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    for stage in ("modes", "aero", "rfa", "flutter", "branches", "simulate"):
        assert f"[{stage}] unchanged inputs: reused" in err
    assert f"{done_rows} of 19 rows reused" in err, err
    assert _results(run) == _results(ref)
    assert (run / "results.json").read_bytes() == (ref / "results.json").read_bytes()
    assert (run / "report.html").exists()
